//! `tessera reproduce`: the paper's whole set of simulations with replicates
//! in one parallel pool, and a report that puts every table and figure of
//! ours beside the paper's values and claims.
//!
//! Stages: the initial optimisation, homeostasis (five rules), compression
//! (five rules × two stiffnesses, Table 3, through [`crate::rheology`]), the
//! strain-rate sweep (Figure 3 C–E, also through [`crate::rheology`]), the
//! channel (Table 4), de-mixing and mixing (Figure 5). Every stage whose
//! scenarios start from a state file starts from the *shipped* state in
//! `scenarios/states/`, so the stages do not wait for each other and all
//! their runs go into one pool.
//!
//! Reduced modes ([`Mode::Quick`], [`Mode::Tiny`]) edit the shipped
//! scenarios at load time (through [`tessera_scenario::load_str_edited`]): run
//! lengths, fate cycles, sampling and MSD windows are multiplied by one
//! fraction per stage, so the number of fate cycles and of samples stays
//! that of the full run.
//!
//! The library prints nothing: progress goes through a callback, the report
//! comes back as a value and as files in the output directory.
//!
//! The code follows the stages: `plan.rs` turns the configuration into
//! jobs, `execute.rs` runs one job, and each stage's comparisons with the paper
//! and its section of the report live in its own file (`initial.rs`,
//! `homeostasis.rs`, `compression.rs` for Table 3 and the sweep,
//! `channel.rs`, `sorting.rs` for de-mixing and mixing); `report.rs` writes
//! `report.md`, `report.json`, `timing.json` and the figures.

mod channel;
mod compression;
pub use crate::edits;
mod execute;
mod homeostasis;
mod initial;
mod plan;
mod report;
mod sorting;
mod tables;
mod verdict;

pub use crate::edits::Edit;
pub use channel::PAPER_TABLE4;
pub use initial::{KURTOSIS_TOLERANCE, MEAN_TOLERANCE, PAPER_INITIAL};
pub use plan::reduce;
pub use verdict::{Comparison, Verdict};

use crate::claims::{self, Claim, Evidence};
use crate::rheology::{self, RunFit, RULES};
use execute::{execute, Finished};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use tessera_report::lock::DirLock;
use tessera_report::out_dir::{check_out_dir, create_dir};
use tessera_report::OutputError;

/// The stages, in the paper's order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// 900 random cells relax (paper, "Initial Setup").
    Initial,
    /// Five rules for 5 × 10⁵ acceptances (Figure 2).
    Homeostasis,
    /// Compression, five rules × two stiffnesses (Table 3).
    Table3,
    /// The strain-rate sweep (Figure 3 C–E).
    Sweep,
    /// Expansion into a channel (Table 4, Figure 4).
    Channel,
    /// De-mixing of an initially mixed two-type tissue (Figure 5 A–C).
    Demixing,
    /// Mixing of an initially segregated tissue (Figure 5 D–F).
    Mixing,
}

/// Every stage.
pub const STAGES: [Stage; 7] = [
    Stage::Initial,
    Stage::Homeostasis,
    Stage::Table3,
    Stage::Sweep,
    Stage::Channel,
    Stage::Demixing,
    Stage::Mixing,
];

impl Stage {
    /// Short name (directory and JSON key).
    pub fn key(self) -> &'static str {
        match self {
            Stage::Initial => "initial",
            Stage::Homeostasis => "homeostasis",
            Stage::Table3 => "table3",
            Stage::Sweep => "sweep",
            Stage::Channel => "channel",
            Stage::Demixing => "demixing",
            Stage::Mixing => "mixing",
        }
    }

    /// Section title.
    pub fn title(self) -> &'static str {
        match self {
            Stage::Initial => "Initial optimisation (paper: Initial Setup, Figure 1)",
            Stage::Homeostasis => "Homeostasis (paper: Figure 2)",
            Stage::Table3 => "Compression rheology (paper: Table 3)",
            Stage::Sweep => "Strain-rate sweep (paper: Figure 3 C–E)",
            Stage::Channel => "Expansion into a channel (paper: Table 4, Figure 4)",
            Stage::Demixing => "De-mixing (paper: Figure 5 A–C)",
            Stage::Mixing => "Mixing (paper: Figure 5 D–F)",
        }
    }

    /// Relative cost of one acceptance (≈ 1 / acceptances per second on one
    /// core, measured on the shipped scenarios); only orders the job queue.
    fn cost_per_acceptance(self) -> f64 {
        match self {
            Stage::Initial => 1.0 / 8000.0,
            Stage::Homeostasis => 1.0 / 6500.0,
            Stage::Table3 | Stage::Sweep => 1.0 / 2500.0,
            Stage::Channel => 1.0 / 2500.0,
            Stage::Demixing | Stage::Mixing => 1.0 / 800.0,
        }
    }
}

/// How much of the paper's set to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// The shipped scenarios unchanged.
    Full,
    /// Every stage and rule, shorter runs, four sweep rates: minutes.
    Quick,
    /// Two rules (area, none), one sweep rate, a few hundred acceptances per
    /// run: a smoke test of the pipeline (seconds, also in a debug build).
    Tiny,
    /// A calibration screen point (issue 22): `Quick`'s lengths, but the
    /// homeostasis runs at full length (5 × 10⁵ acceptances: H1's drift
    /// under turnover shows only over the paper's length, and these runs
    /// are cheap), the Table 3 compressions 3 × 10⁴ Iter (long enough to
    /// saturate) and the fate cycle *not* shortened, so that the one
    /// schedule a search sets holds in every experiment.
    Screen,
}

impl Mode {
    /// The fraction of the shipped run length (acceptances, fate cycle,
    /// sampling, MSD window) a stage runs in this mode.
    pub fn fraction(self, stage: Stage) -> f64 {
        match (self, stage) {
            (Mode::Full, _) => 1.0,
            (Mode::Quick, Stage::Initial) => 1.0,
            (Mode::Quick, Stage::Homeostasis) => 0.03,
            (Mode::Quick, Stage::Table3) => 0.05,
            (Mode::Quick, Stage::Sweep) => 0.05,
            (Mode::Quick, _) => 0.05,
            (Mode::Tiny, Stage::Initial) => 0.001,
            (Mode::Tiny, Stage::Homeostasis) => 0.0008,
            (Mode::Tiny, Stage::Table3) => 0.004,
            (Mode::Tiny, Stage::Sweep) => 0.04,
            (Mode::Tiny, _) => 0.003,
            (Mode::Screen, Stage::Homeostasis) => 1.0,
            (Mode::Screen, Stage::Table3) => 0.6,
            (Mode::Screen, s) => Mode::Quick.fraction(s),
        }
    }

    /// Whether the reduction shortens the fate cycle with the run (so that
    /// a reduced run sees as many cycles as the full one). `Screen` keeps the
    /// scenarios' cycle: the schedule is one of the searched parameters.
    pub fn scales_fate_cycle(self) -> bool {
        !matches!(self, Mode::Screen)
    }

    /// The rules run (paper column order).
    pub fn rules(self) -> Vec<&'static str> {
        match self {
            Mode::Tiny => vec!["area", "none"],
            _ => RULES.to_vec(),
        }
    }

    /// The sweep's strain rates (nm/Iter).
    pub fn rates(self) -> Vec<f64> {
        match self {
            Mode::Full => rheology::SWEEP_RATES.to_vec(),
            Mode::Quick | Mode::Screen => vec![0.5, 2.0, 10.0, 40.0],
            Mode::Tiny => vec![2.0],
        }
    }
}

/// What to run and where.
#[derive(Clone, Debug)]
pub struct Config {
    /// Directory of the shipped scenarios (`scenarios`).
    pub scenarios: PathBuf,
    /// Output directory.
    pub out: PathBuf,
    /// Mode.
    pub mode: Mode,
    /// Replicates (seeds 1, 2, …) of every stage but the sweep.
    pub replicates: u64,
    /// Replicates of the sweep.
    pub sweep_replicates: u64,
    /// Parallel runs (`None`: all cores).
    pub jobs: Option<usize>,
    /// Write into a non-empty output directory.
    pub force: bool,
    /// With `force`: read finished run directories of the same scenario
    /// instead of running them again (interrupted ones are resumed from
    /// their checkpoints in any case).
    pub reuse: bool,
    /// Stops every run with a checkpoint when requested (SIGTERM, in the
    /// CLI); the runs not yet started are not started, and no report is
    /// written ([`ReproduceError::Interrupted`]). Running the same
    /// reproduction again with `force` and `reuse` finishes it.
    pub interrupt: tessera_runner::Interrupt,
    /// Edits applied to every scenario of the set where they apply
    /// ([`edits`]): one parameter set and one reading for every experiment.
    pub edits: Vec<Edit>,
    /// Compute each distinct relaxation stage once, in
    /// [`RELAXATIONS_DIR`] under the output directory, and give every run
    /// its own copy (the run directories are the same either way).
    pub share_relaxations: bool,
}

/// The directory under a reproduction's output directory that holds the
/// relaxation stages its runs share ([`tessera_runner::RelaxationStore`])
/// while it runs; removed once the report is written.
pub const RELAXATIONS_DIR: &str = "relaxations";

impl Config {
    /// The defaults of a mode: full 3 replicates (sweep 1), quick and tiny 1.
    pub fn new(scenarios: impl Into<PathBuf>, out: impl Into<PathBuf>, mode: Mode) -> Config {
        Config {
            scenarios: scenarios.into(),
            out: out.into(),
            mode,
            replicates: if mode == Mode::Full { 3 } else { 1 },
            sweep_replicates: 1,
            jobs: None,
            force: false,
            reuse: false,
            interrupt: tessera_runner::Interrupt::default(),
            edits: Vec::new(),
            share_relaxations: true,
        }
    }
}

/// Errors that stop the whole reproduction (a failing run does not: it is
/// reported in the report).
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// The output directory cannot be used.
    #[error(transparent)]
    Out(#[from] OutputError),
    /// Bad configuration or scenarios: every problem found before the
    /// first run, one per line.
    #[error("{}", .0.join("\n"))]
    Config(Vec<String>),
    /// The thread pool could not be built.
    #[error("cannot build the thread pool: {0}")]
    Pool(String),
    /// [`Config::interrupt`] stopped the runs (with checkpoints) before all
    /// had finished; no report was written.
    #[error("interrupted with {done} of {total} runs finished; the others keep their checkpoints")]
    Interrupted {
        /// Runs finished.
        done: usize,
        /// Runs in all.
        total: usize,
    },
}

impl ReproduceError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            ReproduceError::Out(e) => e.is_bad_input(),
            ReproduceError::Config(_) => true,
            ReproduceError::Pool(_) | ReproduceError::Interrupted { .. } => false,
        }
    }
}

/// One run of the reproduction, as it appears in `report.json`.
#[derive(Clone, Debug, Serialize)]
pub struct RunRecord {
    /// Stage.
    pub stage: Stage,
    /// Rule.
    pub rule: String,
    /// Seed.
    pub seed: u64,
    /// Run directory relative to the output directory.
    pub dir: String,
    /// The scenario's name with a suffix saying which variant (`_half`, `_rate<ε̇>`).
    pub variant: String,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// Measured values: `<observer>.<key>` from the summary, `acceptances`,
    /// the first time-series values `start.<column>`, and for compression
    /// runs the Maxwell fit (`mu`, `eta`, `tau_r`, `adj_r2`, `maxwell_accepted`).
    pub values: BTreeMap<String, f64>,
}

/// The report: every run, the tables and every comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Mode.
    pub mode: Mode,
    /// Replicates per scenario (sweep: `sweep_replicates`).
    pub replicates: u64,
    /// Sweep replicates.
    pub sweep_replicates: u64,
    /// The fraction of the shipped run lengths per stage.
    pub fractions: BTreeMap<String, f64>,
    /// The edits applied to every scenario that has the path (`--set`;
    /// absent when there are none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub edits: Vec<Edit>,
    /// Runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// Table 3, ours beside the paper's.
    pub table3: Vec<rheology::Table3Entry>,
    /// The sweep's points.
    pub sweep: Vec<rheology::SweepPoint>,
    /// Every comparison with the paper.
    pub comparisons: Vec<Comparison>,
    /// The paper's qualitative claims, each judged by its criterion
    /// ([`crate::claims`]).
    pub claims: Vec<Claim>,
}

/// Progress of the pool, passed to the callback after every start and finish.
#[derive(Clone, Debug)]
pub struct Progress {
    /// Runs finished.
    pub done: usize,
    /// Runs in all.
    pub total: usize,
    /// Per stage: (stage, finished, running, total).
    pub stages: Vec<(Stage, usize, usize, usize)>,
}

impl Progress {
    /// "homeostasis 2/5, channel 0/5": the stages with runs in progress.
    pub fn running(&self) -> String {
        let v: Vec<String> = self
            .stages
            .iter()
            .filter(|s| s.2 > 0)
            .map(|(s, d, _, t)| format!("{} {d}/{t}", s.key()))
            .collect();
        v.join(", ")
    }
}

/// What [`reproduce`] returns: the report, the files written and the wall time.
#[derive(Debug)]
pub struct Outcome {
    /// The report (also `report.json`).
    pub report: Report,
    /// Files written into the output directory (names).
    pub files: Vec<String>,
    /// Wall time of the runs and the report.
    pub wall_time: std::time::Duration,
    /// Relaxation stages computed and taken from the store by this call
    /// (`None` without [`Config::share_relaxations`]).
    pub relaxations: Option<Relaxations>,
}

/// How the runs of a reproduction got their relaxation stages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Relaxations {
    /// Stages computed (from the start or from a checkpoint).
    pub computed: usize,
    /// Runs that took a stage another run had computed.
    pub shared: usize,
}

/// The report's file name in the output directory.
pub use crate::one_run::REPORT_JSON;

/// Every problem of `cfg` that [`reproduce`] would refuse it for, without
/// running anything or touching `cfg.out`: each scenario of the set read and
/// resolved with `cfg.edits`, and the edits checked over the whole set.
pub fn check(cfg: &Config) -> Vec<String> {
    if !cfg.scenarios.is_dir() {
        return vec![format!(
            "--scenarios: {} is not a directory",
            cfg.scenarios.display()
        )];
    }
    plan::plan(cfg).err().unwrap_or_default()
}

/// A reproduction planned: every problem of its configuration and scenarios
/// found ([`Plan::new`]), its jobs ready for [`reproduce_planned`] and, for a
/// batch system, its runs ([`Plan::runs`]). Planning reads and resolves every
/// scenario of the set, so a caller that checks before it commits (the CLI:
/// the problems, then the locked output directory) plans once and runs that.
pub struct Plan {
    jobs: Vec<plan::Job>,
    /// The output directory the jobs were planned under (`Config::out`).
    out: PathBuf,
}

impl std::fmt::Debug for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plan")
            .field("runs", &self.jobs.len())
            .field("out", &self.out)
            .finish()
    }
}

impl Plan {
    /// The jobs of `cfg`, or every problem [`reproduce`] would refuse it for
    /// ([`ReproduceError::Config`]). Nothing is run or written.
    pub fn new(cfg: &Config) -> Result<Plan, ReproduceError> {
        Ok(Plan {
            jobs: checked_jobs(cfg)?,
            out: cfg.out.clone(),
        })
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.jobs.len()
    }

    /// Whether there is no run.
    pub fn is_empty(&self) -> bool {
        self.jobs.is_empty()
    }

    /// The runs for a batch system ([`crate::slurm::campaign_tasks`]): each
    /// job's resolved scenario — the one [`reproduce_planned`] runs — and its
    /// run directory under `cfg.out`; or every job that cannot be loaded.
    pub fn runs(&self, cfg: &Config) -> Result<Vec<crate::slurm::PlannedRun>, ReproduceError> {
        self.check_config(cfg)?;
        let mut runs = Vec::with_capacity(self.jobs.len());
        let mut problems = Vec::new();
        for job in &self.jobs {
            match execute::load_job(cfg, job) {
                Ok(loaded) => runs.push(crate::slurm::PlannedRun {
                    dir: cfg.out.join(&job.dir),
                    loaded,
                    cost: job.cost,
                }),
                Err(e) => problems.push(format!("{}: {e}", job.dir)),
            }
        }
        if problems.is_empty() {
            Ok(runs)
        } else {
            Err(ReproduceError::Config(problems))
        }
    }

    /// `cfg` is the configuration this plan was made from (its output directory).
    fn check_config(&self, cfg: &Config) -> Result<(), ReproduceError> {
        if self.out == cfg.out {
            Ok(())
        } else {
            Err(ReproduceError::Config(vec![format!(
                "the plan is of the output directory {}, not {}",
                self.out.display(),
                cfg.out.display()
            )]))
        }
    }
}

/// Run the whole set and write the report into `cfg.out`: `report.md`,
/// `report.json` (deterministic: same configuration, same bytes),
/// `timing.json` (wall times) and the figures (`*.svg`). Plans ([`Plan::new`]),
/// checks and creates the output directory, and runs the plan
/// ([`reproduce_planned`] without the lock).
pub fn reproduce(cfg: &Config, progress: impl Fn(&Progress) + Sync) -> Result<Outcome, ReproduceError> {
    let plan = Plan::new(cfg)?;
    check_out_dir(&cfg.out, cfg.force)?;
    create_dir(&cfg.out)?;
    run_plan(cfg, &plan.jobs, progress)
}

/// [`reproduce`] of a plan made from `cfg` ([`Plan::new`]) into the output
/// directory the caller has checked, created and locked (`lock`, on
/// `cfg.out`): nothing is planned or checked again. `cfg` may differ from the
/// planned configuration in `force` and `reuse` (the Slurm path reads the
/// runs the cluster made) and its interrupt.
pub fn reproduce_planned(
    cfg: &Config,
    plan: &Plan,
    lock: &DirLock,
    progress: impl Fn(&Progress) + Sync,
) -> Result<Outcome, ReproduceError> {
    plan.check_config(cfg)?;
    if lock.dir() != cfg.out {
        return Err(ReproduceError::Config(vec![format!(
            "the lock held is of {}, not of the output directory {}",
            lock.dir().display(),
            cfg.out.display()
        )]));
    }
    run_plan(cfg, &plan.jobs, progress)
}

/// The runs of `jobs` into `cfg.out` (which exists) and the report.
fn run_plan(
    cfg: &Config,
    jobs: &[plan::Job],
    progress: impl Fn(&Progress) + Sync,
) -> Result<Outcome, ReproduceError> {
    let started = Instant::now();
    let threads = cfg.jobs.unwrap_or_else(rayon::current_num_threads).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ReproduceError::Pool(e.to_string()))?;
    // Longest first (a greedy list schedule); results go back to plan order.
    let mut queue: Vec<usize> = (0..jobs.len()).collect();
    queue.sort_by(|&a, &b| jobs[b].cost.total_cmp(&jobs[a].cost));
    let counts = Mutex::new(
        STAGES
            .iter()
            .map(|&s| (s, 0, 0, jobs.iter().filter(|j| j.stage == s).count()))
            .filter(|c| c.3 > 0)
            .collect::<Vec<_>>(),
    );
    let done = AtomicUsize::new(0);
    let report_progress = |stage: Stage, start: bool| {
        let Ok(mut c) = counts.lock() else { return };
        if let Some(e) = c.iter_mut().find(|e| e.0 == stage) {
            if start {
                e.2 += 1;
            } else {
                e.2 -= 1;
                e.1 += 1;
            }
        }
        let d = if start {
            done.load(Ordering::Relaxed)
        } else {
            done.fetch_add(1, Ordering::Relaxed) + 1
        };
        progress(&Progress {
            done: d,
            total: jobs.len(),
            stages: c.clone(),
        });
    };
    let store = cfg.share_relaxations.then(|| relaxation_store(cfg, jobs));
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Finished>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    pool.scope(|s| {
        for _ in 0..threads {
            s.spawn(|_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = queue.get(k) else { break };
                report_progress(jobs[i].stage, true);
                let f = execute(cfg, &jobs[i], store.as_ref());
                if let Ok(mut r) = results.lock() {
                    r[i] = Some(f);
                }
                report_progress(jobs[i].stage, false);
            });
        }
    });
    let finished: Vec<Finished> = results
        .into_inner()
        .unwrap_or_default()
        .into_iter()
        .flatten()
        .collect();
    if cfg.interrupt.is_requested() {
        return Err(ReproduceError::Interrupted {
            done: finished.iter().filter(|f| f.record.error.is_none()).count(),
            total: jobs.len(),
        });
    }
    let relaxations = store.as_ref().map(|s| Relaxations {
        computed: s.computed(),
        shared: s.shared(),
    });
    let report = build_report(cfg, &finished);
    let wall_time = started.elapsed();
    let files = report::write_report(cfg, &report, &finished, wall_time.as_secs_f64(), relaxations)?;
    if let Some(s) = &store {
        // Every run directory holds its own copy; the shared stages are only
        // needed while runs may still ask for them.
        match std::fs::remove_dir_all(s.dir()) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                tracing::warn!(dir = %s.dir().display(), "cannot remove the shared relaxations: {e}")
            }
            _ => {}
        }
    }
    Ok(Outcome {
        report,
        files,
        wall_time,
        relaxations,
    })
}

/// The store of the relaxation stages `jobs` share, every job announced
/// (a job that cannot be loaded fails when it runs, not here).
fn relaxation_store(cfg: &Config, jobs: &[plan::Job]) -> tessera_runner::RelaxationStore {
    let store = tessera_runner::RelaxationStore::new(cfg.out.join(RELAXATIONS_DIR));
    for job in jobs {
        if let Ok(loaded) = execute::load_job(cfg, job) {
            if let Err(e) = store.expect(&loaded.resolved, &loaded.base_dir) {
                tracing::debug!(dir = %job.dir, "no shared relaxation: {e}");
            }
        }
    }
    store
}

/// The jobs of `cfg`, or every problem of its configuration and scenarios.
fn checked_jobs(cfg: &Config) -> Result<Vec<plan::Job>, ReproduceError> {
    let mut problems = Vec::new();
    if cfg.replicates == 0 || cfg.sweep_replicates == 0 {
        problems.push("replicates must be at least 1".to_string());
    }
    if cfg.jobs == Some(0) {
        problems.push("--jobs must be at least 1".to_string());
    }
    let mut jobs = Vec::new();
    if !cfg.scenarios.is_dir() {
        problems.push(format!(
            "--scenarios: {} is not a directory",
            cfg.scenarios.display()
        ));
    } else {
        match plan::plan(cfg) {
            Ok(planned) => jobs = planned,
            Err(errors) => problems.extend(errors),
        }
    }
    if !problems.is_empty() {
        return Err(ReproduceError::Config(problems));
    }
    Ok(jobs)
}

/// The runs of `cfg` for a batch system ([`crate::slurm::campaign_tasks`]):
/// [`Plan::new`] and [`Plan::runs`]; or every problem [`reproduce`] would
/// refuse `cfg` for. Nothing is run or written.
pub fn planned_runs(cfg: &Config) -> Result<Vec<crate::slurm::PlannedRun>, ReproduceError> {
    Plan::new(cfg)?.runs(cfg)
}

/// The finished runs of the reproduction in `cfg.out` whose start state is
/// not the one they ran from (the reuse rule,
/// [`tessera_runner::provenance`]), each as its directory and why: what a
/// finished reproduction must run again (a campaign sweep's point, whose
/// `report.json` says it is finished). Runs not finished, or of another
/// resolved scenario, are not listed.
pub fn changed_start_states(cfg: &Config) -> Result<Vec<String>, ReproduceError> {
    use tessera_runner::provenance::{holds_run_of, Mismatch};
    Ok(planned_runs(cfg)?
        .iter()
        .filter(|r| crate::one_run::is_finished(&r.dir))
        .filter_map(|r| match holds_run_of(&r.dir, &r.loaded) {
            Ok(()) | Err(Mismatch::Scenario) => None,
            Err(m) => Some(format!("{}: {m}", r.dir.display())),
        })
        .collect())
}

fn build_report(cfg: &Config, finished: &[Finished]) -> Report {
    let runs: Vec<RunRecord> = finished.iter().map(|f| f.record.clone()).collect();
    let fits_of = |stage: Stage| -> Vec<RunFit> {
        finished
            .iter()
            .filter(|f| f.record.stage == stage)
            .filter_map(|f| f.fit.clone())
            .collect()
    };
    let table3 = rheology::table3(&fits_of(Stage::Table3), &cfg.scenarios)
        .into_iter()
        .filter(|e| cfg.mode.rules().contains(&e.rule.as_str()))
        .collect::<Vec<_>>();
    let sweep = rheology::sweep_points(&fits_of(Stage::Sweep), &cfg.mode.rates())
        .into_iter()
        .filter(|p| cfg.mode.rules().contains(&p.rule.as_str()))
        .collect::<Vec<_>>();
    let mut comparisons = Vec::new();
    let agg = tables::Aggregate { runs: &runs };
    comparisons.extend(initial::compare(&agg));
    comparisons.extend(homeostasis::compare(&agg, &cfg.mode.rules()));
    comparisons.extend(compression::compare_table3(&table3));
    comparisons.extend(compression::compare_sweep(&sweep));
    comparisons.extend(channel::compare(&agg, &cfg.mode.rules()));
    comparisons.extend(sorting::compare(&agg, &cfg.mode.rules()));
    let rules = cfg.mode.rules();
    let values = |stage: &str, rule: &str, key: &str| claim_values(&runs, stage, rule, key);
    let claims = claims::evaluate(&Evidence {
        rules: &rules,
        values: &values,
        table3: &table3,
        sweep: &sweep,
    });
    Report {
        mode: cfg.mode,
        replicates: cfg.replicates,
        sweep_replicates: cfg.sweep_replicates,
        fractions: STAGES
            .iter()
            .map(|&s| (s.key().to_string(), cfg.mode.fraction(s)))
            .collect(),
        edits: cfg.edits.clone(),
        runs,
        table3,
        sweep,
        comparisons,
        claims,
    }
}

/// The finite values of `key` of the successful runs of `rule` in the stage
/// with key `stage`; `table3` is the baseline stiffness, `table3_half` the
/// half-stiffness variants.
fn claim_values(runs: &[RunRecord], stage: &str, rule: &str, key: &str) -> Vec<f64> {
    let (stage, half) = match stage.strip_suffix("_half") {
        Some(s) => (s, true),
        None => (stage, false),
    };
    runs.iter()
        .filter(|r| r.stage.key() == stage && r.rule == rule && r.error.is_none())
        .filter(|r| r.stage != Stage::Table3 || r.variant.ends_with("_half") == half)
        .filter_map(|r| r.values.get(key).copied())
        .filter(|v| v.is_finite())
        .collect()
}
