//! The state file (`*.state.json`) as plain data. Reading and writing the
//! file is the job of `tessera-scenario` and `tessera-report`; this module
//! only defines the shape and converts.
//!
//! ```text
//! { "format": "tessera-state", "version": 2,
//!   "domain": [[x, y], ...],            // µm, counter-clockwise
//!   "reference_area": A0,               // µm²
//!   "cell_types": { "<name>": { "stiffness": k, "adhesion": γ, "pressure": λ } },
//!   "phantom_types": ["<name>", ...],   // optional; types flagged phantom
//!   "cells": [ { "id", "x", "y", "type", "area", "perimeter", "energy", "parent", "birth",
//!                "fate", "fate_ends",                    // version 2
//!                "stiffness", "adhesion", "pressure" } ], // version 2: effective mechanics
//!   "total_energy": E, "acceptances": n, "iterations": n }
//! ```
//!
//! Version 2 adds, per cell, its fate state (`normal`, `dying`, `dividing`,
//! `protected`), the acceptance at which that state ends, and the effective
//! mechanics the energy was computed with (a dying cell's pressure is
//! `fate_cycle.dying_pressure`, a dividing cell's stiffness and adhesion are
//! scaled): with them, `total_energy` is Eq. 1 evaluated from the file alone.
//! Version 1 files (no such fields) are still read; their cells are normal
//! with their type's mechanics.

use crate::cell::{CellRecord, CellType, CellTypeId, Mechanics};
use crate::engine::Engine;
use crate::geometry::{CellId, Vec2};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The value of the `format` key.
pub const STATE_FORMAT: &str = "tessera-state";
/// The current `version` (written).
pub const STATE_VERSION: u32 = 2;
/// The versions this build reads.
pub const STATE_VERSIONS_READ: &[u32] = &[1, 2];

pub use crate::status::FateKind;

/// One cell in a state file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellState {
    /// Stable id.
    pub id: CellId,
    /// Generator x (µm).
    pub x: f64,
    /// Generator y (µm).
    pub y: f64,
    /// Cell type name.
    #[serde(rename = "type")]
    pub cell_type: String,
    /// Area (µm²), informative.
    #[serde(default)]
    pub area: f64,
    /// Perimeter (µm), informative.
    #[serde(default)]
    pub perimeter: f64,
    /// Energy (ε), informative.
    #[serde(default)]
    pub energy: f64,
    /// Mother cell id, if born by division.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<CellId>,
    /// Birth time (acceptances).
    #[serde(default)]
    pub birth: u64,
    /// Fate state (version 2; `normal` when absent).
    #[serde(default)]
    pub fate: FateKind,
    /// Count of the fate clock (acceptances; proposals under
    /// `fate_cycle.clock: Proposals`) at which the fate state ends: the deletion of a
    /// dying cell, the division of a dividing one, the end of a daughter's
    /// protection (version 2; absent for normal cells).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fate_ends: Option<u64>,
    /// Effective stiffness `k` the energy was computed with (ε/µm²; version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Effective adhesion `γ` (ε/µm; version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adhesion: Option<f64>,
    /// Effective pressure coefficient `λ` (ε; version 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<f64>,
}

impl CellState {
    /// The effective mechanics this file gives the cell: its own (version 2)
    /// or, where a field is absent (version 1), its type's from `types`.
    pub fn mechanics(&self, types: &BTreeMap<String, Mechanics>) -> Option<Mechanics> {
        let t = types.get(&self.cell_type);
        Some(Mechanics {
            stiffness: self.stiffness.or(t.map(|m| m.stiffness))?,
            adhesion: self.adhesion.or(t.map(|m| m.adhesion))?,
            pressure: self.pressure.or(t.map(|m| m.pressure))?,
        })
    }
}

/// A whole tissue state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TissueState {
    /// Always [`STATE_FORMAT`].
    pub format: String,
    /// Format version, [`STATE_VERSION`].
    pub version: u32,
    /// Domain polygon vertices, counter-clockwise (µm).
    pub domain: Vec<[f64; 2]>,
    /// `A_0` (µm²).
    pub reference_area: f64,
    /// Cell types by name.
    pub cell_types: BTreeMap<String, Mechanics>,
    /// Names of the phantom types (informative: a scenario's own `cell_types`
    /// decide); absent when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phantom_types: Vec<String>,
    /// Cells, ascending id.
    pub cells: Vec<CellState>,
    /// Total energy (ε).
    pub total_energy: f64,
    /// Accepted configurations so far.
    #[serde(default)]
    pub acceptances: u64,
    /// Iterations so far.
    #[serde(default)]
    pub iterations: u64,
}

/// Problems converting a state into cells.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// Wrong `format` key.
    #[error("not a tessera state file: format is `{0}`, expected `{STATE_FORMAT}`")]
    Format(String),
    /// Unsupported version.
    #[error("state file version {0} is not supported (this build reads versions 1 and 2)")]
    Version(u32),
    /// A cell names a type that is not defined.
    #[error("cell {id} has type `{name}`, which is not defined; defined types: {}", defined.join(", "))]
    UnknownType {
        /// Cell id.
        id: CellId,
        /// Type name.
        name: String,
        /// Defined names.
        defined: Vec<String>,
    },
    /// Two cells share an id.
    #[error("cell id {0} appears twice")]
    DuplicateId(CellId),
    /// A coordinate is not finite.
    #[error("cell {0} has a non-finite position")]
    NonFinite(CellId),
    /// No cells.
    #[error("the state has no cells")]
    Empty,
}

impl TissueState {
    /// Snapshot of an engine.
    pub fn from_engine(engine: &Engine) -> TissueState {
        let tess = engine.tessellation();
        let types = engine.cell_types();
        let cells = tess
            .ids()
            .iter()
            .map(|&id| {
                let g = tess.geometry(id);
                let p = tess.position(id).unwrap_or_default();
                let r = engine.cell(id);
                let (fate, fate_ends) = engine.fate_kind(id);
                let m = engine.mechanics(id);
                CellState {
                    id,
                    x: p.x,
                    y: p.y,
                    cell_type: types[r.cell_type as usize].name.clone(),
                    area: g.area,
                    perimeter: g.perimeter,
                    energy: engine.cell_energy(id),
                    parent: r.parent,
                    birth: r.birth,
                    fate,
                    fate_ends,
                    stiffness: Some(m.stiffness),
                    adhesion: Some(m.adhesion),
                    pressure: Some(m.pressure),
                }
            })
            .collect();
        TissueState {
            format: STATE_FORMAT.to_string(),
            version: STATE_VERSION,
            domain: tess.domain().vertices().iter().map(|v| [v.x, v.y]).collect(),
            reference_area: engine.reference_area(),
            cell_types: types.iter().map(|t| (t.name.clone(), t.mechanics)).collect(),
            phantom_types: types
                .iter()
                .filter(|t| t.phantom)
                .map(|t| t.name.clone())
                .collect(),
            cells,
            total_energy: engine.total_energy(),
            acceptances: engine.stats().accepted,
            iterations: engine.stats().proposals,
        }
    }

    /// Check `format` and `version`.
    pub fn check_header(&self) -> Result<(), StateError> {
        if self.format != STATE_FORMAT {
            return Err(StateError::Format(self.format.clone()));
        }
        if !STATE_VERSIONS_READ.contains(&self.version) {
            return Err(StateError::Version(self.version));
        }
        Ok(())
    }

    /// Cells and positions, with type names resolved against `types`.
    pub fn initial_cells(&self, types: &[CellType]) -> Result<Vec<(CellRecord, Vec2)>, StateError> {
        self.check_header()?;
        if self.cells.is_empty() {
            return Err(StateError::Empty);
        }
        let mut seen = std::collections::BTreeSet::new();
        let mut out = Vec::with_capacity(self.cells.len());
        for c in &self.cells {
            if !seen.insert(c.id) {
                return Err(StateError::DuplicateId(c.id));
            }
            if !(c.x.is_finite() && c.y.is_finite()) {
                return Err(StateError::NonFinite(c.id));
            }
            let t =
                types
                    .iter()
                    .position(|t| t.name == c.cell_type)
                    .ok_or_else(|| StateError::UnknownType {
                        id: c.id,
                        name: c.cell_type.clone(),
                        defined: types.iter().map(|t| t.name.clone()).collect(),
                    })?;
            out.push((
                CellRecord {
                    id: c.id,
                    cell_type: t as CellTypeId,
                    parent: c.parent,
                    birth: c.birth,
                },
                Vec2::new(c.x, c.y),
            ));
        }
        Ok(out)
    }
}
