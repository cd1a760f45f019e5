//! # tessera-report
//!
//! What a run leaves on disk, and the pictures of it: the names of a run
//! directory's files ([`files`]), safe writing of output directories
//! ([`out_dir`]: refusal of a non-empty directory, atomic writes; [`lock`]:
//! one writer per directory; [`done`]: the marker of how a run ended), the
//! `summary.json` document and the state file ([`summary`]), tolerant CSV
//! tables ([`csv`]), the tissue picture ([`tissue`]), the generic line chart
//! ([`chart`]), the heat map of a value over a grid ([`heatmap`]) and the plots of a run directory ([`run_plots`]), and the fit
//! report of a CSV column pair behind `tessera fit` ([`fit_report`]: strict
//! CSV reading, `fit.json`, `fit.svg`), and the frames of a run: the tissue
//! cell by cell ([`frame`]), as VTU files and a `.pvd` for ParaView
//! ([`vtu`]), as rows of the per-cell table ([`cells_table`]) and as an
//! animated GIF ([`movie`], drawn with the bundled pixel font [`glyphs`]).
//!
//! **May depend on:** `tessera-core` (the engine it describes) and
//! `tessera-fit` (the fits it reports). Not on scenarios or on running: it
//! writes and reads files of results, whoever made them.
//!
//! **Promises:** output is deterministic — the same input gives the same
//! bytes (fixed precision, no timestamps, sorted maps); a file is never seen
//! half-written; a missing or unreadable file given to a reader is empty data
//! (logged), never a panic. It never prints (errors are `thiserror` enums,
//! logs go through `tracing`).

pub mod cells_table;
pub mod chart;
pub mod csv;
pub mod done;
pub mod files;
pub mod fit_report;
pub mod frame;
pub mod glyphs;
pub mod heatmap;
pub mod lock;
pub mod movie;
pub mod out_dir;
pub mod run_plots;
pub mod summary;
pub mod tissue;
pub mod vtu;

pub use out_dir::{check_out_dir, write_atomic, OutputError};
pub use summary::{state_json, summarize, Summary};
