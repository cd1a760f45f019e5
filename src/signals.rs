//! SIGTERM and SIGINT: the first asks every run of this process to write a
//! checkpoint and stop ([`tessera_runner::Interrupt`]); the process then
//! exits with [`crate::INTERRUPTED`]. A second SIGINT (Ctrl-C twice) exits at
//! once. Slurm sends SIGTERM at a job's time limit and on preemption, some
//! time before SIGKILL, which is what this is for.

use signal_hook::consts::{SIGINT, SIGTERM};
use std::sync::OnceLock;
use tessera_runner::Interrupt;

/// The process's interrupt, its handlers installed on first use.
pub fn interrupt() -> Interrupt {
    static INTERRUPT: OnceLock<Interrupt> = OnceLock::new();
    INTERRUPT
        .get_or_init(|| {
            let interrupt = Interrupt::new();
            let flag = interrupt.flag();
            // The conditional exit first: it only fires once the flag is set.
            let installed = signal_hook::flag::register_conditional_shutdown(SIGINT, 130, flag.clone())
                .and_then(|_| signal_hook::flag::register(SIGINT, flag.clone()))
                .and_then(|_| signal_hook::flag::register(SIGTERM, flag.clone()));
            if let Err(e) = installed {
                tracing::warn!("cannot install the SIGTERM/SIGINT handlers: {e}");
            }
            interrupt
        })
        .clone()
}

/// `` `tessera <this command line> --resume` ``: how a campaign that SIGTERM
/// stopped is finished (its `--force`, `--reuse` and `--resume` left out).
pub fn resume_command() -> String {
    let flags: Vec<String> = std::env::args()
        .skip(1)
        .filter(|f| !matches!(f.as_str(), "--force" | "--reuse" | "--resume"))
        .collect();
    format!("`tessera {} --resume`", flags.join(" "))
}
