//! Expansion into a channel (paper, Table 4, Figure 4): the leading cell's
//! distance past the mouth and the invaded area beside the paper's.

use super::tables::{ours_pm, pm, stage_table, Aggregate};
use super::verdict::{order, order_comparison, within, Comparison};
use super::Stage;
use crate::rheology::RULES;

/// The paper's Table 4 in [`RULES`] order: (leading-cell distance µm mean,
/// sd; invaded area µm² mean, sd).
pub const PAPER_TABLE4: [[(f64, f64); 2]; 5] = [
    [(23.9, 1.3), (412.0, 194.0)],
    [(20.9, 2.5), (292.0, 4.0)],
    [(150.2, 55.0), (5265.0, 2666.0)],
    [(69.6, 4.5), (3470.0, 111.0)],
    [(15.6, 1.5), (210.0, 82.0)],
];
pub(crate) fn compare(a: &Aggregate, rules: &[&str]) -> Vec<Comparison> {
    let s = Stage::Channel;
    let mut out = Vec::new();
    let keys = [
        (
            "leading-cell distance (µm)",
            "channel_invasion.final_lead_distance",
        ),
        ("invaded area (µm²)", "channel_invasion.final_invaded_area"),
    ];
    for (i, rule) in RULES.iter().enumerate().filter(|(_, r)| rules.contains(r)) {
        for (k, (name, key)) in keys.iter().enumerate() {
            let ours = a.stat(s, rule, key);
            out.push(Comparison {
                stage: s,
                claim: format!("{name}, {rule} (2 combined sd or 10 %)"),
                paper: pm(PAPER_TABLE4[i][k]),
                ours: ours_pm(ours),
                verdict: within(ours, PAPER_TABLE4[i][k]),
            });
        }
    }
    out.push(order_comparison(
        s,
        "order of the rules by leading-cell distance",
        &["random", "shape", "area", "perimeter", "none"],
        order(rules, |r| a.mean(s, r, keys[0].1)),
        rules,
    ));
    out
}

/// The section's table: invasion at the end of the runs.
pub(crate) fn section(a: &Aggregate, rules: &[&str]) -> String {
    stage_table(
        a,
        Stage::Channel,
        rules,
        &[
            (
                "leading-cell distance (µm)",
                "channel_invasion.final_lead_distance",
            ),
            ("invaded area (µm²)", "channel_invasion.final_invaded_area"),
            ("cells past the mouth", "channel_invasion.final_invading_cells"),
            ("N/N_start", "population.final_rel"),
        ],
    )
}
