//! Single-cell proposals per second on `tessera bench`'s tissue at one N,
//! and the final total energy's bits: for comparing two builds (run their
//! binaries in turn) and checking that a change leaves the chain alone.
//!
//! ```text
//! cargo run --release --example throughput -- N PROPOSALS
//! ```
//!
//! It warms up with PROPOSALS / 5 proposals, then times PROPOSALS.

use std::time::Instant;
use tessera::bench::benchmark_engine;
use tessera_core::cell::Mechanics;
use tessera_core::engine::MoveScheme;

fn main() -> std::process::ExitCode {
    let args: Result<Vec<u64>, _> = std::env::args().skip(1).map(|a| a.parse()).collect();
    let (n, count) = match args.as_deref() {
        Ok([n, c]) if *n > 0 && *c > 0 => (*n as usize, *c),
        _ => {
            eprintln!("usage: throughput N PROPOSALS (positive whole numbers)");
            return std::process::ExitCode::from(2);
        }
    };
    let mechanics = Mechanics {
        stiffness: 1.0,
        adhesion: 24.0,
        pressure: 1.0,
    };
    let mut e = benchmark_engine(n, MoveScheme::Single, mechanics, 10.0);
    for _ in 0..count / 5 {
        e.step();
    }
    let accepted = e.stats().accepted;
    let t = Instant::now();
    for _ in 0..count {
        e.step();
    }
    let dt = t.elapsed().as_secs_f64();
    println!(
        "n={n} {:.0} proposals/s acceptance={:.3} total_energy={:.17e} bits={:016x}",
        count as f64 / dt,
        (e.stats().accepted - accepted) as f64 / count as f64,
        e.total_energy(),
        e.total_energy().to_bits()
    );
    std::process::ExitCode::SUCCESS
}
