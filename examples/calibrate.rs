//! Calibration sweep for the default mechanics (see the book, "Calibration").
//!
//! Runs the paper's initial optimisation — 900 cells placed at random in a
//! 300 × 300 µm box, collective 1 % moves, until the energy changes by less
//! than 0.5 % over 10³ iterations or 10⁶ iterations — for every parameter set
//! given on the command line, and prints the all-cell and interior-cell means
//! and kurtoses of area, perimeter and shape index.
//!
//! ```text
//! cargo run --release --example calibrate -- K:GAMMA:LAMBDA:KT [K:GAMMA:LAMBDA:KT ...] [--seeds N] [--max N] [--rel X]
//! ```

use std::time::Instant;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{MonteCarloConfig, MoveScheme};
use tessera_core::run::{self, Convergence, RunConfig, RunSink, Sample, StopReason};
use tessera_core::stats::Moments;

/// The sweep needs only the final state.
struct Discard;
impl RunSink for Discard {
    type Error = std::convert::Infallible;
    fn sample(&mut self, _: &Sample, _: &[f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}

fn run(m: Mechanics, kt: f64, seed: u64, max: u64, rel: f64) -> String {
    let mc = MonteCarloConfig {
        temperature: kt,
        scheme: MoveScheme::Collective { fraction: 0.01 },
        mean_step: 0.5,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    };
    let mut e = tessera_plugins::random_box_engine(900, 300.0, m, mc, seed).unwrap();
    let t = Instant::now();
    let config = RunConfig {
        max_iterations: max,
        max_acceptances: None,
        convergence: (rel > 0.0).then_some(Convergence {
            window: 1000,
            rel_change: rel,
        }),
        sample_every: max.max(1),
    };
    let report = match run::run(&mut e, &mut [], &config, &mut Discard) {
        Ok(r) => r,
        Err(never) => match never {},
    };
    let (it, converged) = (report.iterations, report.reason == StopReason::Converged);
    let tess = e.tessellation();
    let (mut all, mut inner) = (vec![[0.0; 3]; 0], vec![[0.0; 3]; 0]);
    for &id in tess.ids() {
        let g = tess.geometry(id);
        let row = [g.area, g.perimeter, g.perimeter / g.area.sqrt()];
        all.push(row);
        if !g.touches_wall() {
            inner.push(row);
        }
    }
    let fmt = |xs: &[[f64; 3]]| {
        (0..3)
            .map(|q| {
                let m = Moments::of(&xs.iter().map(|r| r[q]).collect::<Vec<_>>());
                format!("{:.3} (κ {:.2})", m.mean, m.kurtosis)
            })
            .collect::<Vec<_>>()
            .join(" | ")
    };
    format!(
        "| {}:{}:{}:{} | {seed} | {it} | {} | {:.3} | {} | {} | {:.0}s |",
        m.stiffness,
        m.adhesion,
        m.pressure,
        kt,
        if converged { "yes" } else { "no" },
        e.stats().accepted as f64 / it as f64,
        fmt(&inner),
        fmt(&all),
        t.elapsed().as_secs_f64()
    )
}

fn main() {
    tessera_runner::ending::closed_stdout_ends_process();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut sets = Vec::new();
    let mut seeds = 1;
    let mut max = 1_000_000;
    let mut rel = 0.005;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--seeds" => {
                i += 1;
                seeds = args[i].parse().expect("--seeds N");
            }
            "--rel" => {
                i += 1;
                rel = args[i]
                    .parse()
                    .expect("--rel X (0 disables the convergence test)");
            }
            "--max" => {
                i += 1;
                max = args[i].parse().expect("--max N");
            }
            s => {
                let v: Vec<f64> = s
                    .split(':')
                    .map(|x| x.parse().expect("K:GAMMA:LAMBDA:KT"))
                    .collect();
                assert_eq!(v.len(), 4, "K:GAMMA:LAMBDA:KT");
                sets.push(v);
            }
        }
        i += 1;
    }
    let jobs: Vec<(Vec<f64>, u64)> = sets
        .iter()
        .flat_map(|v| (1..=seeds).map(move |s| (v.clone(), s)))
        .collect();
    println!("| k:γ:λ:kT | seed | iterations | converged | acceptance | interior area (µm²) | interior perimeter (µm) | interior shape | all area | all perimeter | all shape | wall |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let j = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some((v, seed)) = jobs.get(j) else { break };
                let m = Mechanics {
                    stiffness: v[0],
                    adhesion: v[1],
                    pressure: v[2],
                };
                println!("{}", run(m, v[3], *seed, max, rel));
            });
        }
    });
}
