//! Compression: Table 3 (the Maxwell μ, η and τ_r of five rules × two
//! stiffnesses beside the paper's) and the strain-rate sweep (Figure 3 C–E:
//! μ and η rising with ε̇), with the Table 3 figure.

use super::tables::{md_table, ours_pm, pm};
use super::verdict::{order, order_comparison, within, Comparison, Verdict};
use super::Stage;
use crate::claims::log_slope;
use crate::rheology::{self, RULES};
use tessera_report::chart::{fmt_sig, Chart, Series};

pub(crate) fn compare_table3(entries: &[rheology::Table3Entry]) -> Vec<Comparison> {
    let mut out = Vec::new();
    let names = ["μ (pN/nm)", "η (nN·Iter/nm)", "τ_r (Iter)"];
    for e in entries {
        let ours = [e.mu, e.eta, e.tau_r];
        for k in 0..3 {
            out.push(Comparison {
                stage: Stage::Table3,
                claim: format!(
                    "{} {}, {} (2 combined sd or 10 %)",
                    names[k],
                    e.rule,
                    if e.half { "half stiffness" } else { "baseline" }
                ),
                paper: pm((e.paper[k].mean, e.paper[k].sd)),
                ours: ours_pm(ours[k]),
                verdict: within(ours[k], (e.paper[k].mean, e.paper[k].sd)),
            });
        }
    }
    let rules: Vec<&str> = RULES
        .iter()
        .copied()
        .filter(|r| entries.iter().any(|e| e.rule == *r))
        .collect();
    for (k, name) in names.iter().enumerate() {
        let paper_order = order(&RULES, |r| {
            let i = RULES.iter().position(|x| *x == r).unwrap_or(0);
            rheology::PAPER_TABLE3[0][i][k].mean
        })
        .unwrap_or_default();
        let paper_order: Vec<&str> = paper_order.iter().map(String::as_str).collect();
        let ours = order(&rules, |r| {
            entries
                .iter()
                .find(|e| !e.half && e.rule == r)
                .map_or(f64::NAN, |e| [e.mu, e.eta, e.tau_r][k].0)
        });
        out.push(order_comparison(
            Stage::Table3,
            &format!("order of the rules by {name}, baseline"),
            &paper_order,
            ours,
            &rules,
        ));
    }
    let softer: Vec<(String, bool)> = rules
        .iter()
        .filter_map(|r| {
            let base = entries.iter().find(|e| !e.half && e.rule == *r)?;
            let half = entries.iter().find(|e| e.half && e.rule == *r)?;
            (base.mu.0.is_finite() && half.mu.0.is_finite()).then(|| (r.to_string(), half.mu.0 < base.mu.0))
        })
        .collect();
    let paper_softer =
        (0..5).all(|i| rheology::PAPER_TABLE3[1][i][0].mean < rheology::PAPER_TABLE3[0][i][0].mean);
    let lower = softer.iter().filter(|s| s.1).count();
    out.push(Comparison {
        stage: Stage::Table3,
        claim: "half stiffness lowers μ, for every rule".into(),
        paper: if paper_softer {
            "every rule"
        } else {
            "not every rule"
        }
        .into(),
        ours: format!("{lower} of {} rules", softer.len()),
        verdict: Verdict::of_share(!softer.is_empty(), lower, softer.len()),
    });
    out
}
pub(crate) fn compare_sweep(points: &[rheology::SweepPoint]) -> Vec<Comparison> {
    let mut out = Vec::new();
    type Get = fn(&rheology::SweepPoint) -> f64;
    let quantities: [(&str, Get); 2] = [("μ", |p| p.mu.0), ("η", |p| p.eta.0)];
    for (name, get) in quantities {
        let slopes: Vec<(String, f64)> = RULES
            .iter()
            .map(|r| {
                let pts: Vec<(f64, f64)> = points
                    .iter()
                    .filter(|p| p.rule == *r)
                    .map(|p| (p.rate, get(p)))
                    .collect();
                (r.to_string(), log_slope(&pts))
            })
            .filter(|(_, s)| s.is_finite())
            .collect();
        let rising = slopes.iter().filter(|s| s.1 > 0.0).count();
        let text: Vec<String> = slopes
            .iter()
            .map(|(r, s)| format!("{r} {}", fmt_sig(*s, 2)))
            .collect();
        out.push(Comparison {
            stage: Stage::Sweep,
            claim: format!("{name} rises with the strain rate (log-log slope > 0)"),
            paper: "rises, every rule".into(),
            ours: if text.is_empty() {
                "—".into()
            } else {
                format!("slopes: {}", text.join(", "))
            },
            verdict: Verdict::of_share(!slopes.is_empty(), rising, slopes.len()),
        });
    }
    out
}

/// The sweep's section: one row per rule and rate.
pub(crate) fn sweep_section(points: &[rheology::SweepPoint]) -> String {
    let rows: Vec<Vec<String>> = points
        .iter()
        .map(|p| {
            vec![
                p.rule.clone(),
                fmt_sig(p.rate, 3),
                pm(p.mu),
                pm(p.eta),
                pm(p.tau_r),
                format!("{}/{}", p.accepted, p.replicates),
            ]
        })
        .collect();
    md_table(
        &[
            "rule",
            "ε̇ (nm/Iter)",
            "μ (pN/nm)",
            "η (nN·Iter/nm)",
            "τ_r (Iter)",
            "Maxwell accepted",
        ],
        &rows,
    )
}

/// Ours against the paper's Table 3, one point per rule and stiffness.
pub(crate) fn table3_vs_paper(entries: &[rheology::Table3Entry]) -> Option<String> {
    type Get = fn(&rheology::Table3Entry) -> (f64, f64);
    let q: [(&str, usize, Get); 3] = [
        ("μ (pN/nm)", 0, |e| e.mu),
        ("η (nN·Iter/nm)", 1, |e| e.eta),
        ("τ_r (Iter)", 2, |e| e.tau_r),
    ];
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut series = Vec::new();
    for (name, i, get) in &q {
        let mut pts: Vec<(f64, f64)> = entries
            .iter()
            .map(|e| (e.paper[*i].mean, get(e).0))
            .filter(|p| p.0 > 0.0 && p.1 > 0.0 && p.1.is_finite())
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for p in &pts {
            lo = lo.min(p.0.min(p.1));
            hi = hi.max(p.0.max(p.1));
        }
        series.push(Series::new(*name, pts).scatter());
    }
    if !lo.is_finite() {
        return None;
    }
    series.push(
        Series::new("ours = paper", vec![(lo, lo), (hi, hi)])
            .colour("#555555")
            .dashed()
            .no_markers(),
    );
    Some(
        Chart::log_log(
            "Table 3: ours against the paper's",
            "one point per rule and stiffness; on the dashed line ours equals the paper's",
            "the paper's value (in the unit of its quantity, see the legend)",
            "our value (in the unit of its quantity)",
            series,
        )
        .render(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_slope_of_a_power_law() {
        let pts: Vec<(f64, f64)> = [0.5, 2.0, 10.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(-1.0)))
            .collect();
        assert!((log_slope(&pts) + 1.0).abs() < 1e-12);
        assert!(log_slope(&pts[..1]).is_nan());
    }
}
