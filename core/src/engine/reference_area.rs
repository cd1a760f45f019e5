//! `A_0`, the mean area available to each cell: the reference of Eq. 1's
//! pressure term and the `X_0` of the area rule, one value read by both
//! (through [`EnergyContext::reference_area`](crate::energy::EnergyContext)
//! and [`FateContext::reference_area`](crate::fate::FateContext)).
//!
//! ```math
//! A_0 = \frac{|D(t)|}{N(t)} \quad (\texttt{TracksDomain}), \qquad
//! A_0 = \frac{|D(t_0)|}{N(t_0)} \quad (\texttt{Fixed})
//! ```
//!
//! with `|D|` the domain area (µm²) and `N` the number of live cells,
//! phantoms included; `t_0` is the moment the rule is set (the start of the
//! run). The paper: "`A_o` … the mean area available to each cell (total
//! area available to all cells divided by the number of cells)" — it does
//! not say whether the area "available" shrinks with a compressing wall
//! (reading R7 of the calibration). With `TracksDomain` a uniform
//! compression changes no pressure term (every `A_i/A_0` stays), so the
//! term stores no density energy; with `Fixed` it stores
//! `λ N log(ρ A_0)`, and a death lowers it by about `λ`.
//!
//! A constant `A_0` adds `λ_i log A_0` to every cell's energy, which no move
//! changes: under `Fixed` the Monte Carlo moves are those of
//! `TracksDomain` as long as `N` and the domain stay (up to the last bit of
//! rounding in `log(A_i/A_0)`); what differs is the energy trace and the
//! area rule's `X_0`.

use super::Engine;
use serde::{Deserialize, Serialize};

/// How `A_0` is computed (the scenario field `reference_area`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReferenceArea {
    /// Domain area / N, recomputed after every death, division and wall
    /// move (the default, the shipped behaviour).
    #[default]
    TracksDomain,
    /// Domain area / N of the run's initial state, kept for the whole run.
    Fixed,
}

impl ReferenceArea {
    /// Every choice, in the order the book lists them.
    pub const ALL: [ReferenceArea; 2] = [ReferenceArea::TracksDomain, ReferenceArea::Fixed];

    /// The name a scenario writes.
    pub const fn name(self) -> &'static str {
        match self {
            ReferenceArea::TracksDomain => "TracksDomain",
            ReferenceArea::Fixed => "Fixed",
        }
    }

    /// `A_0` (µm²) for a tissue of `n` cells in a domain of `domain_area`
    /// (µm²), given the value so far (`current`, µm²).
    pub fn value(self, current: f64, domain_area: f64, n: usize) -> f64 {
        match self {
            ReferenceArea::TracksDomain => domain_area / n.max(1) as f64,
            ReferenceArea::Fixed => current,
        }
    }
}

impl Engine {
    /// How `A_0` is computed ([`EngineSetup::reference_area`](super::EngineSetup)).
    pub fn reference_area_rule(&self) -> ReferenceArea {
        self.reference_area_rule
    }

    /// `A_0` for the current domain and cell count under the engine's rule.
    pub(super) fn next_reference_area(&self) -> f64 {
        self.reference_area_rule
            .value(self.reference_area, self.tess.domain().area(), self.tess.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_the_domain_or_keeps_the_start() {
        assert_eq!(ReferenceArea::TracksDomain.value(100.0, 8100.0, 90), 90.0);
        assert_eq!(ReferenceArea::Fixed.value(100.0, 8100.0, 90), 100.0);
        assert_eq!(ReferenceArea::TracksDomain.value(100.0, 50.0, 0), 50.0);
        assert_eq!(ReferenceArea::default(), ReferenceArea::TracksDomain);
    }
}
