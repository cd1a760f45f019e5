//! The sweep directory: [`lock`] makes it one sweep's at a time,
//! [`write_plan`] refuses a directory that holds an earlier sweep or other
//! files unless asked, then writes `plan.json` and every point's scenario;
//! [`read_plan`] reads them back for `--resume`.

use super::plan::{point_file, Plan};
use super::SweepError;
use std::path::Path;
use tessera_report::lock::DirLock;
use tessera_report::out_dir::{create_dir, io_err};
use tessera_report::write_atomic;

/// The plan's file in a sweep directory.
pub const PLAN: &str = "plan.json";

/// Take the sweep directory `dir` (created if missing) for this process
/// until the lock is dropped: a second sweep or `--resume` of it is refused
/// ([`tessera_report::OutputError::Locked`], bad input) while this one runs,
/// and a killed sweep leaves nothing stuck ([`DirLock`]).
pub fn lock(dir: &Path) -> Result<DirLock, SweepError> {
    create_dir(dir)?;
    Ok(DirLock::acquire(dir)?)
}

/// Write `plan` into the sweep directory `dir`. A directory that already
/// holds files is refused unless `force`: then this plan replaces the earlier
/// one, and the runs the two share (same point id and seed) are reused.
pub fn write_plan(plan: &Plan, dir: &Path, force: bool) -> Result<(), SweepError> {
    check_dir(dir, force)?;
    create_dir(&dir.join("points"))?;
    for (p, text) in plan.points.iter().zip(&plan.scenarios) {
        write_atomic(&dir.join(point_file(&p.id)), text.as_bytes())?;
    }
    let mut json = serde_json::to_string_pretty(plan).unwrap_or_default();
    json.push('\n');
    write_atomic(&dir.join(PLAN), json.as_bytes())?;
    Ok(())
}

/// What [`write_plan`] refuses: a directory that holds an earlier sweep or
/// other files (but the lock), unless `force`; a path that is not a
/// directory. Nothing is created.
pub fn check_dir(dir: &Path, force: bool) -> Result<(), SweepError> {
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::Directory(format!(
            "{} already exists and is not a directory; choose another with --out",
            dir.display()
        )));
    }
    if !force && dir.exists() {
        // The lock of this sweep ([`lock`]) does not count.
        let non_empty = std::fs::read_dir(dir)
            .map_err(io_err(dir))?
            .any(|e| e.map_or(true, |e| e.file_name() != tessera_report::files::LOCK));
        if dir.join(PLAN).is_file() {
            return Err(SweepError::Directory(format!(
                "{} holds an earlier sweep; `tessera sweep --resume {}` finishes it, --force writes this \
                 sweep into it (the runs both have are reused, its results are replaced), or choose another --out",
                dir.display(),
                dir.display()
            )));
        }
        if non_empty {
            return Err(SweepError::Directory(format!(
                "{} already exists and is not an empty directory; use --force to write into it, or choose another with --out",
                dir.display()
            )));
        }
    }
    Ok(())
}

/// Read the plan of the sweep directory `dir` (and its points' scenarios).
pub fn read_plan(dir: &Path) -> Result<Plan, SweepError> {
    let path = dir.join(PLAN);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        SweepError::Directory(format!(
            "{} is not a sweep directory that `tessera sweep` wrote: cannot read {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    let mut plan: Plan = serde_json::from_str(&text)
        .map_err(|e| SweepError::Directory(format!("{}: not a sweep plan: {e}", path.display())))?;
    plan.scenarios = Vec::with_capacity(plan.points.len());
    for p in &plan.points {
        let f = dir.join(point_file(&p.id));
        plan.scenarios
            .push(std::fs::read_to_string(&f).map_err(io_err(&f))?);
    }
    Ok(plan)
}
