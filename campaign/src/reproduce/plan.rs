//! Planning: the jobs of the whole set (every stage × rule × replicate, and
//! the compression runs of `crate::rheology`), every scenario read, parsed
//! and resolved once before the first run; and the reduction of a shipped
//! scenario for the quick modes ([`reduce`]).

use super::edits::{self, Edit};
use super::{Config, Stage};
use crate::rheology::{self, RunSpec, RULES};
use std::path::{Path, PathBuf};
use tessera_scenario::{self as scenario, Scenario, ScenarioError};

pub(crate) enum Work {
    /// An ordinary run of a shipped scenario, reduced by `fraction`.
    Plain { scenario: PathBuf, fraction: f64 },
    /// A compression run fitted by [`rheology::run_and_fit`].
    Compression(RunSpec),
}

pub(crate) struct Job {
    pub(crate) stage: Stage,
    pub(crate) rule: String,
    pub(crate) seed: u64,
    /// Run directory relative to the output directory.
    pub(crate) dir: String,
    pub(crate) work: Work,
    pub(crate) cost: f64,
}

fn scale(v: u64, f: f64, min: u64) -> u64 {
    ((v as f64 * f).round() as u64).max(min)
}

/// Shorten a shipped scenario by `f` (no-op at 1): run length, fate cycle,
/// sampling and MSD windows.
pub fn reduce(sc: &mut Scenario, f: f64) {
    reduce_keeping_cycle(sc, f);
    if f < 1.0 {
        sc.fate_cycle.cycle = scale(sc.fate_cycle.cycle, f, 1);
    }
}

/// [`reduce`] without the fate cycle (the calibration screen's reduction,
/// [`super::Mode::Screen`]).
pub fn reduce_keeping_cycle(sc: &mut Scenario, f: f64) {
    if f >= 1.0 {
        return;
    }
    match sc.stop.max_acceptances {
        Some(a) => sc.stop.max_acceptances = Some(scale(a, f, 50)),
        None => sc.stop.max_iterations = scale(sc.stop.max_iterations, f, 100),
    }
    sc.output.sample_every = scale(sc.output.sample_every, f, 1);
    for o in sc.observers.iter_mut().filter(|o| o.name == "msd") {
        let wl = o.params.number("window_length").unwrap_or(125_000.0);
        let wl = (wl * f).round().max(2.0);
        o.params.set_number("window_length", wl);
        let interval = o.params.number("interval").unwrap_or(100.0);
        o.params
            .set_number("interval", interval.min((wl / 20.0).floor()).max(1.0));
    }
}

pub(crate) fn read_scenario(path: &Path) -> Result<(String, Scenario), ScenarioError> {
    let text = scenario::read_text(path)?;
    let sc = scenario::parse_str(&text, path)?;
    Ok((text, sc))
}

/// Reduce `sc` as `mode` reduces the runs of `stage`.
pub(crate) fn reduce_for(sc: &mut Scenario, mode: super::Mode, f: f64) {
    if mode.scales_fate_cycle() {
        reduce(sc, f);
    } else {
        reduce_keeping_cycle(sc, f);
    }
}

/// Reads a scenario once, parses it, and resolves it against the built-in
/// plugins with the reproduction's edits (so that a bad plugin parameter or
/// value is found before any run); returns it as parsed, without the edits.
fn checked_scenario(path: &Path, edits: &[Edit]) -> Result<Scenario, ScenarioError> {
    let (text, sc) = read_scenario(path)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let registry = tessera_plugins::builtin_registry();
    scenario::load_str_edited(&text, path, base, &registry, |s| {
        // Refused values are reported by `edits::check` over the whole set.
        let _ = edits::apply(s, edits, &registry);
    })?;
    Ok(sc)
}

pub(crate) fn stem(p: &Path) -> String {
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
pub(crate) fn plan(cfg: &Config) -> Result<Vec<Job>, Vec<String>> {
    let planned = plan_jobs(cfg).map_err(|e| e.into_iter().map(|e| e.to_string()).collect());
    // One event per planning (the CLI plans once: `tests/suite/reproduce.rs` counts them).
    tracing::debug!(
        out = %cfg.out.display(),
        jobs = planned.as_ref().map_or(0, Vec::len),
        "planned the reproduction"
    );
    planned
}

/// A problem of the set: a scenario's, or one of the edits'.
enum PlanError {
    Scenario(ScenarioError),
    Edit(String),
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanError::Scenario(e) => e.fmt(f),
            PlanError::Edit(m) => f.write_str(m),
        }
    }
}

impl From<ScenarioError> for PlanError {
    fn from(e: ScenarioError) -> PlanError {
        PlanError::Scenario(e)
    }
}

fn plan_jobs(cfg: &Config) -> Result<Vec<Job>, Vec<PlanError>> {
    let mode = cfg.mode;
    let rules = mode.rules();
    let mut jobs = Vec::new();
    let mut errors = Vec::new();
    let seeds = 1..=cfg.replicates;
    let mut all: Vec<Scenario> = Vec::new();
    let mut plain = |stage: Stage, file: String, rule: &str| {
        let path = cfg.scenarios.join(format!("{file}.ron"));
        let sc = match checked_scenario(&path, &cfg.edits) {
            Ok(sc) => sc,
            Err(e) => {
                errors.push(e.into());
                return;
            }
        };
        all.push(sc.clone());
        let f = mode.fraction(stage);
        let mut reduced = sc.clone();
        reduce_for(&mut reduced, mode, f);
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
            errors.push(e.into());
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
    let mut sweep = rheology::sweep_specs(
        &cfg.scenarios,
        &sweep_out,
        &mode.rates(),
        cfg.sweep_replicates,
        mode.fraction(Stage::Sweep),
    );
    // The same edits in every run; the reduced modes but `Screen` shorten
    // the compressions' fate cycle with them (else a quick compression of
    // 2 500 Iter would see no cycle of 5 000).
    let cycle_scale = |f: f64| (f < 1.0 && mode.scales_fate_cycle()).then_some(f);
    let sweep_fraction = mode.fraction(Stage::Sweep);
    for (list, f) in [(&mut specs, f), (&mut sweep, sweep_fraction)] {
        for s in list.iter_mut() {
            s.edits = cfg.edits.clone();
            s.cycle_scale = cycle_scale(f);
        }
    }
    let mine = |s: &RunSpec| rules.contains(&rule_of_scenario(&s.scenario).as_str());
    let compression: Vec<RunSpec> = specs.iter().chain(&sweep).filter(|s| mine(s)).cloned().collect();
    if !cfg.edits.is_empty() {
        let mut seen: Vec<&Path> = Vec::new();
        for s in &compression {
            if !seen.contains(&s.scenario.as_path()) {
                seen.push(&s.scenario);
                if let Ok((_, sc)) = read_scenario(&s.scenario) {
                    all.push(sc);
                }
            }
        }
        let refs: Vec<&Scenario> = all.iter().collect();
        let registry = tessera_plugins::builtin_registry();
        let problems = edits::check(&refs, &cfg.edits, &registry);
        if !problems.is_empty() {
            // The edits' problems, once each (every scenario would repeat them).
            return Err(problems.into_iter().map(PlanError::Edit).collect());
        }
    }
    errors.extend(
        rheology::check_specs(&compression)
            .into_iter()
            .map(PlanError::from),
    );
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduce_scales_length_cycle_sampling_and_msd_window() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/homeostasis_area.ron"
        ))
        .unwrap();
        let mut sc = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        sc.observers.retain(|o| o.name == "msd");
        // A cycle that divides (the previous set's homeostasis cycle); the
        // shipped one, 1, cannot be shortened (below).
        sc.fate_cycle.cycle = 62_500;
        let mut every_acceptance = sc.clone();
        every_acceptance.fate_cycle.cycle = 1;
        reduce(&mut sc, 0.04);
        reduce(&mut every_acceptance, 0.04);
        assert_eq!(sc.stop.max_acceptances, Some(20_000));
        assert_eq!(sc.fate_cycle.cycle, 2500);
        assert_eq!(
            every_acceptance.fate_cycle.cycle, 1,
            "a cycle is at least one tick"
        );
        assert_eq!(sc.output.sample_every, 400);
        assert_eq!(sc.observers[0].params.number("window_length"), Some(5000.0));
        assert_eq!(sc.observers[0].params.number("interval"), Some(100.0));
        let mut full = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        reduce(&mut full, 1.0);
        assert_eq!(full.stop.max_acceptances, Some(500_000));
    }

    fn jobs(mode: super::super::Mode, edits: &[&str]) -> Vec<Job> {
        let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios");
        let mut cfg = Config::new(scenarios, "/nonexistent", mode);
        cfg.edits = edits.iter().map(|e| Edit::parse(e).unwrap()).collect();
        plan(&cfg).unwrap_or_else(|e| panic!("{e:#?}"))
    }

    fn compression_specs(jobs: &[Job]) -> Vec<&RunSpec> {
        jobs.iter()
            .filter_map(|j| match &j.work {
                Work::Compression(s) => Some(s),
                Work::Plain { .. } => None,
            })
            .collect()
    }

    #[test]
    fn quick_compressions_shorten_their_fate_cycle_and_the_screen_keeps_it() {
        use super::super::Mode;
        let quick = jobs(Mode::Quick, &[]);
        let specs = compression_specs(&quick);
        assert!(!specs.is_empty());
        // 5 000 × 0.05 = 250 Iter: ten cycles in a 2 500-Iter compression, as in the full run.
        assert!(specs.iter().all(|s| s.cycle_scale == Some(0.05)), "{specs:#?}");
        let screen = jobs(Mode::Screen, &["fate_cycle.cycle=1000", "reference_area=Fixed"]);
        let specs = compression_specs(&screen);
        assert!(specs.iter().all(|s| s.cycle_scale.is_none()));
        assert!(specs.iter().all(|s| s.edits.len() == 2));
        let table3: Vec<_> = specs.iter().filter(|s| s.rate.is_none()).collect();
        assert!(
            table3.iter().all(|s| s.acceptances == Some(30_000)),
            "3 × 10⁴ Iter"
        );
        let loaded = super::super::super::rheology::check_specs(
            &specs.iter().map(|s| (*s).clone()).collect::<Vec<_>>(),
        );
        assert!(loaded.is_empty(), "{loaded:?}");
        let full = jobs(Mode::Full, &[]);
        assert!(compression_specs(&full).iter().all(|s| s.cycle_scale.is_none()));
    }

    #[test]
    fn the_screen_runs_homeostasis_at_full_length_and_the_other_plain_stages_reduced() {
        use super::super::{Mode, Stage};
        let screen = jobs(Mode::Screen, &[]);
        let plain = |stage: Stage| -> Vec<f64> {
            screen
                .iter()
                .filter(|j| j.stage == stage)
                .filter_map(|j| match &j.work {
                    Work::Plain { fraction, .. } => Some(*fraction),
                    Work::Compression(_) => None,
                })
                .collect()
        };
        // The paper's 5 × 10⁵ acceptances: the turnover's drift of N (the
        // random rule's ≈ 3p² per cycle) is invisible over 3 % of them.
        let h = plain(Stage::Homeostasis);
        assert_eq!(h, vec![1.0; 5], "five rules, full length");
        for stage in [Stage::Channel, Stage::Demixing, Stage::Mixing] {
            assert!(plain(stage).iter().all(|&f| f == 0.05), "{stage:?}");
        }
    }

    #[test]
    fn the_screen_reduction_keeps_the_cycle() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/homeostasis_area.ron"
        ))
        .unwrap();
        let mut sc = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        sc.fate_cycle.cycle = 1000;
        reduce_for(&mut sc, super::super::Mode::Screen, 0.03);
        assert_eq!(sc.fate_cycle.cycle, 1000);
        assert_eq!(sc.stop.max_acceptances, Some(15_000));
        reduce_for(&mut sc, super::super::Mode::Quick, 0.5);
        assert_eq!(sc.fate_cycle.cycle, 500);
    }
}
