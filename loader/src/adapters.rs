//! The adapters: a plugin model behind a core trait, called through the
//! methods of its interface version. A plugin error or panic is recorded
//! once with a label naming the model and the library; the adapter then
//! returns `NaN` and never calls the plugin again, and the run loop, which
//! polls `failure()`, stops with `StopReason::PluginFailed`.

use crate::views::{fate_cell, fate_input_v1, fate_tissue, observer_input_v1, snapshot_v1, Sample};
use std::sync::OnceLock;
use tessera_abi::{AbiError, EnergyInput, EnergyObject, FateObject, Needs, ObserverObject};
use tessera_core::checkpoint::PluginState;
use tessera_core::energy::{EnergyContext, EnergyTerm};
use tessera_core::fate::{FateContext, FateProbabilities, FateRule};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::quantity::Quantities;

fn record(failure: &OnceLock<String>, label: &str, what: impl std::fmt::Display) {
    let _ = failure.set(format!("{label} failed: {what}"));
}

/// The core's quantities for a plugin's declaration.
fn quantities(n: Needs) -> Quantities {
    let mut q = Quantities::NONE;
    if n.contains(Needs::CENTROID) {
        q |= Quantities::CENTROID;
    }
    if n.contains(Needs::TERM_ENERGIES) {
        q |= Quantities::TERM_ENERGIES;
    }
    q
}

/// A fate rule in a library.
pub struct DylibFate {
    obj: FateObject,
    label: String,
    needs: Quantities,
    failure: OnceLock<String>,
}

impl DylibFate {
    pub(crate) fn new(obj: FateObject, label: String) -> DylibFate {
        DylibFate {
            needs: quantities(obj.needs()),
            obj,
            label,
            failure: OnceLock::new(),
        }
    }

    /// The probabilities as the plugin computes them, or its error.
    pub fn call(&self, ctx: &FateContext<'_>) -> Result<FateProbabilities, AbiError> {
        let out = if self.obj.is_v2() {
            let mut buf = Vec::new();
            let cell = fate_cell(ctx, &mut buf);
            self.obj.probabilities_v2(&cell, &fate_tissue(ctx))
        } else {
            self.obj.probabilities(&fate_input_v1(ctx))
        };
        out.into_result().map(|o| FateProbabilities {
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
    fn needs(&self) -> Quantities {
        self.needs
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
            sides: ctx.geometry.edge_count() as u32,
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
    cell_columns: Vec<String>,
    needs: Quantities,
    failure: OnceLock<String>,
}

impl DylibObserver {
    pub(crate) fn new(
        obj: ObserverObject,
        label: String,
        columns: Vec<String>,
        cell_columns: Vec<String>,
    ) -> DylibObserver {
        DylibObserver {
            needs: quantities(obj.needs()),
            obj,
            label,
            columns,
            cell_columns,
            failure: OnceLock::new(),
        }
    }
}

impl Observer for DylibObserver {
    fn columns(&self) -> Vec<String> {
        self.columns.clone()
    }
    fn sample(&mut self, ctx: &ObserverContext<'_>, row: &mut Vec<f64>) {
        let n = self.columns.len();
        if self.failure.get().is_none() {
            let got = if self.obj.is_v2() {
                let s = Sample::of(ctx);
                let views = s.views(ctx);
                self.obj.sample_v2(&s.input(&views))
            } else {
                let cells = snapshot_v1(ctx);
                self.obj.sample(&observer_input_v1(ctx, &cells))
            };
            match got.into_result() {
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
        let got = if self.obj.is_v2() {
            let s = Sample::of(ctx);
            let views = s.views(ctx);
            self.obj.summary_v2(&s.input(&views))
        } else {
            let cells = snapshot_v1(ctx);
            self.obj.summary(&observer_input_v1(ctx, &cells))
        };
        match got.into_result() {
            Ok(v) => v.into_iter().map(|t| (t.0.into(), t.1)).collect(),
            Err(e) => {
                tracing::warn!("{} failed in its summary: {e}", self.label);
                Vec::new()
            }
        }
    }
    fn failure(&self) -> Option<String> {
        self.failure.get().cloned()
    }
    fn needs(&self) -> Quantities {
        self.needs
    }
    fn cell_quantities(&self) -> Vec<String> {
        self.cell_columns.clone()
    }
    fn cell_values(&self, ctx: &ObserverContext<'_>, index: usize) -> Vec<f64> {
        let k = self.cell_columns.len();
        let n = ctx.tessellation().len();
        if index >= k || self.failure.get().is_some() {
            return vec![f64::NAN; n];
        }
        let s = Sample::of(ctx);
        let views = s.views(ctx);
        match self.obj.cell_values(&s.input(&views)).into_result() {
            Ok(v) if v.len() == n * k => v.iter().skip(index).step_by(k).copied().collect(),
            Ok(v) => {
                tracing::warn!(
                    "{}: cell_values returned {} values for {n} cells × {k} quantities",
                    self.label,
                    v.len()
                );
                vec![f64::NAN; n]
            }
            Err(e) => {
                tracing::warn!("{} failed in cell_values: {e}", self.label);
                vec![f64::NAN; n]
            }
        }
    }
    /// A library observer of interface 2 saves and restores its own state;
    /// one of interface 1 cannot, so a run with it is not checkpointed (logged).
    fn save_state(&self) -> Result<Option<PluginState>, String> {
        match self.obj.save_state().into_result() {
            Ok(state) => Ok(state.into_option().map(|b| PluginState::from_bytes(b.into_vec()))),
            Err(e) => Err(format!("{} cannot save its state: {e}", self.label)),
        }
    }
    fn restore_state(&mut self, state: &PluginState) -> Result<(), String> {
        self.obj
            .restore_state(state.as_bytes())
            .into_result()
            .map_err(|e| format!("{} cannot restore its state: {e}", self.label))
    }
}
