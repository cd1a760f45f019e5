//! De-mixing and mixing of stiff and soft cells (paper, Figure 5):
//! segregation, interpenetration, the ratio of the types and their speeds.

use super::{list, n, ordered, per_rule, Claim, Evidence, Outcome};

const DEMIX: &str = "demixing";
const MIX: &str = "mixing";
const WITH_FATE: [&str; 4] = ["area", "perimeter", "random", "shape"];
const ALL: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];

pub(super) fn claims(ev: &Evidence) -> Vec<Claim> {
    let mut out = Vec::new();
    let get = |v: &[(&str, f64)], r: &str| v.iter().find(|x| x.0 == r).map_or(f64::NAN, |x| x.1);
    let (seg, ok) = per_rule(&ALL, |r| ev.mean(DEMIX, r, "sorting.segregation"));
    let none = get(&seg, "none");
    out.push(Claim {
        id: "S1",
        stage: DEMIX,
        paper: "death and division, irrespective of the rule, drives the separation of stiff and soft cells into distinct phases",
        criterion: "every rule ends with a lower segregation parameter S than none (the `sorting` observer's S)",
        ours: format!("S: {}", list(&seg)),
        outcome: Outcome::of(ok, WITH_FATE.iter().all(|r| get(&seg, r) < none)),
    });
    out.push(Claim {
        id: "S2",
        stage: DEMIX,
        paper: "the segregation parameter for the tissue without death and division is close to 1, signifying almost no segregation",
        criterion: "S of none ≥ 0.95",
        ours: format!("S none {}", n(none)),
        outcome: Outcome::of(none.is_finite(), none >= 0.95),
    });
    let three = ["area", "perimeter", "random"].map(|r| get(&seg, r));
    let (lo, hi) = three
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    out.push(Claim {
        id: "S3",
        stage: DEMIX,
        paper: "The area, perimeter and random rule produce approximately the same segregation and the shape rule produces less",
        criterion: "S of area, perimeter and random within 0.05 of each other, and shape's S above all three",
        ours: format!("spread of the three {}, shape {} against their highest {}", n(hi - lo), n(get(&seg, "shape")), n(hi)),
        outcome: Outcome::of(ok, hi - lo <= 0.05 && get(&seg, "shape") > hi),
    });
    let (interface, ok) = per_rule(&ALL, |r| ev.mean(MIX, r, "sorting.interface_length"));
    let o = ordered(&interface);
    out.push(Claim {
        id: "S4",
        stage: MIX,
        paper: "[the perimeter rule shows] the highest extent of interpenetration when starting from an initially segregated system",
        criterion: "the longest final stiff–soft interface is the perimeter rule's",
        ours: format!("{} (µm: {})", o.join(" > "), list(&interface)),
        outcome: Outcome::of(ok, o.first().is_some_and(|r| r == "perimeter")),
    });
    let size = get(&interface, "area").min(get(&interface, "perimeter"));
    let jammed = ["random", "shape", "none"]
        .iter()
        .map(|r| get(&interface, r))
        .fold(f64::NEG_INFINITY, f64::max);
    out.push(Claim {
        id: "S5",
        stage: MIX,
        paper: "The faster moving softer cells are unable to penetrate the slower moving stiffer cells in scenarios with no death and division or … random or shape-based … rules. In the scenarios with size-dependent … rules, the increased mobility and fluidity … allows for interpenetration",
        criterion: "the final interfaces of area and perimeter are both longer than those of random, shape and none",
        ours: format!("area/perimeter shortest {} µm, random/shape/none longest {} µm", n(size), n(jammed)),
        outcome: Outcome::of(ok, size > jammed),
    });
    let ratio = |stage: &str| {
        per_rule(&["area", "perimeter", "shape"], |r| {
            ev.mean(stage, r, "sorting.count.soft") / ev.mean(stage, r, "sorting.count.stiff")
        })
    };
    let ((d, ok_d), (m, ok_m)) = (ratio(DEMIX), ratio(MIX));
    out.push(Claim {
        id: "S6",
        stage: DEMIX,
        paper: "We expect the number of softer cells to be greater than the number of stiffer cells for death and division driven by the area, perimeter, and shape rules",
        criterion: "soft : stiff > 1 at the end of both de-mixing and mixing for area, perimeter and shape",
        ours: format!("soft : stiff de-mixing {}; mixing {}", list(&d), list(&m)),
        outcome: Outcome::of(ok_d && ok_m, d.iter().chain(&m).all(|(_, v)| *v > 1.0)),
    });
    // `speed` is the run's mean, `speed_late` the mean over the later half
    // of its intervals (the sorting observer's summary).
    let faster = |stage: &str, key: &str| {
        per_rule(&ALL, |r| {
            ev.mean(stage, r, &format!("sorting.{key}.soft"))
                / ev.mean(stage, r, &format!("sorting.{key}.stiff"))
        })
    };
    let (seg_speed, ok) = faster(MIX, "speed");
    out.push(Claim {
        id: "S7",
        stage: MIX,
        paper: "separated populations of softer cells showed high motility compared to separated populations of stiffer cells. This trend was observed irrespective of the various death and division rules, or an absence of death and division",
        criterion: "in the initially segregated tissue, soft cells are faster than stiff ones over the whole run (the paper: “all time points”) under every rule and none",
        ours: format!("soft/stiff speed: {}", list(&seg_speed)),
        outcome: Outcome::of(ok, seg_speed.iter().all(|(_, v)| *v > 1.0)),
    });
    let (mixed_speed, ok) = faster(DEMIX, "speed_late");
    out.push(Claim {
        id: "S8",
        stage: DEMIX,
        paper: "An initially mixed system segregated into soft, fast-moving cells and stiff, slow-moving cells",
        criterion: "in the initially mixed tissue, soft cells are faster than stiff ones at the end (over the later half of the run's speed intervals; the paper: “later time points”) under every rule with death and division",
        ours: format!("soft/stiff speed: {}", list(&mixed_speed)),
        outcome: Outcome::of(
            ok,
            mixed_speed.iter().filter(|(r, _)| *r != "none").all(|(_, v)| *v > 1.0),
        ),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::{Fixture, ALL};
    use super::super::Outcome;

    fn paper_like() -> Fixture {
        let mut f = Fixture::new();
        f.set(
            "demixing",
            "sorting.segregation",
            &[
                ("area", 0.80),
                ("perimeter", 0.78),
                ("random", 0.82),
                ("shape", 0.9),
                ("none", 0.98),
            ],
        );
        f.set(
            "mixing",
            "sorting.interface_length",
            &[
                ("area", 700.0),
                ("perimeter", 800.0),
                ("random", 500.0),
                ("shape", 480.0),
                ("none", 450.0),
            ],
        );
        for s in ["demixing", "mixing"] {
            f.set(s, "sorting.count.soft", &ALL.map(|r| (r, 480.0)));
            f.set(s, "sorting.count.stiff", &ALL.map(|r| (r, 420.0)));
            f.set(s, "sorting.speed.soft", &ALL.map(|r| (r, 3.0)));
            f.set(s, "sorting.speed.stiff", &ALL.map(|r| (r, 2.0)));
        }
        f.set("demixing", "sorting.speed_late.soft", &ALL.map(|r| (r, 3.0)));
        f.set("demixing", "sorting.speed_late.stiff", &ALL.map(|r| (r, 2.0)));
        f
    }

    #[test]
    fn figure5_as_the_paper_describes_it_passes() {
        let f = paper_like();
        for id in ["S1", "S2", "S3", "S4", "S5", "S6", "S7", "S8"] {
            assert_eq!(f.outcome(id), Outcome::Holds, "{id}: {:#?}", f.claims());
        }
    }

    #[test]
    fn criteria_fail_past_their_edges() {
        let mut f = paper_like();
        f.set("demixing", "sorting.segregation", &[("none", 0.949)]);
        assert_eq!(f.outcome("S2"), Outcome::Fails);
        assert_eq!(f.outcome("S1"), Outcome::Holds);
        f.set("demixing", "sorting.segregation", &[("shape", 0.95)]);
        assert_eq!(f.outcome("S1"), Outcome::Fails);
        let mut f = paper_like();
        f.set("demixing", "sorting.segregation", &[("random", 0.831)]); // spread 0.051
        assert_eq!(f.outcome("S3"), Outcome::Fails);
        let mut f = paper_like();
        f.set("mixing", "sorting.interface_length", &[("area", 499.0)]);
        assert_eq!(f.outcome("S5"), Outcome::Fails);
        assert_eq!(f.outcome("S4"), Outcome::Holds);
        f.set("mixing", "sorting.interface_length", &[("shape", 900.0)]);
        assert_eq!(f.outcome("S4"), Outcome::Fails);
        let mut f = paper_like();
        f.set("mixing", "sorting.count.soft", &[("shape", 420.0)]);
        assert_eq!(f.outcome("S6"), Outcome::Fails);
        let mut f = paper_like();
        f.set("mixing", "sorting.speed.soft", &[("none", 2.0)]);
        assert_eq!(f.outcome("S7"), Outcome::Fails);
        f.set("demixing", "sorting.speed_late.soft", &[("none", 1.0)]); // none is not part of S8
        assert_eq!(f.outcome("S8"), Outcome::Holds);
        // S8 reads the later half, not the run's mean.
        f.set("demixing", "sorting.speed.soft", &[("area", 1.0)]);
        assert_eq!(f.outcome("S8"), Outcome::Holds);
        f.set("demixing", "sorting.speed_late.soft", &[("area", 1.0)]);
        assert_eq!(f.outcome("S8"), Outcome::Fails);
    }
}
