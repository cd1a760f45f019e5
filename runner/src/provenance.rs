//! What a run directory was run from, and the reuse rule: whether a
//! finished run directory holds the run of a given scenario.
//!
//! A run directory records its resolved scenario (`scenario.resolved.ron`),
//! which names a start state by its path only. A run that starts from a
//! state file (`initial: FromState(...)`) also records the state's bytes
//! when it starts: their length and FNV-1a digest ([`StateDigest`], the
//! digest the relaxation store keys its stages by) in `start_state.json`:
//!
//! ```json
//! {
//!   "bytes": 238112,
//!   "fnv1a": "3f0c5e1d2a4b6978"
//! }
//! ```
//!
//! # The reuse rule
//!
//! A finished run directory holds the run of a loaded scenario
//! ([`holds_run_of`]) when its resolved scenario is the scenario's resolved
//! text, byte for byte, and its start state is unchanged:
//!
//! - a run that starts from no state file (a generated start) has nothing
//!   more to compare;
//! - a directory with `start_state.json` holds the run if the state file's
//!   bytes now have the recorded length and digest;
//! - a directory written before runs recorded the digest (no
//!   `start_state.json`) holds the run if the state file was last modified
//!   no later than the directory's `scenario.resolved.ron` was written. The
//!   run read the state before it wrote that file, so a state modified
//!   after it (regenerated, checked out anew) may hold other bytes than the
//!   run started from, and its run is made again; one not modified since is
//!   the one the run read. Trusting the text alone would reuse a run of a
//!   regenerated state at the same path, and treating every such directory
//!   as unknown would make every existing campaign run everything from a
//!   state again; the modification time tells the two apart without either.
//!   When a time cannot be read the run is made again.
//!
//! `tessera resume` holds an interrupted run to the same rule: a run whose
//! start state changed since it started is not continued (its checkpoint and
//! its rows came from the old bytes), and a campaign runs it again.

use crate::RunError;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::{Path, PathBuf};
use tessera_core::checkpoint::fnv1a;
use tessera_report::files;
use tessera_report::out_dir::{io_err, remove_if_present, write_atomic};
use tessera_scenario::{Initial, Loaded, Scenario};

/// The bytes of a state file, as a run's provenance and the relaxation key
/// record them: their length and FNV-1a digest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateDigest {
    /// Length (bytes).
    pub bytes: u64,
    /// FNV-1a digest of the bytes.
    pub fnv1a: u64,
}

impl StateDigest {
    /// The digest of `bytes`.
    pub fn of(bytes: &[u8]) -> StateDigest {
        StateDigest {
            bytes: bytes.len() as u64,
            fnv1a: fnv1a(bytes),
        }
    }

    /// The digest of the file at `path`.
    pub fn of_file(path: &Path) -> std::io::Result<StateDigest> {
        std::fs::read(path).map(|b| StateDigest::of(&b))
    }
}

impl fmt::Display for StateDigest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} bytes, FNV-1a {:016x}", self.bytes, self.fnv1a)
    }
}

/// `start_state.json` as written.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Record {
    bytes: u64,
    fnv1a: String,
}

/// The state file the run of `resolved` starts from (relative paths against
/// `base_dir`), or `None` for a generated start.
pub fn start_state_file(resolved: &Scenario, base_dir: &Path) -> Option<PathBuf> {
    match &resolved.initial {
        Initial::FromState { path, .. } => Some(base_dir.join(path)),
        _ => None,
    }
}

/// Record in `dir` the bytes of the state the run of `resolved` starts from
/// (or remove an earlier run's record when it starts from none).
pub(crate) fn record(dir: &Path, resolved: &Scenario, base_dir: &Path) -> Result<(), RunError> {
    let path = dir.join(files::START_STATE);
    let Some(state) = start_state_file(resolved, base_dir) else {
        return Ok(remove_if_present(&path)?);
    };
    let d = StateDigest::of_file(&state).map_err(io_err(&state))?;
    let record = Record {
        bytes: d.bytes,
        fnv1a: format!("{:016x}", d.fnv1a),
    };
    let mut json = serde_json::to_string_pretty(&record).unwrap_or_default();
    json.push('\n');
    write_atomic(&path, json.as_bytes())?;
    Ok(())
}

/// The start state's digest recorded in `dir`: `Ok(None)` when there is no
/// record (a generated start, or a directory written before records).
pub fn recorded(dir: &Path) -> Result<Option<StateDigest>, String> {
    let path = dir.join(files::START_STATE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("{}: {e}", path.display())),
    };
    let bad = |e: String| format!("{}: not a start-state record: {e}", path.display());
    let r: Record = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let fnv1a = u64::from_str_radix(&r.fnv1a, 16).map_err(|e| bad(e.to_string()))?;
    Ok(Some(StateDigest {
        bytes: r.bytes,
        fnv1a,
    }))
}

/// Why a run directory does not hold a scenario's run ([`holds_run_of`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Mismatch {
    /// Its resolved scenario is another.
    Scenario,
    /// The start state's bytes are not those the run started from.
    StartState {
        /// The state file.
        path: PathBuf,
        /// What the run started from.
        then: StateDigest,
        /// What the file holds now.
        now: StateDigest,
    },
    /// The directory records no digest and the state file was modified
    /// after the run started.
    StartStateModified {
        /// The state file.
        path: PathBuf,
    },
    /// Whether the start state is the run's cannot be told.
    Unknown {
        /// The state file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for Mismatch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Mismatch::Scenario => write!(f, "the run directory holds another scenario's run"),
            Mismatch::StartState { path, then, now } => write!(
                f,
                "the start state {} changed since the run started ({then} then, {now} now)",
                path.display()
            ),
            Mismatch::StartStateModified { path } => write!(
                f,
                "the start state {} was modified after the run started (the run directory \
                 predates start-state digests)",
                path.display()
            ),
            Mismatch::Unknown { path, reason } => write!(
                f,
                "cannot tell whether the start state {} is the one the run started from: {reason}",
                path.display()
            ),
        }
    }
}

/// Whether the finished run directory `dir` holds the run of `loaded`: the
/// same resolved scenario from the same start state (see the module for the
/// rule, and for directories written before start states were recorded).
pub fn holds_run_of(dir: &Path, loaded: &Loaded) -> Result<(), Mismatch> {
    let same_text =
        std::fs::read_to_string(dir.join(files::RESOLVED)).is_ok_and(|t| t == loaded.resolved_ron());
    if !same_text {
        return Err(Mismatch::Scenario);
    }
    start_state_unchanged(dir, &loaded.resolved, &loaded.base_dir)
}

/// Whether the start state of the run of `resolved` in `dir` is the one it
/// started from (see the module).
pub fn start_state_unchanged(dir: &Path, resolved: &Scenario, base_dir: &Path) -> Result<(), Mismatch> {
    let Some(path) = start_state_file(resolved, base_dir) else {
        return Ok(());
    };
    let unknown = |reason: String| Mismatch::Unknown {
        path: path.clone(),
        reason,
    };
    match recorded(dir).map_err(unknown)? {
        Some(then) => {
            let now = StateDigest::of_file(&path).map_err(|e| unknown(e.to_string()))?;
            if now == then {
                Ok(())
            } else {
                Err(Mismatch::StartState { path, then, now })
            }
        }
        None => {
            let modified = |p: &Path| {
                std::fs::metadata(p)
                    .and_then(|m| m.modified())
                    .map_err(|e| unknown(format!("{}: {e}", p.display())))
            };
            let (state, run) = (modified(&path)?, modified(&dir.join(files::RESOLVED))?);
            if state <= run {
                Ok(())
            } else {
                Err(Mismatch::StartStateModified { path })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_digest_is_the_length_and_fnv1a_of_the_bytes() {
        // FNV-1a 64 of "a" (the published test vector).
        let d = StateDigest::of(b"a");
        assert_eq!(d.fnv1a, 0xaf63dc4c8601ec8c);
        assert_eq!(d.to_string(), "1 bytes, FNV-1a af63dc4c8601ec8c");
    }
}
