//! How a comparison with the paper comes out ([`Verdict`]) and the kinds of
//! comparison the stages make: an order of the rules, a leader, every rule
//! against none, a value within the paper's spread.

use super::tables::num;
use super::Stage;
use serde::Serialize;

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
    pub(crate) fn word(self) -> &'static str {
        match self {
            Verdict::Agree => "agree",
            Verdict::Partly => "partly",
            Verdict::Disagree => "disagree",
            Verdict::NotMeasured => "not measured",
        }
    }
    pub(crate) fn of(ok: bool) -> Verdict {
        if ok {
            Verdict::Agree
        } else {
            Verdict::Disagree
        }
    }
    /// For "every rule …": agree if all `total` cases hold, partly if some
    /// do, disagree if none; not measured unless `measured`.
    pub(crate) fn of_share(measured: bool, holds: usize, total: usize) -> Verdict {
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

/// The rules ordered by `value`, largest first, as "a > b > c"; `None` if
/// any value is missing.
pub(crate) fn order(rules: &[&str], value: impl Fn(&str) -> f64) -> Option<Vec<String>> {
    let mut v: Vec<(String, f64)> = rules.iter().map(|r| (r.to_string(), value(r))).collect();
    if v.iter().any(|(_, x)| !x.is_finite()) {
        return None;
    }
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    Some(v.into_iter().map(|(r, _)| r).collect())
}

/// The paper's order restricted to the rules run.
pub(crate) fn present(paper: &[&str], rules: &[&str]) -> Vec<String> {
    paper
        .iter()
        .filter(|r| rules.contains(r))
        .map(|r| r.to_string())
        .collect()
}
/// "Every rule … more than none": `(claim, paper)`, each rule's value
/// against none's by `beats(value, none)`, agreeing by share; `ours` lists
/// the values after `prefix`.
pub(crate) fn every_rule_beats_none(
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

/// "`leader` comes first": `ours` is the rules in decreasing order of the
/// measured value; not measured if nothing was measured or `leader` did not run.
/// `paper` is (the expected leader, the paper's statement as shown).
pub(crate) fn leader_comparison(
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

pub(crate) fn order_comparison(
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

/// Ours agrees with a paper value `mean ± sd` when the difference is within
/// two combined standard deviations or 10 % of the paper's mean.
pub(crate) fn within(ours: (f64, f64), paper: (f64, f64)) -> Verdict {
    if !ours.0.is_finite() {
        return Verdict::NotMeasured;
    }
    let sd = (ours.1.powi(2) + paper.1.powi(2)).sqrt();
    Verdict::of((ours.0 - paper.0).abs() <= (2.0 * sd).max(0.1 * paper.0.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
