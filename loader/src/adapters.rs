//! The adapters: a plugin model behind a core trait. A plugin error or
//! panic is recorded once with a label naming the model and the library;
//! the adapter then returns `NaN` and never calls the plugin again, and the
//! run loop, which polls `failure()`, stops with `StopReason::PluginFailed`.

use std::sync::OnceLock;
use tessera_abi::{
    AbiError, CellSnapshot, EnergyInput, EnergyObject, FateInput, FateObject, ObserverInput, ObserverObject,
};
use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::fate::{FateContext, FateProbabilities, FateRule};
use tessera_core::observer::{Observer, ObserverContext};

fn record(failure: &OnceLock<String>, label: &str, what: impl std::fmt::Display) {
    let _ = failure.set(format!("{label} failed: {what}"));
}

/// A fate rule in a library.
pub struct DylibFate {
    obj: FateObject,
    label: String,
    failure: OnceLock<String>,
}

impl DylibFate {
    pub(crate) fn new(obj: FateObject, label: String) -> DylibFate {
        DylibFate {
            obj,
            label,
            failure: OnceLock::new(),
        }
    }

    /// The probabilities as the plugin computes them, or its error.
    pub fn call(&self, ctx: &FateContext<'_>) -> Result<FateProbabilities, AbiError> {
        let c = ctx.cell;
        let input = FateInput {
            id: c.id,
            cell_type: c.cell_type,
            has_parent: c.parent.is_some(),
            parent: c.parent.unwrap_or(0),
            birth: c.birth,
            now: ctx.now,
            area: ctx.geometry.area,
            perimeter: ctx.geometry.perimeter,
            sides: ctx.geometry.edges.len() as u32,
            stiffness: ctx.mechanics.stiffness,
            adhesion: ctx.mechanics.adhesion,
            pressure: ctx.mechanics.pressure,
            mean_area: ctx.means.area,
            mean_perimeter: ctx.means.perimeter,
            mean_shape: ctx.means.shape,
            reference_area: ctx.reference_area,
        };
        self.obj
            .probabilities(&input)
            .into_result()
            .map(|o| FateProbabilities {
                death: o.death,
                division: o.division,
            })
    }
}

impl FateRule for DylibFate {
    fn probabilities(&self, ctx: &FateContext<'_>) -> FateProbabilities {
        let nan = FateProbabilities {
            death: f64::NAN,
            division: f64::NAN,
        };
        if self.failure.get().is_some() {
            return nan;
        }
        match self.call(ctx) {
            Ok(p) => {
                if let Some(problem) = p.problem() {
                    record(
                        &self.failure,
                        &self.label,
                        format_args!("{problem} (cell {}, acceptance {})", ctx.cell.id, ctx.now),
                    );
                }
                p
            }
            Err(e) => {
                record(&self.failure, &self.label, e);
                nan
            }
        }
    }
    fn failure(&self) -> Option<String> {
        self.failure.get().cloned()
    }
}

/// An energy term in a library.
pub struct DylibEnergy {
    obj: EnergyObject,
    label: String,
    failure: OnceLock<String>,
}

impl DylibEnergy {
    pub(crate) fn new(obj: EnergyObject, label: String) -> DylibEnergy {
        DylibEnergy {
            obj,
            label,
            failure: OnceLock::new(),
        }
    }
}

impl EnergyTerm for DylibEnergy {
    fn cell_energy(&self, ctx: &EnergyContext<'_>) -> f64 {
        if self.failure.get().is_some() {
            return f64::NAN;
        }
        let input = EnergyInput {
            id: ctx.id,
            area: ctx.geometry.area,
            perimeter: ctx.geometry.perimeter,
            sides: ctx.geometry.edges.len() as u32,
            stiffness: ctx.mechanics.stiffness,
            adhesion: ctx.mechanics.adhesion,
            pressure: ctx.mechanics.pressure,
            reference_area: ctx.reference_area,
        };
        match self.obj.cell_energy(&input).into_result() {
            Ok(e) if e.is_finite() => e,
            Ok(e) => {
                record(
                    &self.failure,
                    &self.label,
                    format_args!("non-finite energy {e} for cell {}", ctx.id),
                );
                f64::NAN
            }
            Err(e) => {
                record(&self.failure, &self.label, e);
                f64::NAN
            }
        }
    }
    fn failure(&self) -> Option<String> {
        self.failure.get().cloned()
    }
}

/// An observer in a library.
pub struct DylibObserver {
    obj: ObserverObject,
    label: String,
    columns: Vec<String>,
    failure: OnceLock<String>,
}

impl DylibObserver {
    pub(crate) fn new(obj: ObserverObject, label: String, columns: Vec<String>) -> DylibObserver {
        DylibObserver {
            obj,
            label,
            columns,
            failure: OnceLock::new(),
        }
    }
}

fn snapshot(ctx: &ObserverContext<'_>) -> Vec<CellSnapshot> {
    let tess = ctx.tessellation();
    tess.ids()
        .iter()
        .map(|&id| {
            let r = ctx.cell(id);
            let g = tess.geometry(id);
            let p = tess.position(id).unwrap_or_default();
            CellSnapshot {
                id,
                cell_type: r.cell_type,
                birth: r.birth,
                x: p.x,
                y: p.y,
                area: g.area,
                perimeter: g.perimeter,
            }
        })
        .collect()
}

fn input<'a>(ctx: &ObserverContext<'_>, cells: &'a [CellSnapshot]) -> ObserverInput<'a> {
    ObserverInput {
        acceptances: ctx.acceptances(),
        iterations: ctx.iterations(),
        hours: ctx.hours(),
        total_energy: ctx.total_energy(),
        cells: cells.into(),
    }
}

impl Observer for DylibObserver {
    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }
    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let n = self.columns.len();
        if self.failure.get().is_none() {
            let cells = snapshot(ctx);
            match self.obj.sample(&input(ctx, &cells)).into_result() {
                Ok(v) if v.len() == n => {
                    row.extend_from_slice(&v);
                    return;
                }
                Ok(v) => record(
                    &self.failure,
                    &self.label,
                    format_args!("sample returned {} values for {n} columns", v.len()),
                ),
                Err(e) => record(&self.failure, &self.label, e),
            }
        }
        row.extend(std::iter::repeat_n(f64::NAN, n));
    }
    fn summary(&self, ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        if self.failure.get().is_some() {
            return Vec::new();
        }
        let cells = snapshot(ctx);
        match self.obj.summary(&input(ctx, &cells)).into_result() {
            Ok(v) => v.into_iter().map(|t| (t.0.into(), t.1)).collect(),
            Err(e) => {
                tracing::error!("{} failed in its summary: {e}", self.label);
                Vec::new()
            }
        }
    }
    fn failure(&self) -> Option<String> {
        self.failure.get().cloned()
    }
    /// The plugin ABI has no state hooks: a library observer may accumulate
    /// state we cannot see, so a run with one is not checkpointed (logged).
    fn save_state(&self) -> Result<Option<tessera_core::checkpoint::PluginState>, String> {
        Err(format!(
            "{} comes from a plugin library, which cannot save its state",
            self.label
        ))
    }
}
