//! The relaxation stage (`relaxation: Acceptances(n)`, issue 22): before
//! the protocol, the start state relaxes under the scenario's own mechanics
//! — its cell types, energy terms, temperature, move scheme and
//! `reference_area` — with fate off (no marks, deaths or divisions) and every
//! boundary held still, in the state file's own domain; then the protocol
//! runs from the relaxed state with its clock at 0, exactly as a run of the
//! scenario started from that state with the option off would.
//!
//! This module is data only: the two scenarios the stage splits a scenario
//! into. Running them (the held boundary, the relaxation's own random
//! stream, `relaxation.csv`, checkpoints) is `tessera-runner`'s job.
//!
//! - [`Scenario::relaxation_stage`]: the state file's cells as the file has
//!   them — before `initial.types` re-types them and before
//!   `initial.phantoms` fills the boundary's domain beyond the state's (a
//!   channel stays closed: the real cells relax in their box) — with no fate
//!   rule, no observers, no pictures and no frames. In a re-typed start (the
//!   sorting scenarios) every cell relaxes as the assignment's `first` type
//!   (the baseline, stiff cells), since the relaxed tissue is re-typed after;
//!   relaxing the two types would start the de-mixing with fate off.
//! - [`Scenario::after_relaxation`]: the scenario itself, started from the
//!   relaxation's end state, without the option.
//!
//! Cells in transition: a state file's fate marks (`dying`, `dividing`,
//! `protected`) are not carried into any run (every run starts with every
//! cell normal, with its type's mechanics), so the relaxation has none, and
//! with fate off it makes none.

use crate::model::{Initial, MeansSpec, PluginRef, Relaxation, Scenario, Stop, TypeAssignment};
use std::path::Path;

impl Scenario {
    /// The scenario of this scenario's relaxation stage (see the module), or
    /// `None` without one. Its boundary is still this scenario's; the runner
    /// replaces it by a static boundary with the state's domain.
    pub fn relaxation_stage(&self) -> Option<Scenario> {
        let (max_iterations, max_acceptances) = match self.relaxation {
            Relaxation::None => return None,
            Relaxation::Acceptances(n) => (self.stop.max_iterations, Some(n)),
            Relaxation::Proposals(n) => (n, None),
        };
        let mut s = self.clone();
        s.relaxation = Relaxation::None;
        s.fate = PluginRef::none();
        s.observers.clear();
        s.reference_means = MeansSpec::FromInitial;
        s.stop = Stop {
            max_iterations,
            max_acceptances,
            convergence: None,
        };
        s.output.pictures = false;
        s.output.frames = None;
        s.output.colour = None;
        if let Initial::FromState { types, phantoms, .. } = &mut s.initial {
            *phantoms = None;
            if let Some(t) = types.as_ref() {
                let first = t.parts().0.to_string();
                // Every cell `first`, without a draw from the RNG.
                *types = Some(TypeAssignment::Segregated {
                    second: first.clone(),
                    first,
                    fraction: 1.0,
                });
            }
        }
        Some(s)
    }

    /// The protocol after the relaxation: this scenario started from `state`
    /// (the relaxation's end state, an absolute path) without the option.
    pub fn after_relaxation(&self, state: &Path) -> Scenario {
        let mut s = self.clone();
        s.relaxation = Relaxation::None;
        if let Initial::FromState { path, .. } = &mut s.initial {
            *path = state.display().to_string();
        }
        s
    }

    /// The problems of the `relaxation` field (for [`Scenario::resolve`]).
    pub(crate) fn relaxation_problems(&self) -> Vec<String> {
        let mut p = Vec::new();
        if let Relaxation::Acceptances(0) | Relaxation::Proposals(0) = self.relaxation {
            p.push(format!(
                "`{}`: a relaxation is at least 1; write `None` for none",
                self.relaxation.label()
            ));
        }
        if self.relaxation != Relaxation::None && matches!(self.initial, Initial::Random { .. }) {
            p.push(
                "a relaxation relaxes a start state: it needs `initial: FromState(...)` \
                 (a random placement is what the initial optimisation relaxes)"
                    .to_string(),
            );
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SORTING: &str = r#"Scenario(
        name: "t", seed: 3,
        boundary: (name: "box_walls", params: (width: 50, height: 40.0)),
        cell_types: { "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0), "b": (stiffness: 0.5, adhesion: 1.0, pressure: 1.0) },
        initial: FromState(path: "s.json", types: Mixed(first: "a", second: "b", fraction: 0.5), phantoms: (cell_type: "b")),
        energy: [(name: "perimeter_elasticity")],
        fate: (name: "area"),
        observers: [(name: "population")],
        monte_carlo: (temperature: 1.0),
        stop: (max_iterations: 777, max_acceptances: Some(50)),
        relaxation: Acceptances(12),
    )"#;

    #[test]
    fn the_stage_keeps_the_mechanics_and_drops_fate_observers_types_and_phantoms() {
        let s = crate::parse_str(SORTING, Path::new("t.ron")).unwrap();
        assert_eq!(s.relaxation, Relaxation::Acceptances(12));
        let r = s.relaxation_stage().unwrap();
        assert_eq!(r.cell_types, s.cell_types);
        assert_eq!(r.monte_carlo, s.monte_carlo);
        assert_eq!(r.energy, s.energy);
        assert_eq!(r.fate.name, "none");
        assert!(r.observers.is_empty());
        assert_eq!((r.stop.max_iterations, r.stop.max_acceptances), (777, Some(12)));
        let Initial::FromState { types, phantoms, .. } = &r.initial else {
            panic!("{:?}", r.initial)
        };
        assert!(phantoms.is_none());
        assert_eq!(
            types,
            &Some(TypeAssignment::Segregated {
                first: "a".into(),
                second: "a".into(),
                fraction: 1.0
            })
        );
        assert_eq!(r.relaxation_stage(), None);
        let mut p = s.clone();
        p.relaxation = Relaxation::Proposals(9);
        let r = p.relaxation_stage().unwrap();
        assert_eq!((r.stop.max_iterations, r.stop.max_acceptances), (9, None));
    }

    #[test]
    fn the_protocol_is_the_scenario_from_the_relaxed_state() {
        let s = crate::parse_str(SORTING, Path::new("t.ron")).unwrap();
        let p = s.after_relaxation(Path::new("/x/relaxation.state.json"));
        let mut expected = s.clone();
        expected.relaxation = Relaxation::None;
        let Initial::FromState { path, .. } = &mut expected.initial else {
            unreachable!()
        };
        *path = "/x/relaxation.state.json".into();
        assert_eq!(p, expected);
    }

    #[test]
    fn labels_round_trip_and_bad_ones_are_refused() {
        for r in [
            Relaxation::None,
            Relaxation::Acceptances(10_000),
            Relaxation::Proposals(3),
        ] {
            assert_eq!(Relaxation::from_label(&r.label()), Some(r));
        }
        assert_eq!(
            Relaxation::from_label("Acceptances(10_000)"),
            Some(Relaxation::Acceptances(10_000))
        );
        for bad in [
            "Acceptances",
            "Acceptances(1.5)",
            "Sweeps(3)",
            "10000",
            "Acceptances(-1)",
        ] {
            assert_eq!(Relaxation::from_label(bad), None, "{bad}");
        }
    }
}
