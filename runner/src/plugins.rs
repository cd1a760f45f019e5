//! What a run records of its plugin libraries (`summary.json`'s `plugins`
//! and `plugin_changes`), how a resume finds the libraries that changed, and
//! the per-cell quantity its pictures are coloured by (`output.colour`).

use tessera_core::engine::Engine;
use tessera_core::observer::{Observer, ObserverContext};
use tessera_report::summary::{PluginChange, PluginLibrary};
use tessera_report::tissue::{cell_quantity, CELL_QUANTITIES};
use tessera_scenario::{LibraryModel, PluginRef, Scenario};

/// `summary.json`'s record of the scenario's library models.
pub(crate) fn records(libraries: &[LibraryModel]) -> Vec<PluginLibrary> {
    libraries
        .iter()
        .map(|l| PluginLibrary {
            field: l.field.clone(),
            name: l.name.clone(),
            path: l.path.display().to_string(),
            sha256: l.sha256.clone(),
            interface_version: l.interface_version,
            config: l.config.clone(),
        })
        .collect()
}

/// Every plugin reference of a scenario with its field, in resolution order.
fn references(s: &Scenario) -> Vec<(String, &PluginRef)> {
    let mut v: Vec<(String, &PluginRef)> = s
        .energy
        .iter()
        .enumerate()
        .map(|(i, r)| (format!("energy[{i}]"), r))
        .collect();
    v.push(("fate".into(), &s.fate));
    v.extend(
        s.observers
            .iter()
            .enumerate()
            .map(|(i, r)| (format!("observers[{i}]"), r)),
    );
    v
}

/// Forget the libraries' recorded hashes, so that the scenario resolves
/// with the libraries as they are now.
pub(crate) fn unpin(s: &mut Scenario) {
    for r in s.energy.iter_mut().chain(s.observers.iter_mut()) {
        r.sha256 = None;
    }
    s.fate.sha256 = None;
}

/// Put the hashes of `from` back into `s` (to compare the rest).
pub(crate) fn pin_like(s: &mut Scenario, from: &Scenario) {
    let hashes: Vec<Option<String>> = references(from)
        .into_iter()
        .map(|(_, r)| r.sha256.clone())
        .collect();
    let refs = s
        .energy
        .iter_mut()
        .chain(std::iter::once(&mut s.fate))
        .chain(s.observers.iter_mut());
    for (r, h) in refs.zip(hashes) {
        r.sha256 = h;
    }
}

/// The libraries whose hash differs between the resolved scenario a run
/// started with (`before`) and the same scenario resolved now (`now`).
pub(crate) fn changes(before: &Scenario, now: &Scenario, libraries: &[LibraryModel]) -> Vec<PluginChange> {
    references(before)
        .into_iter()
        .zip(references(now))
        .filter_map(|((field, b), (_, n))| {
            let (Some(was), Some(is)) = (&b.sha256, &n.sha256) else {
                return None;
            };
            (was != is).then(|| PluginChange {
                path: libraries.iter().find(|l| l.field == field).map_or_else(
                    || n.path.clone().unwrap_or_default(),
                    |l| l.path.display().to_string(),
                ),
                field,
                sha256_before: was.clone(),
                sha256_after: is.clone(),
                from_acceptance: 0,
            })
        })
        .collect()
}

/// Every name `output.colour` may take with these observers: the built-in
/// per-cell quantities, then the observers' own.
pub(crate) fn colour_names(observers: &[Box<dyn Observer>]) -> Vec<String> {
    CELL_QUANTITIES
        .iter()
        .map(|(n, _)| n.to_string())
        .chain(observers.iter().flat_map(|o| o.cell_quantities()))
        .collect()
}

/// `Err` with the valid names if `name` is no per-cell quantity of this run.
pub(crate) fn check_colour(name: &str, observers: &[Box<dyn Observer>]) -> Result<(), String> {
    let names = colour_names(observers);
    if names.iter().any(|n| n == name) {
        Ok(())
    } else {
        Err(format!(
            "output.colour: no per-cell quantity `{name}`; this run has: {}",
            names.join(", ")
        ))
    }
}

/// The values of quantity `name` for every live cell (built-in first, then the observers').
pub(crate) fn colour_values(
    engine: &Engine,
    observers: &[Box<dyn Observer>],
    name: &str,
) -> Option<Vec<f64>> {
    if let Some(v) = cell_quantity(engine, name) {
        return Some(v);
    }
    let ctx = ObserverContext::new(engine);
    observers.iter().find_map(|o| {
        let k = o.cell_quantities().iter().position(|n| n == name)?;
        Some(o.cell_values(&ctx, k))
    })
}
