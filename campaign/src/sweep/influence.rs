//! Which varied parameters move a collected value: `influence.csv` for every
//! sweep of two or more parameters, and the heat map of a value over its two
//! most influential parameters for sweeps whose points do not form a grid
//! (Sobol, Latin hypercube, lists), where no two points share a cell of a
//! grid of the raw values.
//!
//! Each point counts once, with the mean of its finished seeds. A parameter's
//! points are split into groups — the levels of a named parameter or of a
//! numeric one with at most [`BINS`] distinct values, otherwise [`BINS`]
//! bins of equal counts by rank (equal values always share a bin) — and
//!
//! ```math
//! \eta^2 = \frac{\sum_g n_g (\bar y_g - \bar y)^2}{\sum_i (y_i - \bar y)^2}
//! ```
//!
//! is the share of the value's variance between the groups (the correlation
//! ratio: 1 when the groups alone fix the value, 0 when their means are
//! equal). With `G` groups over `n` points and no effect its expectation is
//! `(G − 1)/(n − 1)` (the `chance` column): values near it are noise. For a
//! numeric parameter the file also gives Spearman's rank correlation ρ (ties
//! get their mean rank), the sign and steadiness of a trend.

use super::file::Item;
use super::plan::Plan;
use super::results::Results;
use tessera_report::chart::fmt_sig;
use tessera_report::heatmap::HeatMap;

/// The influence table's file name in the sweep directory.
pub const INFLUENCE_CSV: &str = "influence.csv";

/// Groups of a numeric parameter with more distinct values than this.
pub const BINS: usize = 4;

/// One parameter's influence on one value.
#[derive(Clone, Debug, PartialEq)]
pub struct Influence {
    /// The collected value.
    pub value: String,
    /// The varied parameter.
    pub parameter: String,
    /// Points with a finished value.
    pub points: usize,
    /// Groups the points fall into.
    pub groups: usize,
    /// The correlation ratio (`None`: fewer than two groups, or a constant value).
    pub eta2: Option<f64>,
    /// What η² is with no effect, `(G − 1)/(n − 1)`.
    pub chance: Option<f64>,
    /// Spearman's ρ (numeric parameters; `None` for names or a constant).
    pub spearman: Option<f64>,
}

/// Each point's parameter values and the mean of value `k` over its finished
/// seeds; points with none are left out.
fn point_means(plan: &Plan, r: &Results, k: usize) -> Vec<(Vec<Item>, f64)> {
    super::results::by_point(plan, r, k)
        .into_iter()
        .filter_map(|(values, v)| {
            let v: Vec<f64> = v.into_iter().filter(|v| v.is_finite()).collect();
            (!v.is_empty()).then(|| (values, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

/// The numbers of `items`, if every one is a number.
fn numbers(items: &[&Item]) -> Option<Vec<f64>> {
    items
        .iter()
        .map(|i| match i {
            Item::Number(x) => Some(*x),
            Item::Name(_) => None,
        })
        .collect()
}

/// The group of each of `items` (one parameter's values, point by point) and
/// each group's label, in ascending order.
pub fn groups(items: &[&Item]) -> (Vec<usize>, Vec<String>) {
    match numbers(items) {
        Some(xs) => {
            let mut distinct = xs.clone();
            distinct.sort_by(f64::total_cmp);
            distinct.dedup();
            if distinct.len() <= BINS {
                let g = xs
                    .iter()
                    .map(|x| distinct.iter().position(|d| d == x).unwrap_or(0))
                    .collect();
                return (g, distinct.iter().map(|d| fmt_sig(*d, 3)).collect());
            }
            // Bins of equal counts by rank; an equal value takes the bin of its
            // first rank, so equal values share a bin.
            let mut order: Vec<usize> = (0..xs.len()).collect();
            order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]).then(a.cmp(&b)));
            let n = xs.len();
            let mut g = vec![0; n];
            let mut first = 0;
            for (rank, &i) in order.iter().enumerate() {
                if rank == 0 || xs[i] != xs[order[rank - 1]] {
                    first = rank;
                }
                g[i] = first * BINS / n;
            }
            let mut labels = Vec::new();
            let mut used: Vec<usize> = g.clone();
            used.sort_unstable();
            used.dedup();
            let mut remap = [0; BINS];
            for (new, &old) in used.iter().enumerate() {
                remap[old] = new;
                let members = xs.iter().zip(&g).filter(|(_, &gi)| gi == old).map(|(x, _)| *x);
                let (lo, hi) = members.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                });
                labels.push(format!("{}–{}", fmt_sig(lo, 3), fmt_sig(hi, 3)));
            }
            (g.iter().map(|&gi| remap[gi]).collect(), labels)
        }
        None => {
            let mut names: Vec<String> = items.iter().map(|i| i.to_string()).collect();
            names.sort();
            names.dedup();
            let g = items
                .iter()
                .map(|i| names.iter().position(|n| *n == i.to_string()).unwrap_or(0))
                .collect();
            (g, names)
        }
    }
}

/// The correlation ratio of `y` over `group` (ids below `count`).
pub fn eta2(y: &[f64], group: &[usize], count: usize) -> Option<f64> {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let total: f64 = y.iter().map(|v| (v - mean).powi(2)).sum();
    if count < 2 || total <= 0.0 {
        return None;
    }
    let mut sum = vec![0.0; count];
    let mut num = vec![0usize; count];
    for (v, &g) in y.iter().zip(group) {
        sum[g] += v;
        num[g] += 1;
    }
    let between: f64 = sum
        .iter()
        .zip(&num)
        .filter(|(_, &c)| c > 0)
        .map(|(s, &c)| c as f64 * (s / c as f64 - mean).powi(2))
        .sum();
    Some(between / total)
}

/// Mean ranks (1-based) of `x`, ties sharing their mean rank.
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && x[order[j + 1]] == x[order[i]] {
            j += 1;
        }
        let mean_rank = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            r[o] = mean_rank;
        }
        i = j + 1;
    }
    r
}

/// Spearman's ρ: Pearson's correlation of the mean ranks.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    let (rx, ry) = (ranks(x), ranks(y));
    let n = x.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let sxy: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = rx.iter().map(|a| (a - mx).powi(2)).sum();
    let syy: f64 = ry.iter().map(|b| (b - my).powi(2)).sum();
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Every parameter's influence on every collected value, value by value in
/// collection order, parameters in plan order.
pub fn influence(plan: &Plan, r: &Results) -> Vec<Influence> {
    let mut out = Vec::new();
    for (k, value) in r.collect.iter().enumerate() {
        let pts = point_means(plan, r, k);
        let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
        for (j, parameter) in plan.parameters.iter().enumerate() {
            let items: Vec<&Item> = pts.iter().map(|p| &p.0[j]).collect();
            let (group, labels) = groups(&items);
            let n = pts.len();
            out.push(Influence {
                value: value.clone(),
                parameter: parameter.clone(),
                points: n,
                groups: labels.len(),
                eta2: if n > 1 {
                    eta2(&y, &group, labels.len())
                } else {
                    None
                },
                chance: (n > 1 && labels.len() > 1).then(|| (labels.len() - 1) as f64 / (n - 1) as f64),
                spearman: numbers(&items).filter(|_| n > 1).and_then(|x| spearman(&x, &y)),
            });
        }
    }
    out
}

/// The `influence.csv` text: `value,parameter,points,groups,eta2,chance,spearman`,
/// numbers in the shortest form that reads back exactly, empty when undefined.
pub fn csv_text(rows: &[Influence]) -> String {
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x}"));
    let mut out = String::from("value,parameter,points,groups,eta2,chance,spearman\n");
    for i in rows {
        out.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            super::results::csv_field(&i.value),
            super::results::csv_field(&i.parameter),
            i.points,
            i.groups,
            cell(i.eta2),
            cell(i.chance),
            cell(i.spearman)
        ));
    }
    out
}

/// The heat map of value `k` over its two most influential parameters (the
/// largest η², ties to the earlier parameter): the mean over the points in
/// each cell of their groups. `None` with fewer than two parameters or
/// without two parameters of defined η².
pub fn map(plan: &Plan, r: &Results, k: usize, rows: &[Influence]) -> Option<HeatMap> {
    let name = &r.collect[k];
    let mut ranked: Vec<(usize, f64)> = plan
        .parameters
        .iter()
        .enumerate()
        .filter_map(|(j, p)| {
            rows.iter()
                .find(|i| i.value == *name && i.parameter == *p)
                .and_then(|i| i.eta2)
                .map(|e| (j, e))
        })
        .collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let (&(y_par, ey), &(x_par, ex)) = (ranked.first()?, ranked.get(1)?);
    let pts = point_means(plan, r, k);
    let (gy, ly) = groups(&pts.iter().map(|p| &p.0[y_par]).collect::<Vec<_>>());
    let (gx, lx) = groups(&pts.iter().map(|p| &p.0[x_par]).collect::<Vec<_>>());
    let mut sum = vec![vec![0.0; lx.len()]; ly.len()];
    let mut num = vec![vec![0usize; lx.len()]; ly.len()];
    for (i, p) in pts.iter().enumerate() {
        sum[gy[i]][gx[i]] += p.1;
        num[gy[i]][gx[i]] += 1;
    }
    let cells = sum
        .iter()
        .zip(&num)
        .map(|(s, c)| {
            s.iter()
                .zip(c)
                .map(|(s, &c)| (c > 0).then(|| s / c as f64))
                .collect()
        })
        .collect();
    Some(HeatMap {
        title: format!("{name} over its two most influential parameters"),
        subtitle: format!(
            "sweep {} · {} points · each cell the mean of its points · η² {} and {}",
            plan.name,
            pts.len(),
            fmt_sig(ey, 2),
            fmt_sig(ex, 2)
        ),
        x_label: plan.parameters[x_par].clone(),
        y_label: plan.parameters[y_par].clone(),
        value_label: name.clone(),
        x_ticks: lx,
        y_ticks: ly,
        cells,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nums(v: &[f64]) -> Vec<Item> {
        v.iter().map(|&x| Item::Number(x)).collect()
    }

    #[test]
    fn bins_have_equal_counts_and_equal_values_share_one() {
        let items = nums(&[5.0, 1.0, 2.0, 8.0, 7.0, 3.0, 6.0, 4.0]);
        let (g, labels) = groups(&items.iter().collect::<Vec<_>>());
        assert_eq!(g, vec![2, 0, 0, 3, 3, 1, 2, 1]);
        assert_eq!(labels, ["1–2", "3–4", "5–6", "7–8"]);
        // Five values, two of them equal at the edge of a bin.
        let items = nums(&[1.0, 2.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let (g, _) = groups(&items.iter().collect::<Vec<_>>());
        assert_eq!(g[1], g[2]);
        // Few distinct values are their own groups.
        let items = nums(&[2.0, 1.0, 2.0, 1.0]);
        let (g, labels) = groups(&items.iter().collect::<Vec<_>>());
        assert_eq!((g, labels.len()), (vec![1, 0, 1, 0], 2));
        let names = [
            Item::Name("b".into()),
            Item::Name("a".into()),
            Item::Name("b".into()),
        ];
        let (g, labels) = groups(&names.iter().collect::<Vec<_>>());
        assert_eq!(
            (g, labels),
            (vec![1, 0, 1], vec!["a".to_string(), "b".to_string()])
        );
    }

    #[test]
    fn eta2_at_its_known_points() {
        // The groups fix the value: 1. Equal group means: 0.
        assert_eq!(eta2(&[1.0, 1.0, 3.0, 3.0], &[0, 0, 1, 1], 2), Some(1.0));
        assert_eq!(eta2(&[1.0, 3.0, 1.0, 3.0], &[0, 0, 1, 1], 2), Some(0.0));
        // y = 0, 1, 2, 3 in groups {0, 1} and {2, 3}: group means 0.5 and 2.5
        // around 1.5, so between 2·1² + 2·1² = 4 of a total 2.25 + 0.25 +
        // 0.25 + 2.25 = 5.
        let e = eta2(&[0.0, 1.0, 2.0, 3.0], &[0, 0, 1, 1], 2).unwrap();
        assert!((e - 0.8).abs() < 1e-15, "{e}");
        assert_eq!(eta2(&[2.0, 2.0], &[0, 1], 2), None);
        assert_eq!(eta2(&[1.0, 2.0], &[0, 0], 1), None);
    }

    #[test]
    fn spearman_at_its_known_points() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(spearman(&x, &[1.0, 4.0, 9.0, 16.0, 25.0]), Some(1.0));
        assert_eq!(spearman(&x, &[5.0, 3.0, 2.0, 1.0, 0.0]), Some(-1.0));
        // The textbook case with Σd² = 2: ρ = 1 − 6·2/(5·24) = 0.9.
        let r = spearman(&x, &[2.0, 1.0, 3.0, 4.0, 5.0]).unwrap();
        assert!((r - 0.9).abs() < 1e-12, "{r}");
        assert_eq!(spearman(&x, &[1.0; 5]), None);
    }
}
