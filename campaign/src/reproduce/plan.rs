//! Planning: the jobs of the whole set (every stage × rule × replicate, and
//! the compression runs of `crate::rheology`), every scenario read, parsed
//! and resolved once before the first run; and the reduction of a shipped
//! scenario for the quick modes ([`reduce`]).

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
pub(crate) fn plan(cfg: &Config) -> Result<Vec<Job>, Vec<ScenarioError>> {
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
        reduce(&mut sc, 0.04);
        assert_eq!(sc.stop.max_acceptances, Some(20_000));
        assert_eq!(sc.fate_cycle.cycle, 2500);
        assert_eq!(sc.output.sample_every, 400);
        assert_eq!(sc.observers[0].params.number("window_length"), Some(5000.0));
        assert_eq!(sc.observers[0].params.number("interval"), Some(100.0));
        let mut full = scenario::parse_str(&text, Path::new("h.ron")).unwrap();
        reduce(&mut full, 1.0);
        assert_eq!(full.stop.max_acceptances, Some(500_000));
    }
}
