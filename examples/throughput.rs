//! Single-cell proposals per second on `tessera bench`'s tissue at one N,
//! the share of moves that kept the Delaunay connectivity, and the final
//! total energy's bits: for comparing two builds (run their binaries in
//! turn) and checking that a change leaves the chain alone.
//!
//! ```text
//! cargo run --release --example throughput -- N PROPOSALS [MEAN_STEP_UM] [spade|kinetic] [collective] [sweep]
//! ```
//!
//! It warms up with PROPOSALS / 5 proposals, then times PROPOSALS. The
//! mean step defaults to the benchmark's 0.5 µm, the tessellation to the
//! engine's default, the move to a single cell (`collective`: 1 % of the
//! cells, the paper's), the pick order to uniform (`sweep`: cells in id
//! order). With `kinetic` it also prints how the moves went (in place,
//! with flips, re-inserted) and the flips per move; for single-cell moves
//! it then times PROPOSALS / 10 more one by one and prints each path's
//! share and mean cost.

use tessera_campaign::bench::{
    benchmark_engine, time_paths, warm_up_and_time, Backend, Timing, MEAN_STEP, MECHANICS, TEMPERATURE,
};
use tessera_core::engine::{MoveScheme, PickOrder};
use tessera_core::geometry::TessellationKind;

struct Args {
    n: usize,
    count: u64,
    step: f64,
    kind: Option<TessellationKind>,
    scheme: MoveScheme,
    order: PickOrder,
}

fn parse(args: &[String]) -> Option<Args> {
    let (n, count, rest) = match args {
        [n, c, rest @ ..] if rest.len() <= 4 => (n, c, rest),
        _ => return None,
    };
    let mut a = Args {
        n: n.parse().ok()?,
        count: count.parse().ok()?,
        step: MEAN_STEP,
        kind: None,
        scheme: MoveScheme::Single,
        order: PickOrder::Uniform,
    };
    for x in rest {
        if let Some(k) = TessellationKind::from_name(x) {
            a.kind = Some(k);
        } else if x == "collective" {
            a.scheme = MoveScheme::Collective { fraction: 0.01 };
        } else if let Some(o) = PickOrder::from_name(x) {
            a.order = o;
        } else {
            a.step = x.parse().ok()?;
        }
    }
    (a.n > 0 && a.count > 0 && a.step.is_finite() && a.step > 0.0).then_some(a)
}

fn main() -> std::process::ExitCode {
    tessera_runner::ending::closed_stdout_ends_process();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(Args {
        n,
        count,
        step,
        kind,
        scheme,
        order,
    }) = parse(&args)
    else {
        eprintln!(
            "usage: throughput N PROPOSALS [MEAN_STEP_UM] [spade|kinetic] [collective] [sweep] (positive whole numbers; a positive step in µm)"
        );
        return std::process::ExitCode::from(2);
    };
    let backend = Backend {
        tessellation: kind.unwrap_or_default(),
        pick: order,
    };
    let mut e = benchmark_engine(n, scheme, backend, MECHANICS, TEMPERATURE, step);
    let before = e.tessellation().kinetic_counts();
    let Timing {
        seconds,
        acceptance,
        in_place,
    } = warm_up_and_time(&mut e, count);
    println!(
        "n={n} step={step} tessellation={} scheme={scheme:?} order={} {:.0} proposals/s acceptance={acceptance:.3} in_place={} total_energy={:.17e} bits={:016x}",
        e.tessellation().kind().name(),
        order.name(),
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
    if scheme == MoveScheme::Single {
        let paths = time_paths(&mut e, (count / 10).max(1))
            .iter()
            .map(|p| format!("{} {:.4} {:.0} ns", p.path, p.share, p.ns))
            .collect::<Vec<_>>()
            .join(", ");
        println!("paths (timed one by one, share, ns per proposal): {paths}");
    }
    std::process::ExitCode::SUCCESS
}
