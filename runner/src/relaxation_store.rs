//! Relaxation stages shared by the runs of one campaign (issue 22): each
//! distinct relaxation is computed once.
//!
//! A run's relaxation stage ([`crate::relaxation`]) depends on its stage
//! scenario ([`Scenario::relaxation_stage`]: the cell types, energy terms,
//! Monte Carlo settings, `reference_area`, seed, length and the state
//! file's cells and re-typing; fate, observers and the boundary are not in
//! it), on the random stream it draws from, and on the **bytes** of the
//! start state. A [`RelaxationKey`] is the text of all of that — the
//! stage's resolved RON without what its engine is not built from (name,
//! description, boundary: the stage holds the state's own domain; the fate
//! cycle: the stage has no fate rule; the output options), the state path
//! replaced by the bytes' length and FNV-1a digest ([`StateDigest`], what a
//! run directory records of its start state) — and its digest. Runs
//! that differ only in their protocol (fate rule and cycle, wall, protocol
//! length, observers, sampling) share a key.
//!
//! A [`RelaxationStore`] is a directory (a campaign's `relaxations/`) with
//! one directory per computed stage, named by the digest of its key and the
//! sample interval it was sampled at. The first run that needs a stage
//! takes the directory's lock ([`DirLock`]; a second run waits for it),
//! computes the stage there (continuing it from its checkpoint after a
//! kill), and every run, the first included, gets its own
//! `relaxation.csv` — the shared samples at its own interval — and a copy
//! of `relaxation.state.json`, byte for byte the files it would have
//! written itself: samples do not change a trajectory, and a row at an
//! interval that is a multiple of the shared one is the shared row, with
//! the acceptance ratio recomputed over the longer window exactly as the
//! engine computes it. [`RelaxationStore::expect`] announces a campaign's
//! runs beforehand, so that the one computation is sampled at the greatest
//! common divisor of their intervals.

use crate::provenance::StateDigest;
use crate::relaxation::{resolve_stage, run_stage, RELAXATION_STREAM};
use crate::{Interrupt, RunError};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Duration;
use tessera_core::checkpoint::fnv1a;
use tessera_report::files;
use tessera_report::lock::DirLock;
use tessera_report::out_dir::{io_err, remove_stale_temporaries, write_atomic};
use tessera_report::OutputError;
use tessera_scenario::{Initial, OutputOptions, PluginRef, Scenario};

/// The file of a shared stage's directory that holds its whole key.
pub const KEY_FILE: &str = "key.txt";

/// Everything a relaxation stage's result depends on but its sample
/// interval (see the module).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RelaxationKey {
    text: String,
}

impl RelaxationKey {
    /// The key's text: the stream, the state's bytes (length and digest) and
    /// the normalised stage scenario.
    pub fn text(&self) -> &str {
        &self.text
    }
    /// The FNV-1a digest of [`Self::text`].
    pub fn digest(&self) -> u64 {
        fnv1a(self.text.as_bytes())
    }
    /// The key of the stage sampled every `every` proposals (what a shared
    /// directory holds).
    fn sampled(&self, every: u64) -> String {
        format!("{}sample_every: {every}\n", self.text)
    }
}

fn stage_error(e: impl std::fmt::Display) -> RunError {
    RunError::Relaxation(e.to_string())
}

/// The relaxation key of the run of `resolved` (its resolved scenario;
/// relative paths against `base_dir`), or `None` without a relaxation.
pub fn relaxation_key(resolved: &Scenario, base_dir: &Path) -> Result<Option<RelaxationKey>, RunError> {
    let Some(stage) = resolved.relaxation_stage() else {
        return Ok(None);
    };
    let loaded = resolve_stage(&stage, base_dir)?;
    key_of(loaded.resolved, base_dir).map(Some)
}

/// The key of a stage whose resolved scenario is `stage`.
fn key_of(mut stage: Scenario, base_dir: &Path) -> Result<RelaxationKey, RunError> {
    let Initial::FromState { path, .. } = &mut stage.initial else {
        return Err(stage_error("a relaxation needs `initial: FromState(...)`"));
    };
    let full = base_dir.join(&*path);
    let bytes = std::fs::read(&full).map_err(|e| stage_error(format!("{}: {e}", full.display())))?;
    path.clear();
    // What the stage's engine is not built from: labels, the boundary (it
    // holds the state's domain), the fate cycle (the stage has no fate rule)
    // and the output options (the samples are resampled, checkpoints do
    // not change a trajectory).
    stage.name.clear();
    stage.description.clear();
    stage.boundary = PluginRef::none();
    stage.fate_cycle = Default::default();
    stage.output = OutputOptions {
        sample_every: 1,
        pictures: false,
        checkpoint_every: 0,
        checkpoint_after_seconds: 0.0,
        colour: None,
        frames: None,
    };
    Ok(RelaxationKey {
        text: format!(
            "stream: {RELAXATION_STREAM}\nstate: {}\n{}",
            StateDigest::of(&bytes),
            stage.to_ron()
        ),
    })
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// The relaxation stages of one campaign, each computed once (see the module).
#[derive(Debug)]
pub struct RelaxationStore {
    dir: PathBuf,
    /// Per key digest: the greatest common divisor of the announced sample intervals.
    intervals: Mutex<BTreeMap<u64, u64>>,
    computed: AtomicUsize,
    shared: AtomicUsize,
}

impl RelaxationStore {
    /// A store in `dir` (created when the first stage is).
    pub fn new(dir: impl Into<PathBuf>) -> RelaxationStore {
        RelaxationStore {
            dir: dir.into(),
            intervals: Mutex::new(BTreeMap::new()),
            computed: AtomicUsize::new(0),
            shared: AtomicUsize::new(0),
        }
    }

    /// Its directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Announce a run of `resolved` that will ask for its relaxation, so that
    /// the stage its key shares is sampled finely enough for every announced
    /// run (a run without a relaxation is no error).
    pub fn expect(&self, resolved: &Scenario, base_dir: &Path) -> Result<(), RunError> {
        if let Some(key) = relaxation_key(resolved, base_dir)? {
            let every = resolved.output.sample_every.max(1);
            if let Ok(mut m) = self.intervals.lock() {
                let g = m.entry(key.digest()).or_insert(every);
                *g = gcd(*g, every);
            }
        }
        Ok(())
    }

    /// Stages computed by this process (from the start or from a checkpoint).
    pub fn computed(&self) -> usize {
        self.computed.load(Ordering::Relaxed)
    }

    /// Relaxations taken from a stage already in the store.
    pub fn shared(&self) -> usize {
        self.shared.load(Ordering::Relaxed)
    }

    /// The interval the stage of `key` is sampled at for a run sampling every `every`.
    fn interval(&self, key: &RelaxationKey, every: u64) -> u64 {
        let announced = self
            .intervals
            .lock()
            .ok()
            .and_then(|m| m.get(&key.digest()).copied());
        gcd(every, announced.unwrap_or(every))
    }
}

/// Take `dir`'s lock, waiting while another run holds it (a run computing
/// the stage); an interrupt stops the wait.
fn wait_lock(dir: &Path, run_dir: &Path, interrupt: &Interrupt) -> Result<DirLock, RunError> {
    let mut logged = false;
    loop {
        match DirLock::acquire(dir) {
            Ok(lock) => return Ok(lock),
            Err(OutputError::Locked(_)) => {
                if interrupt.is_requested() {
                    return Err(RunError::Interrupted {
                        dir: run_dir.to_path_buf(),
                        iterations: 0,
                        checkpoint: false,
                    });
                }
                if !logged {
                    tracing::info!(stage = %dir.display(), "waiting for another run's relaxation");
                    logged = true;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
            Err(e) => return Err(e.into()),
        }
    }
}

/// The rows of `fine` (a `relaxation.csv` sampled at some interval) at every
/// `every` proposals from its first row, and its last row, with the
/// acceptance ratio over the window since the row before (the engine's
/// `accepted / proposals`); `every` is a multiple of the fine interval.
fn resample(fine: &str, every: u64) -> Result<String, RunError> {
    let bad = || stage_error("a shared relaxation.csv is malformed");
    let mut lines = fine.lines();
    let header = lines.next().ok_or_else(bad)?;
    let names: Vec<&str> = header.split(',').collect();
    let col = |n: &str| names.iter().position(|h| *h == n).ok_or_else(bad);
    let (it, acc, ratio) = (col("iteration")?, col("acceptances")?, col("acceptance_ratio")?);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let int = |row: &[&str], i: usize| row.get(i).and_then(|v| v.parse::<u64>().ok()).ok_or_else(bad);
    let mut out = format!("{header}\n");
    let mut last: Option<(u64, u64)> = None;
    let first = match rows.first() {
        Some(r) => int(r, it)?,
        None => return Ok(out),
    };
    for (k, row) in rows.iter().enumerate() {
        let (i, a) = (int(row, it)?, int(row, acc)?);
        if (i - first.min(i)) % every != 0 && k + 1 != rows.len() {
            continue;
        }
        let mut fields: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        if let Some((pi, pa)) = last {
            let (dp, da) = (
                i.checked_sub(pi).ok_or_else(bad)?,
                a.checked_sub(pa).ok_or_else(bad)?,
            );
            let r = if dp == 0 { f64::NAN } else { da as f64 / dp as f64 };
            *fields.get_mut(ratio).ok_or_else(bad)? = format!("{r}");
        }
        last = Some((i, a));
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    Ok(out)
}

/// The relaxation of the run of `resolved` in `dir` through `store`: the
/// shared stage of its key, computed here if no run has yet, copied into
/// `dir` as `relaxation.csv` and `relaxation.state.json` (see the module);
/// returns the run's relaxed state. A directory past its relaxation is left
/// as it is.
pub(crate) fn relax_shared(
    store: &RelaxationStore,
    resolved: &Scenario,
    base_dir: &Path,
    dir: &Path,
    interrupt: &Interrupt,
) -> Result<PathBuf, RunError> {
    let state_path = std::fs::canonicalize(dir)
        .map(|d| d.join(files::RELAXATION_STATE))
        .unwrap_or_else(|_| dir.join(files::RELAXATION_STATE));
    if state_path.is_file() {
        return Ok(state_path);
    }
    let stage = resolved
        .relaxation_stage()
        .ok_or_else(|| stage_error("the scenario has no relaxation"))?;
    let key = key_of(resolve_stage(&stage, base_dir)?.resolved, base_dir)?;
    let every = stage.output.sample_every.max(1);
    let fine = store.interval(&key, every);
    let text = key.sampled(fine);
    let digest = fnv1a(text.as_bytes());
    let shared = store.dir.join(format!("{digest:016x}"));
    std::fs::create_dir_all(&shared).map_err(io_err(&shared))?;
    let lock = wait_lock(&shared, dir, interrupt)?;
    let key_path = shared.join(KEY_FILE);
    match std::fs::read_to_string(&key_path) {
        Ok(t) if t == text => {}
        Ok(_) => {
            return Err(stage_error(format!(
                "{} holds another relaxation stage than this run's (a digest collision): \
                 remove the directory",
                shared.display()
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_atomic(&key_path, text.as_bytes())?,
        Err(e) => return Err(io_err(&key_path)(e).into()),
    }
    let shared_state = shared.join(files::RELAXATION_STATE);
    if shared_state.is_file() {
        store.shared.fetch_add(1, Ordering::Relaxed);
        tracing::info!(key = %format!("{digest:016x}"), run = %dir.display(), "relaxation stage shared");
    } else {
        remove_stale_temporaries(&shared)?;
        let mut sampled = stage.clone();
        sampled.output.sample_every = fine;
        run_stage(&sampled, base_dir, digest, &shared, true, interrupt, |_| true).map_err(|e| match e {
            RunError::Interrupted {
                iterations,
                checkpoint,
                ..
            } => RunError::Interrupted {
                dir: dir.to_path_buf(),
                iterations,
                checkpoint,
            },
            e => e,
        })?;
        store.computed.fetch_add(1, Ordering::Relaxed);
        tracing::info!(key = %format!("{digest:016x}"), run = %dir.display(), "relaxation stage computed");
    }
    let csv_path = shared.join(files::RELAXATION_CSV);
    let csv = std::fs::read_to_string(&csv_path).map_err(io_err(&csv_path))?;
    let csv = if every == fine {
        csv
    } else {
        resample(&csv, every)?
    };
    let state = std::fs::read(&shared_state).map_err(io_err(&shared_state))?;
    drop(lock);
    write_atomic(&dir.join(files::RELAXATION_CSV), csv.as_bytes())?;
    write_atomic(&state_path, &state)?;
    Ok(state_path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resampled_series_keeps_the_rows_at_the_interval_and_the_last_with_their_window_ratio() {
        let fine = "iteration,acceptances,hours,energy,acceptance_ratio\n\
                    0,0,0,-1,NaN\n5,2,0.05,-2,0.4\n10,3,0.075,-3,0.2\n15,5,0.125,-4,0.4\n17,6,0.15,-5,0.5\n";
        assert_eq!(
            resample(fine, 10).unwrap(),
            "iteration,acceptances,hours,energy,acceptance_ratio\n\
             0,0,0,-1,NaN\n10,3,0.075,-3,0.3\n17,6,0.15,-5,0.42857142857142855\n"
        );
        // An interval that reaches the last row keeps it once.
        assert_eq!(
            resample("iteration,acceptances,acceptance_ratio\n0,0,NaN\n5,1,0.2\n", 5).unwrap(),
            "iteration,acceptances,acceptance_ratio\n0,0,NaN\n5,1,0.2\n"
        );
        assert!(resample("iteration,acceptance_ratio\n0,NaN\n", 5).is_err());
        assert!(resample("iteration,acceptances,acceptance_ratio\n0,x,NaN\n", 5).is_err());
    }

    #[test]
    fn gcd_of_intervals() {
        assert_eq!(gcd(600, 25), 25);
        assert_eq!(gcd(100, 25), 25);
        assert_eq!(gcd(10, 25), 5);
        assert_eq!(gcd(7, 7), 7);
    }
}
