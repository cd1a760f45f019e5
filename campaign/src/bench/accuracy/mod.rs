//! `tessera bench accuracy`: speed against accuracy of the Monte Carlo
//! choices — move scheme (the paper's collective move over a range of
//! fractions, against single-cell moves), step-size mean (0.1–2 µm),
//! geometry (incremental local update against full re-tessellation) and
//! engine (the kinetic tessellation, and its sweep pick order, beside the
//! spade one every other method uses) — on a shipped scenario.
//!
//! The tissue, mechanics, energy terms, kT, boundary and fate rule all come
//! from the scenario file (default `scenarios/homeostasis_equilibrated_none.ron`:
//! 900 cells from the equilibrated state in box walls, Eq. 1, fate `none`),
//! loaded through [`tessera_scenario::load_str_edited`]; only the method is
//! varied (`monte_carlo.scheme`, `monte_carlo.mean_step`,
//! `monte_carlo.tessellation`, `monte_carlo.pick`, and
//! [`Engine::set_full_rebuild`]). Every replicate starts from the scenario's
//! initial state with its own seed.
//!
//! Budgets are counted in **sweeps**: one sweep is N cell-move attempts
//! (N proposals of a single-cell move, N / m proposals of a collective move
//! of m cells), the one time axis common to all methods. Observables are
//! sampled once per sweep:
//!
//! - the mean shape index P/√A over cells,
//! - the standard deviation of the shape index (the width of its distribution),
//! - the energy per cell (ε),
//! - the exponent α of the time-averaged MSD of the generators over lags of
//!   1 … [`Budgets::window`] sweeps, fitted by least squares in log-log with
//!   [`tessera_plugins::observer::msd::fit_power_law`]. Snapshots of the
//!   generator positions live in a ring buffer one window long; displacements
//!   are taken only over cells present in both snapshots (ids are matched),
//!   so births and deaths, if a scenario has them, cannot mix up cells.
//!
//! Each method's error is the RMS deviation of its replicates' time averages
//! (α: of its replicates' fitted α) from a long reference run, against the
//! mean CPU time of a replicate (its thread's own clock: other work on the
//! machine does not count, as it would in wall time).
//!
//! **The reference method** is the paper's: collective moves of 1 % of the
//! cells with a 0.5 µm mean step. For the three static observables any method
//! would do, since every method satisfies detailed balance and samples the
//! same Boltzmann distribution. α is dynamical: schemes and step sizes give
//! different dynamics per sweep, so α over a fixed window of sweeps differs
//! between methods systematically (a bias, not noise). The paper's time
//! mapping (1 acceptance = 1.5 min) and its MSD results refer to the paper's
//! method, so that is the dynamics the α error is measured against.
//!
//! A second measurement shows that observers a scenario leaves out cost
//! nothing: the same run with no observers and with all of them.

mod observables;
mod report;

pub use observables::{LagMsd, Observables};
pub use report::{charts, table, write_report, CHARTS};

use crate::bench::thread_clock::ThreadClock;
use observables::measure;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use tessera_core::engine::{Engine, EngineError, PickOrder};
use tessera_core::geometry::TessellationKind;
use tessera_core::observer::Observer;
use tessera_core::run::{run, RunConfig, RunSink, Sample};
use tessera_plugins::observer::msd::lag_schedule;
use tessera_scenario::{self as scenario, ScenarioError, Scheme};

/// The scenario measured when no other is given.
pub const DEFAULT_SCENARIO: &str = "scenarios/homeostasis_equilibrated_none.ron";

/// What `tessera bench accuracy` measures and where it writes.
#[derive(Clone, Debug, PartialEq)]
pub struct AccuracyOptions {
    /// Small budgets and two replicates (a smoke test, not for quoting).
    pub quick: bool,
    /// Replicates (seeds) per method and budget [default: 4, quick: 2].
    pub replicates: Option<u64>,
    /// Scenario whose tissue, mechanics, kT and boundary are measured.
    pub scenario: PathBuf,
    /// Output directory for accuracy.md, accuracy.json and the SVG charts.
    pub out: PathBuf,
    /// Write into an existing non-empty output directory.
    pub force: bool,
}

/// Errors of `tessera bench accuracy`.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    /// The scenario could not be read or resolved.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario resolved but its tissue cannot be simulated.
    #[error("{path}: {source}")]
    Engine {
        /// Scenario file.
        path: PathBuf,
        /// What went wrong.
        source: EngineError,
    },
    /// The scenario's tissue is empty.
    #[error("{0}: the tissue has no cells")]
    NoCells(PathBuf),
}

impl AccuracyError {
    /// Whether the user's input (the scenario) is at fault.
    pub fn is_bad_input(&self) -> bool {
        true
    }
}

/// One Monte Carlo method.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Method {
    /// Label in tables and charts.
    pub label: String,
    /// Which comparison it belongs to: "scheme", "step", "geometry" or
    /// "engine".
    pub family: &'static str,
    /// Collective move fraction, or `None` for single-cell moves.
    pub fraction: Option<f64>,
    /// Mean step (µm).
    pub mean_step: f64,
    /// Re-triangulate everything on every proposal.
    pub full_rebuild: bool,
    /// The tessellation backend (`monte_carlo.tessellation`).
    pub tessellation: TessellationKind,
    /// The pick order (`monte_carlo.pick`).
    pub pick: PickOrder,
}

impl Method {
    fn scheme(&self) -> Scheme {
        match self.fraction {
            Some(fraction) => Scheme::Collective { fraction },
            None => Scheme::Single,
        }
    }
    /// Cells moved per proposal in a tissue of `n` cells (the engine's rule).
    pub fn cells_per_proposal(&self, n: usize) -> usize {
        match self.fraction {
            Some(f) => ((f * n as f64).round() as usize).clamp(1, n.max(1)),
            None => 1,
        }
    }
}

/// The methods compared; the first is the paper's and the reference's.
/// Every method but the "engine" family uses spade and uniform picks (the
/// defaults); that family repeats the paper's move and the single 0.5 µm
/// move with the kinetic tessellation, and the latter with sweeps.
pub fn methods() -> Vec<Method> {
    let m = |label: String, family, fraction, step, full| Method {
        label,
        family,
        fraction,
        mean_step: step,
        full_rebuild: full,
        tessellation: TessellationKind::Spade,
        pick: PickOrder::Uniform,
    };
    let mut v = Vec::new();
    for pct in [1.0, 5.0, 20.0] {
        v.push(m(
            format!("collective {pct} %, 0.5 µm"),
            "scheme",
            Some(pct / 100.0),
            0.5,
            false,
        ));
    }
    v.push(m("single, 0.5 µm".into(), "scheme", None, 0.5, false));
    for step in [0.1, 0.25, 1.0, 2.0] {
        v.push(m(format!("single, {step} µm"), "step", None, step, false));
    }
    v.push(m(
        "single, 0.5 µm, full rebuild".into(),
        "geometry",
        None,
        0.5,
        true,
    ));
    let kinetic = |label: &str, fraction, pick| Method {
        tessellation: TessellationKind::Kinetic,
        pick,
        ..m(label.into(), "engine", fraction, 0.5, false)
    };
    v.push(kinetic(
        "collective 1 %, 0.5 µm, kinetic",
        Some(0.01),
        PickOrder::Uniform,
    ));
    v.push(kinetic("single, 0.5 µm, kinetic", None, PickOrder::Uniform));
    v.push(kinetic("single, 0.5 µm, kinetic, sweep", None, PickOrder::Sweep));
    v
}

/// The reference method: the paper's collective 1 %, 0.5 µm (see the module docs).
pub fn reference_method() -> Method {
    methods()[0].clone()
}

/// The scenario text, read once; every engine is resolved from it afresh.
#[derive(Clone, Debug)]
pub struct Template {
    text: String,
    path: PathBuf,
    base: PathBuf,
    /// Scenario name.
    pub name: String,
    /// Real cells at the start.
    pub n: usize,
}

impl Template {
    /// Read `path` and check that it resolves into a non-empty tissue.
    pub fn read(path: &Path) -> Result<Template, AccuracyError> {
        let text = scenario::read_text(path)?;
        let mut t = Template {
            text,
            path: path.to_path_buf(),
            base: path.parent().unwrap_or(Path::new(".")).to_path_buf(),
            name: String::new(),
            n: 0,
        };
        let (e, name) = t.engine_named(&reference_method(), 0)?;
        t.n = observables::positions(&e).len();
        t.name = name;
        if t.n == 0 {
            return Err(AccuracyError::NoCells(t.path));
        }
        Ok(t)
    }

    fn engine_named(&self, method: &Method, seed: u64) -> Result<(Engine, String), AccuracyError> {
        let registry = tessera_plugins::builtin_registry();
        let loaded = scenario::load_str_edited(&self.text, &self.path, &self.base, &registry, |sc| {
            sc.seed = seed;
            sc.monte_carlo.scheme = method.scheme();
            sc.monte_carlo.mean_step = method.mean_step;
            sc.monte_carlo.tessellation = method.tessellation;
            sc.monte_carlo.pick = method.pick;
            sc.output.pictures = false;
        })?;
        let err = |source| AccuracyError::Engine {
            path: self.path.clone(),
            source,
        };
        let name = loaded.resolved.name.clone();
        let mut e = Engine::new(loaded.setup).map_err(err)?;
        e.set_full_rebuild(method.full_rebuild);
        scenario::attach_fate(
            &mut e,
            loaded.fate,
            loaded.fate_is_none,
            loaded.fate_cycle,
            loaded.reference_means,
        )
        .map_err(err)?;
        Ok((e, name))
    }

    /// The scenario's engine with `method` and `seed`.
    pub fn engine(&self, method: &Method, seed: u64) -> Result<Engine, AccuracyError> {
        Ok(self.engine_named(method, seed)?.0)
    }

    /// Proposals per sweep (N cell-move attempts) for `method`.
    pub fn proposals_per_sweep(&self, method: &Method) -> u64 {
        let m = method.cells_per_proposal(self.n);
        ((self.n as f64 / m as f64).round() as u64).max(1)
    }
}

/// One point of a chart: a method at a budget.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Method label.
    pub method: String,
    /// Comparison family.
    pub family: &'static str,
    /// Sweeps (N cell-move attempts) per replicate.
    pub sweeps: u64,
    /// Cell-move attempts per replicate.
    pub moves: u64,
    /// Mean CPU time of a replicate (s): the thread clock of the thread
    /// that ran it, so other jobs on the machine do not count.
    pub cpu_s: f64,
    /// RMS deviation from the reference of (shape mean, shape sd, energy per cell, α).
    pub rms: [f64; 4],
    /// Standard error of each RMS (sd of |deviation| / √replicates).
    pub se: [f64; 4],
    /// Mean signed deviation of α from the reference α (the bias).
    pub alpha_bias: f64,
    /// Standard error of that mean.
    pub alpha_bias_se: f64,
    /// Mean over replicates of the MSD at 1 sweep and at the window, over the reference's.
    pub msd_ratio: [f64; 2],
    /// Replicates with a finite value of every observable.
    pub replicates: usize,
}

/// Budgets of one measurement, in sweeps.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Budgets {
    /// Sweeps per reference replicate.
    pub reference: u64,
    /// Sweeps per replicate of the incremental methods.
    pub incremental: Vec<u64>,
    /// Sweeps per replicate of the full-rebuild method (it costs O(N) per proposal).
    pub full_rebuild: Vec<u64>,
    /// Longest MSD lag (sweeps); no longer than the smallest budget.
    pub window: u64,
    /// Lags of the MSD fit (sweeps), geometric from 1 to `window`.
    pub lags: Vec<u64>,
}

impl Budgets {
    /// The budgets of the full run or of `--quick`.
    pub fn new(quick: bool) -> Budgets {
        let (reference, incremental, full_rebuild, window) = if quick {
            (100, vec![10, 30], vec![2], 2)
        } else {
            (6_000, vec![40, 120, 400, 1200], vec![40], 20)
        };
        Budgets {
            reference,
            incremental,
            full_rebuild,
            window,
            lags: lag_schedule(1, window, 8),
        }
    }
}

/// The whole measurement.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Scenario name.
    pub scenario_name: String,
    /// Cells.
    pub n: usize,
    /// The reference method.
    pub reference_method: String,
    /// Reference values (mean over the reference replicates).
    pub reference: Observables,
    /// Standard error of the reference values over its replicates.
    pub reference_se: Observables,
    /// Reference replicates.
    pub reference_replicates: u64,
    /// Budgets and MSD lags.
    pub budgets: Budgets,
    /// The chart points.
    pub points: Vec<Point>,
    /// Wall time of the same run with no observers and with all built-in observers (s).
    pub observers_cost: (f64, f64),
    /// Proposals of the observers-cost runs.
    pub observers_proposals: u64,
}

struct Discard;

impl RunSink for Discard {
    type Error = ();
    fn sample(&mut self, _: &Sample, _: &[f64]) -> Result<(), ()> {
        Ok(())
    }
}

/// Wall time of `proposals` proposals of the reference method through the run loop, with `observers`.
fn run_with(
    tpl: &Template,
    observers: &mut [Box<dyn Observer>],
    proposals: u64,
) -> Result<f64, AccuracyError> {
    let mut e = tpl.engine(&reference_method(), 5)?;
    let cfg = RunConfig {
        max_iterations: proposals,
        max_acceptances: None,
        convergence: None,
        sample_every: 100,
    };
    let t = ThreadClock::start();
    let _ = run(&mut e, observers, &cfg, &mut Discard);
    Ok(t.seconds())
}

fn all_observers() -> Vec<Box<dyn Observer>> {
    let reg = tessera_plugins::builtin_registry();
    ["population", "speed", "msd", "shape_statistics", "compression"]
        .iter()
        .filter_map(|name| {
            let entry = reg.observer(name).ok()?;
            let params = tessera_core::registry::Params::defaults(&entry.info).ok()?;
            (entry.factory)(&params).ok()
        })
        .collect()
}

/// Mean and standard error of the finite values.
fn mean_se(v: &[f64]) -> (f64, f64) {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// Error statistics of one group of replicates against the reference values.
fn point(
    method: &Method,
    sweeps: u64,
    n: usize,
    group: &[(Observables, f64)],
    reference: &Observables,
) -> Point {
    let mean_of = |f: fn(&Observables) -> f64| mean_se(&group.iter().map(|r| f(&r.0)).collect::<Vec<_>>()).0;
    let msd_ratio = [
        mean_of(|o| o.msd_first) / reference.msd_first,
        mean_of(|o| o.msd_last) / reference.msd_last,
    ];
    let reference = &reference.fields();
    let (mut rms, mut se) = ([0.0; 4], [0.0; 4]);
    for i in 0..4 {
        let dev: Vec<f64> = group
            .iter()
            .map(|r| (r.0.fields()[i] - reference[i]).abs())
            .filter(|d| d.is_finite())
            .collect();
        rms[i] = if dev.is_empty() {
            f64::NAN
        } else {
            (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt()
        };
        se[i] = mean_se(&dev).1;
    }
    let signed: Vec<f64> = group.iter().map(|r| r.0.alpha - reference[3]).collect();
    let (alpha_bias, alpha_bias_se) = mean_se(&signed);
    Point {
        method: method.label.clone(),
        family: method.family,
        sweeps,
        moves: sweeps * n as u64,
        cpu_s: group.iter().map(|r| r.1).sum::<f64>() / group.len().max(1) as f64,
        rms,
        se,
        alpha_bias,
        alpha_bias_se,
        msd_ratio,
        replicates: group
            .iter()
            .filter(|r| r.0.fields().iter().all(|x| x.is_finite()))
            .count(),
    }
}

/// Run everything (in parallel over replicates; CPU times are per replicate).
pub fn measure_all<F: Fn(usize, usize) + Sync>(
    a: &AccuracyOptions,
    progress: F,
) -> Result<Report, AccuracyError> {
    let tpl = Template::read(&a.scenario)?;
    let reps = a.replicates.unwrap_or(if a.quick { 2 } else { 4 }).max(1);
    let budgets = Budgets::new(a.quick);
    let all = methods();
    let reference_method = reference_method();
    // (method index or None for the reference, sweeps, seed)
    let mut tasks: Vec<(Option<usize>, u64, u64)> =
        (0..reps).map(|s| (None, budgets.reference, 1000 + s)).collect();
    for (k, m) in all.iter().enumerate() {
        let b = if m.full_rebuild {
            &budgets.full_rebuild
        } else {
            &budgets.incremental
        };
        for &sweeps in b {
            tasks.extend((0..reps).map(|s| (Some(k), sweeps, 1 + s)));
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<(Option<usize>, u64, Observables, f64)> = tasks
        .par_iter()
        .map(|&(k, sweeps, seed)| {
            let m = k.map_or(&reference_method, |k| &all[k]);
            let (o, dt) = measure(&tpl, m, sweeps, &budgets.lags, seed)?;
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                tasks.len(),
            );
            Ok((k, sweeps, o, dt))
        })
        .collect::<Result<_, AccuracyError>>()?;
    let mut reference = [0.0; 6];
    let mut reference_se = [0.0; 6];
    for i in 0..6 {
        let v: Vec<f64> = results
            .iter()
            .filter(|r| r.0.is_none())
            .map(|r| {
                let o = &r.2;
                [
                    o.shape_mean,
                    o.shape_sd,
                    o.energy_per_cell,
                    o.alpha,
                    o.msd_first,
                    o.msd_last,
                ][i]
            })
            .collect();
        (reference[i], reference_se[i]) = mean_se(&v);
    }
    let obs = |v: [f64; 6]| Observables {
        shape_mean: v[0],
        shape_sd: v[1],
        energy_per_cell: v[2],
        alpha: v[3],
        msd_first: v[4],
        msd_last: v[5],
    };
    let (reference, reference_se) = (obs(reference), obs(reference_se));
    let mut points = Vec::new();
    for (k, m) in all.iter().enumerate() {
        let b = if m.full_rebuild {
            &budgets.full_rebuild
        } else {
            &budgets.incremental
        };
        for &sweeps in b {
            let group: Vec<(Observables, f64)> = results
                .iter()
                .filter(|r| r.0 == Some(k) && r.1 == sweeps)
                .map(|r| (r.2, r.3))
                .collect();
            points.push(point(m, sweeps, tpl.n, &group, &reference));
        }
    }
    let proposals = if a.quick { 1_000 } else { 20_000 };
    let none = run_with(&tpl, &mut [], proposals)?;
    let all_obs = run_with(&tpl, &mut all_observers(), proposals)?;
    Ok(Report {
        scenario: a.scenario.clone(),
        scenario_name: tpl.name.clone(),
        n: tpl.n,
        reference_method: reference_method.label.clone(),
        reference,
        reference_se,
        reference_replicates: reps,
        budgets,
        points,
        observers_cost: (none, all_obs),
        observers_proposals: proposals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_cover_the_three_comparisons() {
        let m = methods();
        for family in ["scheme", "step", "geometry", "engine"] {
            assert!(m.iter().any(|x| x.family == family));
        }
        // Step means span 0.1–2 µm, the range.
        let steps: Vec<f64> = m.iter().map(|x| x.mean_step).collect();
        assert!(steps.contains(&0.1) && steps.contains(&2.0));
        // The reference is the paper's move: 9 of 900 cells, 0.5 µm.
        let r = reference_method();
        assert_eq!(r.scheme(), Scheme::Collective { fraction: 0.01 });
        assert_eq!(r.mean_step, 0.5);
        assert_eq!(r.cells_per_proposal(900), 9);
        assert_eq!(m[2].cells_per_proposal(900), 180);
        assert_eq!(m[3].cells_per_proposal(900), 1);
        // Only the engine family leaves spade and uniform picks, and it
        // repeats methods of the others (same scheme and step).
        for x in &m {
            let default = x.tessellation == TessellationKind::Spade && x.pick == PickOrder::Uniform;
            assert_eq!(default, x.family != "engine", "{}", x.label);
            if !default {
                assert!(m
                    .iter()
                    .any(|y| y.family == "scheme" && y.fraction == x.fraction && y.mean_step == x.mean_step));
            }
        }
    }

    #[test]
    fn the_msd_window_fits_in_the_smallest_budget() {
        for quick in [false, true] {
            let b = Budgets::new(quick);
            let smallest = b
                .incremental
                .iter()
                .chain(&b.full_rebuild)
                .min()
                .copied()
                .unwrap();
            assert!(b.window <= smallest, "{b:?}");
            assert_eq!(b.lags.first(), Some(&1));
            assert_eq!(b.lags.last(), Some(&b.window));
        }
    }
}
