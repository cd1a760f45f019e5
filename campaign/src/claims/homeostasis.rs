//! Homeostasis (paper, Figure 2): the population band, the short-interval
//! variability, turnover, speed and the MSD.

use super::{list, n, ordered, per_rule, Claim, Evidence, Outcome};

const STAGE: &str = "homeostasis";
const WITH_FATE: [&str; 4] = ["perimeter", "area", "random", "shape"];
const ALL: [&str; 5] = ["perimeter", "area", "random", "shape", "none"];

fn msd(ev: &Evidence, rule: &str, q: &str) -> Vec<f64> {
    (1..=4)
        .map(|k| ev.mean(STAGE, rule, &format!("msd.window{k}.{q}")))
        .collect()
}

pub(super) fn claims(ev: &Evidence) -> Vec<Claim> {
    let mut out = Vec::new();
    // H1: the worst replicate of every rule.
    let lo: Vec<f64> = ALL
        .iter()
        .flat_map(|r| (ev.values)(STAGE, r, "population.min_rel"))
        .collect();
    let hi: Vec<f64> = ALL
        .iter()
        .flat_map(|r| (ev.values)(STAGE, r, "population.max_rel"))
        .collect();
    let (lo_min, hi_max) = (
        lo.iter().copied().fold(f64::INFINITY, f64::min),
        hi.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    out.push(Claim {
        id: "H1",
        stage: STAGE,
        paper:
            "under each of the rules, the population does not go outside ~10% of the initial number of cells",
        criterion: "0.9 ≤ N/N_start ≤ 1.1 at every sample of every replicate of every rule",
        ours: if lo.is_empty() {
            "—".into()
        } else {
            format!("N/N_start {} – {}", n(lo_min), n(hi_max))
        },
        outcome: Outcome::of(
            WITH_FATE
                .iter()
                .all(|r| !(ev.values)(STAGE, r, "population.min_rel").is_empty()),
            lo_min >= 0.9 && hi_max <= 1.1,
        ),
    });
    // H2
    let (sd, ok) = per_rule(&WITH_FATE, |r| ev.mean(STAGE, r, "trace.n_step_sd"));
    let (smin, smax) = sd
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, v)| {
            (l.min(*v), h.max(*v))
        });
    out.push(Claim {
        id: "H2",
        stage: STAGE,
        paper: "the variability of the number of cells at short intervals of time is drastically different",
        criterion: "the sd of the change of N between samples differs by a factor ≥ 2 between the rules with death and division",
        ours: format!("sd of ΔN (cells): {}", list(&sd)),
        outcome: Outcome::of(ok, smax >= 2.0 * smin),
    });
    // H3
    let (turnover, ok) = per_rule(&WITH_FATE, |r| ev.mean(STAGE, r, "population.turnover"));
    let o = ordered(&turnover);
    out.push(Claim {
        id: "H3",
        stage: STAGE,
        paper: "the perimeter rule has the highest turnover rate, followed by area, random and lastly the shape rule",
        criterion: "turnover (deaths + divisions) / N_start in the order perimeter > area > random > shape",
        ours: format!("{} ({})", o.join(" > "), list(&turnover)),
        outcome: Outcome::of(ok, o == WITH_FATE),
    });
    // H4, H5
    let (speed, ok) = per_rule(&ALL, |r| ev.mean(STAGE, r, "speed.mean"));
    let v = |r: &str| speed.iter().find(|x| x.0 == r).map_or(f64::NAN, |x| x.1);
    out.push(Claim {
        id: "H4",
        stage: STAGE,
        paper: "the perimeter and area rule have the fastest cells, followed by the random and shape rule with the cells in the tissue without death and division the slowest",
        criterion: "mean speed: min(perimeter, area) > random > shape > none",
        ours: format!("µm/h: {}", list(&speed)),
        outcome: Outcome::of(
            ok,
            v("perimeter").min(v("area")) > v("random") && v("random") > v("shape") && v("shape") > v("none"),
        ),
    });
    out.push(Claim {
        id: "H5",
        stage: STAGE,
        paper: "Cell death and division in any form increases average cell mobility",
        criterion: "every rule's mean speed is above none's",
        ours: format!("µm/h: {}", list(&speed)),
        outcome: Outcome::of(ok, WITH_FATE.iter().all(|r| v(r) > v("none"))),
    });
    // H6, H7, H8
    let (k_alpha, ok) = per_rule(&ALL, |r| {
        let w = msd(ev, r, "K_alpha");
        w.iter().sum::<f64>() / w.len() as f64
    });
    let o = ordered(&k_alpha);
    out.push(Claim {
        id: "H6",
        stage: STAGE,
        paper: "the random rule has cells with the highest diffusivity",
        criterion: "K_α (mean over the four windows) is largest for random",
        ours: format!("{} ({})", o.join(" > "), list(&k_alpha)),
        outcome: Outcome::of(ok, o.first().is_some_and(|r| r == "random")),
    });
    let alphas: Vec<f64> = ALL.iter().flat_map(|r| msd(ev, r, "alpha")).collect();
    let amax = alphas.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let alphas_ok = ev.ran(&ALL) && alphas.iter().all(|a| a.is_finite());
    out.push(Claim {
        id: "H7",
        stage: STAGE,
        paper: "The cells undergo sub-diffusion under all the rules since α < 1",
        criterion: "α < 1 for every rule and window",
        ours: if alphas_ok {
            format!("largest α {}", n(amax))
        } else {
            "—".into()
        },
        outcome: Outcome::of(alphas_ok, amax < 1.0),
    });
    let spread: Vec<(&str, f64, f64)> = ALL
        .iter()
        .map(|r| {
            let k = msd(ev, r, "K_alpha");
            let a = msd(ev, r, "alpha");
            let fold = |v: &[f64]| {
                v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                    (l.min(*x), h.max(*x))
                })
            };
            let ((kl, kh), (al, ah)) = (fold(&k), fold(&a));
            (*r, kh / kl, ah - al)
        })
        .collect();
    let stable_ok = alphas_ok && spread.iter().all(|s| s.1.is_finite() && s.2.is_finite());
    out.push(Claim {
        id: "H8",
        stage: STAGE,
        paper: "The stability of K_α and α over different global time intervals",
        criterion: "for every rule, K_α within a factor 1.5 and α within 0.1 across the four windows",
        ours: spread
            .iter()
            .map(|(r, k, a)| format!("{r} ×{} / ±{}", n(*k), n(*a)))
            .collect::<Vec<_>>()
            .join(", "),
        outcome: Outcome::of(stable_ok, spread.iter().all(|s| s.1 <= 1.5 && s.2 <= 0.1)),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::Fixture;
    use super::super::Outcome;

    fn homeostatic() -> Fixture {
        let mut f = Fixture::new();
        let h = "homeostasis";
        f.set(
            h,
            "population.min_rel",
            &[
                ("area", 0.95),
                ("perimeter", 0.93),
                ("random", 0.97),
                ("shape", 0.99),
                ("none", 1.0),
            ],
        );
        f.set(
            h,
            "population.max_rel",
            &[
                ("area", 1.05),
                ("perimeter", 1.02),
                ("random", 1.1),
                ("shape", 1.0),
                ("none", 1.0),
            ],
        );
        f.set(
            h,
            "trace.n_step_sd",
            &[("area", 2.0), ("perimeter", 4.0), ("random", 1.5), ("shape", 1.0)],
        );
        f.set(
            h,
            "population.turnover",
            &[("perimeter", 4.0), ("area", 3.0), ("random", 2.0), ("shape", 1.0)],
        );
        f.set(
            h,
            "speed.mean",
            &[
                ("perimeter", 5.0),
                ("area", 5.1),
                ("random", 4.0),
                ("shape", 3.0),
                ("none", 2.0),
            ],
        );
        for k in 1..=4 {
            let w = |v: f64| v * (1.0 + 0.1 * k as f64);
            f.set(
                h,
                &format!("msd.window{k}.K_alpha"),
                &[
                    ("area", w(1.0)),
                    ("perimeter", w(1.0)),
                    ("random", w(2.0)),
                    ("shape", w(0.5)),
                    ("none", w(0.2)),
                ],
            );
            let a = 0.8 + 0.02 * k as f64;
            f.set(
                h,
                &format!("msd.window{k}.alpha"),
                &[
                    ("area", a),
                    ("perimeter", a),
                    ("random", a),
                    ("shape", a),
                    ("none", a),
                ],
            );
        }
        f
    }

    #[test]
    fn a_tissue_as_the_paper_describes_it_passes_every_claim() {
        let f = homeostatic();
        for id in ["H1", "H2", "H3", "H4", "H5", "H6", "H7", "H8"] {
            assert_eq!(f.outcome(id), Outcome::Holds, "{id}: {:#?}", f.claims());
        }
    }

    #[test]
    fn each_criterion_fails_just_past_its_edge() {
        let h = "homeostasis";
        let mut f = homeostatic();
        f.set(h, "population.max_rel", &[("random", 1.1001)]);
        assert_eq!(f.outcome("H1"), Outcome::Fails);
        let mut f = homeostatic();
        f.set(h, "trace.n_step_sd", &[("perimeter", 1.99), ("shape", 1.01)]); // largest 2.0 < 2 × 1.01
        assert_eq!(f.outcome("H2"), Outcome::Fails);
        let mut f = homeostatic();
        f.set(h, "population.turnover", &[("random", 3.5)]);
        assert_eq!(f.outcome("H3"), Outcome::Fails);
        let mut f = homeostatic();
        f.set(h, "speed.mean", &[("area", 3.9)]);
        assert_eq!(f.outcome("H4"), Outcome::Fails);
        assert_eq!(f.outcome("H5"), Outcome::Holds);
        f.set(h, "speed.mean", &[("shape", 1.9)]);
        assert_eq!(f.outcome("H5"), Outcome::Fails);
        let mut f = homeostatic();
        f.set(h, "msd.window3.alpha", &[("shape", 1.0)]);
        assert_eq!(f.outcome("H7"), Outcome::Fails);
        assert_eq!(f.outcome("H8"), Outcome::Fails);
        let mut f = homeostatic();
        f.set(h, "msd.window4.K_alpha", &[("area", 10.0)]);
        assert_eq!(f.outcome("H6"), Outcome::Fails);
        // A rule that did not run: not measured, not failed.
        let mut f = homeostatic();
        f.map.retain(|k, _| k.1 != "shape");
        assert_eq!(f.outcome("H3"), Outcome::NotMeasured);
        assert_eq!(f.outcome("H1"), Outcome::NotMeasured);
    }
}
