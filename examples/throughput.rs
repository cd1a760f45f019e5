//! Single-cell proposals per second on `tessera bench`'s tissue at one N,
//! and the final total energy's bits: for comparing two builds (run their
//! binaries in turn) and checking that a change leaves the chain alone.
//!
//! ```text
//! cargo run --release --example throughput -- N PROPOSALS
//! ```
//!
//! It warms up with PROPOSALS / 5 proposals, then times PROPOSALS.

use tessera::bench::{benchmark_engine, warm_up_and_time, MECHANICS, TEMPERATURE};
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
    let mut e = benchmark_engine(n, MoveScheme::Single, MECHANICS, TEMPERATURE);
    let (dt, acceptance) = warm_up_and_time(&mut e, count);
    println!(
        "n={n} {:.0} proposals/s acceptance={acceptance:.3} total_energy={:.17e} bits={:016x}",
        count as f64 / dt,
        e.total_energy(),
        e.total_energy().to_bits()
    );
    std::process::ExitCode::SUCCESS
}
