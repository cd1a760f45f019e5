//! # tessera-campaign
//!
//! Campaigns that drive many runs: the paper's whole reproduction with a
//! report beside the paper's values ([`reproduce`]) and its qualitative
//! claims judged by fixed criteria ([`claims`]), the compression rheology
//! campaigns — Table 3 and the strain-rate sweep ([`rheology`]) — and the
//! benchmarks ([`bench`]: throughput, speed against accuracy, the cost of the
//! optional per-cell quantities), declarative parameter sweeps ([`sweep`]:
//! the sweep file, its planner, the local executor, the results), and the
//! Slurm executor ([`slurm`]: a task table as a job array, followed and
//! collected through done markers); every campaign makes its run
//! directories in this process through one executor ([`one_run`]: reused,
//! resumed or run, a done marker left, stopped by SIGTERM with a checkpoint).
//! [`edits`] applies one `path = value` to every scenario of a reproduction
//! that has the path (`tessera reproduce --set`, the campaign sweeps of the
//! calibration, whose points are whole reproductions: [`sweep::campaign`]).
//!
//! **May depend on:** every library crate below it — `tessera-core`,
//! `tessera-plugins`, `tessera-fit`, `tessera-loader`, `tessera-scenario`,
//! `tessera-report` and `tessera-runner` (each run of a campaign is an
//! ordinary run directory written by [`tessera_runner::run`]); nothing
//! depends on it but the CLI.
//!
//! **Promises:** every problem with a campaign's configuration and
//! scenarios is found before the first run and reported together; runs go in
//! parallel (rayon) but each is deterministic, so a campaign's results do not
//! depend on the thread count (`report.json` is byte-identical); it never
//! prints — progress goes through callbacks, results come back as values and
//! files (errors are `thiserror` enums, logs go through `tracing`).

pub mod bench;
pub mod claims;
pub mod edits;
pub mod one_run;
pub mod reproduce;
pub mod rheology;
pub mod slurm;
pub mod sweep;
