//! The initial cells of a scenario: placed at random, or read from a saved
//! state ([`read_state`]) and derived from it — two-type assignments (mixed,
//! segregated) and filling the domain beyond the state's with phantom cells
//! (paper, Methods "Expansion Configuration" and "De-Mixing and Mixing").
//!
//! All of them use the run's seeded RNG before the engine does, so a scenario
//! and a seed give the same initial state every time.

use crate::model::{Initial, PhantomFill, TypeAssignment, MAX_CELLS, MAX_CELLS_REASON};
use rand::seq::SliceRandom;
use rand::RngExt;
use std::path::Path;
use tessera_core::cell::{CellRecord, CellType, CellTypeId};
use tessera_core::geometry::{CellId, Polygon, Vec2};
use tessera_core::state::TissueState;
use tessera_core::SimRng;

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

/// The initial cells of `initial` in the boundary's `domain` (`None` when
/// the boundary is invalid: then only the options are checked), typed by
/// `cell_types`; every problem is pushed (`defined` lists the type names for
/// messages). Draws from `rng` before the engine does.
pub(crate) fn initial_cells(
    initial: &Initial,
    base_dir: &Path,
    domain: &Option<Polygon>,
    cell_types: &[CellType],
    defined: impl Fn() -> String,
    rng: &mut SimRng,
    push: &mut impl FnMut(String, String),
) -> Vec<(CellRecord, Vec2)> {
    let mut cells = Vec::new();
    match initial {
        Initial::Random { count, cell_type } => {
            let mut ok = true;
            if *count == 0 {
                push("initial.count".into(), "must be ≥ 1 cell".into());
                ok = false;
            } else if *count > MAX_CELLS {
                push(
                    "initial.count".into(),
                    format!("must be at most {MAX_CELLS}, got {count}: {MAX_CELLS_REASON}"),
                );
                ok = false;
            }
            let type_index = cell_types.iter().position(|t| &t.name == cell_type);
            if type_index.is_none() {
                push(
                    "initial.cell_type".into(),
                    format!(
                        "cell type `{cell_type}` is not defined; defined types: {}",
                        defined()
                    ),
                );
                ok = false;
            }
            if let (true, Some(domain), Some(t)) = (ok, &domain, type_index) {
                match tessera_core::placement::uniform_random(domain, *count as usize, rng) {
                    Ok(points) => {
                        cells = points
                            .into_iter()
                            .enumerate()
                            .map(|(i, p)| (record(i as u32, t as CellTypeId), p))
                            .collect();
                    }
                    Err(e) => push("initial.count".into(), e.to_string()),
                }
            }
        }
        Initial::FromState {
            path,
            types,
            phantoms,
        } => {
            let full = base_dir.join(path);
            match read_state(&full) {
                Err(msg) => push("initial.path".into(), msg),
                Ok(state) => {
                    // With `phantoms` the domains differ on purpose.
                    let compare = domain.as_ref().filter(|_| phantoms.is_none());
                    check_state_domain(&state, &full, compare, push);
                    // With `types` every cell is re-typed, so the state's own names need not be defined.
                    let lookup: Vec<CellType> = match types {
                        Some(_) => state
                            .cell_types
                            .iter()
                            .map(|(n, m)| CellType::new(n.clone(), *m))
                            .collect(),
                        None => cell_types.to_vec(),
                    };
                    match state.initial_cells(&lookup) {
                        Err(e) => push("initial.path".into(), format!("{}: {e}", full.display())),
                        Ok(c) => {
                            if c.len() as u64 > MAX_CELLS {
                                push(
                                    "initial.path".into(),
                                    format!(
                                        "{}: more than {MAX_CELLS} cells: {MAX_CELLS_REASON}",
                                        full.display()
                                    ),
                                );
                            } else if let Some(domain) = &domain {
                                let outside: Vec<String> = c
                                    .iter()
                                    .filter(|(_, p)| !domain.contains(*p))
                                    .take(5)
                                    .map(|(r, p)| format!("cell {} at ({}, {})", r.id, p.x, p.y))
                                    .collect();
                                if outside.is_empty() {
                                    cells = c;
                                    derive_initial(
                                        &mut cells,
                                        &state,
                                        Some(domain),
                                        cell_types,
                                        types.as_ref(),
                                        phantoms.as_ref(),
                                        rng,
                                        push,
                                    );
                                } else {
                                    push(
                                        "initial.path".into(),
                                        format!(
                                            "{}: cells lie outside the boundary's domain: {}",
                                            full.display(),
                                            outside.join(", ")
                                        ),
                                    );
                                }
                            } else {
                                // No domain (the boundary is invalid): still check the options.
                                cells = c;
                                derive_initial(
                                    &mut cells,
                                    &state,
                                    None,
                                    cell_types,
                                    types.as_ref(),
                                    phantoms.as_ref(),
                                    rng,
                                    push,
                                );
                            }
                        }
                    }
                }
            }
        }
    }
    cells
}

/// Apply `FromState`'s `types` and `phantoms` options to the state's cells.
#[allow(clippy::too_many_arguments)]
fn derive_initial(
    cells: &mut Vec<(CellRecord, Vec2)>,
    state: &TissueState,
    domain: Option<&Polygon>,
    types: &[CellType],
    assignment: Option<&TypeAssignment>,
    phantoms: Option<&PhantomFill>,
    rng: &mut tessera_core::SimRng,
    push: &mut impl FnMut(String, String),
) {
    let defined = || {
        types
            .iter()
            .map(|t| t.name.clone())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let index = |name: &str, field: &str, push: &mut dyn FnMut(String, String)| {
        let i = types.iter().position(|t| t.name == name);
        if i.is_none() {
            push(
                field.to_string(),
                format!("cell type `{name}` is not defined; defined types: {}", defined()),
            );
        }
        i.map(|i| i as CellTypeId)
    };
    if let Some(a) = assignment {
        let (first, second, fraction) = a.parts();
        let f = index(first, "initial.types.first", push);
        let s = index(second, "initial.types.second", push);
        let ok_fraction = (0.0..=1.0).contains(&fraction);
        if !ok_fraction {
            push(
                "initial.types.fraction".into(),
                format!("must be in [0, 1], got {fraction}"),
            );
        }
        if let (Some(f), Some(s), true) = (f, s, ok_fraction) {
            let segregated = matches!(a, TypeAssignment::Segregated { .. });
            assign_types(cells, segregated, f, s, fraction, rng);
        }
    }
    if let Some(fill) = phantoms {
        let (Some(t), Some(domain)) = (index(&fill.cell_type, "initial.phantoms.cell_type", push), domain)
        else {
            return;
        };
        let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
        let Ok(covered) = Polygon::new(vertices) else {
            return; // reported by check_state_domain
        };
        let density = cells.len() as f64 / covered.area();
        let next = cells.iter().map(|(r, _)| r.id).max().map_or(0, |m| m + 1);
        match fill_outside(domain, &covered, density, t, next, rng) {
            Ok(extra) => {
                tracing::info!(phantoms = extra.len(), "domain beyond the state filled");
                cells.extend(extra);
            }
            Err(e) => push("initial.phantoms".into(), e),
        }
    }
}

fn record(id: u32, cell_type: CellTypeId) -> CellRecord {
    CellRecord {
        id,
        cell_type,
        parent: None,
        birth: 0,
    }
}

/// Read and parse a state file; the error names the file.
pub fn read_state(path: &Path) -> Result<TissueState, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read state file: {e}", path.display()))?;
    let state: TissueState = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}:{}:{}: invalid state file: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    state
        .check_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(state)
}

fn check_state_domain(
    state: &TissueState,
    path: &Path,
    domain: Option<&Polygon>,
    push: &mut impl FnMut(String, String),
) {
    let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
    match Polygon::new(vertices) {
        Err(e) => push(
            "initial.path".into(),
            format!(
                "{}: the state's domain is not a valid polygon: {e}",
                path.display()
            ),
        ),
        Ok(p) => {
            if let Some(d) = domain {
                if p.vertices() != d.vertices() {
                    tracing::warn!(
                        "{}: the state's domain differs from the scenario boundary's; using the boundary",
                        path.display()
                    );
                }
            }
        }
    }
}
