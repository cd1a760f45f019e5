//! Single-cell proposals per second on `tessera bench`'s tissue at one N,
//! the share of moves that kept the Delaunay connectivity, and the final
//! total energy's bits: for comparing two builds (run their binaries in
//! turn) and checking that a change leaves the chain alone.
//!
//! ```text
//! cargo run --release --example throughput -- N PROPOSALS [MEAN_STEP_UM] [spade|kinetic]
//! ```
//!
//! It warms up with PROPOSALS / 5 proposals, then times PROPOSALS. The
//! mean step defaults to the benchmark's 0.5 µm, the tessellation to the
//! engine's default. With `kinetic` it also prints how the moves went (in
//! place, with flips, re-inserted) and the flips per move.

use tessera_campaign::bench::{
    benchmark_engine, warm_up_and_time, Timing, MEAN_STEP, MECHANICS, TEMPERATURE,
};
use tessera_core::engine::MoveScheme;
use tessera_core::geometry::TessellationKind;

fn parse(args: &[String]) -> Option<(usize, u64, f64, Option<TessellationKind>)> {
    let (n, count, rest) = match args {
        [n, c, rest @ ..] if rest.len() <= 2 => (n, c, rest),
        _ => return None,
    };
    let n: usize = n.parse().ok()?;
    let count: u64 = count.parse().ok()?;
    let mut step = MEAN_STEP;
    let mut kind = None;
    for a in rest {
        match TessellationKind::from_name(a) {
            Some(k) if kind.is_none() => kind = Some(k),
            Some(_) => return None,
            None => step = a.parse().ok()?,
        }
    }
    (n > 0 && count > 0 && step.is_finite() && step > 0.0).then_some((n, count, step, kind))
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((n, count, step, kind)) = parse(&args) else {
        eprintln!(
            "usage: throughput N PROPOSALS [MEAN_STEP_UM] [spade|kinetic] (positive whole numbers; a positive step in µm)"
        );
        return std::process::ExitCode::from(2);
    };
    let mut e = benchmark_engine(n, MoveScheme::Single, MECHANICS, TEMPERATURE, step);
    if let Some(k) = kind {
        e.set_tessellation(k).expect("the benchmark tissue tessellates");
    }
    let before = e.tessellation().kinetic_counts();
    let Timing {
        seconds,
        acceptance,
        in_place,
    } = warm_up_and_time(&mut e, count);
    println!(
        "n={n} step={step} tessellation={} {:.0} proposals/s acceptance={acceptance:.3} in_place={} total_energy={:.17e} bits={:016x}",
        e.tessellation().kind().name(),
        count as f64 / seconds,
        in_place.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into()),
        e.total_energy(),
        e.total_energy().to_bits()
    );
    if let (Some(a), Some(b)) = (before, e.tessellation().kinetic_counts()) {
        let moves =
            (b.in_place + b.flipped + b.reinserted - a.in_place - a.flipped - a.reinserted).max(1) as f64;
        println!(
            "kinetic (warm-up and timed): in place {:.3}, flipped {:.3}, re-inserted {:.4}, {:.3} flips per move, {} rebuilds",
            (b.in_place - a.in_place) as f64 / moves,
            (b.flipped - a.flipped) as f64 / moves,
            (b.reinserted - a.reinserted) as f64 / moves,
            (b.flips - a.flips) as f64 / moves,
            b.rebuilds - a.rebuilds
        );
    }
    std::process::ExitCode::SUCCESS
}
