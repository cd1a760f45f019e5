//! Homeostasis (paper, Figure 2): the population band, turnover, speed and
//! the MSD's diffusivity and exponent under the five rules.

use super::tables::{md_table, num, stage_table, Aggregate};
use super::verdict::{leader_comparison, order, order_comparison, Comparison, Verdict};
use super::Stage;

pub(crate) fn compare(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let s = Stage::Homeostasis;
    let lo: Vec<f64> = rules.iter().map(|r| a.mean(s, r, "population.min_rel")).collect();
    let hi: Vec<f64> = rules.iter().map(|r| a.mean(s, r, "population.max_rel")).collect();
    let band = if lo.iter().chain(&hi).any(|v| v.is_nan()) {
        Verdict::NotMeasured
    } else {
        Verdict::of(lo.iter().all(|&v| v >= 0.9) && hi.iter().all(|&v| v <= 1.1))
    };
    let lo_min = lo.iter().copied().fold(f64::INFINITY, f64::min);
    let hi_max = hi.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut out = vec![Comparison {
        stage: s,
        claim: "every rule stays within ±10 % of N_start".into(),
        paper: "yes".into(),
        ours: format!("N/N_start {} – {} over all rules", num(lo_min), num(hi_max)),
        verdict: band,
    }];
    let with_turnover: Vec<&str> = rules.iter().copied().filter(|r| *r != "none").collect();
    out.push(order_comparison(
        s,
        "turnover (deaths + divisions) / N_start",
        &["perimeter", "area", "random", "shape"],
        order(&with_turnover, |r| a.mean(s, r, "population.turnover")),
        rules,
    ));
    out.push(order_comparison(
        s,
        "mean speed (paper: perimeter ≈ area > random > shape > none)",
        &["perimeter", "area", "random", "shape", "none"],
        order(rules, |r| a.mean(s, r, "speed.mean")),
        rules,
    ));
    out.push(leader_comparison(
        s,
        "highest diffusivity K_α (mean over the windows)",
        ("random", "random"),
        order(rules, |r| a.msd_mean(r, "K_alpha")),
        rules,
    ));
    let alphas: Vec<f64> = rules
        .iter()
        .flat_map(|r| (1..=4).map(move |k| (r, k)))
        .map(|(r, k)| a.mean(s, r, &format!("msd.window{k}.alpha")))
        .filter(|v| v.is_finite())
        .collect();
    let (amin, amax) = alphas
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    out.push(Comparison {
        stage: s,
        claim: "sub-diffusion, α < 1, for every rule and window".into(),
        paper: "α < 1".into(),
        ours: if alphas.is_empty() {
            "—".into()
        } else {
            format!("α {} – {} ({} fits)", num(amin), num(amax), alphas.len())
        },
        verdict: if alphas.is_empty() {
            Verdict::NotMeasured
        } else {
            Verdict::of(amax < 1.0)
        },
    });
    out
}

/// The section's tables: population and speed, then the MSD fits.
pub(crate) fn section(a: &Aggregate, rules: &[&str]) -> String {
    let stage = Stage::Homeostasis;
    let mut t = stage_table(
        a,
        stage,
        rules,
        &[
            ("N/N_start min", "population.min_rel"),
            ("N/N_start max", "population.max_rel"),
            ("deaths", "population.deaths"),
            ("divisions", "population.divisions"),
            ("turnover", "population.turnover"),
            ("speed (µm/h)", "speed.mean"),
        ],
    );
    t.push_str("\nMSD fits, mean over the replicates, windows 1–4:\n\n");
    let rows: Vec<Vec<String>> = rules
        .iter()
        .map(|r| {
            let w = |q: &str| {
                (1..=4)
                    .map(|k| num(a.mean(stage, r, &format!("msd.window{k}.{q}"))))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            vec![r.to_string(), w("K_alpha"), w("alpha")]
        })
        .collect();
    t.push_str(&md_table(&["rule", "K_α (µm²/h^α)", "α"], &rows));
    t
}
