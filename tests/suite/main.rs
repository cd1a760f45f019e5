//! The integration tests of the `tessera` package, in one test binary.
//!
//! One module per subject (the file names say which). They are one binary,
//! not one per file, so that the workspace links a single test executable
//! and libtest runs every test on the same thread pool: a Slurm test that
//! waits for its cluster overlaps with tests that compute. Run one subject
//! with `cargo test --test suite cli::`, one test with its full name.
//!
//! Shared helpers: [`binary`] (running the `tessera` binary), [`common`]
//! (engine set-ups), [`run_dirs`] (comparing run directories) and
//! [`cargo_build`] (building plugin libraries one at a time).

mod binary;
mod cargo_build;
mod common;
mod run_dirs;

mod architecture;
mod bad_input;
mod book;
mod calibration_sweep;
mod channel;
mod checkpoint;
mod cli;
mod closed_pipe;
mod compare_reproductions;
mod compression;
mod disk_full;
mod dylib;
mod engine;
mod fate;
mod fit;
mod frames;
mod fuzz;
mod kinetic;
mod movie;
mod observers;
mod python_page;
mod quantities;
mod readings;
mod reference;
mod regenerate_states;
mod relaxation;
mod relaxation_shared;
mod reproduce;
mod reuse;
mod rheology;
mod slurm;
mod snapshots;
mod sorting;
mod stability;
mod state_file;
mod sweep;
