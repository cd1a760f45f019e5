//! The progress bars every long command shares (on stderr, hidden when
//! stderr is not a terminal).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

/// The template of a bar counting runs.
pub const RUNS: &str = "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs (eta {eta})";

/// A progress bar of `len` steps on stderr (hidden when stderr is not a
/// terminal), drawn with the indicatif `template`.
pub fn progress_bar(len: u64, template: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if std::io::stderr().is_terminal() {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        },
    );
    bar.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}

/// The bar of one run: iterations, with the acceptances and energy as its message.
pub fn run_progress_bar(max_iterations: u64) -> ProgressBar {
    progress_bar(
        max_iterations,
        "{spinner} [{elapsed_precise}] {wide_bar} {human_pos}/{human_len} it (eta {eta}) {msg}",
    )
}
