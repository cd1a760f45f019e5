//! De-mixing and mixing of two cell types (paper, Figure 5): segregation
//! of an initially mixed tissue, interpenetration of an initially
//! segregated one, and which type moves faster.

use super::tables::{num, stage_table, Aggregate};
use super::verdict::{every_rule_beats_none, leader_comparison, order, Comparison, Verdict};
use super::Stage;

pub(crate) fn compare(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let (d, m) = (Stage::Demixing, Stage::Mixing);
    let mut out = Vec::new();
    let s_none = a.mean(d, "none", "sorting.segregation");
    out.push(Comparison {
        stage: d,
        claim: "no death and division: segregation S stays close to 1 (≥ 0.95)".into(),
        paper: "close to 1".into(),
        ours: format!("S = {}", num(s_none)),
        verdict: if s_none.is_nan() {
            Verdict::NotMeasured
        } else {
            Verdict::of(s_none >= 0.95)
        },
    });
    let with_rule: Vec<&str> = rules.iter().copied().filter(|r| *r != "none").collect();
    out.push(every_rule_beats_none(
        d,
        (
            "every rule segregates more than none (lower S)",
            "yes, irrespective of the rule",
        ),
        String::new(),
        s_none,
        &with_rule
            .iter()
            .map(|r| (*r, a.mean(d, r, "sorting.segregation")))
            .collect::<Vec<_>>(),
        |v, none| v < none,
    ));
    out.push(leader_comparison(
        d,
        "among the rules, shape segregates least (highest S)",
        ("shape", "shape; area ≈ perimeter ≈ random"),
        order(&with_rule, |r| a.mean(d, r, "sorting.segregation")),
        &with_rule,
    ));
    let i_none = a.mean(m, "none", "sorting.interface_length");
    out.push(every_rule_beats_none(
        m,
        (
            "every rule interpenetrates more than none (longer interface)",
            "yes",
        ),
        format!("none {} µm; ", num(i_none)),
        i_none,
        &with_rule
            .iter()
            .map(|r| (*r, a.mean(m, r, "sorting.interface_length")))
            .collect::<Vec<_>>(),
        |v, none| v > none,
    ));
    out.push(leader_comparison(
        m,
        "the perimeter rule interpenetrates most",
        ("perimeter", "perimeter"),
        order(&with_rule, |r| a.mean(m, r, "sorting.interface_length")),
        &with_rule,
    ));
    for (stage, name) in [(d, "de-mixing"), (m, "mixing")] {
        let faster: Vec<(&str, f64, f64)> = rules
            .iter()
            .map(|r| {
                (
                    *r,
                    a.mean(stage, r, "sorting.speed.soft"),
                    a.mean(stage, r, "sorting.speed.stiff"),
                )
            })
            .filter(|(_, a, b)| a.is_finite() && b.is_finite())
            .collect();
        let n = faster.iter().filter(|(_, soft, stiff)| soft > stiff).count();
        out.push(Comparison {
            stage,
            claim: format!("{name}: soft cells move faster than stiff ones"),
            paper: "yes".into(),
            ours: format!("soft faster in {n} of {} rules", faster.len()),
            verdict: Verdict::of_share(!faster.is_empty(), n, faster.len()),
        });
    }
    out
}

/// The section's table (de-mixing or mixing): segregation, interface and
/// the speeds of the two types.
pub(crate) fn section(a: &Aggregate, stage: Stage, rules: &[&str]) -> String {
    stage_table(
        a,
        stage,
        rules,
        &[
            ("S start", "start.segregation"),
            ("S final", "sorting.segregation"),
            ("interface start (µm)", "start.interface_length"),
            ("interface final (µm)", "sorting.interface_length"),
            ("stiff : soft", "sorting.type_ratio"),
            ("speed soft (µm/h)", "sorting.speed.soft"),
            ("speed stiff (µm/h)", "sorting.speed.stiff"),
        ],
    )
}
