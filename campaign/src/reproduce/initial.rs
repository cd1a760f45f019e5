//! The initial optimisation (paper, "Initial Setup", Figure 1): the
//! interior cells' means and kurtoses beside the paper's.

use super::tables::{ours_pm, stage_table, Aggregate};
use super::verdict::{Comparison, Verdict};
use super::Stage;
use tessera_report::chart::fmt_sig;

/// The paper's initial optimisation: (quantity, mean, kurtosis).
pub const PAPER_INITIAL: [(&str, f64, f64); 3] = [
    ("area", 105.7, 17.46),
    ("perimeter", 44.11, 5.31),
    ("shape", 4.297, 3.46),
];
/// A mean agrees within this relative difference.
pub const MEAN_TOLERANCE: f64 = 0.05;
/// A kurtosis agrees within this relative difference.
pub const KURTOSIS_TOLERANCE: f64 = 0.25;
pub(crate) fn compare(a: &Aggregate) -> Vec<Comparison> {
    let mut out = Vec::new();
    for (q, mean, kurt) in PAPER_INITIAL {
        for (what, paper, tol) in [
            ("mean", mean, MEAN_TOLERANCE),
            ("kurtosis", kurt, KURTOSIS_TOLERANCE),
        ] {
            let ours = a.stat(
                Stage::Initial,
                "none",
                &format!("shape_statistics.interior.{q}.{what}"),
            );
            out.push(Comparison {
                stage: Stage::Initial,
                claim: format!("interior cell {q} {what} (within {:.0} %)", tol * 100.0),
                paper: fmt_sig(paper, 4),
                ours: ours_pm(ours),
                verdict: if ours.0.is_nan() {
                    Verdict::NotMeasured
                } else {
                    Verdict::of(((ours.0 - paper) / paper).abs() <= tol)
                },
            });
        }
    }
    out
}

/// The section's table: the interior cells' moments.
pub(crate) fn section(a: &Aggregate) -> String {
    stage_table(
        a,
        Stage::Initial,
        &["none"],
        &[
            ("area mean (µm²)", "shape_statistics.interior.area.mean"),
            ("area kurtosis", "shape_statistics.interior.area.kurtosis"),
            ("perimeter mean (µm)", "shape_statistics.interior.perimeter.mean"),
            (
                "perimeter kurtosis",
                "shape_statistics.interior.perimeter.kurtosis",
            ),
            ("shape mean", "shape_statistics.interior.shape.mean"),
            ("shape kurtosis", "shape_statistics.interior.shape.kurtosis"),
        ],
    )
}
