//! The results of a sweep, read from its run directories only — so they are
//! the same bytes whatever executor made them, with how many workers, in
//! whatever order: the rows of `results.csv` and `results.json`
//! ([`collect`], [`csv_text`]); [`super::output`] writes them with the
//! influence table and the charts.

use super::local::is_finished;
use super::plan::Plan;
use super::Item;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use tessera_report::files;

/// The results' file names in the sweep directory.
pub const RESULTS_CSV: &str = "results.csv";
/// See [`RESULTS_CSV`].
pub const RESULTS_JSON: &str = "results.json";
/// The charts' directory.
pub const CHARTS: &str = "charts";

/// One run's row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// The point's id.
    pub point: String,
    /// The seed.
    pub seed: u64,
    /// The varied parameters' values, in plan order.
    pub parameters: Vec<Item>,
    /// The collected values, in plan order (`None`: the run has no such number).
    pub values: Vec<Option<f64>>,
    /// `done`, `plugin_failed` (finished, but a plugin failed), `incomplete`
    /// (started, not finished: failed, cancelled or killed) or `not_run`.
    pub status: String,
    /// `summary.json`'s `stop_reason` of a finished run, else empty.
    pub stop_reason: String,
}

/// Every row of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Results {
    /// The sweep's name.
    pub sweep: String,
    /// The varied parameters.
    pub parameters: Vec<String>,
    /// The collected values.
    pub collect: Vec<String>,
    /// One row per task, in task order.
    pub runs: Vec<Row>,
}

impl Results {
    /// How many runs are not `done`.
    pub fn unfinished(&self) -> usize {
        self.runs.iter().filter(|r| r.status != "done").count()
    }
}

/// The number at `path` of a `summary.json` document: a top-level field,
/// `stats.<counter>` or `observers.<observer>.<key>` (keys may hold dots).
fn lookup(summary: &serde_json::Value, path: &str) -> Option<f64> {
    let v = if let Some(rest) = path.strip_prefix("observers.") {
        let (name, key) = rest.split_once('.')?;
        summary.get("observers")?.get(name)?.get(key)?
    } else if let Some(counter) = path.strip_prefix("stats.") {
        summary.get("stats")?.get(counter)?
    } else {
        summary.get(path)?
    };
    v.as_f64()
}

/// Read the results of the sweep in `dir`.
pub fn collect(plan: &Plan, dir: &Path) -> Results {
    let values_of: BTreeMap<&str, &[Item]> = plan
        .points
        .iter()
        .map(|p| (p.id.as_str(), p.values.as_slice()))
        .collect();
    let runs = plan
        .tasks
        .iter()
        .map(|t| {
            let rd = dir.join(&t.run_dir);
            let file = if plan.campaign {
                crate::reproduce::REPORT_JSON
            } else {
                files::SUMMARY
            };
            let summary: Option<serde_json::Value> = is_finished(&rd)
                .then(|| std::fs::read_to_string(rd.join(file)).ok())
                .flatten()
                .and_then(|s| serde_json::from_str(&s).ok());
            let (status, stop_reason, values) = match &summary {
                Some(s) => {
                    let reason = s
                        .get("stop_reason")
                        .and_then(|r| r.as_str())
                        .unwrap_or("")
                        .to_string();
                    let status = if s.get("failure").is_some() {
                        "plugin_failed"
                    } else {
                        "done"
                    };
                    let values = plan
                        .collect
                        .iter()
                        .map(|c| {
                            if plan.campaign {
                                super::campaign::lookup(s, c)
                            } else {
                                lookup(s, c)
                            }
                        })
                        .collect();
                    (status, reason, values)
                }
                None => {
                    let status = if rd.exists() { "incomplete" } else { "not_run" };
                    (status, String::new(), vec![None; plan.collect.len()])
                }
            };
            Row {
                point: t.point.clone(),
                seed: t.seed,
                parameters: values_of
                    .get(t.point.as_str())
                    .map(|v| v.to_vec())
                    .unwrap_or_default(),
                values,
                status: status.to_string(),
                stop_reason,
            }
        })
        .collect();
    Results {
        sweep: plan.name.clone(),
        parameters: plan.parameters.clone(),
        collect: plan.collect.clone(),
        runs,
    }
}

pub(super) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The `results.csv` text: `point,seed`, the parameters, the values,
/// `status,stop_reason`; numbers in the shortest form that reads back exactly,
/// an empty cell for a missing value.
pub fn csv_text(r: &Results) -> String {
    let mut header = vec!["point".to_string(), "seed".to_string()];
    header.extend(r.parameters.iter().map(|p| csv_field(p)));
    header.extend(r.collect.iter().map(|c| csv_field(c)));
    header.extend(["status".to_string(), "stop_reason".to_string()]);
    let mut out = header.join(",");
    out.push('\n');
    for row in &r.runs {
        let mut cells = vec![row.point.clone(), row.seed.to_string()];
        cells.extend(row.parameters.iter().map(|p| csv_field(&p.to_string())));
        cells.extend(
            row.values
                .iter()
                .map(|v| v.map_or(String::new(), |x| format!("{x}"))),
        );
        cells.extend([row.status.clone(), row.stop_reason.clone()]);
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The finished values of value `k`, grouped by point (in point order).
pub(super) fn by_point(plan: &Plan, r: &Results, k: usize) -> Vec<(Vec<Item>, Vec<f64>)> {
    plan.points
        .iter()
        .map(|p| {
            let v: Vec<f64> = r
                .runs
                .iter()
                .filter(|row| row.point == p.id && row.status == "done")
                .filter_map(|row| row.values[k])
                .collect();
            (p.values.clone(), v)
        })
        .collect()
}
