//! Checkpoints: everything a run needs to continue exactly where it stopped.
//!
//! A [`Checkpoint`] holds the engine's whole state ([`EngineSnapshot`]: the
//! tessellation with its triangulation as it is, cached energies, records and
//! lineage, fate timers, counters and the RNG), the run loop's own counters
//! ([`LoopState`]), and each plugin's saved state ([`PluginState`]). Restoring
//! it into an engine built from the same scenario continues the Markov chain
//! bit for bit: the next proposal draws the same random numbers, walks the
//! triangulation in the same order and rounds the same way.
//!
//! The encoding is postcard (compact, exact bits for every `f64`, `NaN`
//! included) behind a magic header and a format version. This module only
//! turns checkpoints into bytes and back; writing them is `tessera-runner`'s job.
//!
//! **Architecture invariant:** a plugin with state that a run depends on
//! (an observer's accumulators, a moving wall's position) saves it through
//! [`crate::observer::Observer::save_state`] /
//! [`crate::boundary::Boundary::save_state`]; energy terms and fate rules are
//! read-only (`&self`) and have no state to save.

use crate::cell::{CellRecord, Mechanics};
use crate::geometry::Tessellation;
pub use crate::saved::{CheckpointError, PluginState};
use crate::status::Stats;
use crate::SimRng;
use serde::{Deserialize, Serialize};

/// First bytes of every checkpoint.
pub const MAGIC: &[u8; 8] = b"TESSCKPT";
/// Version of the checkpoint encoding; bumped whenever any saved type
/// changes (2: the tessellation names its backend, spade or kinetic; the
/// engine saves its sweep cursor; 3: the fate cycle's
/// `clock` and `draw`).
pub const VERSION: u32 = 3;

/// The fate cycle's state: marks and their end times, protection, the next
/// id, the starting population and the counters. The rule itself is not
/// saved: it comes from the scenario and has no state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FateSnapshot {
    pub(crate) config: crate::fate::FateConfig,
    pub(crate) means: crate::fate::ReferenceMeans,
    pub(crate) status: Vec<crate::status::FateStatus>,
    pub(crate) protected_until: Vec<u64>,
    pub(crate) pending: Vec<(u64, crate::geometry::CellId)>,
    pub(crate) next_id: crate::geometry::CellId,
    pub(crate) initial_n: usize,
    pub(crate) counts: crate::status::FateCounts,
}

/// The engine's whole mutable state. Built by [`crate::engine::Engine::snapshot`],
/// applied by [`crate::engine::Engine::restore`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EngineSnapshot {
    pub(crate) tess: Tessellation,
    pub(crate) type_names: Vec<String>,
    pub(crate) records: Vec<Option<CellRecord>>,
    pub(crate) mechanics: Vec<Mechanics>,
    pub(crate) energies: Vec<f64>,
    pub(crate) total: f64,
    pub(crate) reference_area: f64,
    pub(crate) phantoms: usize,
    pub(crate) rng: SimRng,
    pub(crate) stats: Stats,
    pub(crate) full_rebuild: bool,
    /// The next cell of a sweep ([`crate::engine::PickOrder::Sweep`]).
    pub(crate) sweep: usize,
    pub(crate) fate: Option<FateSnapshot>,
    pub(crate) failure: Option<String>,
    /// The boundary's own state (`None`: it has none).
    pub(crate) boundary: Option<PluginState>,
}

impl EngineSnapshot {
    /// Counters at the moment of the snapshot.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    /// Live cells at the moment of the snapshot.
    pub fn n_cells(&self) -> usize {
        self.tess.len()
    }
}

/// The run loop's own counters (see [`crate::run::run_from`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoopState {
    /// Iterations made by the loop so far (across resumes).
    pub done: u64,
    /// (proposals, acceptances) at the last time-series sample.
    pub last_sample: (u64, u64),
    /// Iteration (loop count) of the last sample.
    pub emitted_at: u64,
    /// Energy at the last convergence test (ε).
    pub reference_energy: f64,
    /// Proposals when the loop first started.
    pub start: u64,
}

/// Everything needed to continue a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The run loop.
    pub run: LoopState,
    /// The engine.
    pub engine: EngineSnapshot,
    /// Each observer's state, in scenario order (`None`: it has none).
    pub observers: Vec<Option<PluginState>>,
    /// Anything the caller needs besides (`tessera-runner`: file lengths, the scenario digest).
    pub extra: PluginState,
}

impl Checkpoint {
    /// Encode with the magic header and version.
    pub fn to_bytes(&self) -> Result<Vec<u8>, CheckpointError> {
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&VERSION.to_le_bytes());
        let body = postcard::to_stdvec(self).map_err(|e| CheckpointError::Codec(e.to_string()))?;
        out.extend_from_slice(&fnv1a(&body).to_le_bytes());
        out.extend_from_slice(&body);
        Ok(out)
    }

    /// Decode what [`Checkpoint::to_bytes`] wrote. Never panics on bad bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let rest = bytes
            .strip_prefix(MAGIC.as_slice())
            .ok_or(CheckpointError::BadMagic)?;
        if rest.len() < 12 {
            return Err(CheckpointError::Codec("truncated header".into()));
        }
        let (version, rest) = rest.split_at(4);
        let found = u32::from_le_bytes(version.try_into().unwrap_or_default());
        if found != VERSION {
            return Err(CheckpointError::Version {
                found,
                expected: VERSION,
            });
        }
        let (sum, body) = rest.split_at(8);
        if u64::from_le_bytes(sum.try_into().unwrap_or_default()) != fnv1a(body) {
            return Err(CheckpointError::Codec(
                "checksum mismatch (the file is truncated or corrupted)".into(),
            ));
        }
        let (cp, tail) = postcard::take_from_bytes::<Checkpoint>(body)
            .map_err(|e| CheckpointError::Codec(e.to_string()))?;
        if !tail.is_empty() {
            return Err(CheckpointError::Codec(format!("{} trailing bytes", tail.len())));
        }
        cp.engine.validate()?;
        Ok(cp)
    }
}

/// FNV-1a, 64 bit: detects truncation and corruption of a checkpoint (it
/// is not a cryptographic check).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl EngineSnapshot {
    /// Internal consistency of decoded data, so that a corrupted checkpoint
    /// is an error and not an out-of-bounds index later.
    fn validate(&self) -> Result<(), CheckpointError> {
        let slots = self.records.len();
        let bad = |m: String| Err(CheckpointError::Codec(m));
        if self.mechanics.len() != slots || self.energies.len() != slots {
            return bad("per-cell arrays of different lengths".into());
        }
        for &id in self.tess.ids() {
            if id as usize >= slots || self.records[id as usize].is_none() {
                return bad(format!("live cell {id} has no record"));
            }
        }
        if let Some(f) = &self.fate {
            if f.status.len() < slots || f.protected_until.len() < slots {
                return bad("fate arrays shorter than the cell table".into());
            }
        }
        self.tess.validate().map_err(CheckpointError::Codec)
    }
}
