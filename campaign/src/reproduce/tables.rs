//! The runs aggregated per stage and rule ([`Aggregate`]: mean ± sd over
//! the successful replicates), numbers as the report writes them, and the
//! Markdown tables of the report.

use super::{RunRecord, Stage};
use crate::rheology::mean_sd;
use std::fmt::Write as _;
use tessera_report::chart::fmt_sig;

pub(crate) struct Aggregate<'a> {
    pub(crate) runs: &'a [RunRecord],
}

impl Aggregate<'_> {
    /// Mean and sd over the successful replicates of `rule` in `stage`.
    pub(crate) fn stat(&self, stage: Stage, rule: &str, key: &str) -> (f64, f64) {
        let v: Vec<f64> = self
            .runs
            .iter()
            .filter(|r| r.stage == stage && r.rule == rule && r.error.is_none())
            .filter_map(|r| r.values.get(key).copied())
            .filter(|v| v.is_finite())
            .collect();
        mean_sd(&v)
    }
    pub(crate) fn mean(&self, stage: Stage, rule: &str, key: &str) -> f64 {
        self.stat(stage, rule, key).0
    }
    /// The mean over the four MSD windows of `window<k>.<q>` (`k` = 1 … 4, as the
    /// `msd` observer numbers them).
    pub(crate) fn msd_mean(&self, rule: &str, q: &str) -> f64 {
        let v: Vec<f64> = (1..=4)
            .map(|k| self.mean(Stage::Homeostasis, rule, &format!("msd.window{k}.{q}")))
            .filter(|v| v.is_finite())
            .collect();
        mean_sd(&v).0
    }
    pub(crate) fn replicates(&self, stage: Stage, rule: &str) -> (usize, usize) {
        let all: Vec<&RunRecord> = self
            .runs
            .iter()
            .filter(|r| r.stage == stage && r.rule == rule)
            .collect();
        (all.iter().filter(|r| r.error.is_none()).count(), all.len())
    }
}

pub(crate) fn pm(v: (f64, f64)) -> String {
    if v.0.is_nan() {
        "—".into()
    } else {
        format!("{} ± {}", fmt_sig(v.0, 4), fmt_sig(v.1, 2))
    }
}

/// Ours: the sd only when there is one (more than one replicate).
pub(crate) fn ours_pm(v: (f64, f64)) -> String {
    if v.1 == 0.0 {
        num(v.0)
    } else {
        pm(v)
    }
}

pub(crate) fn num(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else {
        fmt_sig(v, 4)
    }
}

pub(crate) fn md_table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", header.join(" | "), "---|".repeat(header.len()));
    for r in rows {
        let _ = writeln!(s, "| {} |", r.join(" | "));
    }
    s
}

pub(crate) fn stage_table(a: &Aggregate, stage: Stage, rules: &[&str], cols: &[(&str, &str)]) -> String {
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
