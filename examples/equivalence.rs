//! Statistical equivalence of the two tessellation backends: runs a shipped
//! scenario with one backend and one seed (through the library's own
//! loader, fate attachment and run loop; only the backend differs from
//! `tessera run`), and tabulates the runs of both backends.
//!
//! ```text
//! cargo run --release --example equivalence -- run SCENARIO spade|kinetic SEED OUT.json
//! cargo run --release --example equivalence -- table OUT_DIR
//! ```
//!
//! A run records the time series (every `sample_every` iterations), the
//! observers' summaries, every generator's position at each sample and the
//! wall time. `table` reads every `*.json` in the directory, groups them by
//! scenario and backend, and prints per quantity the mean over seeds ± its
//! standard error for each backend, the difference, and whether it lies
//! within two combined standard errors.
//!
//! Quantities: the mean shape index of interior cells (time average over
//! the run, and at its end), the acceptance ratio (accepted / proposals over
//! the run), the MSD exponent α (the `msd` observer's windows where the
//! scenario has it; otherwise fitted to the generators' MSD over lags of
//! 1–16 samples), and N(t) (the population relative to the start at the
//! quarter points and at the end).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tessera_core::engine::Engine;
use tessera_core::geometry::{CellId, TessellationKind, Vec2};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::run::{RunSink, Sample, SAMPLE_COLUMNS};

type Frames = std::sync::Arc<std::sync::Mutex<Vec<Vec<(CellId, Vec2)>>>>;

/// Every generator's position at each sample (not a time-series column),
/// into a handle the caller keeps.
struct PositionLog(Frames);

impl Observer for PositionLog {
    fn sample(&mut self, ctx: &ObserverContext<'_>, _row: &mut Vec<f64>) {
        let t = ctx.tessellation();
        let frame = t
            .ids()
            .iter()
            .map(|&id| (id, t.position(id).unwrap_or_default()))
            .collect();
        if let Ok(mut f) = self.0.lock() {
            f.push(frame);
        }
    }
}

#[derive(Default)]
struct Rows {
    rows: Vec<Vec<f64>>,
}

impl RunSink for Rows {
    type Error = std::convert::Infallible;
    fn sample(&mut self, s: &Sample, observed: &[f64]) -> Result<(), Self::Error> {
        let mut r = vec![
            s.iteration as f64,
            s.acceptances as f64,
            s.hours,
            s.energy,
            s.n_cells as f64,
            s.acceptance_ratio,
            s.stats.rejected_outside as f64,
        ];
        r.extend_from_slice(observed);
        self.rows.push(r);
        Ok(())
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct RunRecord {
    scenario: String,
    tessellation: String,
    seed: u64,
    seconds: f64,
    proposals: u64,
    accepted: u64,
    columns: Vec<String>,
    /// JSON has no NaN: `null` stands for it.
    rows: Vec<Vec<Option<f64>>>,
    summaries: BTreeMap<String, Option<f64>>,
    /// MSD of the generators (µm²) at lags of 1, 2, 4, 8, 16 samples.
    msd_lags: Vec<f64>,
    msd: Vec<f64>,
}

/// Time-averaged MSD over every pair of samples `lag` apart, cells present
/// in both.
fn msd(frames: &[Vec<(CellId, Vec2)>], lag: usize) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for w in 0..frames.len().saturating_sub(lag) {
        let (a, b) = (&frames[w], &frames[w + lag]);
        let mut j = 0;
        for &(id, p) in a {
            while j < b.len() && b[j].0 < id {
                j += 1;
            }
            if j < b.len() && b[j].0 == id {
                sum += (b[j].1 - p).norm2();
                count += 1;
            }
        }
    }
    sum / count.max(1) as f64
}

fn run_one(scenario: &Path, kind: TessellationKind, seed: u64, out: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(scenario).map_err(|e| format!("{}: {e}", scenario.display()))?;
    let base = scenario.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    let loaded = tessera_scenario::load_str_edited(&text, scenario, base, &registry, |s| s.seed = seed)
        .map_err(|e| e.to_string())?;
    let name = loaded.resolved.name.clone();
    let mut engine = Engine::with_tessellation(loaded.setup, kind).map_err(|e| e.to_string())?;
    tessera_scenario::attach_fate(
        &mut engine,
        loaded.fate,
        loaded.fate_is_none,
        loaded.fate_cycle,
        loaded.reference_means,
    )
    .map_err(|e| e.to_string())?;
    let mut observers = loaded.observers;
    let names = loaded.observer_names;
    let mut columns: Vec<String> = SAMPLE_COLUMNS[..7].iter().map(|s| s.to_string()).collect();
    for o in &observers {
        columns.extend(o.columns());
    }
    let frames = Frames::default();
    observers.push(Box::new(PositionLog(frames.clone())));
    let mut sink = Rows::default();
    let t = Instant::now();
    let Ok(_report) = tessera_core::run::run(&mut engine, &mut observers, &loaded.run_config, &mut sink);
    let seconds = t.elapsed().as_secs_f64();
    let ctx = ObserverContext::new(&engine);
    let mut summaries = BTreeMap::new();
    for (o, n) in observers.iter().zip(&names) {
        for (k, v) in o.summary(&ctx) {
            summaries.insert(format!("{n}.{k}"), v.is_finite().then_some(v));
        }
    }
    let frames = frames.lock().map(|f| f.clone()).unwrap_or_default();
    let msd_lags: Vec<f64> = [1usize, 2, 4, 8, 16].iter().map(|&l| l as f64).collect();
    let msd_values = [1usize, 2, 4, 8, 16].iter().map(|&l| msd(&frames, l)).collect();
    let record = RunRecord {
        scenario: name,
        tessellation: kind.name().into(),
        seed,
        seconds,
        proposals: engine.stats().proposals,
        accepted: engine.stats().accepted,
        columns,
        rows: sink
            .rows
            .iter()
            .map(|r| r.iter().map(|v| v.is_finite().then_some(*v)).collect())
            .collect(),
        summaries,
        msd_lags,
        msd: msd_values,
    };
    let json = serde_json::to_string(&record).map_err(|e| e.to_string())?;
    std::fs::write(out, json).map_err(|e| format!("{}: {e}", out.display()))
}

/// Mean and standard error of the mean.
fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

fn column(r: &RunRecord, name: &str) -> Option<Vec<f64>> {
    let k = r.columns.iter().position(|c| c == name)?;
    Some(r.rows.iter().map(|row| row[k].unwrap_or(f64::NAN)).collect())
}

/// The quantities compared for one run, by name.
fn quantities(r: &RunRecord) -> Vec<(String, f64)> {
    let mut q = Vec::new();
    if let Some(shape) = column(r, "interior_mean_shape") {
        let vals: Vec<f64> = shape.iter().copied().filter(|v| v.is_finite()).collect();
        q.push((
            "mean shape index, time average".into(),
            vals.iter().sum::<f64>() / vals.len() as f64,
        ));
        q.push((
            "mean shape index at the end".into(),
            *vals.last().unwrap_or(&f64::NAN),
        ));
    }
    q.push(("acceptance ratio".into(), r.accepted as f64 / r.proposals as f64));
    let windows: Vec<f64> = (1..=8)
        .filter_map(|w| {
            r.summaries
                .get(&format!("msd.window{w}.alpha"))
                .copied()
                .flatten()
        })
        .collect();
    if !windows.is_empty() {
        q.push((
            "MSD α (msd observer, mean of its windows)".into(),
            windows.iter().sum::<f64>() / windows.len() as f64,
        ));
    }
    let lags: Vec<f64> = r
        .msd_lags
        .iter()
        .zip(&r.msd)
        .filter(|(_, m)| **m > 0.0)
        .map(|(l, _)| *l)
        .collect();
    let ms: Vec<f64> = r.msd.iter().copied().filter(|m| *m > 0.0).collect();
    if let Some(fit) = tessera_plugins::observer::msd::fit_power_law(&lags, &ms) {
        q.push(("MSD α (generators, lags of 1–16 samples)".into(), fit.alpha));
    }
    if let Some(n) = column(r, "n_cells") {
        let n0 = n[0];
        for (label, f) in [
            ("N/N₀ at 1/4", 0.25),
            ("N/N₀ at 1/2", 0.5),
            ("N/N₀ at 3/4", 0.75),
            ("N/N₀ at the end", 1.0),
        ] {
            let k = ((n.len() - 1) as f64 * f).round() as usize;
            q.push((label.into(), n[k] / n0));
        }
    }
    q.push(("iterations".into(), r.proposals as f64));
    q
}

fn table(dir: &Path) -> Result<(), String> {
    let mut runs: Vec<RunRecord> = Vec::new();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    for p in paths {
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        runs.push(serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?);
    }
    let scenarios: Vec<String> = {
        let mut s: Vec<String> = runs.iter().map(|r| r.scenario.clone()).collect();
        s.dedup();
        s
    };
    for sc in scenarios {
        let of = |kind: &str| -> Vec<&RunRecord> {
            runs.iter()
                .filter(|r| r.scenario == sc && r.tessellation == kind)
                .collect()
        };
        let (old, new) = (of("spade"), of("kinetic"));
        let seeds = |v: &[&RunRecord]| {
            v.iter()
                .map(|r| r.seed.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!(
            "\n{sc}: spade seeds {}, kinetic seeds {}\n",
            seeds(&old),
            seeds(&new)
        );
        println!(
            "| quantity | spade (mean ± se) | kinetic (mean ± se) | difference | within 2 combined se |"
        );
        println!("|---|---:|---:|---:|:---:|");
        let names: Vec<String> = old
            .first()
            .map(|r| quantities(r).into_iter().map(|q| q.0).collect())
            .unwrap_or_default();
        for name in names {
            let pick = |v: &[&RunRecord]| -> Vec<f64> {
                v.iter()
                    .filter_map(|r| quantities(r).into_iter().find(|q| q.0 == name).map(|q| q.1))
                    .collect()
            };
            let (a, b) = (pick(&old), pick(&new));
            if a.len() < 2 || b.len() < 2 {
                continue;
            }
            let ((ma, sa), (mb, sb)) = (mean_se(&a), mean_se(&b));
            let d = mb - ma;
            let c = (sa * sa + sb * sb).sqrt();
            let ok = if c == 0.0 { d == 0.0 } else { d.abs() <= 2.0 * c };
            println!(
                "| {name} | {ma:.5} ± {sa:.5} | {mb:.5} ± {sb:.5} | {d:+.5} | {} |",
                if ok { "yes" } else { "**no**" }
            );
        }
        let secs = |v: &[&RunRecord]| mean_se(&v.iter().map(|r| r.seconds).collect::<Vec<_>>()).0;
        println!(
            "\nmean wall time per run: spade {:.1} s, kinetic {:.1} s",
            secs(&old),
            secs(&new)
        );
    }
    Ok(())
}

fn main() -> std::process::ExitCode {
    tessera_runner::ending::closed_stdout_ends_process();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [cmd, scenario, kind, seed, out] if cmd == "run" => {
            match (TessellationKind::from_name(kind), seed.parse::<u64>()) {
                (Some(k), Ok(s)) => run_one(Path::new(scenario), k, s, Path::new(out)),
                _ => Err(format!(
                    "unknown tessellation {kind:?} or bad seed {seed:?} (spade|kinetic, a whole number)"
                )),
            }
        }
        [cmd, dir] if cmd == "table" => table(Path::new(dir)),
        _ => {
            Err("usage: equivalence run SCENARIO spade|kinetic SEED OUT.json | equivalence table DIR".into())
        }
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
