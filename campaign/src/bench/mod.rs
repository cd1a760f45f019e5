//! The benchmarks behind `tessera bench`: Monte Carlo throughput on one
//! core (this module), speed against accuracy ([`accuracy`]) and the cost
//! of the optional per-cell quantities ([`quantities`]).
//!
//! Throughput:
//!
//! Measures proposals per second of the incremental engine with each
//! tessellation backend at several N (cells at the paper's density, 100 µm²
//! each, Eq. 1 with the default mechanics; spade to 10⁵, kinetic to 10⁶,
//! there also with the sweep pick order), the collective (1 %) move at
//! N = 10³, and a full-rebuild baseline that re-triangulates and recomputes
//! every cell on every proposal. For the single-cell rows it also times
//! proposals one by one and reports the share of each path a move takes
//! (kept in place, Lawson flips, re-inserted; spade: in place or removed
//! and re-inserted) and its mean cost.
//! With `--plugin LIB` it also times one fate-probability call of the
//! built-in `clock` rule against the same rule from the plugin library.

pub mod accuracy;
pub mod quantities;
mod thread_clock;

use std::time::Instant;
use tessera_core::cell::Mechanics;
use tessera_core::engine::{Engine, MonteCarloConfig, MoveScheme, PickOrder};
use tessera_core::geometry::{MoveCounts, Tessellation, TessellationKind};

/// The benchmark's default mechanics (the shipped scenarios' calibrated
/// k : γ : λ = 1 ε/µm² : 24 ε/µm : 1 ε).
pub const MECHANICS: Mechanics = Mechanics {
    stiffness: 1.0,
    adhesion: 24.0,
    pressure: 1.0,
};

/// The benchmark's default temperature kT (ε).
pub const TEMPERATURE: f64 = 10.0;

/// The benchmark's default mean step (µm): the paper's 0.5 µm.
pub const MEAN_STEP: f64 = 0.5;

/// What `tessera bench` measures.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchOptions {
    /// Fewer proposals per measurement (a smoke test, not for quoting).
    pub quick: bool,
    /// Mechanics of the benchmark tissue: stiffness (ε/µm²).
    pub stiffness: f64,
    /// Adhesion (ε/µm).
    pub adhesion: f64,
    /// Pressure (ε).
    pub pressure: f64,
    /// Temperature kT (ε).
    pub temperature: f64,
    /// Mean step of a move (µm).
    pub mean_step: f64,
    /// Also write the rows as JSON to this file (refused if it exists, unless `force`).
    pub json: Option<std::path::PathBuf>,
    /// Overwrite an existing `json` file.
    pub force: bool,
    /// The `clock_fate` plugin library: time its `clock` rule per call against the built-in `clock`.
    pub plugin: Option<std::path::PathBuf>,
}

impl Default for BenchOptions {
    /// The benchmark's defaults: [`MECHANICS`], [`TEMPERATURE`], [`MEAN_STEP`], no JSON, no plugin.
    fn default() -> Self {
        BenchOptions {
            quick: false,
            stiffness: MECHANICS.stiffness,
            adhesion: MECHANICS.adhesion,
            pressure: MECHANICS.pressure,
            temperature: TEMPERATURE,
            mean_step: MEAN_STEP,
            json: None,
            force: false,
            plugin: None,
        }
    }
}

impl BenchOptions {
    /// Every problem with the values given: the mechanics flags checked by
    /// [`Mechanics::problems`] (as `--flag: what is wrong`), kT and the step
    /// by [`MonteCarloConfig::problems`] (as `monte carlo: …`), the same
    /// checks a scenario gets; and an existing `--json` file without
    /// `--force`.
    pub fn problems(&self) -> Vec<String> {
        let flag = |field: &str| format!("--{}", field.replace('_', "-"));
        let mut p: Vec<String> = mech(self)
            .problems()
            .into_iter()
            .map(|(field, what)| format!("{}: {what}", flag(field)))
            .collect();
        p.extend(
            monte_carlo(MoveScheme::Single, self.temperature, self.mean_step)
                .problems()
                .into_iter()
                .map(|what| format!("monte carlo: {what}")),
        );
        if let Some(path) = &self.json {
            if path.exists() && !self.force {
                p.push(format!(
                    "--json: {} exists (an earlier benchmark's output?); pass --force to overwrite it",
                    path.display()
                ));
            }
        }
        p
    }
}

/// Cost of one fate-probability call.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FateCallRow {
    /// Which rule.
    pub case: String,
    /// Calls timed.
    pub calls: u64,
    /// Nanoseconds per call.
    pub ns_per_call: f64,
}

fn time_fate_calls(
    case: &str,
    rule: &dyn tessera_core::fate::FateRule,
    e: &Engine,
    reps: u64,
) -> FateCallRow {
    use tessera_core::fate::{FateContext, ReferenceMeans};
    let means = ReferenceMeans::of(e.tessellation());
    let ids = e.tessellation().ids().to_vec();
    let mut sum = 0.0;
    let mut calls = 0u64;
    let t = Instant::now();
    for rep in 0..reps {
        for &id in &ids {
            let ctx = FateContext::new(
                e.cell(id),
                e.tessellation().geometry(id),
                e.mechanics(id),
                // Initial cells are born at 0: ages 5000 … 9999 acceptances, on both sides of the default lifespan.
                5_000 + rep % 5_000,
                &means,
                e.reference_area(),
            );
            let p = rule.probabilities(std::hint::black_box(&ctx));
            sum += p.death + p.division;
            calls += 1;
        }
    }
    let dt = t.elapsed().as_secs_f64();
    std::hint::black_box(sum);
    FateCallRow {
        case: case.into(),
        calls,
        ns_per_call: dt / calls as f64 * 1e9,
    }
}

/// Per-call cost of the built-in `clock` rule and of the dylib `clock` rule of
/// `a.plugin`, in the same process on the same 1000-cell tissue; `None`
/// without `--plugin`.
pub fn fate_calls(a: &BenchOptions) -> Option<Result<Vec<FateCallRow>, tessera_loader::DylibError>> {
    let path = a.plugin.as_ref()?;
    let dylib = match tessera_loader::fate_rule(path, "clock", "()") {
        Ok(r) => r.model,
        Err(e) => return Some(Err(e)),
    };
    let reps = if a.quick { 200 } else { 2_000 };
    let e = build(1_000, MoveScheme::Single, Backend::default(), a);
    let builtin = tessera_plugins::fate::clock::ClockFate(tessera_plugins::fate::clock::Clock::default());
    let mut rows = Vec::new();
    // Twice each, interleaved, so that neither profits from running second.
    for _ in 0..2 {
        rows.push(time_fate_calls("built-in clock", &builtin, &e, reps));
        rows.push(time_fate_calls("dylib clock", dylib.as_ref(), &e, reps));
    }
    Some(Ok(rows))
}

/// Markdown table of the fate-call rows with the dylib / built-in ratio (best of each).
pub fn fate_table(rows: &[FateCallRow]) -> String {
    let mut s = String::from("| rule | calls | ns/call |\n|---|---:|---:|\n");
    for r in rows {
        s.push_str(&format!("| {} | {} | {:.1} |\n", r.case, r.calls, r.ns_per_call));
    }
    let best = |c: &str| {
        rows.iter()
            .filter(|r| r.case == c)
            .map(|r| r.ns_per_call)
            .fold(f64::INFINITY, f64::min)
    };
    let (b, d) = (best("built-in clock"), best("dylib clock"));
    s.push_str(&format!(
        "\ndylib / built-in per call (best of 2 each): {:.2}× ({:.1} ns overhead)\n",
        d / b,
        d - b
    ));
    s
}

/// One row of the benchmark table.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BenchRow {
    /// What was measured.
    pub case: String,
    /// The tessellation backend (`spade`, `kinetic`).
    pub tessellation: String,
    /// The pick order (`uniform`, `sweep`).
    pub pick: String,
    /// Number of cells.
    pub n: usize,
    /// Proposals timed.
    pub proposals: u64,
    /// Proposals per second.
    pub proposals_per_s: f64,
    /// Cell moves per second (proposals × cells moved per proposal).
    pub moves_per_s: f64,
    /// Microseconds per proposal.
    pub us_per_proposal: f64,
    /// Acceptance ratio during the timed window.
    pub acceptance: f64,
    /// Share of the cell moves in the timed window that kept the Delaunay
    /// connectivity (the cheap path); `None` if no move was made.
    pub in_place: Option<f64>,
    /// The paths the moves took (single-cell rows): share of the moves and
    /// mean wall time of a proposal that took it, timed one by one.
    pub paths: Vec<PathTime>,
    /// Resident memory added by building the engine, per cell (bytes), where measured.
    pub bytes_per_cell: Option<f64>,
    /// Peak resident memory while building and running this row, above the
    /// resident memory before it, per cell (bytes); `None` where the kernel
    /// cannot reset the peak (not Linux).
    pub peak_bytes_per_cell: Option<f64>,
}

/// One path a move can take through the tessellation, with its cost.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PathTime {
    /// `in place`, `flipped`, `re-inserted` (kinetic) or `in place`,
    /// `re-triangulated` (spade); `no move` for proposals that moved no
    /// generator (the target lay outside the domain).
    pub path: String,
    /// Share of the proposals timed one by one.
    pub share: f64,
    /// Mean wall time of such a proposal (ns), the clock's own cost (the
    /// mean of an empty timed interval) subtracted.
    pub ns: f64,
}

/// The backend and pick order of a benchmark engine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Backend {
    /// Tessellation backend.
    pub tessellation: TessellationKind,
    /// Pick order.
    pub pick: PickOrder,
}

impl Backend {
    const SPADE: Backend = Backend {
        tessellation: TessellationKind::Spade,
        pick: PickOrder::Uniform,
    };
    const KINETIC: Backend = Backend {
        tessellation: TessellationKind::Kinetic,
        pick: PickOrder::Uniform,
    };
    const KINETIC_SWEEP: Backend = Backend {
        tessellation: TessellationKind::Kinetic,
        pick: PickOrder::Sweep,
    };
}

/// Resident memory of this process (bytes), from `/proc/self/statm`.
pub fn rss_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: f64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096.0)
}

/// Resets the kernel's peak-resident-memory mark of this process (Linux:
/// writing 5 to `clear_refs` sets `VmHWM` to the current resident size).
fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Peak resident memory since the last reset (bytes), from `VmHWM`.
fn peak_rss_bytes() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    vm_hwm_bytes(&s)
}

fn vm_hwm_bytes(status: &str) -> Option<f64> {
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let mut parts = line.split_whitespace().skip(1);
    let value: f64 = parts.next()?.parse().ok()?;
    (parts.next()? == "kB").then_some(value * 1024.0)
}

fn build(n: usize, scheme: MoveScheme, backend: Backend, a: &BenchOptions) -> Engine {
    benchmark_engine(n, scheme, backend, mech(a), a.temperature, a.mean_step)
}

/// The benchmark tissue: `n` cells placed at random (seed 42) in a square
/// box of 100 µm² per cell, moves of mean `mean_step` µm
/// ([`MEAN_STEP`] by default), with the given backend and pick order.
///
/// # Panics
/// On values [`BenchOptions::problems`] rejects (negative stiffness or
/// adhesion, kT or step not > 0, non-finite values); `tessera bench`
/// checks them first.
pub fn benchmark_engine(
    n: usize,
    scheme: MoveScheme,
    backend: Backend,
    mechanics: Mechanics,
    temperature: f64,
    mean_step: f64,
) -> Engine {
    let side = (n as f64 * 100.0).sqrt();
    let mut mc = monte_carlo(scheme, temperature, mean_step);
    mc.tessellation = backend.tessellation;
    mc.pick = backend.pick;
    tessera_plugins::random_box_engine(n, side, mechanics, mc, 42).expect("benchmark tissue")
}

/// The benchmark's Monte Carlo settings (1.5 min per acceptance, which no
/// rate depends on).
fn monte_carlo(scheme: MoveScheme, temperature: f64, mean_step: f64) -> MonteCarloConfig {
    MonteCarloConfig {
        temperature,
        scheme,
        mean_step,
        minutes_per_acceptance: 1.5,
        pick: Default::default(),
        tessellation: Default::default(),
        collective_count: Default::default(),
    }
}

fn mech(a: &BenchOptions) -> Mechanics {
    Mechanics {
        stiffness: a.stiffness,
        adhesion: a.adhesion,
        pressure: a.pressure,
    }
}

/// Makes `count / 5` proposals to relax the random start a little (so that
/// acceptance is typical), then times `count` more: (seconds, acceptance
/// ratio and share of in-place moves of the timed ones).
pub fn warm_up_and_time(e: &mut Engine, count: u64) -> Timing {
    for _ in 0..count / 5 {
        e.step();
    }
    let accepted = e.stats().accepted;
    let moves = e.tessellation().move_counts();
    let t = Instant::now();
    for _ in 0..count {
        e.step();
    }
    let seconds = t.elapsed().as_secs_f64();
    let after = e.tessellation().move_counts();
    let window = MoveCounts {
        in_place: after.in_place - moves.in_place,
        retriangulated: after.retriangulated - moves.retriangulated,
    };
    Timing {
        seconds,
        acceptance: (e.stats().accepted - accepted) as f64 / count as f64,
        in_place: window.in_place_share(),
    }
}

/// What [`warm_up_and_time`] measured over the timed proposals.
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    /// Wall time (s).
    pub seconds: f64,
    /// Acceptance ratio.
    pub acceptance: f64,
    /// Share of the cell moves made in place (see [`MoveCounts`]); `None`
    /// if no move was made (every proposal left the domain).
    pub in_place: Option<f64>,
}

/// How many moves took each path so far: (name, count) for each path of
/// the backend.
fn path_counts(t: &Tessellation) -> [(&'static str, u64); 3] {
    match t.kinetic_counts() {
        Some(k) => [
            ("in place", k.in_place),
            ("flipped", k.flipped),
            ("re-inserted", k.reinserted),
        ],
        None => {
            let m = t.move_counts();
            [
                ("in place", m.in_place),
                ("re-triangulated", m.retriangulated),
                ("", 0),
            ]
        }
    }
}

/// Times `count` proposals one by one and sorts them by the path the move
/// took ([`path_counts`]; a proposal that moved nothing is `no move`).
pub fn time_paths(e: &mut Engine, count: u64) -> Vec<PathTime> {
    // The clock's own cost: the mean of an empty interval.
    let reps = 10_000u32;
    let t0 = Instant::now();
    for _ in 0..reps {
        std::hint::black_box(Instant::now());
    }
    let clock_ns = t0.elapsed().as_nanos() as f64 / f64::from(reps);
    let names = path_counts(e.tessellation()).map(|(n, _)| n);
    // Per path (and `no move` last): proposals and nanoseconds.
    let mut sums = [(0u64, 0f64); 4];
    for _ in 0..count {
        let before = path_counts(e.tessellation());
        let t = Instant::now();
        e.step();
        let ns = t.elapsed().as_nanos() as f64;
        let after = path_counts(e.tessellation());
        let k = (0..3).find(|&k| after[k].1 > before[k].1).unwrap_or(3);
        sums[k].0 += 1;
        sums[k].1 += ns;
    }
    let label = |k: usize| if k == 3 { "no move" } else { names[k] };
    (0..4)
        .filter(|&k| sums[k].0 > 0)
        .map(|k| PathTime {
            path: label(k).into(),
            share: sums[k].0 as f64 / count as f64,
            ns: (sums[k].1 / sums[k].0 as f64 - clock_ns).max(0.0),
        })
        .collect()
}

/// Time `count` proposals of the engine; with `full_rebuild` it re-triangulates
/// all N generators and recomputes every cell on every proposal (the baseline:
/// the same Markov chain, [`Engine::set_full_rebuild`]). Single-cell rows
/// then time `count / 10` more one by one ([`time_paths`]).
fn time_engine(
    case: &str,
    n: usize,
    scheme: MoveScheme,
    backend: Backend,
    count: u64,
    full_rebuild: bool,
    a: &BenchOptions,
) -> BenchRow {
    let peak_reset = reset_peak_rss();
    let before = rss_bytes();
    let mut e = build(n, scheme, backend, a);
    let after = rss_bytes();
    e.set_full_rebuild(full_rebuild);
    let Timing {
        seconds: dt,
        acceptance,
        in_place,
    } = warm_up_and_time(&mut e, count);
    let peak = if peak_reset { peak_rss_bytes() } else { None };
    let paths = if scheme == MoveScheme::Single && !full_rebuild {
        time_paths(&mut e, (count / 10).max(1))
    } else {
        Vec::new()
    };
    let per = match scheme {
        MoveScheme::Single => 1.0,
        MoveScheme::Collective { fraction } => (fraction * n as f64).round().max(1.0),
    };
    BenchRow {
        case: case.into(),
        tessellation: backend.tessellation.name().into(),
        pick: backend.pick.name().into(),
        n,
        proposals: count,
        proposals_per_s: count as f64 / dt,
        moves_per_s: count as f64 * per / dt,
        us_per_proposal: dt / count as f64 * 1e6,
        acceptance,
        in_place,
        paths,
        bytes_per_cell: before.zip(after).map(|(b, a)| (a - b) / n as f64),
        peak_bytes_per_cell: before.zip(peak).map(|(b, p)| (p - b) / n as f64),
    }
}

/// Run every measurement in one process: single-cell moves with spade at
/// N = 10³…10⁵ and with the kinetic backend at 10³…10⁶ (at 10⁶ also with
/// the sweep pick), collective moves at 10³ with each, the full rebuild.
pub fn run(a: &BenchOptions) -> Vec<BenchRow> {
    let k = if a.quick { 10 } else { 1 };
    let single = "incremental, single-cell";
    let mut rows = Vec::new();
    let mut cases: Vec<(usize, Backend)> = Vec::new();
    for backend in [Backend::SPADE, Backend::KINETIC] {
        for n in [1_000, 10_000, 100_000] {
            cases.push((n, backend));
        }
    }
    cases.push((1_000_000, Backend::KINETIC));
    cases.push((1_000_000, Backend::KINETIC_SWEEP));
    for (n, backend) in cases {
        tracing::info!(
            "single-cell moves at N = {n} ({}, {})",
            backend.tessellation.name(),
            backend.pick.name()
        );
        rows.push(time_engine(
            single,
            n,
            MoveScheme::Single,
            backend,
            2_000_000 / k,
            false,
            a,
        ));
    }
    for backend in [Backend::SPADE, Backend::KINETIC] {
        tracing::info!("collective moves at N = 1000 ({})", backend.tessellation.name());
        rows.push(time_engine(
            "incremental, collective 1 %",
            1_000,
            MoveScheme::Collective { fraction: 0.01 },
            backend,
            400_000 / k,
            false,
            a,
        ));
    }
    tracing::info!("full rebuild at N = 1000");
    rows.push(time_engine(
        "full rebuild, single-cell",
        1_000,
        MoveScheme::Single,
        Backend::SPADE,
        20_000 / k,
        true,
        a,
    ));
    rows
}

/// Bytes per cell, or `–` where not measured or negative (the memory of an
/// earlier, larger row went back to the system while this one was built,
/// so the difference measures nothing).
fn bytes(b: Option<f64>) -> String {
    b.filter(|&b| b >= 0.0)
        .map(|b| format!("{b:.0}"))
        .unwrap_or_else(|| "–".into())
}

fn share(x: Option<f64>) -> String {
    x.map(|x| format!("{x:.3}")).unwrap_or_else(|| "–".into())
}

/// Markdown tables of the rows: the throughput, the paths of the
/// single-cell moves (share and ns per proposal), and per backend the ratio
/// of per-proposal cost at the largest N to N = 10³ and the speed-up over
/// the full rebuild.
pub fn table(rows: &[BenchRow]) -> String {
    let mut s = String::from(
        "| case | tessellation | pick | N | proposals | proposals/s | cell moves/s | µs/proposal | acceptance | in place | RSS/cell (B) | peak RSS/cell (B) |\n|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.0} | {:.0} | {:.3} | {:.3} | {} | {} | {} |\n",
            r.case,
            r.tessellation,
            r.pick,
            r.n,
            r.proposals,
            r.proposals_per_s,
            r.moves_per_s,
            r.us_per_proposal,
            r.acceptance,
            share(r.in_place),
            bytes(r.bytes_per_cell),
            bytes(r.peak_bytes_per_cell),
        ));
    }
    let timed: Vec<&BenchRow> = rows.iter().filter(|r| !r.paths.is_empty()).collect();
    if !timed.is_empty() {
        s.push_str(
            "\nPaths of the single-cell moves (proposals timed one by one; share, mean ns per proposal):\n\n| tessellation | pick | N | path | share | ns/proposal |\n|---|---|---:|---|---:|---:|\n",
        );
        for r in timed {
            for p in &r.paths {
                s.push_str(&format!(
                    "| {} | {} | {} | {} | {:.4} | {:.0} |\n",
                    r.tessellation, r.pick, r.n, p.path, p.share, p.ns
                ));
            }
        }
    }
    s.push('\n');
    let single = |kind: &str| -> Vec<&BenchRow> {
        rows.iter()
            .filter(|r| r.case == "incremental, single-cell" && r.tessellation == kind && r.pick == "uniform")
            .collect()
    };
    for kind in TessellationKind::ALL.map(TessellationKind::name) {
        let rows = single(kind);
        if let (Some(first), Some(last)) = (rows.first(), rows.last()) {
            if last.n > first.n {
                s.push_str(&format!(
                    "{kind}: per-proposal cost at N = {} / N = {}: {:.2}×\n",
                    last.n,
                    first.n,
                    last.us_per_proposal / first.us_per_proposal
                ));
            }
        }
    }
    if let Some(full) = rows.iter().find(|r| r.case.starts_with("full")) {
        for kind in TessellationKind::ALL.map(TessellationKind::name) {
            if let Some(inc) = single(kind).first() {
                s.push_str(&format!(
                    "{kind} incremental vs full rebuild at N = {}: {:.0}× faster per proposal\n",
                    inc.n,
                    full.us_per_proposal / inc.us_per_proposal
                ));
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `VmHWM` line as proc(5) documents it: a value in kB.
    #[test]
    fn reads_the_peak_from_a_status_text() {
        let status = "Name:\ttessera\nVmPeak:\t  20000 kB\nVmHWM:\t    1536 kB\nVmRSS:\t    1024 kB\n";
        assert_eq!(vm_hwm_bytes(status), Some(1536.0 * 1024.0));
        assert_eq!(vm_hwm_bytes("VmRSS:\t 1024 kB\n"), None);
        assert_eq!(vm_hwm_bytes("VmHWM:\t 1024 pages\n"), None);
    }

    /// Memory per cell is shown where measured and not negative.
    #[test]
    fn negative_or_missing_memory_shows_a_dash() {
        assert_eq!(bytes(Some(523.4)), "523");
        assert_eq!(bytes(Some(0.0)), "0");
        assert_eq!(bytes(Some(-163_213.0)), "–");
        assert_eq!(bytes(None), "–");
    }

    /// On Linux the peak follows a 128 MiB allocation up, and the reset
    /// brings it back down after the allocation is freed (glibc returns
    /// blocks this large to the kernel at once). The margins, 100 and
    /// 50 MiB, leave room for whatever the other tests allocate meanwhile.
    #[cfg(target_os = "linux")]
    #[test]
    fn the_peak_rises_with_an_allocation_and_resets() {
        const MIB: f64 = 1024.0 * 1024.0;
        assert!(reset_peak_rss());
        let base = peak_rss_bytes().unwrap();
        let big = vec![1u8; 128 << 20];
        let high = peak_rss_bytes().unwrap();
        assert!(
            high - base > 100.0 * MIB,
            "peak rose by {} MiB",
            (high - base) / MIB
        );
        std::hint::black_box(&big);
        drop(big);
        assert!(reset_peak_rss());
        let after = peak_rss_bytes().unwrap();
        assert!(high - after > 50.0 * MIB, "peak after reset {} MiB", after / MIB);
    }
}
