//! Resident memory of the benchmark tissue (`tessera bench`'s N-cell case,
//! default mechanics, single-cell moves) after building it and after each
//! given number of proposals: does memory level off over a long run?
//!
//! ```text
//! cargo run --release --example memory -- N PROPOSALS [PROPOSALS ...] [spade|kinetic] [sweep]
//! ```
//!
//! The proposal counts are cumulative (e.g. `10000 600000 2400000 9600000`).
//! "Held" counts the bytes the program has allocated (a counting wrapper around
//! the system allocator); "resident" is what the kernel gives the process.
//! The engine is built with the given tessellation backend (default: the
//! engine's default) directly, and picks cells in the given order; it also
//! prints the peak resident memory (`VmHWM`) of the whole process, per cell.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use tessera_campaign::bench::{rss_bytes, MEAN_STEP, MECHANICS, TEMPERATURE};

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
use tessera_core::engine::{MonteCarloConfig, MoveScheme, PickOrder};
use tessera_core::geometry::TessellationKind;

/// Peak resident memory of the process (bytes), from `VmHWM`.
fn peak_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

fn main() -> std::process::ExitCode {
    tessera_runner::ending::closed_stdout_ends_process();
    let mut kind = TessellationKind::default();
    let mut order = PickOrder::Uniform;
    let mut nums = Vec::new();
    for a in std::env::args().skip(1) {
        if let Some(k) = TessellationKind::from_name(&a) {
            kind = k;
        } else if let Some(o) = PickOrder::from_name(&a) {
            order = o;
        } else {
            nums.push(a.parse::<u64>());
        }
    }
    let args: Result<Vec<u64>, _> = nums.into_iter().collect();
    let (n, counts) = match args.as_deref() {
        Ok([n, counts @ ..]) if *n > 0 && !counts.is_empty() => (*n, counts.to_vec()),
        _ => {
            eprintln!(
                "usage: memory N PROPOSALS [PROPOSALS ...] [spade|kinetic] [sweep] (positive whole numbers)"
            );
            return std::process::ExitCode::from(2);
        }
    };
    let mib = |b: Option<f64>| b.map_or("?".to_string(), |b| format!("{:.1} MiB", b / 1048576.0));
    let before = rss_bytes();
    println!("before building: {}", mib(before));
    // The benchmark tissue (`tessera bench`'s: seed 42, 100 µm² per cell).
    let mc = MonteCarloConfig {
        temperature: TEMPERATURE,
        scheme: MoveScheme::Single,
        mean_step: MEAN_STEP,
        minutes_per_acceptance: 1.5,
        pick: order,
        tessellation: kind,
        collective_count: Default::default(),
    };
    let side = (n as f64 * 100.0).sqrt();
    let mut e =
        tessera_plugins::random_box_engine(n as usize, side, MECHANICS, mc, 42).expect("benchmark tissue");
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
    if let (Some(p), Some(b)) = (peak_bytes(), before) {
        println!(
            "{} tessellation: peak {} resident, {:.0} B per cell above the start",
            e.tessellation().kind().name(),
            mib(Some(p)),
            (p - b) / n as f64
        );
    }
    std::process::ExitCode::SUCCESS
}
