//! Initial states derived from a saved state: two-type assignments (mixed,
//! segregated) and filling the domain beyond the state's with phantom cells
//! (paper, Methods "Expansion Configuration" and "De-Mixing and Mixing").
//!
//! Both use the run's seeded RNG before the engine does, so a scenario and a
//! seed give the same initial state every time.

use rand::seq::SliceRandom;
use rand::RngExt;
use serde::{Deserialize, Serialize};
use tessera_core::cell::{CellRecord, CellTypeId};
use tessera_core::geometry::{CellId, Polygon, Vec2};
use tessera_core::SimRng;

/// Re-typing the cells of a state into two types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TypeAssignment {
    /// Exactly `round(fraction · N)` cells, drawn uniformly at random (a
    /// seeded shuffle), get `first`; the others get `second`.
    Mixed {
        /// Type name of the drawn cells.
        first: String,
        /// Type name of the rest.
        second: String,
        /// Fraction of `first`, in [0, 1] (paper: 0.5).
        fraction: f64,
    },
    /// The `round(fraction · N)` cells with the smallest generator `x` (ties
    /// by id) get `first`, the others `second`: every `first` cell lies left
    /// of every `second` cell.
    Segregated {
        /// Type name of the left cells (paper: the stiff ones).
        first: String,
        /// Type name of the right cells.
        second: String,
        /// Fraction of `first`, in [0, 1] (paper: 0.5).
        fraction: f64,
    },
}

impl TypeAssignment {
    /// `(first, second, fraction)`.
    pub fn parts(&self) -> (&str, &str, f64) {
        match self {
            TypeAssignment::Mixed {
                first,
                second,
                fraction,
            }
            | TypeAssignment::Segregated {
                first,
                second,
                fraction,
            } => (first, second, *fraction),
        }
    }
}

/// Filling the part of the boundary's domain that the state does not cover.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhantomFill {
    /// Type of the new cells (normally one with `phantom: true`).
    pub cell_type: String,
}

/// Give `first` to `round(fraction · N)` cells and `second` to the rest (see [`TypeAssignment`]).
pub fn assign_types(
    cells: &mut [(CellRecord, Vec2)],
    segregated: bool,
    first: CellTypeId,
    second: CellTypeId,
    fraction: f64,
    rng: &mut SimRng,
) {
    let k = (fraction * cells.len() as f64).round() as usize;
    let mut order: Vec<usize> = (0..cells.len()).collect();
    if segregated {
        order.sort_by(|&i, &j| {
            cells[i]
                .1
                .x
                .total_cmp(&cells[j].1.x)
                .then(cells[i].0.id.cmp(&cells[j].0.id))
        });
    } else {
        order.shuffle(rng);
    }
    for (rank, &i) in order.iter().enumerate() {
        cells[i].0.cell_type = if rank < k { first } else { second };
    }
}

/// Generators for the part of `domain` outside `covered`, at `density`
/// (cells/µm²): `round(density · (|domain| − |covered|))` points uniformly at
/// random there (rejection sampling in the bounding box), ids from `first_id`.
pub fn fill_outside(
    domain: &Polygon,
    covered: &Polygon,
    density: f64,
    cell_type: CellTypeId,
    first_id: CellId,
    rng: &mut SimRng,
) -> Result<Vec<(CellRecord, Vec2)>, String> {
    let extra = domain.area() - covered.area();
    let n = (density * extra).round().max(0.0) as usize;
    let (lo, hi) = domain.bounding_box();
    let mut out = Vec::with_capacity(n);
    let max_tries = 10_000 * n + 1000;
    let mut tries = 0;
    while out.len() < n {
        tries += 1;
        if tries > max_tries {
            return Err(format!(
                "placed only {} of {n} phantom cells: the domain beyond the state's is too thin",
                out.len()
            ));
        }
        let p = Vec2::new(
            lo.x + (hi.x - lo.x) * rng.random::<f64>(),
            lo.y + (hi.y - lo.y) * rng.random::<f64>(),
        );
        if domain.contains(p) && !covered.contains(p) {
            let id = first_id + out.len() as CellId;
            out.push((
                CellRecord {
                    id,
                    cell_type,
                    parent: None,
                    birth: 0,
                },
                p,
            ));
        }
    }
    Ok(out)
}
