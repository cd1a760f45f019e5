//! Test doubles for Tessera's own tests (feature `test-doubles`).

use super::{AREA_SPRING, CLOCK, MEAN_AGE};
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};
use tessera_abi::config::{parse, Config};
use tessera_abi::{
    CellView, EnergyInput, EnergyObject, Entry, FateObject, FateOutput, Needs, ObserverObject, ObserverView,
    Plugin, Tissue, UserEnergyTerm, UserFateRule, UserObserver,
};

/// The example's models plus the test doubles.
pub struct WithDoubles;

impl Plugin for WithDoubles {
    const FATE_RULES: &'static [Entry<FateObject>] = &[
        CLOCK,
        Entry::raw(
            "panicking",
            "test double: panics once now ≥ config.at",
            build_panicking,
        ),
        Entry::raw(
            "invalid",
            "test double: returns config.death, config.division",
            build_invalid,
        ),
        Entry::raw(
            "checks_view",
            "test double: checks the identities of every CellView it is shown (an error names the first that fails); death and division 0.02",
            build_checks_view,
        ),
    ];
    const ENERGY_TERMS: &'static [Entry<EnergyObject>] = &[
        AREA_SPRING,
        Entry::raw(
            "panicking",
            "test double: panics after config.calls calls",
            build_panicking_energy,
        ),
    ];
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[
        MEAN_AGE,
        Entry::raw(
            "panicking",
            "test double: panics at the sample with acceptances ≥ config.at",
            build_panicking_observer,
        ),
        Entry::raw(
            "view_sums",
            "test double: sums over the observer's CellViews, for identities the test checks against the domain and the state file",
            build_view_sums,
        ),
        Entry::raw(
            "term_energy_sum",
            "test double: the sum of every cell's term_energies (declares TERM_ENERGIES if config.declare)",
            build_term_energy_sum,
        ),
    ];
}

/// The root module of the test build.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
    tessera_abi::root_module::<WithDoubles>()
}

#[derive(Serialize, Deserialize, Default)]
struct At {
    at: u64,
}
impl Config for At {}

struct Panicking(u64);

impl UserFateRule for Panicking {
    fn probabilities(&self, _cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String> {
        // The `doubles-fixed` build is the same rule "fixed": it never panics.
        if tissue.now >= self.0 && !cfg!(feature = "doubles-fixed") {
            panic!("deliberate test panic at acceptance {}", tissue.now);
        }
        Ok(FateOutput {
            death: 0.0,
            division: 0.0,
        })
    }
}

fn build_panicking(config: &str) -> Result<FateObject, String> {
    let c: At = parse(config)?;
    Ok(FateObject::new(Panicking(c.at)))
}

#[derive(Serialize, Deserialize, Default)]
struct Invalid {
    death: f64,
    division: f64,
}
impl Config for Invalid {}

impl UserFateRule for Invalid {
    fn probabilities(&self, _cell: &CellView<'_>, _tissue: &Tissue) -> Result<FateOutput, String> {
        Ok(FateOutput {
            death: self.death,
            division: self.division,
        })
    }
}

fn build_invalid(config: &str) -> Result<FateObject, String> {
    // `NaN` is written `NaN` in RON.
    Ok(FateObject::new(parse::<Invalid>(config)?))
}

#[derive(Serialize, Deserialize, Default)]
struct Calls {
    calls: u64,
}
impl Config for Calls {}

struct PanickingEnergy {
    after: u64,
    calls: AtomicU64,
}

impl UserEnergyTerm for PanickingEnergy {
    fn cell_energy(&self, _cell: &EnergyInput) -> Result<f64, String> {
        if self.calls.fetch_add(1, Ordering::Relaxed) >= self.after {
            panic!("deliberate test panic in an energy term");
        }
        Ok(0.0)
    }
}

fn build_panicking_energy(config: &str) -> Result<EnergyObject, String> {
    let c: Calls = parse(config)?;
    Ok(EnergyObject::new(PanickingEnergy {
        after: c.calls,
        calls: AtomicU64::new(0),
    }))
}

struct PanickingObserver(u64);

impl UserObserver for PanickingObserver {
    fn columns(&self) -> Vec<String> {
        vec!["doomed".to_string()]
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        if input.acceptances >= self.0 {
            panic!("deliberate test panic in an observer");
        }
        Ok(vec![input.acceptances as f64])
    }
}

fn build_panicking_observer(config: &str) -> Result<ObserverObject, String> {
    let c: At = parse(config)?;
    Ok(ObserverObject::new(PanickingObserver(c.at)))
}

#[derive(Serialize, Deserialize, Default)]
struct Declare {
    declare: bool,
}
impl Config for Declare {}

/// Column `term_energy_sum`: Σ over cells of Σ `term_energies` (0 when
/// the engine maintains none, i.e. without the declaration).
struct TermEnergySum(bool);

impl UserObserver for TermEnergySum {
    fn columns(&self) -> Vec<String> {
        vec!["term_energy_sum".to_string()]
    }
    fn needs(&self) -> Needs {
        if self.0 {
            Needs::TERM_ENERGIES
        } else {
            Needs::NONE
        }
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        Ok(vec![input
            .cells
            .iter()
            .map(|c| c.term_energies.iter().sum::<f64>())
            .sum()])
    }
}

fn build_term_energy_sum(config: &str) -> Result<ObserverObject, String> {
    let c: Declare = parse(config)?;
    Ok(ObserverObject::new(TermEnergySum(c.declare)))
}

/// Identities every cell a rule is shown must satisfy: its perimeter is its
/// shared edges plus its wall edges, its age is `now − birth`, its position
/// and centroid lie in the box `[0, config.size]²`, and an unmarked cell has
/// its type's mechanics (`config.stiffness`, `adhesion`, `pressure`).
#[derive(Serialize, Deserialize, Default)]
struct ViewChecks {
    size: f64,
    stiffness: f64,
    adhesion: f64,
    pressure: f64,
}
impl Config for ViewChecks {}

impl UserFateRule for ViewChecks {
    fn probabilities(&self, cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String> {
        let shared: f64 = cell.neighbours.iter().map(|n| n.shared_length).sum();
        let gap = cell.perimeter - shared - cell.wall_length;
        let inside = |v: f64| (0.0..=self.size).contains(&v);
        let mut ids: Vec<u32> = cell.neighbours.iter().map(|n| n.id).collect();
        ids.sort_unstable();
        ids.dedup();
        let problem = if gap.abs() > 1e-9 * cell.perimeter {
            Some(format!(
                "perimeter {} ≠ shared {shared} + wall {}",
                cell.perimeter, cell.wall_length
            ))
        } else if cell.age != tissue.now - cell.birth {
            Some(format!(
                "age {} ≠ now {} − birth {}",
                cell.age, tissue.now, cell.birth
            ))
        } else if !(inside(cell.x) && inside(cell.y) && inside(cell.centroid_x) && inside(cell.centroid_y)) {
            Some(format!(
                "position ({}, {}) or centroid ({}, {}) outside the box",
                cell.x, cell.y, cell.centroid_x, cell.centroid_y
            ))
        } else if ids.len() != cell.neighbours.len() || ids.contains(&cell.id) {
            Some("neighbour ids repeat or name the cell itself".to_string())
        } else if cell.touches_wall() != (cell.wall_length > 0.0)
            || (cell.sides as usize) < cell.neighbour_count()
        {
            Some(format!(
                "wall flag, wall length {} or sides {} wrong",
                cell.wall_length, cell.sides
            ))
        } else if (cell.stiffness, cell.adhesion, cell.pressure)
            != (self.stiffness, self.adhesion, self.pressure)
        {
            Some(format!(
                "mechanics ({}, {}, {}) of an unmarked cell",
                cell.stiffness, cell.adhesion, cell.pressure
            ))
        } else if !(tissue.mean_area > 0.0 && tissue.relaxed_mean_area > 0.0 && tissue.reference_area > 0.0) {
            Some("means not positive".to_string())
        } else {
            None
        };
        match problem {
            Some(p) => Err(format!("cell {} at {}: {p}", cell.id, tissue.now)),
            None => Ok(FateOutput {
                death: 0.02,
                division: 0.02,
            }),
        }
    }
}

fn build_checks_view(config: &str) -> Result<FateObject, String> {
    Ok(FateObject::new(parse::<ViewChecks>(config)?))
}

/// Columns of sums over the observer's cells, each one side of an identity
/// the test checks: `v_area` (Σ A), `v_area_cx`, `v_area_cy` (Σ A·centroid),
/// `v_wall` (Σ wall length), `v_perimeter_gap` (Σ P − Σ shared − Σ wall),
/// `v_neighbour_asym` (Σ over neighbour pairs of i³ − j³: 0 when the relation
/// is symmetric), `v_shared_asym` (Σ (i − j)·shared), `v_mean_area_gap`
/// (tissue mean − Σ A / cells), `v_age_gap` (Σ |age − (now − birth)|),
/// `v_x`, `v_y` (Σ position), `v_dying`, `v_dividing`, `v_protected` (unmarked),
/// `v_pressure` (Σ λ).
struct ViewSums;

const VIEW_SUMS: [&str; 15] = [
    "v_area",
    "v_area_cx",
    "v_area_cy",
    "v_wall",
    "v_perimeter_gap",
    "v_neighbour_asym",
    "v_shared_asym",
    "v_mean_area_gap",
    "v_age_gap",
    "v_x",
    "v_y",
    "v_dying",
    "v_dividing",
    "v_protected",
    "v_pressure",
];

impl UserObserver for ViewSums {
    fn columns(&self) -> Vec<String> {
        VIEW_SUMS.iter().map(|c| c.to_string()).collect()
    }
    fn needs(&self) -> Needs {
        Needs::CENTROID
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        let mut v = [0.0; 15];
        let now = input.tissue.now;
        for c in input.cells.iter().filter(|c| !c.phantom) {
            v[0] += c.area;
            v[1] += c.area * c.centroid_x;
            v[2] += c.area * c.centroid_y;
            v[3] += c.wall_length;
            let shared: f64 = c.neighbours.iter().map(|n| n.shared_length).sum();
            v[4] += c.perimeter - shared - c.wall_length;
            for n in c.neighbours.iter() {
                v[5] += (c.id as f64).powi(3) - (n.id as f64).powi(3);
                v[6] += (c.id as f64 - n.id as f64) * n.shared_length;
            }
            v[8] += (c.age as f64 - (now - c.birth) as f64).abs();
            v[9] += c.x;
            v[10] += c.y;
            match c.fate {
                tessera_abi::FateState::Dying => v[11] += 1.0,
                tessera_abi::FateState::Dividing => v[12] += 1.0,
                tessera_abi::FateState::Normal => {}
            }
            // As the state file says `protected`: an unmarked daughter.
            if c.protected && matches!(c.fate, tessera_abi::FateState::Normal) {
                v[13] += 1.0;
            }
            v[14] += c.pressure;
        }
        v[7] = input.tissue.mean_area - v[0] / input.tissue.cells as f64;
        Ok(v.to_vec())
    }
}

fn build_view_sums(_config: &str) -> Result<ObserverObject, String> {
    Ok(ObserverObject::new(ViewSums))
}
