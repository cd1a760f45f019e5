//! Compression (paper, Table 3 and Figure 3): which model fits, saturation,
//! stiffness and viscosity against none, the central claim on fluidity,
//! density, half stiffness, and the strain-rate sweep.

use super::{list, log_slope, n, per_rule, Claim, Evidence, Outcome};
use crate::rheology::Table3Entry;

const STAGE: &str = "table3";
const SWEEP: &str = "sweep";
const ALL: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];
const WITH_FATE: [&str; 4] = ["area", "perimeter", "random", "shape"];
const SIZE: [&str; 2] = ["area", "perimeter"];
const JAMMED: [&str; 3] = ["random", "shape", "none"];

fn base<'e>(ev: &'e Evidence, rule: &str) -> Option<&'e Table3Entry> {
    ev.table3(rule, false).filter(|e| e.replicates > 0)
}

fn q(ev: &Evidence, rule: &str, half: bool, k: usize) -> f64 {
    ev.table3(rule, half)
        .filter(|e| e.replicates > 0)
        .map_or(f64::NAN, |e| [e.mu, e.eta, e.tau_r][k].0)
}

/// `ρ_end/ρ₀ − 1` over the rise `1/(1 − s) − 1` a tissue without deaths or
/// divisions would show at the final strain `s` (0: density kept, 1: every
/// cell kept).
fn density_share(ev: &Evidence, rule: &str) -> f64 {
    let ratio = ev.mean(STAGE, rule, "trace.density_ratio");
    let s = ev.mean(STAGE, rule, "final_strain");
    let closed = 1.0 / (1.0 - s) - 1.0;
    if closed > 0.0 {
        (ratio - 1.0) / closed
    } else {
        f64::NAN
    }
}

/// The relaxation time (Iter) that the Maxwell form gives a rise ratio `r`
/// over a window of `window` Iter.
///
/// ```math
/// E(t) \propto (1 - e^{-t/\tau})^2 \;\Rightarrow\;
/// r = \frac{E(T) - E(T/2)}{E(T/2) - E(0)} = x^2 + 2x,\quad x = e^{-T/2\tau}
/// \;\Rightarrow\; \tau = \frac{T}{2 \ln(1/x)},\quad x = \sqrt{1 + r} - 1
/// ```
///
/// `r ≤ 0` (no rise after half the window) gives 0 and `r ≥ 3` (a rise at
/// least as steep as the purely elastic `t²`) gives ∞; NaN in, NaN out.
pub(crate) fn tau_from_rise(r: f64, window: f64) -> f64 {
    if r.is_nan() || window.is_nan() {
        return f64::NAN;
    }
    if r <= 0.0 {
        return 0.0;
    }
    if r >= 3.0 {
        return f64::INFINITY;
    }
    let x = (1.0 + r).sqrt() - 1.0;
    window / (2.0 * (1.0 / x).ln())
}

pub(super) fn claims(ev: &Evidence) -> Vec<Claim> {
    let mut out = Vec::new();
    // C1
    let entries: Vec<&Table3Entry> = ALL.iter().filter_map(|r| base(ev, r)).collect();
    let measured = entries.len() == ALL.len();
    let all_rules = |m: usize| entries.iter().all(|e| e.accepted_by_model[m] == e.replicates);
    let others: Vec<usize> = (1..5).filter(|&m| all_rules(m)).map(|m| m + 1).collect();
    out.push(Claim {
        id: "C1",
        stage: STAGE,
        paper: "the Maxwell model is the only model which fits data across all the rules",
        criterion: "at baseline stiffness the Maxwell fit passes the acceptance test in every replicate of every rule, and no other model does",
        ours: format!(
            "Maxwell accepted in {} of {} runs; other models accepted for every rule: {}",
            entries.iter().map(|e| e.accepted_by_model[0]).sum::<usize>(),
            entries.iter().map(|e| e.replicates).sum::<usize>(),
            if others.is_empty() { "none".to_string() } else { format!("{others:?}") }
        ),
        outcome: Outcome::of(measured, all_rules(0) && others.is_empty()),
    });
    // C2
    let (rise, ok) = per_rule(&WITH_FATE, |r| ev.mean(STAGE, r, "trace.energy_rise"));
    let get = |v: &[(&str, f64)], r: &str| v.iter().find(|x| x.0 == r).map_or(f64::NAN, |x| x.1);
    out.push(Claim {
        id: "C2",
        stage: STAGE,
        paper: "the energy for the area and perimeter rule saturate and for the random and shape rule continually increase",
        criterion: "rise ratio (E(T) − E(T/2)) / (E(T/2) − E(0)) of the baseline energy trace (0 saturated, 1 straight): < 0.5 for area and perimeter, ≥ 0.8 for random and shape",
        ours: format!("rise: {}", list(&rise)),
        outcome: Outcome::of(
            ok,
            SIZE.iter().all(|r| get(&rise, r) < 0.5) && ["random", "shape"].iter().all(|r| get(&rise, r) >= 0.8),
        ),
    });
    // C3, C4
    let (mu, ok_mu) = per_rule(&ALL, |r| q(ev, r, false, 0));
    let (eta, ok_eta) = per_rule(&ALL, |r| q(ev, r, false, 1));
    let (mu_none, eta_none) = (get(&mu, "none"), get(&eta, "none"));
    out.push(Claim {
        id: "C3",
        stage: STAGE,
        paper: "All the rules generate a higher stiffness and viscosity than the tissue with no death or division",
        criterion: "at baseline, every rule's Maxwell μ and η are above none's",
        ours: format!("μ (pN/nm): {}; η (nN·Iter/nm): {}", list(&mu), list(&eta)),
        outcome: Outcome::of(
            ok_mu && ok_eta,
            WITH_FATE.iter().all(|r| get(&mu, r) > mu_none && get(&eta, r) > eta_none),
        ),
    });
    let (rm, re) = (get(&mu, "random") / mu_none, get(&eta, "random") / eta_none);
    out.push(Claim {
        id: "C4",
        stage: STAGE,
        paper: "with the random rule only marginally higher",
        criterion: "random's μ and η are each 1–1.5 times none's (the paper: 1.1 and 1.2)",
        ours: format!("μ ×{}, η ×{}", n(rm), n(re)),
        outcome: Outcome::of(
            ok_mu && ok_eta,
            (1.0..=1.5).contains(&rm) && rm > 1.0 && (1.0..=1.5).contains(&re) && re > 1.0,
        ),
    });
    // C5: the central claim. A rule whose Maxwell fit was rejected (τ_r = ∞)
    // enters with the τ_r its energy trace's rise ratio gives under the
    // Maxwell form ([`tau_from_rise`]).
    // Only a run that lasted the whole window enters so: one stopped early
    // (its population left the band) has no τ_r to give.
    let fitted = |r: &str| q(ev, r, false, 2);
    let window = |r: &str| ev.mean(STAGE, r, "trace.window");
    let whole = ALL.iter().map(|r| window(r)).fold(f64::NEG_INFINITY, f64::max);
    let tau_of = |r: &str| {
        let t = fitted(r);
        if t.is_finite() {
            t
        } else if window(r) >= whole {
            tau_from_rise(ev.mean(STAGE, r, "trace.energy_rise"), window(r))
        } else {
            f64::NAN
        }
    };
    let tau: Vec<(&str, f64)> = ALL.iter().map(|r| (*r, tau_of(r))).collect();
    let ok = ALL.iter().all(|r| base(ev, r).is_some()) && tau.iter().all(|(_, t)| !t.is_nan());
    let unfitted = |stopped: bool| -> Vec<&str> {
        ALL.iter()
            .copied()
            .filter(|r| !fitted(r).is_finite() && (window(r) < whole) == stopped)
            .collect()
    };
    let note = |rules: Vec<&str>, what: &str| {
        if rules.is_empty() {
            String::new()
        } else {
            format!(" ({} {what})", rules.join(", "))
        }
    };
    let slowest_size = SIZE
        .iter()
        .map(|r| get(&tau, r))
        .fold(f64::NEG_INFINITY, f64::max);
    let fastest_jammed = JAMMED.iter().map(|r| get(&tau, r)).fold(f64::INFINITY, f64::min);
    out.push(Claim {
        id: "C5",
        stage: STAGE,
        paper: "the cell size-dependent rules, perimeter and area produce much more fluid tissues than the other rules",
        criterion: "at baseline, τ_r of area and of perimeter are each at most a third of the shortest τ_r of random, shape and none (the paper: 16–65 times shorter); a rule whose Maxwell fit is rejected enters with the τ_r that its energy trace's rise ratio r gives under the Maxwell form, T / (2 ln(1/(√(1 + r) − 1))): 0 for r ≤ 0, ∞ for r ≥ 3, if its run lasted the whole window T (not measured if it stopped early)",
        ours: format!(
            "τ_r (Iter): {}{}{}; ratio {}",
            list(&tau),
            note(unfitted(false), "from the rise ratio"),
            note(unfitted(true), "stopped before the window's end"),
            if ok { n(fastest_jammed / slowest_size) } else { "—".to_string() }
        ),
        outcome: Outcome::of(ok, 3.0 * slowest_size <= fastest_jammed),
    });
    // C6, C7
    let (share, ok) = per_rule(&ALL, |r| density_share(ev, r));
    out.push(Claim {
        id: "C6",
        stage: STAGE,
        paper: "Increased cell density (Figure 3(B)) is a hallmark of tissue jamming, which is demonstrated in the random, shape and no death and division rules",
        criterion: "at baseline, the density of random, shape and none rises by at least half of what the strain alone gives (share ≥ 0.5)",
        ours: format!("share of the strain's density rise: {}", list(&share)),
        outcome: Outcome::of(ok, JAMMED.iter().all(|r| get(&share, r) >= 0.5)),
    });
    out.push(Claim {
        id: "C7",
        stage: STAGE,
        paper: "the density self-correcting nature of the size-dependent rules",
        criterion: "at baseline, the density of area and perimeter rises by less than half of what the strain alone gives (share < 0.5)",
        ours: format!("share: {}", list(&share)),
        outcome: Outcome::of(ok, SIZE.iter().all(|r| get(&share, r) < 0.5)),
    });
    // C8
    let ratios: Vec<(&str, [f64; 3])> = ALL
        .iter()
        .map(|r| (*r, [0, 1, 2].map(|k| q(ev, r, true, k) / q(ev, r, false, k))))
        .collect();
    let finite = ratios.iter().all(|(_, v)| v.iter().all(|x| x.is_finite()));
    out.push(Claim {
        id: "C8",
        stage: STAGE,
        paper: "the properties of the tissues do not change much when we use cells with a lower stiffness",
        criterion: "for every rule, μ, η and τ_r at half stiffness are within a factor 1.5 of baseline (the paper: 0.71–1.26)",
        ours: ratios
            .iter()
            .map(|(r, v)| format!("{r} ×{}/{}/{}", n(v[0]), n(v[1]), n(v[2])))
            .collect::<Vec<_>>()
            .join(", "),
        outcome: Outcome::of(
            finite,
            ratios
                .iter()
                .all(|(_, v)| v.iter().all(|x| (1.0 / 1.5..=1.5).contains(x))),
        ),
    });
    out.extend(sweep_claims(ev));
    out
}

/// The sweep's points of `rule` by `get`, in increasing rate.
fn curve(ev: &Evidence, rule: &str, get: fn(&crate::rheology::SweepPoint) -> f64) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = ev
        .sweep
        .iter()
        .filter(|p| p.rule == rule)
        .map(|p| (p.rate, get(p)))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// Change of the τ_r curve's log–log slope across 1 nm/Iter: the slope from
/// the lowest rate to the first rate above 1, against the slope from that
/// rate up; NaN without two finite points on each side.
pub(super) fn slope_change(points: &[(f64, f64)]) -> f64 {
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.1.is_finite() && p.1 > 0.0)
        .collect();
    let Some(k) = finite.iter().position(|p| p.0 > 1.0) else {
        return f64::NAN;
    };
    if k == 0 || finite.len() - k < 2 {
        return f64::NAN;
    }
    let low = log_slope(&finite[..=k]);
    let high = log_slope(&finite[k..]);
    (high - low).abs()
}

fn sweep_claims(ev: &Evidence) -> Vec<Claim> {
    let mut out = Vec::new();
    let slopes =
        |get: fn(&crate::rheology::SweepPoint) -> f64| per_rule(&ALL, |r| log_slope(&curve(ev, r, get)));
    let (mu, ok_mu) = slopes(|p| p.mu.0);
    let (eta, ok_eta) = slopes(|p| p.eta.0);
    out.push(Claim {
        id: "R1",
        stage: SWEEP,
        paper:
            "all the tissues demonstrate an increase in stiffness and viscosity with increasing strain rate",
        criterion: "for every rule, the log–log slopes of μ and of η against ε̇ are positive",
        ours: format!("slopes μ: {}; η: {}", list(&mu), list(&eta)),
        outcome: Outcome::of(ok_mu && ok_eta, mu.iter().chain(&eta).all(|(_, s)| *s > 0.0)),
    });
    let (fall, ok) = per_rule(&ALL, |r| {
        let c = curve(ev, r, |p| p.tau_r.0);
        match (c.first(), c.last()) {
            (Some(lo), Some(hi)) if c.len() >= 2 => hi.1 / lo.1,
            _ => f64::NAN,
        }
    });
    out.push(Claim {
        id: "R2",
        stage: SWEEP,
        paper: "At high values of strain rate, all tissues begin demonstrating fluid-like characteristics",
        criterion: "for every rule, τ_r at the highest rate is at most half of τ_r at the lowest",
        ours: format!("τ_r(highest)/τ_r(lowest): {}", list(&fall)),
        outcome: Outcome::of(ok, fall.iter().all(|(_, f)| *f <= 0.5)),
    });
    let (change, ok) = per_rule(&ALL, |r| slope_change(&curve(ev, r, |p| p.tau_r.0)));
    let get = |r: &str| change.iter().find(|x| x.0 == r).map_or(f64::NAN, |x| x.1);
    out.push(Claim {
        id: "R3",
        stage: SWEEP,
        paper: "these more jammed tissues show a transition … as seen by the abrupt change in the slope of the relaxation time curve around ε̇ = 1 nm/Iter, whereas the perimeter and area rule show a more gradual change",
        criterion: "the τ_r curve's log–log slope changes across 1 nm/Iter by ≥ 0.5 for random, shape and none, and by < 0.5 for area and perimeter",
        ours: format!("slope change: {}", list(&change)),
        outcome: Outcome::of(
            ok,
            JAMMED.iter().all(|r| get(r) >= 0.5) && SIZE.iter().all(|r| get(r) < 0.5),
        ),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::{Fixture, ALL};
    use super::super::Outcome;
    use super::{slope_change, tau_from_rise};
    use crate::rheology::{SweepPoint, Table3Entry, PAPER_TABLE3};

    fn entry(rule: &str, half: bool, (mu, eta, tau): (f64, f64, f64)) -> Table3Entry {
        Table3Entry {
            rule: rule.into(),
            half,
            replicates: 2,
            mu: (mu, 0.0),
            eta: (eta, 0.0),
            tau_r: (tau, 0.0),
            maxwell_accepted: 2,
            adj_r2: 0.9,
            accepted_by_model: [2, 0, 1, 0, 0],
            paper: [tessera_fit_paper(); 3],
        }
    }
    fn tessera_fit_paper() -> crate::rheology::PaperValue {
        PAPER_TABLE3[0][0][0]
    }

    /// The paper's Table 3 itself, with its traces and densities.
    fn paper_like() -> Fixture {
        let mut f = Fixture::new();
        for (h, half) in [false, true].into_iter().enumerate() {
            for (i, r) in ALL.iter().enumerate() {
                let p = PAPER_TABLE3[h][i];
                f.table3.push(entry(r, half, (p[0].mean, p[1].mean, p[2].mean)));
            }
        }
        let t = "table3";
        f.set(
            t,
            "trace.energy_rise",
            &[("area", 0.1), ("perimeter", 0.2), ("random", 1.0), ("shape", 0.9)],
        );
        f.set(t, "final_strain", &ALL.map(|r| (r, 0.2)));
        // 1/(1 − 0.2) − 1 = 0.25: share 0.2 for the size rules, 0.8–1 for the others.
        f.set(
            t,
            "trace.density_ratio",
            &[
                ("area", 1.05),
                ("perimeter", 1.05),
                ("random", 1.2),
                ("shape", 1.25),
                ("none", 1.25),
            ],
        );
        f
    }

    #[test]
    fn the_papers_table3_passes_the_table3_claims() {
        let f = paper_like();
        for id in ["C1", "C2", "C4", "C5", "C6", "C7", "C8"] {
            assert_eq!(f.outcome(id), Outcome::Holds, "{id}: {:#?}", f.claims());
        }
        // The paper's own Table 3 contradicts its C3: area's η (14.4) is
        // below none's (18.0).
        assert_eq!(f.outcome("C3"), Outcome::Fails);
    }

    #[test]
    fn criteria_fail_past_their_edges() {
        let mut f = paper_like();
        f.table3[0].tau_r.0 = 17705.0 / 2.9; // area only 2.9× faster than none
        assert_eq!(f.outcome("C5"), Outcome::Fails);
        let mut f = paper_like();
        f.table3[3].accepted_by_model[0] = 1; // shape: Maxwell in 1 of 2
        assert_eq!(f.outcome("C1"), Outcome::Fails);
        let mut f = paper_like();
        for e in &mut f.table3 {
            e.accepted_by_model[2] = e.replicates; // model 3 fits everything too
        }
        assert_eq!(f.outcome("C1"), Outcome::Fails);
        let mut f = paper_like();
        f.set("table3", "trace.energy_rise", &[("perimeter", 0.5)]);
        assert_eq!(f.outcome("C2"), Outcome::Fails);
        let mut f = paper_like();
        f.set("table3", "trace.density_ratio", &[("shape", 1.12)]);
        assert_eq!(f.outcome("C6"), Outcome::Fails);
        f.set("table3", "trace.density_ratio", &[("area", 1.13)]);
        assert_eq!(f.outcome("C7"), Outcome::Fails);
        let mut f = paper_like();
        f.table3[7].mu.0 = f.table3[2].mu.0 * 1.6; // random at half stiffness 1.6× stiffer
        assert_eq!(f.outcome("C8"), Outcome::Fails);
        let mut f = paper_like();
        f.table3[2].mu.0 = 1.6; // random 1.6× none
        assert_eq!(f.outcome("C4"), Outcome::Fails);
        f.table3[0].eta.0 = 20.0; // area more viscous than none
        assert_eq!(f.outcome("C3"), Outcome::Holds);
        f.table3[1].eta.0 = 17.0; // perimeter less viscous than none
        assert_eq!(f.outcome("C3"), Outcome::Fails);
        let mut f = paper_like();
        f.table3.retain(|e| e.rule != "none");
        assert_eq!(f.outcome("C5"), Outcome::NotMeasured);
    }

    #[test]
    fn the_rise_ratio_gives_back_the_maxwell_relaxation_time() {
        // A Maxwell energy trace E = (1 − e^(−t/τ))² over T = 3·10⁴ Iter.
        let window = 3.0e4;
        for tau in [2_000.0, 5_000.0, 17_000.0, 60_000.0] {
            let e = |t: f64| (1.0 - (-t / tau).exp()).powi(2);
            let r = (e(window) - e(window / 2.0)) / (e(window / 2.0) - e(0.0));
            let back = tau_from_rise(r, window);
            assert!((back / tau - 1.0).abs() < 1e-9, "τ {tau}: r {r} gives {back}");
        }
        assert_eq!(tau_from_rise(-0.4, window), 0.0);
        assert_eq!(tau_from_rise(0.0, window), 0.0);
        assert_eq!(tau_from_rise(3.0, window), f64::INFINITY);
        assert!(tau_from_rise(f64::NAN, window).is_nan());
    }

    #[test]
    fn a_rejected_maxwell_fit_enters_c5_by_its_rise_ratio() {
        let window = |f: &mut Fixture| f.set("table3", "trace.window", &ALL.map(|r| (r, 3.0e4)));
        // Shape's fit rejected; its trace rises almost elastically (r 2.9:
        // τ ≈ 6·10⁵ Iter): the size rules are still far faster.
        let mut f = paper_like();
        window(&mut f);
        f.table3[3].tau_r.0 = f64::INFINITY;
        f.set("table3", "trace.energy_rise", &[("shape", 2.9)]);
        assert_eq!(f.outcome("C5"), Outcome::Holds, "{:#?}", f.claims());
        // Saturated instead (r 0.01: τ ≈ 2.8·10³ Iter, under 3 × area's
        // 1 130): shape is nearly as fluid as area.
        f.set("table3", "trace.energy_rise", &[("shape", 0.01)]);
        assert_eq!(f.outcome("C5"), Outcome::Fails);
        // A size rule whose energy falls after half the window is fluid (τ 0).
        let mut f = paper_like();
        window(&mut f);
        f.table3[1].tau_r.0 = f64::INFINITY;
        f.set("table3", "trace.energy_rise", &[("perimeter", -0.3)]);
        assert_eq!(f.outcome("C5"), Outcome::Holds);
        // Perimeter's run stopped early (a window shorter than the others'):
        // its rise ratio gives no τ_r.
        f.set("table3", "trace.window", &[("perimeter", 4_000.0)]);
        assert_eq!(f.outcome("C5"), Outcome::NotMeasured);
        // No trace to read: not measured.
        let mut f = paper_like();
        f.table3[1].tau_r.0 = f64::INFINITY;
        assert_eq!(f.outcome("C5"), Outcome::NotMeasured);
    }

    fn point(rule: &str, rate: f64, mu: f64, eta: f64, tau: f64) -> SweepPoint {
        SweepPoint {
            rule: rule.into(),
            rate,
            mu: (mu, 0.0),
            eta: (eta, 0.0),
            tau_r: (tau, 0.0),
            accepted: 1,
            replicates: 1,
        }
    }

    #[test]
    fn sweep_claims_on_constructed_curves() {
        // τ_r ∝ ε̇^-0.2 for the size rules; for the jammed rules flat below
        // 1 nm/Iter and ∝ ε̇^-1 above: slope change 1 (measured 0.5→2 then 2→40).
        let mut f = Fixture::new();
        for r in ALL {
            for rate in [0.5f64, 2.0, 10.0, 40.0] {
                let tau: f64 = if r == "area" || r == "perimeter" {
                    1000.0 * rate.powf(-0.2)
                } else if rate <= 2.0 {
                    20000.0 * rate.powf(-0.05)
                } else {
                    20000.0 * 2f64.powf(-0.05) * (rate / 2.0).powf(-1.0)
                };
                f.sweep.push(point(r, rate, rate.sqrt(), rate.powf(0.3), tau));
            }
        }
        let size = slope_change(&[
            (0.5, 1000.0 * 0.5f64.powf(-0.2)),
            (2.0, 1000.0 * 2f64.powf(-0.2)),
            (10.0, 1000.0 * 10f64.powf(-0.2)),
        ]);
        assert!(size < 1e-12, "{size}");
        assert_eq!(f.outcome("R1"), Outcome::Holds, "{:#?}", f.claims());
        // The size rules fall only by 80^-0.2 = 0.42 ≤ 0.5: holds; jammed far more.
        assert_eq!(f.outcome("R2"), Outcome::Holds);
        assert_eq!(f.outcome("R3"), Outcome::Holds);
        f.sweep[0].mu.0 = 100.0; // area's μ falls with the rate
        assert_eq!(f.outcome("R1"), Outcome::Fails);
        // Without a point below 1 nm/Iter the slope change is not measured.
        f.sweep.retain(|p| p.rate > 1.0);
        assert_eq!(f.outcome("R3"), Outcome::NotMeasured);
    }
}
