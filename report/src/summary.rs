//! The `summary.json` document of a run: built from the finished engine
//! ([`summarize`]), its MSD curve points moved into `msd.csv`
//! ([`take_msd_curves`]), and read back ([`observer_summaries`]); and the
//! text of `final.state.json` ([`state_json`]).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use tessera_core::engine::{Engine, Stats};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::run::StopReason;
use tessera_core::state::TissueState;

/// The `summary.json` document.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Seed used.
    pub seed: u64,
    /// `StopReason::as_str()`: `max_iterations`, `max_acceptances`, `converged`,
    /// `cancelled`, `population_out_of_band` or `plugin_failed`.
    pub stop_reason: String,
    /// What failed, when `stop_reason` is `plugin_failed` (names the plugin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Iterations (proposals) made.
    pub iterations: u64,
    /// Accepted configurations.
    pub acceptances: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// All engine counters.
    pub stats: Stats,
    /// Running total energy at the end (ε).
    pub final_energy: f64,
    /// Total energy from a fresh tessellation (ε); `null` if that failed.
    pub final_energy_from_scratch: Option<f64>,
    /// `|final − scratch| / |scratch|`.
    pub energy_relative_difference: Option<f64>,
    /// `A_0 = domain area / N` (µm²).
    pub reference_area: f64,
    /// Cells at the end.
    pub n_cells: usize,
    /// Each observer's `summary()` pairs, keyed by observer name.
    pub observers: BTreeMap<String, BTreeMap<String, f64>>,
    /// Every model from a plugin library: its file, the file's SHA-256 and
    /// its resolved config (absent when the run uses none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub plugins: Vec<PluginLibrary>,
    /// Plugin libraries that had changed when the run was resumed and were
    /// accepted (`tessera resume --accept-changed-plugin`); absent when none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub plugin_changes: Vec<PluginChange>,
}

/// A model from a plugin library, as `summary.json` records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PluginLibrary {
    /// The scenario field of the reference (`fate`, `energy[3]`, `observers[2]`).
    pub field: String,
    /// The model's name in the library.
    pub name: String,
    /// The library file (absolute).
    pub path: String,
    /// SHA-256 of the file (lowercase hex).
    pub sha256: String,
    /// The interface version the library implements.
    pub interface_version: u32,
    /// The model's config with every default filled in (RON).
    pub config: String,
}

/// A plugin library that changed between a run's start (or an earlier
/// resume) and a resume that accepted it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PluginChange {
    /// The scenario field of the reference.
    pub field: String,
    /// The library file (absolute).
    pub path: String,
    /// SHA-256 before.
    pub sha256_before: String,
    /// SHA-256 after.
    pub sha256_after: String,
    /// Acceptances at the checkpoint the run continued from with the changed library (0: from the start).
    pub from_acceptance: u64,
}

/// Build the summary of a finished run.
pub fn summarize(
    engine: &Engine,
    observers: &[Box<dyn Observer>],
    names: &[String],
    scenario: &str,
    seed: u64,
    reason: StopReason,
) -> Summary {
    let st = *engine.stats();
    let scratch = match engine.recompute_total_energy_from_scratch() {
        Ok(e) => Some(e),
        Err(e) => {
            tracing::warn!("recomputing the energy from scratch failed: {e}");
            None
        }
    };
    let total = engine.total_energy();
    let rel = scratch.map(|s| (total - s).abs() / s.abs().max(f64::MIN_POSITIVE));
    let ctx = ObserverContext::new(engine);
    let mut obs = BTreeMap::new();
    for (i, o) in observers.iter().enumerate() {
        let base = names.get(i).cloned().unwrap_or_else(|| format!("observer{i}"));
        let mut key = base.clone();
        let mut k = 2;
        while obs.contains_key(&key) {
            key = format!("{base}#{k}");
            k += 1;
        }
        obs.insert(key, o.summary(&ctx).into_iter().collect());
    }
    Summary {
        scenario: scenario.to_string(),
        seed,
        stop_reason: reason.as_str().to_string(),
        failure: None,
        iterations: st.proposals,
        acceptances: st.accepted,
        hours: engine.hours(),
        stats: st,
        final_energy: total,
        final_energy_from_scratch: scratch,
        energy_relative_difference: rel,
        reference_area: engine.reference_area(),
        n_cells: engine.tessellation().len(),
        observers: obs,
        plugins: Vec::new(),
        plugin_changes: Vec::new(),
    }
}

/// The state file text of an engine.
pub fn state_json(engine: &Engine) -> String {
    let mut s = serde_json::to_string_pretty(&TissueState::from_engine(engine)).unwrap_or_default();
    s.push('\n');
    s
}

/// Observer summaries as read back from `summary.json` (nulls dropped).
pub type ObserverSummaries = BTreeMap<String, BTreeMap<String, f64>>;

/// Remove the MSD curve points (`curve.w<k>.i<i>.<field>`) from the `msd`
/// observer's summary and return them as the `msd.csv` text
/// (`window,t_hours,msd,cells`, ordered by window and lag). `None` if there is
/// no `msd` observer.
pub fn take_msd_curves(observers: &mut ObserverSummaries) -> Option<String> {
    let m = observers.get_mut("msd")?;
    let mut points: BTreeMap<(u64, u64), [f64; 3]> = BTreeMap::new();
    m.retain(|key, v| {
        let Some(rest) = key.strip_prefix("curve.w") else {
            return true;
        };
        let mut parts = rest.splitn(3, '.');
        let (Some(w), Some(i), Some(field)) = (parts.next(), parts.next(), parts.next()) else {
            return true;
        };
        let (Ok(w), Some(Ok(i))) = (w.parse::<u64>(), i.strip_prefix('i').map(str::parse::<u64>)) else {
            return true;
        };
        let slot = match field {
            "t_hours" => 0,
            "msd" => 1,
            "cells" => 2,
            _ => return true,
        };
        points.entry((w, i)).or_insert([f64::NAN; 3])[slot] = *v;
        false
    });
    let mut out = String::from("window,t_hours,msd,cells\n");
    for ((w, _), [t, msd, cells]) in points {
        let _ = writeln!(out, "{w},{t},{msd},{cells}");
    }
    Some(out)
}

/// Parse the `observers` object of `summary.json` text.
pub fn observer_summaries(summary_json: &str) -> ObserverSummaries {
    let Ok(v) = serde_json::from_str::<serde_json::Value>(summary_json) else {
        tracing::warn!("summary.json does not parse; no plots");
        return BTreeMap::new();
    };
    let mut out = BTreeMap::new();
    if let Some(obs) = v.get("observers").and_then(|o| o.as_object()) {
        for (name, kv) in obs {
            let map: BTreeMap<String, f64> = kv
                .as_object()
                .map(|kv| {
                    kv.iter()
                        .filter_map(|(k, v)| Some((k.clone(), v.as_f64()?)))
                        .collect()
                })
                .unwrap_or_default();
            out.insert(name.clone(), map);
        }
    }
    out
}
