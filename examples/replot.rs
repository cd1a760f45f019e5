//! Redraw the plots of existing run directories from their files
//! (`timeseries.csv`, `summary.json`, `msd.csv`), with this build's chart
//! code; nothing is rerun. Used to re-render the book's run plots.
//!
//! ```text
//! cargo run --release --example replot -- RUN_DIR [RUN_DIR ...]
//! ```
//!
//! Each plot (`population.svg`, `turnover.svg`, `speed.svg`, `msd.svg`, as
//! the run's observers allow) is replaced in place. A fit directory is
//! redrawn by running `tessera fit` again, a campaign's charts by its
//! `--force --reuse` (`reproduce`, `rheology sweep`).

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    tessera_runner::ending::closed_stdout_ends_process();
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    if dirs.is_empty() {
        eprintln!("usage: replot RUN_DIR [RUN_DIR ...]");
        return ExitCode::from(2);
    }
    let mut failed = false;
    for d in &dirs {
        let dir = Path::new(d);
        if !dir.join(tessera_report::files::SUMMARY).is_file() {
            eprintln!(
                "{d}: no {} here; not a run directory",
                tessera_report::files::SUMMARY
            );
            failed = true;
            continue;
        }
        for (name, svg) in tessera_report::run_plots::from_run_dir(dir) {
            match tessera_report::write_atomic(&dir.join(name), svg.as_bytes()) {
                Ok(()) => println!("wrote {}", dir.join(name).display()),
                Err(e) => {
                    eprintln!("{e}");
                    failed = true;
                }
            }
        }
    }
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
