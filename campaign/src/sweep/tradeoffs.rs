//! The claims of a campaign sweep, point by point, and the pairs of claims
//! that trade off against each other: `claims.csv` and `tradeoffs.csv`.
//!
//! `claims.csv` has a row per point with a finished reproduction (its first
//! seed's `report.json`): `point`, `held`, then every claim of
//! [`crate::claims::criteria`] in that order, `1` holds, `0` fails, empty
//! when not measured.
//!
//! `tradeoffs.csv` has a row per pair of claims both measured at two or more
//! points: the counts of points where both hold, only the first, only the
//! second, neither, and the φ coefficient of the two verdicts,
//!
//! ```math
//! \varphi = \frac{n_{11} n_{00} - n_{10} n_{01}}
//!               {\sqrt{(n_{11}+n_{10})(n_{01}+n_{00})(n_{11}+n_{01})(n_{10}+n_{00})}}
//! ```
//!
//! (empty when a claim has one verdict at all those points). A negative φ
//! means that where one holds the other tends to fail: the claims trade
//! off. Rows go from the most negative φ up (undefined last), ties in claim
//! order.

use super::local::is_finished;
use super::plan::Plan;
use std::path::Path;

/// The per-point claims' file name in the sweep directory.
pub const CLAIMS_CSV: &str = "claims.csv";
/// The pairs' file name in the sweep directory.
pub const TRADEOFFS_CSV: &str = "tradeoffs.csv";

/// Every finished point's verdicts, claim by claim (`Some(true)` holds).
pub struct ClaimsTable {
    /// The claims' ids, in criteria order.
    pub ids: Vec<&'static str>,
    /// `(point id, verdicts)` in point order.
    pub points: Vec<(String, Vec<Option<bool>>)>,
}

/// The verdicts in a `report.json` document, in the order of `ids`.
pub fn verdicts(report: &serde_json::Value, ids: &[&str]) -> Vec<Option<bool>> {
    let claims = report.get("claims").and_then(|c| c.as_array());
    ids.iter()
        .map(|id| {
            let c = claims?
                .iter()
                .find(|c| c.get("id").and_then(|i| i.as_str()) == Some(id))?;
            match c.get("outcome")?.as_str()? {
                "holds" => Some(true),
                "fails" => Some(false),
                _ => None,
            }
        })
        .collect()
}

/// Read the claims of every finished point of `plan` in the sweep directory `dir`.
pub fn read(plan: &Plan, dir: &Path) -> ClaimsTable {
    let ids: Vec<&'static str> = crate::claims::criteria().iter().map(|c| c.id).collect();
    let mut points = Vec::new();
    for p in &plan.points {
        let Some(task) = plan.tasks.iter().find(|t| t.point == p.id) else {
            continue;
        };
        let rd = dir.join(&task.run_dir);
        if !is_finished(&rd) {
            continue;
        }
        let report: Option<serde_json::Value> =
            std::fs::read_to_string(rd.join(crate::reproduce::REPORT_JSON))
                .ok()
                .and_then(|s| serde_json::from_str(&s).ok());
        if let Some(r) = report {
            points.push((p.id.clone(), verdicts(&r, &ids)));
        }
    }
    ClaimsTable { ids, points }
}

/// The `claims.csv` text.
pub fn claims_csv(t: &ClaimsTable) -> String {
    let mut out = String::from("point,held");
    for id in &t.ids {
        out.push(',');
        out.push_str(id);
    }
    out.push('\n');
    for (point, v) in &t.points {
        let held = v.iter().filter(|x| **x == Some(true)).count();
        out.push_str(&format!("{point},{held}"));
        for x in v {
            out.push_str(match x {
                Some(true) => ",1",
                Some(false) => ",0",
                None => ",",
            });
        }
        out.push('\n');
    }
    out
}

/// One pair of claims over the points where both are measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Pair {
    /// The first claim's id (earlier in criteria order).
    pub a: &'static str,
    /// The second claim's id.
    pub b: &'static str,
    /// Points where both hold, only `a`, only `b`, neither.
    pub counts: [usize; 4],
    /// The φ coefficient (`None` when a margin is empty).
    pub phi: Option<f64>,
}

/// φ of a 2 × 2 table `[n11, n10, n01, n00]`.
pub fn phi([n11, n10, n01, n00]: [usize; 4]) -> Option<f64> {
    let f = |x: usize| x as f64;
    let den = f(n11 + n10) * f(n01 + n00) * f(n11 + n01) * f(n10 + n00);
    (den > 0.0).then(|| (f(n11) * f(n00) - f(n10) * f(n01)) / den.sqrt())
}

/// Every pair measured together at two or more points, most opposed first.
pub fn pairs(t: &ClaimsTable) -> Vec<Pair> {
    let mut out = Vec::new();
    for i in 0..t.ids.len() {
        for j in i + 1..t.ids.len() {
            let mut counts = [0usize; 4];
            for (_, v) in &t.points {
                if let (Some(a), Some(b)) = (v[i], v[j]) {
                    counts[match (a, b) {
                        (true, true) => 0,
                        (true, false) => 1,
                        (false, true) => 2,
                        (false, false) => 3,
                    }] += 1;
                }
            }
            if counts.iter().sum::<usize>() >= 2 {
                out.push((
                    (i, j),
                    Pair {
                        a: t.ids[i],
                        b: t.ids[j],
                        counts,
                        phi: phi(counts),
                    },
                ));
            }
        }
    }
    out.sort_by(|(ka, a), (kb, b)| match (a.phi, b.phi) {
        (Some(x), Some(y)) => x.total_cmp(&y).then(ka.cmp(kb)),
        (Some(_), None) => std::cmp::Ordering::Less,
        (None, Some(_)) => std::cmp::Ordering::Greater,
        (None, None) => ka.cmp(kb),
    });
    out.into_iter().map(|(_, p)| p).collect()
}

/// The `tradeoffs.csv` text.
pub fn tradeoffs_csv(pairs: &[Pair]) -> String {
    let mut out = String::from("a,b,points,both_hold,only_a,only_b,neither,phi\n");
    for p in pairs {
        let [n11, n10, n01, n00] = p.counts;
        out.push_str(&format!(
            "{},{},{},{n11},{n10},{n01},{n00},{}\n",
            p.a,
            p.b,
            n11 + n10 + n01 + n00,
            p.phi.map_or(String::new(), |x| format!("{x}"))
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_at_its_known_points() {
        // Always together: 1; always opposite: −1; independent margins: 0.
        assert_eq!(phi([3, 0, 0, 2]), Some(1.0));
        assert_eq!(phi([0, 3, 2, 0]), Some(-1.0));
        assert_eq!(phi([1, 1, 1, 1]), Some(0.0));
        // By hand: (2·1 − 1·1)/√(3·2·3·2) = 1/6.
        let p = phi([2, 1, 1, 1]).unwrap();
        assert!((p - 1.0 / 6.0).abs() < 1e-15, "{p}");
        // One claim with one verdict throughout: undefined.
        assert_eq!(phi([2, 3, 0, 0]), None);
    }

    #[test]
    fn pairs_count_only_points_where_both_are_measured_and_sort_the_opposed_first() {
        let t = ClaimsTable {
            ids: vec!["X", "Y", "Z"],
            points: vec![
                ("p1".into(), vec![Some(true), Some(false), Some(true)]),
                ("p2".into(), vec![Some(false), Some(true), Some(false)]),
                ("p3".into(), vec![Some(true), None, Some(true)]),
                ("p4".into(), vec![Some(false), Some(true), None]),
            ],
        };
        let p = pairs(&t);
        let xy = p.iter().find(|p| (p.a, p.b) == ("X", "Y")).unwrap();
        assert_eq!(xy.counts, [0, 1, 2, 0]);
        assert_eq!(xy.phi, Some(-1.0));
        let xz = p.iter().find(|p| (p.a, p.b) == ("X", "Z")).unwrap();
        assert_eq!((xz.counts, xz.phi), ([2, 0, 0, 1], Some(1.0)));
        assert_eq!((p[0].a, p[0].b), ("X", "Y"));
        assert_eq!((p[2].a, p[2].b), ("X", "Z"));
        let csv = claims_csv(&t);
        assert_eq!(csv.lines().nth(3), Some("p3,2,1,,1"));
    }
}
