//! Building a plugin library of this workspace from a test, one build at a
//! time.
//!
//! `cargo build -p clock_fate --features …` writes
//! `<target>/<profile>/libclock_fate.so` whatever the features, so a test
//! that builds one variant and then copies that file must not let another
//! test build a different variant in between. Every such build and its copy
//! hold [`LOCK`].

use std::sync::Mutex;

/// Held from a plugin build until its library file has been copied away.
pub static LOCK: Mutex<()> = Mutex::new(());

/// Holds [`LOCK`], even after a test panicked while holding it.
pub fn lock() -> std::sync::MutexGuard<'static, ()> {
    LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}
