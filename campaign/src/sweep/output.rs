//! The files a sweep's results go to: `results.csv`, `results.json`,
//! `influence.csv` when two or more parameters vary ([`super::influence`]),
//! a campaign sweep's `claims.csv` and `tradeoffs.csv`
//! ([`super::tradeoffs`]), and a chart per collected value in `charts/` (a
//! line over one parameter — the mean over seeds ± one standard deviation —
//! a heat map of the mean over a grid of two, or, for any other design, a
//! heat map over the value's two most influential parameters).

use super::influence::{self, Influence, INFLUENCE_CSV};
use super::plan::Plan;
use super::results::{by_point, collect, csv_text, Results, CHARTS, RESULTS_CSV, RESULTS_JSON};
use super::tradeoffs;
use super::{Item, SweepError};
use std::path::{Path, PathBuf};
use tessera_report::chart::{Chart, Series, PALETTE};
use tessera_report::heatmap::HeatMap;
use tessera_report::out_dir::create_dir;
use tessera_report::write_atomic;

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
