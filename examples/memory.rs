//! Resident memory of the benchmark tissue (`tessera bench`'s N-cell case,
//! default mechanics, single-cell moves) after building it and after each
//! given number of proposals: does memory level off over a long run?
//!
//! ```text
//! cargo run --release --example memory -- N PROPOSALS [PROPOSALS ...]
//! ```
//!
//! The proposal counts are cumulative (e.g. `10000 600000 2400000 9600000`).
//! "Held" counts the bytes the program has allocated (a counting wrapper around
//! the system allocator); "resident" is what the kernel gives the process.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use tessera_campaign::bench::{benchmark_engine, rss_bytes, MEAN_STEP, MECHANICS, TEMPERATURE};

/// The system allocator, counting the bytes currently allocated.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: `ptr` was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn live_mib() -> f64 {
    LIVE.load(Ordering::Relaxed) as f64 / 1048576.0
}
use tessera_core::engine::MoveScheme;

fn main() -> std::process::ExitCode {
    let args: Result<Vec<u64>, _> = std::env::args().skip(1).map(|a| a.parse()).collect();
    let (n, counts) = match args.as_deref() {
        Ok([n, counts @ ..]) if *n > 0 && !counts.is_empty() => (*n, counts.to_vec()),
        _ => {
            eprintln!("usage: memory N PROPOSALS [PROPOSALS ...] (positive whole numbers)");
            return std::process::ExitCode::from(2);
        }
    };
    let mib = |b: Option<f64>| b.map_or("?".to_string(), |b| format!("{:.1} MiB", b / 1048576.0));
    println!("before building: {}", mib(rss_bytes()));
    let mut e = benchmark_engine(n as usize, MoveScheme::Single, MECHANICS, TEMPERATURE, MEAN_STEP);
    println!(
        "built, {n} cells: {} resident, {:.1} MiB held",
        mib(rss_bytes()),
        live_mib()
    );
    let mut done = 0u64;
    for &c in &counts {
        while done < c {
            e.step();
            done += 1;
        }
        println!(
            "after {done} proposals: {} resident, {:.1} MiB held",
            mib(rss_bytes()),
            live_mib()
        );
    }
    std::process::ExitCode::SUCCESS
}
