//! What a plugin call returns when it fails ([`AbiError`]), and the guard
//! that every call into plugin code runs in ([`guarded`]): it catches a
//! panic, with its message and where it happened, and keeps the panic hook
//! of the plugin's own standard library quiet, so that a panic is reported
//! once — by Tessera, from the error — and not also on standard error.

use abi_stable::std_types::{RResult, RString};
use abi_stable::StableAbi;
use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

/// What went wrong inside a plugin call.
#[repr(C)]
#[derive(StableAbi, Clone, Debug, PartialEq)]
pub struct AbiError {
    /// The plugin code panicked (the shim caught it); otherwise it returned an error.
    pub panicked: bool,
    /// The panic message (with the file and line of the panic) or the error text.
    pub message: RString,
}

impl AbiError {
    pub(crate) fn error(message: String) -> AbiError {
        AbiError {
            panicked: false,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for AbiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.panicked {
            write!(f, "panicked: {}", self.message)
        } else {
            f.write_str(&self.message)
        }
    }
}

/// Result of a plugin call.
pub type AbiResult<T> = RResult<T, AbiError>;

thread_local! {
    /// Inside a guarded call: where the last panic happened (`file:line:col`).
    static GUARDED: Cell<bool> = const { Cell::new(false) };
    static LOCATION: Cell<Option<String>> = const { Cell::new(None) };
}

/// Install (once per library) a panic hook that stays silent inside a
/// guarded call and only records where the panic happened; outside one it
/// defers to the previous hook.
fn install_quiet_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if GUARDED.with(Cell::get) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}:{}", l.file(), l.line(), l.column()));
                LOCATION.with(|c| c.set(at));
            } else {
                previous(info);
            }
        }));
    });
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(non-string panic payload)".to_string()
    }
}

/// Run `f`, turning a panic or an error into an [`AbiError`].
pub(crate) fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> AbiResult<T> {
    install_quiet_hook();
    let outer = GUARDED.with(|g| g.replace(true));
    let result = catch_unwind(AssertUnwindSafe(f));
    GUARDED.with(|g| g.set(outer));
    match result {
        Ok(Ok(v)) => RResult::ROk(v),
        Ok(Err(e)) => RResult::RErr(AbiError::error(e)),
        Err(payload) => {
            let message = panic_message(&*payload);
            let message = match LOCATION.with(Cell::take) {
                Some(at) => format!("{message} (at {at})"),
                None => message,
            };
            RResult::RErr(AbiError {
                panicked: true,
                message: message.into(),
            })
        }
    }
}
