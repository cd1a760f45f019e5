//! The results of a sweep, read from its run directories only — so they are
//! the same bytes whatever executor made them, with how many workers, in
//! whatever order: `results.csv` (one row per task, in task order),
//! `results.json`, `influence.csv` when two or more parameters vary
//! ([`influence`]), and a chart per collected value in `charts/` (a line over
//! one parameter — the mean over seeds ± one standard deviation — a heat map
//! of the mean over a grid of two, or, for any other design, a heat map over
//! the value's two most influential parameters); a campaign sweep adds
//! `claims.csv` and `tradeoffs.csv` ([`tradeoffs`]).

use super::influence::{self, Influence, INFLUENCE_CSV};
use super::local::is_finished;
use super::plan::Plan;
use super::tradeoffs;
use super::{Item, SweepError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tessera_report::chart::{Chart, Series, PALETTE};
use tessera_report::files;
use tessera_report::heatmap::HeatMap;
use tessera_report::out_dir::create_dir;
use tessera_report::write_atomic;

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

/// Collect the results of the sweep in `dir` and write `results.csv`,
/// `results.json` and the charts; returns the results and the charts written.
pub fn write_results(plan: &Plan, dir: &Path) -> Result<(Results, Vec<PathBuf>), SweepError> {
    let r = collect(plan, dir);
    write_atomic(&dir.join(RESULTS_CSV), csv_text(&r).as_bytes())?;
    let mut json = serde_json::to_string_pretty(&r).unwrap_or_default();
    json.push('\n');
    write_atomic(&dir.join(RESULTS_JSON), json.as_bytes())?;
    if plan.campaign {
        let claims = tradeoffs::read(plan, dir);
        write_atomic(
            &dir.join(tradeoffs::CLAIMS_CSV),
            tradeoffs::claims_csv(&claims).as_bytes(),
        )?;
        let pairs = tradeoffs::pairs(&claims);
        write_atomic(
            &dir.join(tradeoffs::TRADEOFFS_CSV),
            tradeoffs::tradeoffs_csv(&pairs).as_bytes(),
        )?;
    }
    let rows = influence::influence(plan, &r);
    if plan.parameters.len() >= 2 {
        write_atomic(&dir.join(INFLUENCE_CSV), influence::csv_text(&rows).as_bytes())?;
    }
    let mut charts = Vec::new();
    for (k, name) in r.collect.iter().enumerate() {
        let Some(svg) = chart(plan, &r, k, &rows) else {
            continue;
        };
        let charts_dir = dir.join(CHARTS);
        create_dir(&charts_dir)?;
        let file: String = name
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let path = charts_dir.join(format!("{file}.svg"));
        write_atomic(&path, svg.as_bytes())?;
        charts.push(path);
    }
    Ok((r, charts))
}

/// Mean and sample standard deviation (0 for one value).
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = if v.len() > 1 {
        v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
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

/// The chart of value `k`: a line over one parameter, a heat map over a grid
/// of two, otherwise the heat map over the value's two most influential
/// parameters ([`influence::map`]).
fn chart(plan: &Plan, r: &Results, k: usize, rows: &[Influence]) -> Option<String> {
    let name = &r.collect[k];
    let groups = by_point(plan, r, k);
    let seeds = plan.tasks.len() / plan.points.len().max(1);
    let subtitle = format!(
        "sweep {} · {} points × {seeds} seeds",
        plan.name,
        plan.points.len()
    );
    match plan.parameters.len() {
        1 => {
            let mut pts: Vec<(f64, f64, f64)> = groups
                .iter()
                .filter(|g| !g.1.is_empty())
                .filter_map(|(x, v)| match x[0] {
                    Item::Number(x) => {
                        let (m, s) = mean_sd(v);
                        Some((x, m, s))
                    }
                    Item::Name(_) => None,
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let log_x = xs.first().is_some_and(|&a| a > 0.0)
                && xs.last().zip(xs.first()).is_some_and(|(b, a)| b / a >= 20.0);
            let mut series = vec![
                Series::new("mean over seeds", pts.iter().map(|p| (p.0, p.1)).collect())
                    .colour(PALETTE[0])
                    .every_marker(),
            ];
            if seeds > 1 {
                // One legend entry for the two dashed lines of the spread.
                series.push(Series::key("mean ± 1 sd").colour(PALETTE[0]).dashed().width(1.0));
                for sign in [1.0, -1.0] {
                    series.push(
                        Series::new("", pts.iter().map(|p| (p.0, p.1 + sign * p.2)).collect())
                            .colour(PALETTE[0])
                            .dashed()
                            .width(1.0)
                            .no_markers(),
                    );
                }
            }
            Some(
                Chart {
                    title: format!("{name} over {}", plan.parameters[0]),
                    subtitle,
                    x_label: plan.parameters[0].clone(),
                    y_label: name.clone(),
                    log_x,
                    series,
                    ..Chart::default()
                }
                .render(),
            )
        }
        2 if plan.grid => {
            let mut xs: Vec<Item> = Vec::new();
            let mut ys: Vec<Item> = Vec::new();
            for p in &plan.points {
                if !xs.contains(&p.values[1]) {
                    xs.push(p.values[1].clone());
                }
                if !ys.contains(&p.values[0]) {
                    ys.push(p.values[0].clone());
                }
            }
            let mut cells = vec![vec![None; xs.len()]; ys.len()];
            for (values, v) in &groups {
                let (Some(i), Some(j)) = (
                    ys.iter().position(|y| *y == values[0]),
                    xs.iter().position(|x| *x == values[1]),
                ) else {
                    continue;
                };
                if !v.is_empty() {
                    cells[i][j] = Some(mean_sd(v).0);
                }
            }
            Some(
                HeatMap {
                    title: format!("{name}, mean over seeds"),
                    subtitle,
                    x_label: plan.parameters[1].clone(),
                    y_label: plan.parameters[0].clone(),
                    value_label: name.clone(),
                    x_ticks: xs.iter().map(Item::to_string).collect(),
                    y_ticks: ys.iter().map(Item::to_string).collect(),
                    cells,
                }
                .render(),
            )
        }
        _ => influence::map(plan, r, k, rows).map(|m| m.render()),
    }
}
