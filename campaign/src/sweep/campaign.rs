//! A sweep over a campaign: each point is a whole reproduction of the paper
//! (`tessera reproduce`, usually [`Mode::Screen`]) with the point's values
//! applied to every scenario of the set ([`crate::edits`]), scored
//! by the paper's claims. The sweep file names `campaign: Reproduce(...)`
//! instead of a `base` scenario (`sweeps/calibration_screen.ron`); the
//! collected values are read from each point's `report.json`:
//! `claims.held`, `claims.failed`, `claims.not_measured`, `claims.<id>`
//! (1 holds, 0 fails, empty if not measured) and `runs.failed`.
//!
//! A point's file `points/<id>.ron` is its reproduction, written
//! `Reproduce(mode: …, replicates: …, scenarios: "<abs>", set: [...])`; its
//! run directory is the reproduction's output directory.

use super::file::{Campaign, CampaignMode, Item, SweepFile};
use crate::claims;
use crate::one_run::RunStatus;
use crate::reproduce::{self, Config, Edit, Mode};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What a campaign sweep collects besides `claims.<id>`.
pub const CAMPAIGN_VALUES: &[&str] = &[
    "claims.held",
    "claims.failed",
    "claims.not_measured",
    "runs.failed",
];

/// The reproduction of one point (`points/<id>.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Reproduce", deny_unknown_fields)]
pub struct CampaignPoint {
    /// How much of the paper's set.
    pub mode: CampaignMode,
    /// Replicates of every stage (the sweep stage's too).
    pub replicates: u64,
    /// The shipped scenarios' directory (absolute).
    pub scenarios: String,
    /// `(path, value)` edits, the sweep's `set` then the point's values.
    pub set: Vec<(String, String)>,
}

impl CampaignMode {
    /// The reproduction's mode.
    pub fn mode(self) -> Mode {
        match self {
            CampaignMode::Full => Mode::Full,
            CampaignMode::Quick => Mode::Quick,
            CampaignMode::Screen => Mode::Screen,
            CampaignMode::Tiny => Mode::Tiny,
        }
    }
    fn flag(self) -> Option<&'static str> {
        match self {
            CampaignMode::Full => None,
            CampaignMode::Quick => Some("--quick"),
            CampaignMode::Screen => Some("--screen"),
            CampaignMode::Tiny => Some("--tiny"),
        }
    }
}

impl CampaignPoint {
    /// The edits.
    pub fn edits(&self) -> Vec<Edit> {
        self.set
            .iter()
            .map(|(path, value)| Edit {
                path: path.clone(),
                value: value.clone(),
            })
            .collect()
    }

    /// The reproduction's configuration, writing into `out` (one run at a
    /// time: the sweep runs its points in parallel).
    pub fn config(&self, out: &Path) -> Config {
        let mut cfg = Config::new(&self.scenarios, out, self.mode.mode());
        cfg.replicates = self.replicates;
        cfg.sweep_replicates = self.replicates;
        cfg.jobs = Some(1);
        cfg.force = true;
        cfg.reuse = true;
        cfg.edits = self.edits();
        cfg
    }

    /// The `tessera reproduce` command line of the point (without the program).
    pub fn args(&self, out: &Path) -> Vec<String> {
        let mut a = vec!["reproduce".to_string()];
        a.extend(self.mode.flag().map(String::from));
        a.extend([
            "--scenarios".into(),
            self.scenarios.clone(),
            "--replicates".into(),
            self.replicates.to_string(),
            "--jobs".into(),
            "1".into(),
        ]);
        for e in self.edits() {
            a.push("--set".into());
            a.push(e.arg());
        }
        a.extend([
            "--out".into(),
            out.display().to_string(),
            "--force".into(),
            "--reuse".into(),
        ]);
        a
    }
}

/// The campaign's settings: mode, replicates, scenario directory (resolved
/// against the sweep file's directory).
pub(super) fn settings(c: &Campaign, sweep_dir: &Path) -> (CampaignMode, u64, std::path::PathBuf) {
    let Campaign::Reproduce {
        mode,
        replicates,
        scenarios,
    } = c;
    let dir = sweep_dir.join(scenarios);
    let dir = std::fs::canonicalize(&dir).unwrap_or(dir);
    (*mode, *replicates, dir)
}

/// The edits of one point: the sweep's `set`, then the varied values.
pub(super) fn point_edits(sweep: &SweepFile, values: &[Item]) -> Vec<Edit> {
    let mut edits: Vec<Edit> = sweep
        .set
        .iter()
        .map(|(k, v)| Edit {
            path: k.clone(),
            value: v.to_string(),
        })
        .collect();
    for (v, x) in sweep.vary.iter().zip(values) {
        edits.push(Edit {
            path: v.path.clone(),
            value: x.to_string(),
        });
    }
    edits
}

/// The problems of a reproduction with these edits (every scenario of the
/// set loaded and resolved with them), one per line.
pub(super) fn problems(
    mode: CampaignMode,
    replicates: u64,
    scenarios: &Path,
    edits: Vec<Edit>,
) -> Vec<String> {
    let mut cfg = Config::new(scenarios, "/nonexistent", mode.mode());
    cfg.replicates = replicates;
    cfg.sweep_replicates = replicates;
    cfg.edits = edits;
    reproduce::check(&cfg)
}

/// What became of one point's reproduction in `rd`: reused if its
/// `report.json` is there and every finished run of it still has its start
/// state (the reuse rule, [`reproduce::changed_start_states`]; a state file
/// regenerated since is run again, the other runs are reused and the report
/// is written again); an interrupted reproduction keeps its finished runs,
/// and the next call finishes it.
pub(super) fn run_point(text: &str, rd: &Path, interrupt: &tessera_runner::Interrupt) -> RunStatus {
    let body: String = text
        .lines()
        .filter(|l| !l.starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let point: CampaignPoint = match ron::from_str(&body) {
        Ok(p) => p,
        Err(e) => return RunStatus::Failed(format!("the point file: {e}")),
    };
    let mut cfg = point.config(rd);
    cfg.interrupt = interrupt.clone();
    if rd.join(reproduce::REPORT_JSON).is_file() {
        match reproduce::changed_start_states(&cfg) {
            Ok(changed) if changed.is_empty() => return RunStatus::Reused,
            Ok(changed) => tracing::warn!(
                point = %rd.display(),
                runs = changed.len(),
                "the finished point's start states changed ({}): reproducing it again, \
                 its other runs reused",
                changed.join("; ")
            ),
            Err(e) => {
                tracing::warn!(point = %rd.display(), "cannot plan the finished point ({e}): kept as it is");
                return RunStatus::Reused;
            }
        }
    }
    match reproduce::reproduce(&cfg, |_| {}) {
        Ok(_) => RunStatus::Ran,
        Err(reproduce::ReproduceError::Interrupted { .. }) => RunStatus::Interrupted,
        Err(e) => RunStatus::Failed(e.to_string()),
    }
}

/// The number at `path` of a `report.json` document (see the module).
pub(super) fn lookup(report: &serde_json::Value, path: &str) -> Option<f64> {
    let claims = report.get("claims")?.as_array()?;
    let count = |word: &str| {
        claims
            .iter()
            .filter(|c| c.get("outcome").and_then(|o| o.as_str()) == Some(word))
            .count() as f64
    };
    match path {
        "claims.held" => Some(count("holds")),
        "claims.failed" => Some(count("fails")),
        "claims.not_measured" => Some(count("not_measured")),
        "runs.failed" => Some(
            report
                .get("runs")?
                .as_array()?
                .iter()
                .filter(|r| r.get("error").is_some_and(|e| !e.is_null()))
                .count() as f64,
        ),
        _ => {
            let id = path.strip_prefix("claims.")?;
            let c = claims
                .iter()
                .find(|c| c.get("id").and_then(|i| i.as_str()) == Some(id))?;
            match c.get("outcome")?.as_str()? {
                "holds" => Some(1.0),
                "fails" => Some(0.0),
                _ => None,
            }
        }
    }
}

/// Why `c` is not a value a campaign sweep collects, if it is not.
pub(super) fn bad_collect(c: &str) -> Option<String> {
    if CAMPAIGN_VALUES.contains(&c) {
        return None;
    }
    let ids: Vec<&str> = claims::criteria().iter().map(|c| c.id).collect();
    if c.strip_prefix("claims.").is_some_and(|id| ids.contains(&id)) {
        return None;
    }
    let mut valid: Vec<String> = CAMPAIGN_VALUES.iter().map(|v| format!("`{v}`")).collect();
    valid.push(format!("`claims.<id>` (ids: {})", ids.join(", ")));
    Some(format!(
        "`{c}` is not a value of a reproduction's report.json; valid: {}",
        valid.join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_values_count_the_outcomes() {
        let report: serde_json::Value = serde_json::from_str(
            r#"{"claims": [{"id": "H1", "outcome": "holds"}, {"id": "C5", "outcome": "fails"},
                           {"id": "R1", "outcome": "not_measured"}, {"id": "C1", "outcome": "holds"}],
                "runs": [{"error": null}, {"error": "boom"}]}"#,
        )
        .unwrap();
        assert_eq!(lookup(&report, "claims.held"), Some(2.0));
        assert_eq!(lookup(&report, "claims.failed"), Some(1.0));
        assert_eq!(lookup(&report, "claims.not_measured"), Some(1.0));
        assert_eq!(lookup(&report, "claims.H1"), Some(1.0));
        assert_eq!(lookup(&report, "claims.C5"), Some(0.0));
        assert_eq!(lookup(&report, "claims.R1"), None);
        assert_eq!(lookup(&report, "runs.failed"), Some(1.0));
        assert!(bad_collect("claims.C5").is_none());
        let e = bad_collect("claims.C55").unwrap();
        assert!(e.contains("`claims.held`") && e.contains("H1"), "{e}");
    }
}
