//! A per-run time estimate, for a batch system's time limit when none is
//! given ([`estimate`]).
//!
//! ```math
//! t_run ≈ I_max · c,    c = t_pilot / I_pilot
//! ```
//!
//! `I_max` is the largest proposal budget of the sweep's points
//! (`stop.max_iterations`, an upper bound: a run that stops on
//! `max_acceptances` or convergence stops earlier); `c` (s per proposal) is
//! measured by a pilot: the first [`PILOT_ITERATIONS`] proposals (at most
//! [`PILOT_SECONDS`] of wall time) of that point's run, on this machine, in a
//! scratch directory that is removed afterwards. The Slurm executor turns it
//! into a limit with a safety margin (`tessera_campaign::slurm::time_limit`):
//! the pilot ran on the submitting machine, and the start of a run is not its
//! whole (fate events grow the tissue, acceptance rates change).

use super::plan::{point_file, Plan};
use super::SweepError;
use std::path::Path;
use std::time::{Duration, Instant};
use tessera_scenario::Overrides;

/// Proposals of the pilot run.
pub const PILOT_ITERATIONS: u64 = 5_000;
/// The pilot stops after this much wall time even if it has not made
/// [`PILOT_ITERATIONS`] proposals (a large tissue).
pub const PILOT_SECONDS: f64 = 3.0;

/// Whether [`estimate`] can time `plan`'s runs: not when its points are
/// campaigns (`campaign: ...`), each a reproduction of many runs, which no
/// pilot of one scenario times; the error says to give a limit instead.
pub fn estimable(plan: &Plan) -> Result<(), SweepError> {
    if !plan.campaign {
        return Ok(());
    }
    Err(SweepError::Directory(format!(
        "sweep {}: its points are campaigns (`campaign: ...`), whose wall time no pilot run \
         estimates; give each task's time limit with `--time MINUTES` (the longest point's \
         wall time on one node, with a margin)",
        plan.name
    )))
}

/// An estimate of one run's wall time and how it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// The estimated wall time of the longest run.
    pub per_run: Duration,
    /// The longest run's proposal budget.
    pub budget: u64,
    /// The measured cost of one proposal (s).
    pub seconds_per_proposal: f64,
    /// Proposals the pilot made.
    pub pilot_iterations: u64,
    /// The point the pilot ran.
    pub point: String,
}

impl Estimate {
    /// One line saying how the estimate was derived (for the batch script).
    pub fn how(&self) -> String {
        format!(
            "{} proposals (the largest stop.max_iterations of the sweep) × {:.3} µs per proposal \
             (a pilot of {} proposals of point {} on the submitting machine) = {:.0} s",
            self.budget,
            self.seconds_per_proposal * 1e6,
            self.pilot_iterations,
            self.point,
            self.per_run.as_secs_f64()
        )
    }
}

/// Run `loaded` as a pilot (no pictures, no frames, at most
/// [`PILOT_SECONDS`]) in `<dir>/.pilot`, removed afterwards.
fn pilot(mut loaded: tessera_scenario::Loaded, dir: &Path) -> Result<tessera_runner::RunOutcome, SweepError> {
    loaded.resolved.output.pictures = false;
    loaded.resolved.output.frames = None;
    let pilot = dir.join(".pilot");
    let started = Instant::now();
    let outcome = tessera_runner::run(loaded, &pilot, true, |_| {
        started.elapsed().as_secs_f64() < PILOT_SECONDS
    });
    let _ = std::fs::remove_dir_all(&pilot);
    outcome.map_err(|e| SweepError::Directory(format!("the pilot run for the time estimate failed: {e}")))
}

/// Estimate the wall time of one planned run of a campaign (`reproduce`,
/// `rheology`: the costliest), the resolved scenario `scenario`, by a pilot of its first [`PILOT_ITERATIONS`]
/// proposals (at most [`PILOT_SECONDS`]) in `<dir>/.pilot`, removed
/// afterwards: its acceptance budget × the pilot's wall time per acceptance
/// when it has one (a campaign's runs stop on `max_acceptances`), capped by
/// its proposal budget × the time per proposal. `what` names the run in the
/// explanation. The estimate and how it was derived, in one line.
pub fn estimate_run(scenario: &Path, what: &str, dir: &Path) -> Result<(Duration, String), SweepError> {
    let registry = tessera_plugins::builtin_registry();
    let mut loaded = tessera_scenario::load_with(scenario, &Overrides::default(), &registry)
        .map_err(|e| SweepError::Directory(e.to_string()))?;
    let budget = loaded.run_config.max_iterations;
    let acceptances = loaded.run_config.max_acceptances;
    loaded.run_config.max_iterations = PILOT_ITERATIONS.min(budget);
    loaded.run_config.max_acceptances = None;
    loaded.run_config.convergence = None;
    let outcome = pilot(loaded, dir)?;
    let seconds = outcome.wall_time.as_secs_f64();
    let made = outcome.iterations_this_call.max(1);
    let per_proposal = seconds / made as f64;
    let by_proposals = per_proposal * budget as f64;
    let accepted = outcome.summary.acceptances;
    let (time, how) = match acceptances {
        Some(a) if accepted > 0 => {
            let per_acceptance = seconds / accepted as f64;
            let t = (per_acceptance * a as f64).min(by_proposals);
            (
                t,
                format!(
                    "{a} acceptances (the budget of {what}) × {:.3} µs per acceptance (a pilot of {made} \
                     proposals, {accepted} accepted, on the submitting machine) = {t:.0} s",
                    per_acceptance * 1e6
                ),
            )
        }
        _ => (
            by_proposals,
            format!(
                "{budget} proposals (the budget of {what}) × {:.3} µs per proposal (a pilot of {made} \
                 proposals on the submitting machine) = {by_proposals:.0} s",
                per_proposal * 1e6
            ),
        ),
    };
    Ok((Duration::from_secs_f64(time), how))
}

/// Estimate the wall time of the sweep's longest run by a pilot of its point
/// (see the module docs); the pilot runs in `<dir>/.pilot`, removed
/// afterwards.
pub fn estimate(plan: &Plan, dir: &Path) -> Result<Estimate, SweepError> {
    estimable(plan)?;
    let mut longest: Option<(u64, usize)> = None;
    for (i, text) in plan.scenarios.iter().enumerate() {
        let path = dir.join(point_file(&plan.points[i].id));
        let s = tessera_scenario::parse_str(text, &path).map_err(|e| SweepError::Directory(e.to_string()))?;
        if longest.is_none_or(|(b, _)| s.stop.max_iterations > b) {
            longest = Some((s.stop.max_iterations, i));
        }
    }
    let (budget, i) = longest.ok_or_else(|| SweepError::Directory("the sweep has no points".to_string()))?;
    let point = &plan.points[i];
    let seed = plan.tasks.iter().find(|t| t.point == point.id).map(|t| t.seed);
    let scenario_path = dir.join(point_file(&point.id));
    let base_dir = scenario_path.parent().unwrap_or(dir);
    let overrides = Overrides {
        seed,
        max_iterations: Some(PILOT_ITERATIONS.min(budget)),
        ..Overrides::default()
    };
    let registry = tessera_plugins::builtin_registry();
    let loaded = tessera_scenario::load_str(
        &plan.scenarios[i],
        &scenario_path,
        base_dir,
        &overrides,
        &registry,
    )
    .map_err(|e| SweepError::Directory(e.to_string()))?;
    let outcome = pilot(loaded, dir)?;
    let made = outcome.iterations_this_call.max(1);
    let seconds_per_proposal = outcome.wall_time.as_secs_f64() / made as f64;
    Ok(Estimate {
        per_run: Duration::from_secs_f64(seconds_per_proposal * budget as f64),
        budget,
        seconds_per_proposal,
        pilot_iterations: made,
        point: point.id.clone(),
    })
}
