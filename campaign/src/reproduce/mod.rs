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
//! scenarios at load time (through [`scenario::load_str_edited`]): run
//! lengths, fate cycles, sampling and MSD windows are multiplied by one
//! fraction per stage, so the number of fate cycles and of samples stays
//! that of the full run.
//!
//! The library prints nothing: progress goes through a callback, the report
//! comes back as a value and as files in the output directory.

use crate::output::{self, check_out_dir, write_atomic, RunError};
use crate::plots::{fmt_sig, Chart, Series, Table, PALETTE};
use crate::rheology::{self, mean_sd, RunFit, RunSpec, RULES};
use crate::scenario::{self, Scenario, ScenarioError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;
use tessera_fit::FitOptions;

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
        }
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
            Mode::Quick => vec![0.5, 2.0, 10.0, 40.0],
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
    /// With `force`: read finished run directories (with `summary.json`)
    /// instead of running them again.
    pub reuse: bool,
}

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
        }
    }
}

/// Errors that stop the whole reproduction (a failing run does not: it is
/// reported in the report).
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// The output directory cannot be used.
    #[error(transparent)]
    Out(#[from] RunError),
    /// Bad configuration or scenarios: every problem found before the
    /// first run, one per line.
    #[error("{}", .0.join("\n"))]
    Config(Vec<String>),
    /// The thread pool could not be built.
    #[error("cannot build the thread pool: {0}")]
    Pool(String),
}

impl ReproduceError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            ReproduceError::Out(e) => e.is_bad_input(),
            ReproduceError::Config(_) => true,
            ReproduceError::Pool(_) => false,
        }
    }
}

enum Work {
    /// An ordinary run of a shipped scenario, reduced by `fraction`.
    Plain { scenario: PathBuf, fraction: f64 },
    /// A compression run fitted by [`rheology::run_and_fit`].
    Compression(RunSpec),
}

struct Job {
    stage: Stage,
    rule: String,
    seed: u64,
    /// Run directory relative to the output directory.
    dir: String,
    work: Work,
    cost: f64,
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

/// How a comparison with the paper came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Ours agrees within the stated criterion.
    Agree,
    /// Part of the claim holds.
    Partly,
    /// It does not.
    Disagree,
    /// Not measurable in this run (missing rules, too short, failed runs).
    NotMeasured,
}

impl Verdict {
    fn word(self) -> &'static str {
        match self {
            Verdict::Agree => "agree",
            Verdict::Partly => "partly",
            Verdict::Disagree => "disagree",
            Verdict::NotMeasured => "not measured",
        }
    }
    fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Agree
        } else {
            Verdict::Disagree
        }
    }
    /// For "every rule …": agree if all `total` cases hold, partly if some
    /// do, disagree if none; not measured unless `measured`.
    fn of_share(measured: bool, holds: usize, total: usize) -> Verdict {
        if !measured {
            Verdict::NotMeasured
        } else if holds == total {
            Verdict::Agree
        } else if holds > 0 {
            Verdict::Partly
        } else {
            Verdict::Disagree
        }
    }
}

/// One of the paper's values or claims beside ours.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// Stage.
    pub stage: Stage,
    /// What is compared.
    pub claim: String,
    /// The paper's value or statement.
    pub paper: String,
    /// Ours.
    pub ours: String,
    /// The criterion's outcome.
    pub verdict: Verdict,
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
    /// Runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// Table 3, ours beside the paper's.
    pub table3: Vec<rheology::Table3Entry>,
    /// The sweep's points.
    pub sweep: Vec<rheology::SweepPoint>,
    /// Every comparison with the paper.
    pub comparisons: Vec<Comparison>,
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
}

fn scale(v: u64, f: f64, min: u64) -> u64 {
    ((v as f64 * f).round() as u64).max(min)
}

/// Shorten a shipped scenario by `f` (no-op at 1): run length, fate cycle,
/// sampling and MSD windows.
pub fn reduce(sc: &mut Scenario, f: f64) {
    if f >= 1.0 {
        return;
    }
    match sc.stop.max_acceptances {
        Some(a) => sc.stop.max_acceptances = Some(scale(a, f, 50)),
        None => sc.stop.max_iterations = scale(sc.stop.max_iterations, f, 100),
    }
    sc.output.sample_every = scale(sc.output.sample_every, f, 1);
    sc.fate_cycle.cycle = scale(sc.fate_cycle.cycle, f, 1);
    for o in sc.observers.iter_mut().filter(|o| o.name == "msd") {
        let wl = o.params.0.get("window_length").copied().unwrap_or(125_000.0);
        let wl = (wl * f).round().max(2.0);
        o.params.0.insert("window_length".into(), wl);
        let interval = o.params.0.get("interval").copied().unwrap_or(100.0);
        o.params
            .0
            .insert("interval".into(), interval.min((wl / 20.0).floor()).max(1.0));
    }
}

fn read_scenario(path: &Path) -> Result<(String, Scenario), ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let sc = scenario::parse_str(&text, path)?;
    Ok((text, sc))
}

/// Reads a scenario once, parses it, and resolves it against the built-in
/// plugins (so that a bad plugin parameter is found before any run);
/// returns it as parsed.
fn checked_scenario(path: &Path) -> Result<Scenario, ScenarioError> {
    let (text, sc) = read_scenario(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    scenario::load_str(&text, path, base, &scenario::Overrides::default(), &registry)?;
    Ok(sc)
}

fn stem(p: &Path) -> String {
    p.file_stem().unwrap_or_default().to_string_lossy().into_owned()
}

fn rel(out: &Path, p: &Path) -> String {
    p.strip_prefix(out).unwrap_or(p).to_string_lossy().into_owned()
}

fn rule_of_scenario(p: &Path) -> String {
    let s = stem(p);
    RULES
        .iter()
        .find(|r| s == format!("compression_{r}") || s == format!("compression_{r}_half"))
        .map_or(s, |r| r.to_string())
}

/// The jobs of the whole set; or every scenario that cannot be loaded (each
/// is read, parsed and resolved against the built-in plugins once, so that
/// all problems are found before the first run).
fn plan(cfg: &Config) -> Result<Vec<Job>, Vec<ScenarioError>> {
    let mode = cfg.mode;
    let rules = mode.rules();
    let mut jobs = Vec::new();
    let mut errors = Vec::new();
    let seeds = 1..=cfg.replicates;
    let mut plain = |stage: Stage, file: String, rule: &str| {
        let path = cfg.scenarios.join(format!("{file}.ron"));
        let sc = match checked_scenario(&path) {
            Ok(sc) => sc,
            Err(e) => {
                errors.push(e);
                return;
            }
        };
        let f = mode.fraction(stage);
        let mut reduced = sc.clone();
        reduce(&mut reduced, f);
        let acc = reduced
            .stop
            .max_acceptances
            .unwrap_or(reduced.stop.max_iterations / 2);
        for seed in seeds.clone() {
            jobs.push(Job {
                stage,
                rule: rule.to_string(),
                seed,
                dir: format!("{}/{file}_s{seed}", stage.key()),
                work: Work::Plain {
                    scenario: path.clone(),
                    fraction: f,
                },
                cost: acc as f64 * stage.cost_per_acceptance(),
            });
        }
    };
    plain(Stage::Initial, "initial_optimization".into(), "none");
    for stage in [Stage::Homeostasis, Stage::Channel, Stage::Demixing, Stage::Mixing] {
        for rule in &rules {
            plain(stage, format!("{}_{rule}", stage.key()), rule);
        }
    }
    // Compression: the rheology module's run lists, filtered to the mode's rules.
    let base = match read_scenario(&rheology::compression_scenario(&cfg.scenarios, "area", false)) {
        Ok((_, base)) => base,
        Err(e) => {
            errors.push(e);
            return Err(errors);
        }
    };
    let f = mode.fraction(Stage::Table3);
    let acc = base.stop.max_acceptances.unwrap_or(50_000);
    let table_out = cfg.out.join(Stage::Table3.key());
    let mut specs = rheology::table3_specs(
        &cfg.scenarios,
        &table_out,
        cfg.replicates,
        (f < 1.0).then(|| scale(acc, f, 50)),
    );
    if f < 1.0 {
        for s in &mut specs {
            s.sample_every = Some(scale(base.output.sample_every, f, 1));
        }
    }
    let sweep_out = cfg.out.join(Stage::Sweep.key());
    let sweep = rheology::sweep_specs(
        &cfg.scenarios,
        &sweep_out,
        &mode.rates(),
        cfg.sweep_replicates,
        mode.fraction(Stage::Sweep),
    );
    let mine = |s: &RunSpec| rules.contains(&rule_of_scenario(&s.scenario).as_str());
    let compression: Vec<RunSpec> = specs.iter().chain(&sweep).filter(|s| mine(s)).cloned().collect();
    errors.extend(rheology::check_specs(&compression));
    if !errors.is_empty() {
        return Err(errors);
    }
    for (stage, list) in [(Stage::Table3, specs), (Stage::Sweep, sweep)] {
        for spec in list {
            let rule = rule_of_scenario(&spec.scenario);
            if !rules.contains(&rule.as_str()) {
                continue;
            }
            let acc = spec.acceptances.unwrap_or(acc);
            jobs.push(Job {
                stage,
                rule,
                seed: spec.seed,
                dir: rel(&cfg.out, &spec.out),
                cost: acc as f64 * stage.cost_per_acceptance(),
                work: Work::Compression(spec),
            });
        }
    }
    Ok(jobs)
}

fn flatten_summary(dir: &Path, values: &mut BTreeMap<String, f64>) -> Result<(), String> {
    let text = std::fs::read_to_string(dir.join(output::files::SUMMARY))
        .map_err(|e| format!("{}: {e}", dir.join(output::files::SUMMARY).display()))?;
    for (obs, kv) in crate::plots::observer_summaries(&text) {
        for (k, v) in kv.into_iter().filter(|(k, _)| !k.starts_with("curve.")) {
            values.insert(format!("{obs}.{k}"), v);
        }
    }
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    if let Some(a) = v["acceptances"].as_f64() {
        values.insert("acceptances".into(), a);
    }
    let ts = Table::parse(&std::fs::read_to_string(dir.join(output::files::TIMESERIES)).unwrap_or_default());
    for col in ["segregation", "interface_length", "lead_distance", "invaded_area"] {
        if let Some(first) = ts.column(col).and_then(|c| c.first().copied()) {
            values.insert(format!("start.{col}"), first);
        }
    }
    Ok(())
}

fn run_plain(cfg: &Config, job: &Job, scenario: &Path, f: f64) -> Result<BTreeMap<String, f64>, String> {
    let dir = cfg.out.join(&job.dir);
    let reuse = cfg.reuse && dir.join(output::files::SUMMARY).is_file();
    if !reuse {
        let (text, _) = read_scenario(scenario).map_err(|e| e.to_string())?;
        let base = scenario.parent().unwrap_or(Path::new("."));
        let registry = tessera_plugins::builtin_registry();
        let loaded = scenario::load_str_edited(&text, scenario, base, &registry, |sc| {
            sc.seed = job.seed;
            sc.output.pictures = false;
            reduce(sc, f);
        })
        .map_err(|e| e.to_string())?;
        let outcome = output::run(loaded, &dir, true, |_| true).map_err(|e| e.to_string())?;
        if let Some(failure) = outcome.summary.failure {
            return Err(failure);
        }
    }
    let mut values = BTreeMap::new();
    flatten_summary(&dir, &mut values)?;
    Ok(values)
}

fn fit_values(fit: &RunFit) -> BTreeMap<String, f64> {
    BTreeMap::from([
        ("rate".to_string(), fit.rate),
        ("mu".to_string(), fit.mu),
        ("eta".to_string(), fit.eta),
        ("tau_r".to_string(), fit.tau_r),
        ("adj_r2".to_string(), fit.adj_r2),
        (
            "maxwell_accepted".to_string(),
            f64::from(u8::from(fit.maxwell_accepted)),
        ),
        ("final_strain".to_string(), fit.final_strain),
        ("final_rel_population".to_string(), fit.final_rel_population),
    ])
}

struct Finished {
    record: RunRecord,
    fit: Option<RunFit>,
    seconds: f64,
}

fn execute(cfg: &Config, job: &Job) -> Finished {
    let started = Instant::now();
    let (result, fit, variant) = match &job.work {
        Work::Plain { scenario, fraction } => {
            (run_plain(cfg, job, scenario, *fraction), None, stem(scenario))
        }
        Work::Compression(spec) => {
            let variant = match spec.rate {
                Some(r) => format!("{}_rate{r}", stem(&spec.scenario)),
                None => stem(&spec.scenario),
            };
            match rheology::run_and_fit(spec, true, cfg.reuse, &FitOptions::default()) {
                Ok(fit) => (Ok(fit_values(&fit)), Some(fit), variant),
                Err(e) => (Err(e.to_string()), None, variant),
            }
        }
    };
    let (values, error) = match result {
        Ok(v) => (v, None),
        Err(e) => (BTreeMap::new(), Some(e)),
    };
    Finished {
        record: RunRecord {
            stage: job.stage,
            rule: job.rule.clone(),
            seed: job.seed,
            dir: job.dir.clone(),
            variant,
            error,
            values,
        },
        fit,
        seconds: started.elapsed().as_secs_f64(),
    }
}

/// Run the whole set and write the report into `cfg.out`: `report.md`,
/// `report.json` (deterministic: same configuration, same bytes),
/// `timing.json` (wall times) and the figures (`*.svg`).
pub fn reproduce(cfg: &Config, progress: impl Fn(&Progress) + Sync) -> Result<Outcome, ReproduceError> {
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
        match plan(cfg) {
            Ok(planned) => jobs = planned,
            Err(errors) => problems.extend(errors.iter().map(|e| e.to_string())),
        }
    }
    if !problems.is_empty() {
        return Err(ReproduceError::Config(problems));
    }
    check_out_dir(&cfg.out, cfg.force)?;
    std::fs::create_dir_all(&cfg.out).map_err(|source| RunError::Io {
        path: cfg.out.clone(),
        source,
    })?;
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
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Finished>>> = Mutex::new((0..jobs.len()).map(|_| None).collect());
    pool.scope(|s| {
        for _ in 0..threads {
            s.spawn(|_| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = queue.get(k) else { break };
                report_progress(jobs[i].stage, true);
                let f = execute(cfg, &jobs[i]);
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
    let report = build_report(cfg, &finished);
    let wall_time = started.elapsed();
    let files = write_report(cfg, &report, &finished, wall_time.as_secs_f64())?;
    Ok(Outcome {
        report,
        files,
        wall_time,
    })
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
    let agg = Aggregate { runs: &runs };
    comparisons.extend(compare_initial(&agg));
    comparisons.extend(compare_homeostasis(&agg, &cfg.mode.rules()));
    comparisons.extend(compare_table3(&table3));
    comparisons.extend(compare_sweep(&sweep));
    comparisons.extend(compare_channel(&agg, &cfg.mode.rules()));
    comparisons.extend(compare_sorting(&agg, &cfg.mode.rules()));
    Report {
        mode: cfg.mode,
        replicates: cfg.replicates,
        sweep_replicates: cfg.sweep_replicates,
        fractions: STAGES
            .iter()
            .map(|&s| (s.key().to_string(), cfg.mode.fraction(s)))
            .collect(),
        runs,
        table3,
        sweep,
        comparisons,
    }
}

struct Aggregate<'a> {
    runs: &'a [RunRecord],
}

impl Aggregate<'_> {
    /// Mean and sd over the successful replicates of `rule` in `stage`.
    fn stat(&self, stage: Stage, rule: &str, key: &str) -> (f64, f64) {
        let v: Vec<f64> = self
            .runs
            .iter()
            .filter(|r| r.stage == stage && r.rule == rule && r.error.is_none())
            .filter_map(|r| r.values.get(key).copied())
            .filter(|v| v.is_finite())
            .collect();
        mean_sd(&v)
    }
    fn mean(&self, stage: Stage, rule: &str, key: &str) -> f64 {
        self.stat(stage, rule, key).0
    }
    /// The mean over the four MSD windows of `window<k>.<q>` (`k` = 1 … 4, as the
    /// `msd` observer numbers them).
    fn msd_mean(&self, rule: &str, q: &str) -> f64 {
        let v: Vec<f64> = (1..=4)
            .map(|k| self.mean(Stage::Homeostasis, rule, &format!("msd.window{k}.{q}")))
            .filter(|v| v.is_finite())
            .collect();
        mean_sd(&v).0
    }
    fn replicates(&self, stage: Stage, rule: &str) -> (usize, usize) {
        let all: Vec<&RunRecord> = self
            .runs
            .iter()
            .filter(|r| r.stage == stage && r.rule == rule)
            .collect();
        (all.iter().filter(|r| r.error.is_none()).count(), all.len())
    }
}

fn pm(v: (f64, f64)) -> String {
    if v.0.is_nan() {
        "—".into()
    } else {
        format!("{} ± {}", fmt_sig(v.0, 4), fmt_sig(v.1, 2))
    }
}

/// Ours: the sd only when there is one (more than one replicate).
fn ours_pm(v: (f64, f64)) -> String {
    if v.1 == 0.0 {
        num(v.0)
    } else {
        pm(v)
    }
}

fn num(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else {
        fmt_sig(v, 4)
    }
}

/// The rules ordered by `value`, largest first, as "a > b > c"; `None` if
/// any value is missing.
fn order(rules: &[&str], value: impl Fn(&str) -> f64) -> Option<Vec<String>> {
    let mut v: Vec<(String, f64)> = rules.iter().map(|r| (r.to_string(), value(r))).collect();
    if v.iter().any(|(_, x)| !x.is_finite()) {
        return None;
    }
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    Some(v.into_iter().map(|(r, _)| r).collect())
}

/// The paper's order restricted to the rules run.
fn present(paper: &[&str], rules: &[&str]) -> Vec<String> {
    paper
        .iter()
        .filter(|r| rules.contains(r))
        .map(|r| r.to_string())
        .collect()
}

/// "`leader` comes first": `ours` is the rules in decreasing order of the
/// measured value; not measured if nothing was measured or `leader` did not run.
/// `paper` is (the expected leader, the paper's statement as shown).
/// "Every rule … more than none": `(claim, paper)`, each rule's value
/// against none's by `beats(value, none)`, agreeing by share; `ours` lists
/// the values after `prefix`.
fn every_rule_beats_none(
    stage: Stage,
    (claim, paper): (&str, &str),
    prefix: String,
    none: f64,
    values: &[(&str, f64)],
    beats: impl Fn(f64, f64) -> bool,
) -> Comparison {
    let holds = values.iter().filter(|(_, v)| beats(*v, none)).count();
    let measured = !none.is_nan() && !values.is_empty() && values.iter().all(|(_, v)| v.is_finite());
    let list: Vec<String> = values.iter().map(|(r, v)| format!("{r} {}", num(*v))).collect();
    Comparison {
        stage,
        claim: claim.into(),
        paper: paper.into(),
        ours: format!("{prefix}{}", list.join(", ")),
        verdict: Verdict::of_share(measured, holds, values.len()),
    }
}

fn leader_comparison(
    stage: Stage,
    claim: &str,
    paper: (&str, &str),
    ours: Option<Vec<String>>,
    rules: &[&str],
) -> Comparison {
    let (leader, statement) = paper;
    let verdict = match ours.as_ref().and_then(|o| o.first()) {
        Some(t) if rules.contains(&leader) => Verdict::of(t == leader),
        _ => Verdict::NotMeasured,
    };
    Comparison {
        stage,
        claim: claim.into(),
        paper: statement.into(),
        ours: ours.map_or("—".into(), |o| o.join(" > ")),
        verdict,
    }
}

fn order_comparison(
    stage: Stage,
    claim: &str,
    paper: &[&str],
    ours: Option<Vec<String>>,
    rules: &[&str],
) -> Comparison {
    let paper_present = present(paper, rules);
    let (ours_s, verdict) = match ours {
        Some(o) => {
            let o: Vec<String> = o.into_iter().filter(|r| paper_present.contains(r)).collect();
            let v = if paper_present.len() < 2 {
                Verdict::NotMeasured
            } else if o == paper_present {
                Verdict::Agree
            } else if o.first() == paper_present.first() {
                Verdict::Partly
            } else {
                Verdict::Disagree
            };
            (o.join(" > "), v)
        }
        None => ("—".into(), Verdict::NotMeasured),
    };
    Comparison {
        stage,
        claim: claim.into(),
        paper: paper.join(" > "),
        ours: ours_s,
        verdict,
    }
}

/// The paper's initial optimisation: (quantity, mean, kurtosis).
pub const PAPER_INITIAL: [(&str, f64, f64); 3] = [
    ("area", 105.7, 17.46),
    ("perimeter", 44.11, 5.31),
    ("shape", 4.297, 3.46),
];
/// A mean agrees within this relative difference.
pub const MEAN_TOLERANCE: f64 = 0.05;
/// A kurtosis agrees within this relative difference.
pub const KURTOSIS_TOLERANCE: f64 = 0.25;

fn compare_initial(a: &Aggregate) -> Vec<Comparison> {
    let mut out = Vec::new();
    for (q, mean, kurt) in PAPER_INITIAL {
        for (what, paper, tol) in [
            ("mean", mean, MEAN_TOLERANCE),
            ("kurtosis", kurt, KURTOSIS_TOLERANCE),
        ] {
            let ours = a.stat(
                Stage::Initial,
                "none",
                &format!("shape_statistics.interior.{q}.{what}"),
            );
            out.push(Comparison {
                stage: Stage::Initial,
                claim: format!("interior cell {q} {what} (within {:.0} %)", tol * 100.0),
                paper: fmt_sig(paper, 4),
                ours: ours_pm(ours),
                verdict: if ours.0.is_nan() {
                    Verdict::NotMeasured
                } else {
                    Verdict::of(((ours.0 - paper) / paper).abs() <= tol)
                },
            });
        }
    }
    out
}

fn compare_homeostasis(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let s = Stage::Homeostasis;
    let lo: Vec<f64> = rules.iter().map(|r| a.mean(s, r, "population.min_rel")).collect();
    let hi: Vec<f64> = rules.iter().map(|r| a.mean(s, r, "population.max_rel")).collect();
    let band = if lo.iter().chain(&hi).any(|v| v.is_nan()) {
        Verdict::NotMeasured
    } else {
        Verdict::of(lo.iter().all(|&v| v >= 0.9) && hi.iter().all(|&v| v <= 1.1))
    };
    let lo_min = lo.iter().copied().fold(f64::INFINITY, f64::min);
    let hi_max = hi.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut out = vec![Comparison {
        stage: s,
        claim: "every rule stays within ±10 % of N_start".into(),
        paper: "yes".into(),
        ours: format!("N/N_start {} – {} over all rules", num(lo_min), num(hi_max)),
        verdict: band,
    }];
    let with_turnover: Vec<&str> = rules.iter().copied().filter(|r| *r != "none").collect();
    out.push(order_comparison(
        s,
        "turnover (deaths + divisions) / N_start",
        &["perimeter", "area", "random", "shape"],
        order(&with_turnover, |r| a.mean(s, r, "population.turnover")),
        rules,
    ));
    out.push(order_comparison(
        s,
        "mean speed (paper: perimeter ≈ area > random > shape > none)",
        &["perimeter", "area", "random", "shape", "none"],
        order(rules, |r| a.mean(s, r, "speed.mean")),
        rules,
    ));
    out.push(leader_comparison(
        s,
        "highest diffusivity K_α (mean over the windows)",
        ("random", "random"),
        order(rules, |r| a.msd_mean(r, "K_alpha")),
        rules,
    ));
    let alphas: Vec<f64> = rules
        .iter()
        .flat_map(|r| (1..=4).map(move |k| (r, k)))
        .map(|(r, k)| a.mean(s, r, &format!("msd.window{k}.alpha")))
        .filter(|v| v.is_finite())
        .collect();
    let (amin, amax) = alphas
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    out.push(Comparison {
        stage: s,
        claim: "sub-diffusion, α < 1, for every rule and window".into(),
        paper: "α < 1".into(),
        ours: if alphas.is_empty() {
            "—".into()
        } else {
            format!("α {} – {} ({} fits)", num(amin), num(amax), alphas.len())
        },
        verdict: if alphas.is_empty() {
            Verdict::NotMeasured
        } else {
            Verdict::of(amax < 1.0)
        },
    });
    out
}

/// Ours agrees with a paper value `mean ± sd` when the difference is within
/// two combined standard deviations or 10 % of the paper's mean.
fn within(ours: (f64, f64), paper: (f64, f64)) -> Verdict {
    if !ours.0.is_finite() {
        return Verdict::NotMeasured;
    }
    let sd = (ours.1.powi(2) + paper.1.powi(2)).sqrt();
    Verdict::of((ours.0 - paper.0).abs() <= (2.0 * sd).max(0.1 * paper.0.abs()))
}

fn compare_table3(entries: &[rheology::Table3Entry]) -> Vec<Comparison> {
    let mut out = Vec::new();
    let names = ["μ (pN/nm)", "η (nN·Iter/nm)", "τ_r (Iter)"];
    for e in entries {
        let ours = [e.mu, e.eta, e.tau_r];
        for k in 0..3 {
            out.push(Comparison {
                stage: Stage::Table3,
                claim: format!(
                    "{} {}, {} (2 combined sd or 10 %)",
                    names[k],
                    e.rule,
                    if e.half { "half stiffness" } else { "baseline" }
                ),
                paper: pm((e.paper[k].mean, e.paper[k].sd)),
                ours: ours_pm(ours[k]),
                verdict: within(ours[k], (e.paper[k].mean, e.paper[k].sd)),
            });
        }
    }
    let rules: Vec<&str> = RULES
        .iter()
        .copied()
        .filter(|r| entries.iter().any(|e| e.rule == *r))
        .collect();
    for (k, name) in names.iter().enumerate() {
        let paper_order = order(&RULES, |r| {
            let i = RULES.iter().position(|x| *x == r).unwrap_or(0);
            rheology::PAPER_TABLE3[0][i][k].mean
        })
        .unwrap_or_default();
        let paper_order: Vec<&str> = paper_order.iter().map(String::as_str).collect();
        let ours = order(&rules, |r| {
            entries
                .iter()
                .find(|e| !e.half && e.rule == r)
                .map_or(f64::NAN, |e| [e.mu, e.eta, e.tau_r][k].0)
        });
        out.push(order_comparison(
            Stage::Table3,
            &format!("order of the rules by {name}, baseline"),
            &paper_order,
            ours,
            &rules,
        ));
    }
    let softer: Vec<(String, bool)> = rules
        .iter()
        .filter_map(|r| {
            let base = entries.iter().find(|e| !e.half && e.rule == *r)?;
            let half = entries.iter().find(|e| e.half && e.rule == *r)?;
            (base.mu.0.is_finite() && half.mu.0.is_finite()).then(|| (r.to_string(), half.mu.0 < base.mu.0))
        })
        .collect();
    let paper_softer =
        (0..5).all(|i| rheology::PAPER_TABLE3[1][i][0].mean < rheology::PAPER_TABLE3[0][i][0].mean);
    let lower = softer.iter().filter(|s| s.1).count();
    out.push(Comparison {
        stage: Stage::Table3,
        claim: "half stiffness lowers μ, for every rule".into(),
        paper: if paper_softer {
            "every rule"
        } else {
            "not every rule"
        }
        .into(),
        ours: format!("{lower} of {} rules", softer.len()),
        verdict: Verdict::of_share(!softer.is_empty(), lower, softer.len()),
    });
    out
}

/// Least-squares slope of log y against log x over the finite positive points.
fn log_slope(points: &[(f64, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    sxy / sxx
}

fn compare_sweep(points: &[rheology::SweepPoint]) -> Vec<Comparison> {
    let mut out = Vec::new();
    type Get = fn(&rheology::SweepPoint) -> f64;
    let quantities: [(&str, Get); 2] = [("μ", |p| p.mu.0), ("η", |p| p.eta.0)];
    for (name, get) in quantities {
        let slopes: Vec<(String, f64)> = RULES
            .iter()
            .map(|r| {
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter(|p| p.rule == *r)
                    .map(|p| (p.rate, get(p)))
                    .collect();
                (r.to_string(), log_slope(&pts))
            })
            .filter(|(_, s)| s.is_finite())
            .collect();
        let rising = slopes.iter().filter(|s| s.1 > 0.0).count();
        let text: Vec<String> = slopes
            .iter()
            .map(|(r, s)| format!("{r} {}", fmt_sig(*s, 2)))
            .collect();
        out.push(Comparison {
            stage: Stage::Sweep,
            claim: format!("{name} rises with the strain rate (log-log slope > 0)"),
            paper: "rises, every rule".into(),
            ours: if text.is_empty() {
                "—".into()
            } else {
                format!("slopes: {}", text.join(", "))
            },
            verdict: Verdict::of_share(!slopes.is_empty(), rising, slopes.len()),
        });
    }
    out
}

/// The paper's Table 4 in [`RULES`] order: (leading-cell distance µm mean,
/// sd; invaded area µm² mean, sd).
pub const PAPER_TABLE4: [[(f64, f64); 2]; 5] = [
    [(23.9, 1.3), (412.0, 194.0)],
    [(20.9, 2.5), (292.0, 4.0)],
    [(150.2, 55.0), (5265.0, 2666.0)],
    [(69.6, 4.5), (3470.0, 111.0)],
    [(15.6, 1.5), (210.0, 82.0)],
];

fn compare_channel(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let s = Stage::Channel;
    let mut out = Vec::new();
    let keys = [
        (
            "leading-cell distance (µm)",
            "channel_invasion.final_lead_distance",
        ),
        ("invaded area (µm²)", "channel_invasion.final_invaded_area"),
    ];
    for (i, rule) in RULES.iter().enumerate().filter(|(_, r)| rules.contains(r)) {
        for (k, (name, key)) in keys.iter().enumerate() {
            let ours = a.stat(s, rule, key);
            out.push(Comparison {
                stage: s,
                claim: format!("{name}, {rule} (2 combined sd or 10 %)"),
                paper: pm(PAPER_TABLE4[i][k]),
                ours: ours_pm(ours),
                verdict: within(ours, PAPER_TABLE4[i][k]),
            });
        }
    }
    out.push(order_comparison(
        s,
        "order of the rules by leading-cell distance",
        &["random", "shape", "area", "perimeter", "none"],
        order(rules, |r| a.mean(s, r, keys[0].1)),
        rules,
    ));
    out
}

fn compare_sorting(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let (d, m) = (Stage::Demixing, Stage::Mixing);
    let mut out = Vec::new();
    let s_none = a.mean(d, "none", "sorting.segregation");
    out.push(Comparison {
        stage: d,
        claim: "no death and division: segregation S stays close to 1 (≥ 0.95)".into(),
        paper: "close to 1".into(),
        ours: format!("S = {}", num(s_none)),
        verdict: if s_none.is_nan() {
            Verdict::NotMeasured
        } else {
            Verdict::of(s_none >= 0.95)
        },
    });
    let with_rule: Vec<&str> = rules.iter().copied().filter(|r| *r != "none").collect();
    out.push(every_rule_beats_none(
        d,
        (
            "every rule segregates more than none (lower S)",
            "yes, irrespective of the rule",
        ),
        String::new(),
        s_none,
        &with_rule
            .iter()
            .map(|r| (*r, a.mean(d, r, "sorting.segregation")))
            .collect::<Vec<_>>(),
        |v, none| v < none,
    ));
    out.push(leader_comparison(
        d,
        "among the rules, shape segregates least (highest S)",
        ("shape", "shape; area ≈ perimeter ≈ random"),
        order(&with_rule, |r| a.mean(d, r, "sorting.segregation")),
        &with_rule,
    ));
    let i_none = a.mean(m, "none", "sorting.interface_length");
    out.push(every_rule_beats_none(
        m,
        (
            "every rule interpenetrates more than none (longer interface)",
            "yes",
        ),
        format!("none {} µm; ", num(i_none)),
        i_none,
        &with_rule
            .iter()
            .map(|r| (*r, a.mean(m, r, "sorting.interface_length")))
            .collect::<Vec<_>>(),
        |v, none| v > none,
    ));
    out.push(leader_comparison(
        m,
        "the perimeter rule interpenetrates most",
        ("perimeter", "perimeter"),
        order(&with_rule, |r| a.mean(m, r, "sorting.interface_length")),
        &with_rule,
    ));
    for (stage, name) in [(d, "de-mixing"), (m, "mixing")] {
        let faster: Vec<(&str, f64, f64)> = rules
            .iter()
            .map(|r| {
                (
                    *r,
                    a.mean(stage, r, "sorting.speed.soft"),
                    a.mean(stage, r, "sorting.speed.stiff"),
                )
            })
            .filter(|(_, a, b)| a.is_finite() && b.is_finite())
            .collect();
        let n = faster.iter().filter(|(_, soft, stiff)| soft > stiff).count();
        out.push(Comparison {
            stage,
            claim: format!("{name}: soft cells move faster than stiff ones"),
            paper: "yes".into(),
            ours: format!("soft faster in {n} of {} rules", faster.len()),
            verdict: Verdict::of_share(!faster.is_empty(), n, faster.len()),
        });
    }
    out
}

fn time_series_chart(
    out: &Path,
    runs: &[RunRecord],
    stage: Stage,
    column: &str,
    title: &str,
    y_label: &str,
) -> Option<String> {
    let series: Vec<Series> = runs
        .iter()
        .filter(|r| r.stage == stage && r.seed == 1 && r.error.is_none())
        .enumerate()
        .filter_map(|(k, r)| {
            let text = std::fs::read_to_string(out.join(&r.dir).join(output::files::TIMESERIES)).ok()?;
            let pts = Table::parse(&text).xy("acceptances", column)?;
            let pts = pts.into_iter().filter(|p| p.1.is_finite()).collect();
            Some(Series::line(r.rule.clone(), PALETTE[k % PALETTE.len()], pts))
        })
        .collect();
    if series.is_empty() {
        return None;
    }
    let chart = Chart {
        title: title.into(),
        subtitle: "seed 1 of each rule".into(),
        x_label: "acceptances (Iter)".into(),
        y_label: y_label.into(),
        series,
        ..Chart::default()
    };
    Some(chart.render())
}

fn table3_vs_paper(entries: &[rheology::Table3Entry]) -> Option<String> {
    type Get = fn(&rheology::Table3Entry) -> (f64, f64);
    let q: [(&str, usize, Get); 3] = [
        ("μ (pN/nm)", 0, |e| e.mu),
        ("η (nN·Iter/nm)", 1, |e| e.eta),
        ("τ_r (Iter)", 2, |e| e.tau_r),
    ];
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut series = Vec::new();
    for (k, (name, i, get)) in q.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = entries
            .iter()
            .map(|e| (e.paper[*i].mean, get(e).0))
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.1.is_finite())
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for p in &pts {
            lo = lo.min(p.0.min(p.1));
            hi = hi.max(p.0.max(p.1));
        }
        series.push(
            Series::line(*name, PALETTE[k], pts)
                .with_markers()
                .with_width(0.6),
        );
    }
    if !lo.is_finite() {
        return None;
    }
    series.push(Series::line("ours = paper", PALETTE[7], vec![(lo, lo), (hi, hi)]).dashed());
    Some(
        Chart::log_log(
            "Table 3: ours against the paper's",
            "one point per rule and stiffness; on the dashed line ours equals the paper's",
            "paper",
            "ours",
            series,
        )
        .render(),
    )
}

fn md_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in rows {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    s
}

fn stage_table(a: &Aggregate, stage: Stage, rules: &[&str], cols: &[(&str, &str)]) -> String {
    let mut header = vec!["rule", "runs ok"];
    header.extend(cols.iter().map(|c| c.0));
    let rows: Vec<Vec<String>> = rules
        .iter()
        .map(|r| {
            let (ok, n) = a.replicates(stage, r);
            let mut row = vec![r.to_string(), format!("{ok}/{n}")];
            row.extend(cols.iter().map(|c| ours_pm(a.stat(stage, r, c.1))));
            row
        })
        .collect();
    md_table(&header, &rows)
}

fn comparisons_md(cs: &[Comparison], stage: Option<Stage>) -> String {
    let rows: Vec<Vec<String>> = cs
        .iter()
        .filter(|c| stage.is_none_or(|s| c.stage == s))
        .map(|c| {
            let mut row = Vec::new();
            if stage.is_none() {
                row.push(c.stage.key().to_string());
            }
            row.extend([
                c.claim.clone(),
                c.paper.clone(),
                c.ours.clone(),
                format!("**{}**", c.verdict.word()),
            ]);
            row
        })
        .collect();
    if stage.is_none() {
        md_table(&["stage", "compared", "paper", "ours", "verdict"], &rows)
    } else {
        md_table(&["compared", "paper", "ours", "verdict"], &rows)
    }
}

fn report_markdown(cfg: &Config, report: &Report, figures: &[(Stage, String)], wall: f64) -> String {
    let a = Aggregate { runs: &report.runs };
    let rules = cfg.mode.rules();
    let mut s = String::from("# Reproduction of Reddy & Katira: ours beside the paper\n\n");
    let failed = report.runs.iter().filter(|r| r.error.is_some()).count();
    let _ = writeln!(
        s,
        "Mode **{:?}**, {} replicate(s) per scenario (sweep: {}), {} runs ({} failed), wall time {:.0} s \
         on {} thread(s). Stages whose scenarios start from a state file start from the **shipped states** in \
         `scenarios/states/` (the end states of the shipped scenarios with seed 1), not from this run's \
         earlier stages, so all runs go into one parallel pool.\n",
        report.mode,
        report.replicates,
        report.sweep_replicates,
        report.runs.len(),
        failed,
        wall,
        cfg.jobs.unwrap_or_else(rayon::current_num_threads)
    );
    if cfg.mode != Mode::Full {
        let f: Vec<String> = report.fractions.iter().map(|(k, v)| format!("{k} {v}")).collect();
        let _ = writeln!(
            s,
            "Reduced run lengths (fraction of the shipped scenario's acceptances, fate cycle, sampling and MSD \
             window): {}. Rules: {}; sweep rates: {:?} nm/Iter. Compression runs keep the shipped 5 000-Iter \
             fate cycle. Reduced runs are smoke tests of the pipeline; their comparisons say little about the model.\n",
            f.join(", "),
            rules.join(", "),
            cfg.mode.rates()
        );
    }
    let counts = |v: Verdict| report.comparisons.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "Verdicts: {} agree, {} partly, {} disagree, {} not measured.\n",
        counts(Verdict::Agree),
        counts(Verdict::Partly),
        counts(Verdict::Disagree),
        counts(Verdict::NotMeasured)
    );
    for stage in STAGES {
        let _ = writeln!(s, "## {}\n", stage.title());
        let body = match stage {
            Stage::Initial => stage_table(
                &a,
                stage,
                &["none"],
                &[
                    ("area mean (µm²)", "shape_statistics.interior.area.mean"),
                    ("area kurtosis", "shape_statistics.interior.area.kurtosis"),
                    ("perimeter mean (µm)", "shape_statistics.interior.perimeter.mean"),
                    (
                        "perimeter kurtosis",
                        "shape_statistics.interior.perimeter.kurtosis",
                    ),
                    ("shape mean", "shape_statistics.interior.shape.mean"),
                    ("shape kurtosis", "shape_statistics.interior.shape.kurtosis"),
                ],
            ),
            Stage::Homeostasis => {
                let mut t = stage_table(
                    &a,
                    stage,
                    &rules,
                    &[
                        ("N/N_start min", "population.min_rel"),
                        ("N/N_start max", "population.max_rel"),
                        ("deaths", "population.deaths"),
                        ("divisions", "population.divisions"),
                        ("turnover", "population.turnover"),
                        ("speed (µm/h)", "speed.mean"),
                    ],
                );
                t.push_str("\nMSD fits, mean over the replicates, windows 1–4:\n\n");
                let rows: Vec<Vec<String>> = rules
                    .iter()
                    .map(|r| {
                        let w = |q: &str| {
                            (1..=4)
                                .map(|k| num(a.mean(stage, r, &format!("msd.window{k}.{q}"))))
                                .collect::<Vec<_>>()
                                .join(", ")
                        };
                        vec![r.to_string(), w("K_alpha"), w("alpha")]
                    })
                    .collect();
                t.push_str(&md_table(&["rule", "K_α (µm²/h^α)", "α"], &rows));
                t
            }
            Stage::Table3 => rheology::table3_markdown(&report.table3),
            Stage::Sweep => {
                let rows: Vec<Vec<String>> = report
                    .sweep
                    .iter()
                    .map(|p| {
                        vec![
                            p.rule.clone(),
                            fmt_sig(p.rate, 3),
                            pm(p.mu),
                            pm(p.eta),
                            pm(p.tau_r),
                            format!("{}/{}", p.accepted, p.replicates),
                        ]
                    })
                    .collect();
                md_table(
                    &[
                        "rule",
                        "ε̇ (nm/Iter)",
                        "μ (pN/nm)",
                        "η (nN·Iter/nm)",
                        "τ_r (Iter)",
                        "Maxwell accepted",
                    ],
                    &rows,
                )
            }
            Stage::Channel => stage_table(
                &a,
                stage,
                &rules,
                &[
                    (
                        "leading-cell distance (µm)",
                        "channel_invasion.final_lead_distance",
                    ),
                    ("invaded area (µm²)", "channel_invasion.final_invaded_area"),
                    ("cells past the mouth", "channel_invasion.final_invading_cells"),
                    ("N/N_start", "population.final_rel"),
                ],
            ),
            Stage::Demixing | Stage::Mixing => stage_table(
                &a,
                stage,
                &rules,
                &[
                    ("S start", "start.segregation"),
                    ("S final", "sorting.segregation"),
                    ("interface start (µm)", "start.interface_length"),
                    ("interface final (µm)", "sorting.interface_length"),
                    ("stiff : soft", "sorting.type_ratio"),
                    ("speed soft (µm/h)", "sorting.speed.soft"),
                    ("speed stiff (µm/h)", "sorting.speed.stiff"),
                ],
            ),
        };
        s.push_str(&body);
        s.push('\n');
        for (_, file) in figures.iter().filter(|f| f.0 == stage) {
            let _ = writeln!(s, "![{file}]({file})\n");
        }
        let _ = writeln!(
            s,
            "Beside the paper:\n\n{}",
            comparisons_md(&report.comparisons, Some(stage))
        );
        for r in report.runs.iter().filter(|r| r.stage == stage) {
            if let Some(e) = &r.error {
                let _ = writeln!(s, "- failed: `{}` — {e}", r.dir);
            }
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "## Every comparison\n\n{}",
        comparisons_md(&report.comparisons, None)
    );
    s
}

fn write_report(
    cfg: &Config,
    report: &Report,
    finished: &[Finished],
    wall: f64,
) -> Result<Vec<String>, ReproduceError> {
    let mut files: Vec<(Stage, String, String)> = Vec::new();
    let charts = [
        (
            Stage::Homeostasis,
            "homeostasis_population.svg",
            "n_cells_rel",
            "Population under each rule (Fig. 2A)",
            "N / N_start",
        ),
        (
            Stage::Channel,
            "channel_lead_distance.svg",
            "lead_distance",
            "Leading-cell distance past the mouth (Fig. 4)",
            "distance (µm)",
        ),
        (
            Stage::Demixing,
            "demixing_segregation.svg",
            "segregation",
            "Segregation S, initially mixed (Fig. 5C)",
            "S",
        ),
        (
            Stage::Mixing,
            "mixing_interface.svg",
            "interface_length",
            "Stiff–soft interface, initially segregated (Fig. 5F)",
            "interface length (µm)",
        ),
    ];
    for (stage, file, col, title, y) in charts {
        if let Some(svg) = time_series_chart(&cfg.out, &report.runs, stage, col, title, y) {
            files.push((stage, file.into(), svg));
        }
    }
    if let Some(svg) = table3_vs_paper(&report.table3) {
        files.push((Stage::Table3, "table3_vs_paper.svg".into(), svg));
    }
    if !report.sweep.is_empty() {
        for (file, svg) in rheology::sweep_charts(&report.sweep) {
            files.push((Stage::Sweep, file.into(), svg));
        }
    }
    let figures: Vec<(Stage, String)> = files.iter().map(|f| (f.0, f.1.clone())).collect();
    let md = report_markdown(cfg, report, &figures, wall);
    let json = serde_json::to_string_pretty(report).unwrap_or_default();
    let timing: Vec<serde_json::Value> = finished
        .iter()
        .map(|f| serde_json::json!({ "dir": f.record.dir, "seconds": f.seconds }))
        .collect();
    let timing = serde_json::to_string_pretty(&serde_json::json!({ "wall_seconds": wall, "runs": timing }))
        .unwrap_or_default();
    let mut written = Vec::new();
    let mut put = |name: &str, text: &str| -> Result<(), ReproduceError> {
        write_atomic(&cfg.out.join(name), text.as_bytes())?;
        written.push(name.to_string());
        Ok(())
    };
    for (_, name, svg) in &files {
        put(name, svg)?;
    }
    put("report.json", &json)?;
    put("timing.json", &timing)?;
    put("report.md", &md)?;
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduce_scales_length_cycle_sampling_and_msd_window() {
        let text = std::fs::read_to_string("scenarios/homeostasis_area.ron").unwrap();
        let mut sc = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        sc.observers.retain(|o| o.name == "msd");
        reduce(&mut sc, 0.04);
        assert_eq!(sc.stop.max_acceptances, Some(20_000));
        assert_eq!(sc.fate_cycle.cycle, 2500);
        assert_eq!(sc.output.sample_every, 400);
        assert_eq!(sc.observers[0].params.0["window_length"], 5000.0);
        assert_eq!(sc.observers[0].params.0["interval"], 100.0);
        let mut full = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        reduce(&mut full, 1.0);
        assert_eq!(full.stop.max_acceptances, Some(500_000));
    }

    #[test]
    fn orders_and_verdicts() {
        let o = order(&["a", "b", "c"], |r| match r {
            "a" => 1.0,
            "b" => 3.0,
            _ => 2.0,
        });
        assert_eq!(o, Some(vec!["b".to_string(), "c".into(), "a".into()]));
        assert_eq!(order(&["a"], |_| f64::NAN), None);
        let c = order_comparison(Stage::Channel, "x", &["b", "c", "a"], o.clone(), &["a", "b", "c"]);
        assert_eq!(c.verdict, Verdict::Agree);
        let c = order_comparison(Stage::Channel, "x", &["b", "a", "c"], o.clone(), &["a", "b", "c"]);
        assert_eq!(c.verdict, Verdict::Partly);
        let c = order_comparison(Stage::Channel, "x", &["a", "b", "c"], o, &["a", "b", "c"]);
        assert_eq!(c.verdict, Verdict::Disagree);
        assert_eq!(within((10.0, 1.0), (12.0, 0.5)), Verdict::Agree);
        assert_eq!(within((10.0, 0.0), (12.0, 0.5)), Verdict::Disagree);
        assert_eq!(within((f64::NAN, 0.0), (12.0, 0.5)), Verdict::NotMeasured);
        // The 10 % floor: 10.9 against 10 agrees even with no spread.
        assert_eq!(within((10.9, 0.0), (10.0, 0.0)), Verdict::Agree);
    }

    #[test]
    fn log_slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [0.5, 2.0, 10.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(-1.0)))
            .collect();
        assert!((log_slope(&pts) + 1.0).abs() < 1e-12);
        assert!(log_slope(&pts[..1]).is_nan());
    }
}
