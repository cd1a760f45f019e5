//! Single-cell proposals per second on `tessera bench`'s tissue at one N,
//! the share of moves that kept the Delaunay connectivity, and the final
//! total energy's bits: for comparing two builds (run their binaries in
//! turn) and checking that a change leaves the chain alone.
//!
//! ```text
//! cargo run --release --example throughput -- N PROPOSALS [MEAN_STEP_UM]
//! ```
//!
//! It warms up with PROPOSALS / 5 proposals, then times PROPOSALS. The
//! mean step defaults to the benchmark's 0.5 µm.

use tessera_campaign::bench::{
    benchmark_engine, warm_up_and_time, Timing, MEAN_STEP, MECHANICS, TEMPERATURE,
};
use tessera_core::engine::MoveScheme;

fn parse(args: &[String]) -> Option<(usize, u64, f64)> {
    let (n, count, step) = match args {
        [n, c] => (n, c, None),
        [n, c, s] => (n, c, Some(s)),
        _ => return None,
    };
    let n: usize = n.parse().ok()?;
    let count: u64 = count.parse().ok()?;
    let step: f64 = match step {
        Some(s) => s.parse().ok()?,
        None => MEAN_STEP,
    };
    (n > 0 && count > 0 && step.is_finite() && step > 0.0).then_some((n, count, step))
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((n, count, step)) = parse(&args) else {
        eprintln!(
            "usage: throughput N PROPOSALS [MEAN_STEP_UM] (positive whole numbers; a positive step in µm)"
        );
        return std::process::ExitCode::from(2);
    };
    let mut e = benchmark_engine(n, MoveScheme::Single, MECHANICS, TEMPERATURE, step);
    let Timing {
        seconds,
        acceptance,
        in_place,
    } = warm_up_and_time(&mut e, count);
    println!(
        "n={n} step={step} {:.0} proposals/s acceptance={acceptance:.3} in_place={} total_energy={:.17e} bits={:016x}",
        count as f64 / seconds,
        in_place.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into()),
        e.total_energy(),
        e.total_energy().to_bits()
    );
    std::process::ExitCode::SUCCESS
}
