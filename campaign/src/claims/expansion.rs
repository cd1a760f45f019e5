//! Expansion into a channel (paper, Figure 4 and Table 4): early invasion,
//! stalling fronts, the order of the leading cells, and fluidity against
//! invasiveness.

use super::{list, n, ordered, per_rule, Claim, Evidence, Outcome};

const STAGE: &str = "channel";
const ALL: [&str; 5] = ["area", "perimeter", "random", "shape", "none"];
/// One cell length (µm), the paper's characteristic length.
const CELL: f64 = 10.0;

pub(super) fn claims(ev: &Evidence) -> Vec<Claim> {
    let mut out = Vec::new();
    let (early, ok) = per_rule(&ALL, |r| ev.mean(STAGE, r, "trace.lead_distance_quarter"));
    let (lo, hi) = early
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), (_, v)| {
            (l.min(*v), h.max(*v))
        });
    out.push(Claim {
        id: "E1",
        stage: STAGE,
        paper: "Early in the simulation, all the rules demonstrate similar invasiveness",
        criterion: "at a quarter of the run, the largest leading-cell distance is at most twice the smallest (the smallest taken as at least one cell length, 10 µm)",
        ours: format!("µm: {}", list(&early)),
        outcome: Outcome::of(ok, hi <= 2.0 * lo.max(CELL)),
    });
    let (advance, ok) = per_rule(&ALL, |r| {
        ev.mean(STAGE, r, "channel_invasion.final_lead_distance")
            - ev.mean(STAGE, r, "trace.lead_distance_half")
    });
    let get = |v: &[(&str, f64)], r: &str| v.iter().find(|x| x.0 == r).map_or(f64::NAN, |x| x.1);
    out.push(Claim {
        id: "E2",
        stage: STAGE,
        paper: "at larger times the area and perimeter rules have their leading cell fluctuating near the boundary whereas the random and shape rules cause the leading cell to continuously travel into the channel",
        criterion: "over the second half of the run the leading cell advances by less than one cell length (10 µm) under area and perimeter and by at least one under random and shape",
        ours: format!("advance (µm): {}", list(&advance)),
        outcome: Outcome::of(
            ok,
            ["area", "perimeter"].iter().all(|r| get(&advance, r) < CELL)
                && ["random", "shape"].iter().all(|r| get(&advance, r) >= CELL),
        ),
    });
    let (lead, ok) = per_rule(&ALL, |r| {
        ev.mean(STAGE, r, "channel_invasion.final_lead_distance")
    });
    let o = ordered(&lead);
    out.push(Claim {
        id: "E3",
        stage: STAGE,
        paper: "Table 4: distance travelled by the leading cell, random > shape > area > perimeter > none",
        criterion: "final leading-cell distance in exactly that order",
        ours: format!("{} ({})", o.join(" > "), list(&lead)),
        outcome: Outcome::of(ok, o == ["random", "shape", "area", "perimeter", "none"]),
    });
    let size = get(&lead, "area").max(get(&lead, "perimeter"));
    let jammed = get(&lead, "random").min(get(&lead, "shape"));
    out.push(Claim {
        id: "E4",
        stage: STAGE,
        paper: "This fluidity does not however translate into invasiveness into an empty channel",
        criterion: "the leading cells of area and perimeter (the fluid rules) both end behind those of random and shape",
        ours: format!("area/perimeter best {} µm, random/shape worst {} µm", n(size), n(jammed)),
        outcome: Outcome::of(ok, size < jammed),
    });
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::Fixture;
    use super::super::Outcome;

    /// Table 4's distances, early fronts at 8–12 µm, stalled size rules.
    fn paper_like() -> Fixture {
        let mut f = Fixture::new();
        let c = "channel";
        f.set(
            c,
            "trace.lead_distance_quarter",
            &[
                ("area", 12.0),
                ("perimeter", 11.0),
                ("random", 15.0),
                ("shape", 14.0),
                ("none", 8.0),
            ],
        );
        f.set(
            c,
            "trace.lead_distance_half",
            &[
                ("area", 20.0),
                ("perimeter", 18.0),
                ("random", 70.0),
                ("shape", 40.0),
                ("none", 13.0),
            ],
        );
        f.set(
            c,
            "channel_invasion.final_lead_distance",
            &[
                ("area", 23.9),
                ("perimeter", 20.9),
                ("random", 150.2),
                ("shape", 69.6),
                ("none", 15.6),
            ],
        );
        f
    }

    #[test]
    fn table4_as_the_paper_has_it_passes() {
        let f = paper_like();
        for id in ["E1", "E2", "E3", "E4"] {
            assert_eq!(f.outcome(id), Outcome::Holds, "{id}: {:#?}", f.claims());
        }
    }

    #[test]
    fn criteria_fail_past_their_edges() {
        let c = "channel";
        let mut f = paper_like();
        f.set(c, "trace.lead_distance_quarter", &[("random", 20.1)]); // > 2 × max(8, 10)
        assert_eq!(f.outcome("E1"), Outcome::Fails);
        let mut f = paper_like();
        f.set(c, "trace.lead_distance_half", &[("area", 13.8)]); // area advances 10.1 µm
        assert_eq!(f.outcome("E2"), Outcome::Fails);
        let mut f = paper_like();
        f.set(c, "channel_invasion.final_lead_distance", &[("area", 70.0)]);
        assert_eq!(f.outcome("E3"), Outcome::Fails);
        assert_eq!(f.outcome("E4"), Outcome::Fails);
    }
}
