//! The paper's qualitative claims, each with a criterion fixed before any
//! search, judged from the numbers of a reproduction ([`evaluate`]).
//!
//! The paper's central results are statements about orders and trends ("the
//! size-dependent rules … produce much more fluid tissues", "the energy …
//! saturates", "the leading cell … continuously travels"), not values. Each
//! [`Claim`] quotes the paper, states the criterion that decides it in
//! numbers, shows ours, and holds, fails or could not be measured. The
//! exact values stay in the reproduction's comparisons.
//!
//! The criteria are written here once and are not tuned to a result: a
//! calibration that moves the score moves it by changing the model's numbers,
//! not the criteria. Where the paper's words are vague ("much more",
//! "marginally", "similar"), the criterion names the factor it reads into
//! them; the book's Reproduction page lists every criterion.
//!
//! This module knows only numbers: a run value by stage, rule and key
//! ([`Evidence::values`]), Table 3 and the sweep. It does not depend on the
//! reproduction that produces them.
//!
//! **Architecture invariant:** every claim is evaluated from [`Evidence`]
//! alone, so the same numbers give the same verdicts (tests build evidence
//! by hand and check each criterion at its edge).

mod compression;
mod expansion;
mod homeostasis;
mod sorting;

use crate::rheology::{SweepPoint, Table3Entry};
use serde::Serialize;
use std::fmt::Write as _;
use tessera_report::chart::fmt_sig;

/// How a claim came out.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The criterion is met.
    Holds,
    /// It is not.
    Fails,
    /// The numbers it needs are missing (rules not run, failed runs, too few
    /// sweep rates, fits not accepted).
    NotMeasured,
}

impl Outcome {
    /// The word the report writes.
    pub fn word(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::Fails => "fails",
            Outcome::NotMeasured => "not measured",
        }
    }
    fn of(measured: bool, ok: bool) -> Outcome {
        match (measured, ok) {
            (false, _) => Outcome::NotMeasured,
            (true, true) => Outcome::Holds,
            (true, false) => Outcome::Fails,
        }
    }
}

/// One qualitative claim of the paper and its verdict.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    /// Stable identifier (`H1`, `C5`, …): H homeostasis, C compression,
    /// R the strain-rate sweep, E expansion, S sorting.
    pub id: &'static str,
    /// Stage key of the reproduction it is judged on (`homeostasis`,
    /// `table3`, `sweep`, `channel`, `demixing`, `mixing`).
    pub stage: &'static str,
    /// The paper's words.
    pub paper: &'static str,
    /// The criterion, in numbers.
    pub criterion: &'static str,
    /// Our numbers.
    pub ours: String,
    /// Holds, fails or not measured.
    pub outcome: Outcome,
}

/// The numbers claims are judged on.
pub struct Evidence<'a> {
    /// The rules that were run.
    pub rules: &'a [&'a str],
    /// Every successful replicate's finite value of `key` for `rule` in the
    /// stage with key `stage` (empty if none).
    pub values: &'a dyn Fn(&str, &str, &str) -> Vec<f64>,
    /// Table 3, ours.
    pub table3: &'a [Table3Entry],
    /// The strain-rate sweep, ours.
    pub sweep: &'a [SweepPoint],
}

impl Evidence<'_> {
    /// Mean over the replicates (NaN if none).
    pub(crate) fn mean(&self, stage: &str, rule: &str, key: &str) -> f64 {
        let v = (self.values)(stage, rule, key);
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    }
    /// Whether every one of `rules` was run.
    pub(crate) fn ran(&self, rules: &[&str]) -> bool {
        rules.iter().all(|r| self.rules.contains(r))
    }
    /// The Table 3 entry of `rule` at baseline (`half` false) or half stiffness.
    pub(crate) fn table3(&self, rule: &str, half: bool) -> Option<&Table3Entry> {
        self.table3.iter().find(|e| e.rule == rule && e.half == half)
    }
}

/// Every claim, judged on `ev`, in the paper's order.
pub fn evaluate(ev: &Evidence) -> Vec<Claim> {
    let mut out = homeostasis::claims(ev);
    out.extend(compression::claims(ev));
    out.extend(expansion::claims(ev));
    out.extend(sorting::claims(ev));
    out
}

/// "N of M claims hold (K not measured)".
pub fn score_line(claims: &[Claim]) -> String {
    let holds = claims.iter().filter(|c| c.outcome == Outcome::Holds).count();
    let unmeasured = claims
        .iter()
        .filter(|c| c.outcome == Outcome::NotMeasured)
        .count();
    let mut s = format!("{holds} of {} claims hold", claims.len());
    if unmeasured > 0 {
        let _ = write!(s, " ({unmeasured} not measured)");
    }
    s
}

/// The claims as a Markdown table.
pub fn markdown(claims: &[Claim]) -> String {
    let mut s =
        String::from("| id | stage | the paper | criterion | ours | verdict |\n|---|---|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | **{}** |",
            c.id,
            c.stage,
            c.paper,
            c.criterion,
            c.ours,
            c.outcome.word()
        );
    }
    s
}

/// Every claim with its id, stage, the paper's words and criterion, judged
/// on no evidence (all not measured).
pub fn criteria() -> Vec<Claim> {
    let none = |_: &str, _: &str, _: &str| Vec::new();
    evaluate(&Evidence {
        rules: &[],
        values: &none,
        table3: &[],
        sweep: &[],
    })
}

/// The claims' ids, stages, the paper's words and the criteria, as the
/// book's Reproduction page lists them (no numbers).
pub fn criteria_markdown() -> String {
    let claims = criteria();
    let mut s = String::from("| id | stage | the paper | criterion |\n|---|---|---|---|\n");
    for c in claims {
        let _ = writeln!(s, "| {} | {} | {} | {} |", c.id, c.stage, c.paper, c.criterion);
    }
    s
}

/// A number as the report writes it (4 significant digits, `—` for NaN).
pub(crate) fn n(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else {
        fmt_sig(v, 4)
    }
}

/// "a 1.2, b 3.4": each rule with its value.
pub(crate) fn list(values: &[(&str, f64)]) -> String {
    values
        .iter()
        .map(|(r, v)| format!("{r} {}", n(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The value of each rule by `get`; measured if all are finite.
pub(crate) fn per_rule<'r>(rules: &[&'r str], get: impl Fn(&str) -> f64) -> (Vec<(&'r str, f64)>, bool) {
    let v: Vec<(&str, f64)> = rules.iter().map(|r| (*r, get(r))).collect();
    let finite = !v.is_empty() && v.iter().all(|(_, x)| x.is_finite());
    (v, finite)
}

/// The rules in decreasing order of their values, as "a > b > c".
pub(crate) fn ordered(values: &[(&str, f64)]) -> Vec<String> {
    let mut v = values.to_vec();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    v.into_iter().map(|(r, _)| r.to_string()).collect()
}

/// Least-squares slope of log y against log x over the finite positive points
/// (NaN with fewer than two).
pub(crate) fn log_slope(points: &[(f64, f64)]) -> f64 {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return f64::NAN;
    }
    let k = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / k,
        p.iter().map(|q| q.1).sum::<f64>() / k,
    );
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    sxy / sxx
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// Evidence from a map (stage, rule, key) → values.
    pub(crate) struct Fixture {
        pub(crate) map: BTreeMap<(String, String, String), Vec<f64>>,
        pub(crate) table3: Vec<Table3Entry>,
        pub(crate) sweep: Vec<SweepPoint>,
    }

    pub(crate) const ALL: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];

    impl Fixture {
        pub(crate) fn new() -> Fixture {
            Fixture {
                map: BTreeMap::new(),
                table3: Vec::new(),
                sweep: Vec::new(),
            }
        }
        pub(crate) fn set(&mut self, stage: &str, key: &str, values: &[(&str, f64)]) {
            for (r, v) in values {
                self.map
                    .insert((stage.into(), r.to_string(), key.into()), vec![*v]);
            }
        }
        pub(crate) fn claims(&self) -> Vec<Claim> {
            let get = |s: &str, r: &str, k: &str| {
                self.map
                    .get(&(s.to_string(), r.to_string(), k.to_string()))
                    .cloned()
                    .unwrap_or_default()
            };
            evaluate(&Evidence {
                rules: &ALL,
                values: &get,
                table3: &self.table3,
                sweep: &self.sweep,
            })
        }
        pub(crate) fn outcome(&self, id: &str) -> Outcome {
            let c = self.claims();
            c.iter()
                .find(|c| c.id == id)
                .map(|c| c.outcome)
                .unwrap_or_else(|| panic!("no claim {id}"))
        }
    }

    #[test]
    fn ids_are_unique_and_empty_evidence_measures_nothing() {
        let claims = Fixture::new().claims();
        let mut ids: Vec<&str> = claims.iter().map(|c| c.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), claims.len());
        assert!(claims.len() >= 25, "{}", claims.len());
        assert!(
            claims.iter().all(|c| c.outcome == Outcome::NotMeasured),
            "{claims:#?}"
        );
        assert_eq!(
            score_line(&claims),
            format!(
                "0 of {} claims hold ({} not measured)",
                claims.len(),
                claims.len()
            )
        );
        let md = markdown(&claims);
        assert_eq!(md.lines().count(), claims.len() + 2);
    }

    /// The book's Reproduction page lists every claim with its criterion as
    /// the code has it; `TESSERA_UPDATE_BOOK=1` rewrites the table between
    /// its markers.
    #[test]
    fn the_book_lists_every_criterion() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../book/src/reproduction.md");
        let text = std::fs::read_to_string(&path).unwrap();
        let (begin, end) = ("<!-- claims:begin -->\n", "<!-- claims:end -->");
        let (a, b) = (
            text.find(begin).expect("begin marker"),
            text.find(end).expect("end marker"),
        );
        let want = criteria_markdown();
        let have = &text[a + begin.len()..b];
        if std::env::var_os("TESSERA_UPDATE_BOOK").is_some() {
            let new = format!("{}{want}{}", &text[..a + begin.len()], &text[b..]);
            std::fs::write(&path, new).unwrap();
        } else {
            assert_eq!(
                have, want,
                "book/src/reproduction.md is stale: TESSERA_UPDATE_BOOK=1 cargo test -p tessera-campaign"
            );
        }
    }

    #[test]
    fn slopes_of_known_lines() {
        // y = 3 x²: slope 2 on log–log axes; one point or a NaN is dropped.
        let pts: Vec<(f64, f64)> = [0.5, 1.0, 2.0, 8.0].iter().map(|&x| (x, 3.0 * x * x)).collect();
        assert!((log_slope(&pts) - 2.0).abs() < 1e-12);
        assert!(log_slope(&pts[..1]).is_nan());
        assert!(log_slope(&[(1.0, 2.0), (2.0, f64::NAN)]).is_nan());
    }
}
