//! `tessera bench accuracy`: speed against accuracy of the Monte Carlo
//! choices — move scheme (the paper's collective move over a range of
//! fractions, against single-cell moves), step-size mean (0.1–2 µm), and
//! geometry (incremental local update against full re-tessellation).
//!
//! Every method samples the same Boltzmann distribution (each satisfies
//! detailed balance), so a finite run's error is statistical: how far its
//! time averages of the equilibrium observables lie from a long reference
//! run. For each method and budget (cell moves per replicate) we run
//! `replicates` seeds from the same equilibrated tissue and report, per
//! observable, the RMS deviation of the replicate averages from the
//! reference, against the mean wall time of a replicate.
//!
//! Observables (sampled once per N cell moves, a "sweep"): the mean shape
//! index P/√A over cells, the standard deviation of the shape index (the
//! width of its distribution), and the energy per cell (ε).
//!
//! A second measurement shows that observers a scenario leaves out cost
//! nothing: the same run with no observers and with all of them.

use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme};
use tessera_core::geometry::Vec2;
use tessera_core::observer::Observer;
use tessera_core::run::{run, RunConfig, RunSink, Sample};

/// Options of `tessera bench accuracy`.
#[derive(Clone, Debug, clap::Args)]
pub struct AccuracyArgs {
    /// Small budgets and two replicates (a smoke test, not for quoting).
    #[arg(long)]
    pub quick: bool,
    /// Replicates (seeds) per method and budget [default: 4, --quick: 2].
    #[arg(long)]
    pub replicates: Option<u64>,
    /// Output directory for accuracy.md, accuracy.json and the SVG charts.
    #[arg(long, short, default_value = "runs/accuracy")]
    pub out: std::path::PathBuf,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

/// Cells in the test tissue (a 200 × 200 µm box, 100 µm² per cell).
pub const N: usize = 400;
const SIDE: f64 = 200.0;
const MECH: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 24.0,
    pressure: 1.0,
};
const KT: f64 = 10.0;

/// One Monte Carlo method.
#[derive(Clone, Debug, Serialize)]
pub struct Method {
    /// Label in tables and charts.
    pub label: String,
    /// Which comparison it belongs to: "scheme", "step" or "geometry".
    pub family: &'static str,
    /// Cells moved per proposal (1 for single-cell moves).
    pub cells_per_proposal: usize,
    /// Mean step (µm).
    pub mean_step: f64,
    /// Re-triangulate everything on every proposal.
    pub full_rebuild: bool,
}

impl Method {
    fn scheme(&self) -> MoveScheme {
        if self.cells_per_proposal == 1 {
            MoveScheme::Single
        } else {
            MoveScheme::Collective {
                fraction: self.cells_per_proposal as f64 / N as f64,
            }
        }
    }
}

/// The methods compared.
pub fn methods() -> Vec<Method> {
    let m = |label: String, family, cells, step, full| Method {
        label,
        family,
        cells_per_proposal: cells,
        mean_step: step,
        full_rebuild: full,
    };
    let mut v = vec![m("single, 0.5 µm".into(), "scheme", 1, 0.5, false)];
    for (pct, cells) in [(1.0, 4), (5.0, 20), (20.0, 80)] {
        v.push(m(
            format!("collective {pct} %, 0.5 µm"),
            "scheme",
            cells,
            0.5,
            false,
        ));
    }
    for step in [0.1, 0.25, 1.0, 2.0] {
        v.push(m(format!("single, {step} µm"), "step", 1, step, false));
    }
    v.push(m("single, 0.5 µm, full rebuild".into(), "geometry", 1, 0.5, true));
    v
}

/// Time averages of the observables over one run.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Observables {
    /// Mean shape index.
    pub shape_mean: f64,
    /// Standard deviation of the shape index.
    pub shape_sd: f64,
    /// Energy per cell (ε).
    pub energy_per_cell: f64,
}

fn snapshot(e: &Engine) -> Observables {
    let t = e.tessellation();
    let s: Vec<f64> = t
        .ids()
        .iter()
        .map(|&id| {
            let g = t.geometry(id);
            g.perimeter / g.area.sqrt()
        })
        .collect();
    let m = tessera_core::stats::Moments::of(&s);
    Observables {
        shape_mean: m.mean,
        shape_sd: m.sd,
        energy_per_cell: e.total_energy() / m.n as f64,
    }
}

fn engine(start: &[Vec2], method: &Method, seed: u64) -> Engine {
    let mc = MonteCarloConfig {
        temperature: KT,
        scheme: method.scheme(),
        mean_step: method.mean_step,
        minutes_per_acceptance: 1.5,
    };
    let walls = tessera_plugins::boundary::box_walls::BoxWalls::new(SIDE, SIDE).expect("valid box");
    let mut e = tessera_plugins::engine_from_points(
        Box::new(walls),
        start.to_vec(),
        MECH,
        mc,
        tessera_core::rng_from_seed(seed),
    )
    .expect("the equilibrated tissue is valid");
    e.set_full_rebuild(method.full_rebuild);
    e
}

/// Run `moves` cell moves; time averages of the observables once per sweep, and the wall time.
fn measure(start: &[Vec2], method: &Method, moves: u64, seed: u64) -> (Observables, f64) {
    let mut e = engine(start, method, seed);
    let proposals = (moves / method.cells_per_proposal as u64).max(1);
    let every = (N as u64 / method.cells_per_proposal as u64).max(1);
    let mut sum = Observables::default();
    let mut count = 0.0;
    let t = Instant::now();
    for k in 1..=proposals {
        e.step();
        if k % every == 0 {
            let o = snapshot(&e);
            sum.shape_mean += o.shape_mean;
            sum.shape_sd += o.shape_sd;
            sum.energy_per_cell += o.energy_per_cell;
            count += 1.0;
        }
    }
    let dt = t.elapsed().as_secs_f64();
    let avg = Observables {
        shape_mean: sum.shape_mean / count,
        shape_sd: sum.shape_sd / count,
        energy_per_cell: sum.energy_per_cell / count,
    };
    (avg, dt)
}

/// The equilibrated start: N random cells relaxed by `proposals` single-cell moves (seed 0).
pub fn equilibrated_start(proposals: u64) -> Vec<Vec2> {
    let mc = MonteCarloConfig {
        temperature: KT,
        scheme: MoveScheme::Single,
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
    };
    let mut e = tessera_plugins::random_box_engine(N, SIDE, MECH, mc, 0).expect("valid tissue");
    for _ in 0..proposals {
        e.step();
    }
    let t = e.tessellation();
    t.ids()
        .iter()
        .map(|&id| t.position(id).unwrap_or_default())
        .collect()
}

/// One point of a chart: a method at a budget.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    /// Method label.
    pub method: String,
    /// Comparison family.
    pub family: &'static str,
    /// Cell moves per replicate.
    pub moves: u64,
    /// Mean wall time of a replicate (s).
    pub wall_s: f64,
    /// RMS deviation from the reference of (shape mean, shape sd, energy per cell).
    pub rms: [f64; 3],
    /// Standard error of each RMS (sd of |deviation| / √replicates).
    pub se: [f64; 3],
    /// Replicates.
    pub replicates: usize,
}

/// The whole measurement.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Cells.
    pub n: usize,
    /// Reference values (mean over the reference replicates).
    pub reference: Observables,
    /// Cell moves per reference replicate, and replicates.
    pub reference_moves: u64,
    /// Reference replicates.
    pub reference_replicates: u64,
    /// The chart points.
    pub points: Vec<Point>,
    /// Wall time of the same run with no observers and with all built-in observers (s).
    pub observers_cost: (f64, f64),
}

fn fields(o: &Observables) -> [f64; 3] {
    [o.shape_mean, o.shape_sd, o.energy_per_cell]
}

struct Discard;

impl RunSink for Discard {
    type Error = ();
    fn sample(&mut self, _: &Sample, _: &[f64]) -> Result<(), ()> {
        Ok(())
    }
}

/// Wall time of `proposals` collective proposals through the run loop, with `observers`.
fn run_with(start: &[Vec2], observers: &mut [Box<dyn Observer>], proposals: u64) -> f64 {
    let method = &methods()[1];
    let mut e = engine(start, method, 5);
    let cfg = RunConfig {
        max_iterations: proposals,
        max_acceptances: None,
        convergence: None,
        sample_every: 100,
    };
    let t = Instant::now();
    let _ = run(&mut e, observers, &cfg, &mut Discard);
    t.elapsed().as_secs_f64()
}

fn all_observers() -> Vec<Box<dyn Observer>> {
    let reg = tessera_plugins::builtin_registry();
    ["population", "speed", "msd", "shape_statistics", "compression"]
        .iter()
        .filter_map(|name| {
            let entry = reg.observer(name).ok()?;
            let params = tessera_core::registry::Params::resolve(&entry.info, &Default::default()).ok()?;
            (entry.factory)(&params).ok()
        })
        .collect()
}

/// Run everything (in parallel over replicates; wall times are per replicate).
pub fn measure_all<F: Fn(usize, usize) + Sync>(a: &AccuracyArgs, progress: F) -> Report {
    let reps = a.replicates.unwrap_or(if a.quick { 2 } else { 4 });
    let (relax, ref_moves, budgets, rebuild_budgets): (u64, u64, Vec<u64>, Vec<u64>) = if a.quick {
        (20_000, 200_000, vec![4_000, 12_000], vec![4_000])
    } else {
        (
            400_000,
            4_000_000,
            vec![20_000, 60_000, 200_000, 600_000],
            vec![20_000, 60_000],
        )
    };
    let start = equilibrated_start(relax);
    let single = methods()[0].clone();
    let mut tasks: Vec<(Option<usize>, u64, u64)> = (0..reps).map(|s| (None, ref_moves, 1000 + s)).collect();
    for (k, m) in methods().iter().enumerate() {
        let b = if m.full_rebuild {
            &rebuild_budgets
        } else {
            &budgets
        };
        for &moves in b {
            for s in 0..reps {
                tasks.push((Some(k), moves, 1 + s));
            }
        }
    }
    let done = std::sync::atomic::AtomicUsize::new(0);
    let all = methods();
    let results: Vec<(Option<usize>, u64, Observables, f64)> = tasks
        .par_iter()
        .map(|&(k, moves, seed)| {
            let m = k.map_or(&single, |k| &all[k]);
            let (o, dt) = measure(&start, m, moves, seed);
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
                tasks.len(),
            );
            (k, moves, o, dt)
        })
        .collect();
    let refs: Vec<[f64; 3]> = results
        .iter()
        .filter(|r| r.0.is_none())
        .map(|r| fields(&r.2))
        .collect();
    let mut reference = [0.0; 3];
    for r in &refs {
        for i in 0..3 {
            reference[i] += r[i] / refs.len() as f64;
        }
    }
    let mut points = Vec::new();
    for (k, m) in all.iter().enumerate() {
        let b = if m.full_rebuild {
            &rebuild_budgets
        } else {
            &budgets
        };
        for &moves in b {
            let group: Vec<&(Option<usize>, u64, Observables, f64)> = results
                .iter()
                .filter(|r| r.0 == Some(k) && r.1 == moves)
                .collect();
            let n = group.len() as f64;
            let mut rms = [0.0; 3];
            let mut se = [0.0; 3];
            for i in 0..3 {
                let dev: Vec<f64> = group
                    .iter()
                    .map(|r| (fields(&r.2)[i] - reference[i]).abs())
                    .collect();
                rms[i] = (dev.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
                let mean = dev.iter().sum::<f64>() / n;
                let var = dev.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
                se[i] = (var / n).sqrt();
            }
            points.push(Point {
                method: m.label.clone(),
                family: m.family,
                moves,
                wall_s: group.iter().map(|r| r.3).sum::<f64>() / n,
                rms,
                se,
                replicates: group.len(),
            });
        }
    }
    let proposals = if a.quick { 2_000 } else { 20_000 };
    let none = run_with(&start, &mut [], proposals);
    let all_obs = run_with(&start, &mut all_observers(), proposals);
    Report {
        n: N,
        reference: Observables {
            shape_mean: reference[0],
            shape_sd: reference[1],
            energy_per_cell: reference[2],
        },
        reference_moves: ref_moves,
        reference_replicates: reps,
        points,
        observers_cost: (none, all_obs),
    }
}

const NAMES: [(&str, &str); 3] = [
    ("accuracy_shape_mean.svg", "mean shape index"),
    ("accuracy_shape_sd.svg", "sd of the shape index"),
    ("accuracy_energy.svg", "energy per cell (ε)"),
];

/// The three charts: (file, SVG), wall time against RMS error, one line per method.
pub fn charts(r: &Report) -> Vec<(&'static str, String)> {
    use crate::plots::{Chart, Series, PALETTE};
    NAMES
        .iter()
        .enumerate()
        .map(|(i, &(file, what))| {
            let series = methods()
                .iter()
                .enumerate()
                .map(|(k, m)| {
                    let pts = r
                        .points
                        .iter()
                        .filter(|p| p.method == m.label && p.rms[i] > 0.0)
                        .map(|p| (p.wall_s, p.rms[i]))
                        .collect();
                    let s = Series::line(m.label.clone(), PALETTE[k % PALETTE.len()], pts).with_markers();
                    if m.family == "step" {
                        s.dashed()
                    } else {
                        s
                    }
                })
                .collect();
            let chart = Chart::log_log(
                format!("Speed against accuracy: {what}"),
                format!(
                    "N = {}; RMS deviation of {} replicate averages from a {:.0e}-move reference",
                    r.n, r.reference_replicates, r.reference_moves as f64
                ),
                "wall time per replicate (s)",
                format!("RMS error of the {what}"),
                series,
            );
            (file, chart.render())
        })
        .collect()
}

/// The table as Markdown.
pub fn table(r: &Report) -> String {
    use crate::plots::fmt_sig;
    let mut s = format!(
        "Reference (single-cell moves, 0.5 µm, {} × {:.0e} cell moves): shape mean {}, shape sd {}, energy/cell {} ε\n\n",
        r.reference_replicates,
        r.reference_moves as f64,
        fmt_sig(r.reference.shape_mean, 5),
        fmt_sig(r.reference.shape_sd, 4),
        fmt_sig(r.reference.energy_per_cell, 5)
    );
    s.push_str("| method | cell moves | wall s | RMS err shape mean | RMS err shape sd | RMS err energy/cell (ε) |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|\n");
    for p in &r.points {
        s.push_str(&format!(
            "| {} | {} | {} | {} ± {} | {} ± {} | {} ± {} |\n",
            p.method,
            p.moves,
            fmt_sig(p.wall_s, 3),
            fmt_sig(p.rms[0], 2),
            fmt_sig(p.se[0], 1),
            fmt_sig(p.rms[1], 2),
            fmt_sig(p.se[1], 1),
            fmt_sig(p.rms[2], 2),
            fmt_sig(p.se[2], 1)
        ));
    }
    s.push_str(&format!(
        "\nObservers: the same 1 % collective run with none took {} s, with all five built-in observers {} s ({}×).\n",
        fmt_sig(r.observers_cost.0, 3),
        fmt_sig(r.observers_cost.1, 3),
        fmt_sig(r.observers_cost.1 / r.observers_cost.0, 3)
    ));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn methods_cover_the_three_comparisons() {
        let m = methods();
        for family in ["scheme", "step", "geometry"] {
            assert!(m.iter().any(|x| x.family == family));
        }
        // Step means span 0.1–2 µm, the range.
        let steps: Vec<f64> = m.iter().map(|x| x.mean_step).collect();
        assert!(steps.contains(&0.1) && steps.contains(&2.0));
        assert_eq!(m[1].scheme(), MoveScheme::Collective { fraction: 0.01 });
    }
}
