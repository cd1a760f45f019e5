//! The state file says everything: its `total_energy` and every cell's
//! `energy` are Eq. 1 recomputed from the file alone — the generators, the
//! domain, `reference_area` and each cell's effective mechanics — by a slow
//! reference written here, independently of the engine: each Voronoi cell
//! is the domain clipped by the bisector half-plane of every other
//! generator (O(N²), convex domains only), and Eq. 1 is evaluated term by
//! term on the result.
//!
//! The run (`tests/data/turnover.ron`) ends with cells dying, dividing and
//! protected, so a file without effective mechanics (version 1) would not
//! give its own energy back: the test also shows that evaluating Eq. 1 with
//! the types' mechanics misses by far more than the tolerance.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use tessera_core::cell::Mechanics;
use tessera_core::state::{FateKind, TissueState, STATE_VERSION};

type P = [f64; 2];

/// What lies across an edge of a reference polygon.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Across {
    Wall,
    Cell(usize),
}

/// A convex polygon as vertices, each with the label of the edge that starts at it.
struct RefCell {
    vertices: Vec<(P, Across)>,
}

/// Keep the part of `poly` on `p`'s side of the bisector of `p` and `q`; the
/// new edge along the bisector is labelled `label`.
fn clip(poly: &[(P, Across)], p: P, q: P, label: Across) -> Vec<(P, Across)> {
    let n = [q[0] - p[0], q[1] - p[1]];
    let m = [(p[0] + q[0]) / 2.0, (p[1] + q[1]) / 2.0];
    // Signed distance (times |n|) from the bisector; ≤ 0 is p's side.
    let side = |v: P| (v[0] - m[0]) * n[0] + (v[1] - m[1]) * n[1];
    let mut out = Vec::with_capacity(poly.len() + 1);
    for k in 0..poly.len() {
        let (a, la) = poly[k];
        let (b, _) = poly[(k + 1) % poly.len()];
        let (sa, sb) = (side(a), side(b));
        let cut = |t: f64| [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t];
        match (sa <= 0.0, sb <= 0.0) {
            (true, true) => out.push((a, la)),
            (true, false) => {
                out.push((a, la));
                out.push((cut(sa / (sa - sb)), label));
            }
            (false, true) => out.push((cut(sa / (sa - sb)), la)),
            (false, false) => {}
        }
    }
    out
}

/// The Voronoi cells of `gens` in the convex `domain`, by brute force.
fn reference_cells(domain: &[P], gens: &[P]) -> Vec<RefCell> {
    gens.iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut poly: Vec<(P, Across)> = domain.iter().map(|&v| (v, Across::Wall)).collect();
            for (j, &q) in gens.iter().enumerate() {
                if j != i && !poly.is_empty() {
                    poly = clip(&poly, p, q, Across::Cell(j));
                }
            }
            RefCell { vertices: poly }
        })
        .collect()
}

impl RefCell {
    fn edges(&self) -> impl Iterator<Item = (f64, Across)> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |k| {
            let (a, l) = self.vertices[k];
            let (b, _) = self.vertices[(k + 1) % n];
            (((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt(), l)
        })
    }
    fn area(&self) -> f64 {
        let n = self.vertices.len();
        0.5 * (0..n)
            .map(|k| {
                let (a, _) = self.vertices[k];
                let (b, _) = self.vertices[(k + 1) % n];
                a[0] * b[1] - b[0] * a[1]
            })
            .sum::<f64>()
    }
    fn perimeter(&self) -> f64 {
        self.edges().map(|(l, _)| l).sum()
    }
}

/// Eq. 1 per cell: ½k(P − 2√(πA))² − ½Σ_j min(γ_i, γ_j) l_ij − λ ln(A/A0).
fn eq1(cells: &[RefCell], mech: &[Mechanics], a0: f64) -> Vec<f64> {
    cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (a, p) = (c.area(), c.perimeter());
            let m = mech[i];
            let elastic = 0.5 * m.stiffness * (p - 2.0 * (std::f64::consts::PI * a).sqrt()).powi(2);
            let adhesion: f64 = c
                .edges()
                .map(|(l, across)| match across {
                    Across::Cell(j) => m.adhesion.min(mech[j].adhesion) * l,
                    Across::Wall => 0.0,
                })
                .sum();
            let pressure = if m.pressure == 0.0 {
                0.0
            } else {
                -m.pressure * (a / a0).ln()
            };
            elastic - 0.5 * adhesion + pressure
        })
        .collect()
}

struct Recomputed {
    per_cell: Vec<f64>,
    areas: Vec<f64>,
    total: f64,
}

fn recompute(state: &TissueState, mech: &[Mechanics]) -> Recomputed {
    let gens: Vec<P> = state.cells.iter().map(|c| [c.x, c.y]).collect();
    let cells = reference_cells(&state.domain, &gens);
    let per_cell = eq1(&cells, mech, state.reference_area);
    Recomputed {
        total: per_cell.iter().sum(),
        areas: cells.iter().map(RefCell::area).collect(),
        per_cell,
    }
}

fn file_mechanics(state: &TissueState) -> Vec<Mechanics> {
    state
        .cells
        .iter()
        .map(|c| c.mechanics(&state.cell_types).expect("every cell has mechanics"))
        .collect()
}

/// The file's energies against the reference. Tolerances: the reference
/// computes the Voronoi vertices by another route (bisector clipping, not
/// circumcentres), so areas and energies agree to rounding, ~1e-13 relative;
/// 1e-9 leaves room for that and nothing else.
fn assert_energies_match(state: &TissueState, what: &str) -> Recomputed {
    let r = recompute(state, &file_mechanics(state));
    for (c, (&e, &a)) in state.cells.iter().zip(r.per_cell.iter().zip(&r.areas)) {
        assert!(
            (a - c.area).abs() <= 1e-9 * c.area.abs().max(1.0),
            "{what}: cell {}: reference area {a}, file {}",
            c.id,
            c.area
        );
        assert!(
            (e - c.energy).abs() <= 1e-9 * c.energy.abs().max(1.0),
            "{what}: cell {} ({:?}): Eq. 1 from the file gives {e}, the file says {}",
            c.id,
            c.fate,
            c.energy
        );
    }
    assert!(
        (r.total - state.total_energy).abs() <= 1e-9 * state.total_energy.abs(),
        "{what}: Eq. 1 from the file gives {}, the file says {}",
        r.total,
        state.total_energy
    );
    r
}

fn read_state(path: &Path) -> TissueState {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let s: TissueState = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    s.check_header().unwrap();
    s
}

#[test]
fn a_final_state_gives_its_own_energy_back_with_cells_in_transition() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = Command::new(env!("CARGO_BIN_EXE_tessera"))
        .args(["run", "tests/data/turnover.ron", "--out"])
        .arg(&out)
        .current_dir(root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let state = read_state(&out.join("final.state.json"));
    assert_eq!(state.version, STATE_VERSION);

    // The run must end with every fate state present, or the test proves little.
    let count = |k: FateKind| state.cells.iter().filter(|c| c.fate == k).count();
    for k in [
        FateKind::Dying,
        FateKind::Dividing,
        FateKind::Protected,
        FateKind::Normal,
    ] {
        assert!(
            count(k) > 0,
            "no {} cell at the end; change the scenario",
            k.as_str()
        );
    }
    for c in &state.cells {
        assert_eq!(c.fate_ends.is_some(), c.fate != FateKind::Normal, "cell {}", c.id);
        if let Some(ends) = c.fate_ends {
            assert!(
                ends > state.acceptances,
                "cell {}: ends at {ends}, now {}",
                c.id,
                state.acceptances
            );
        }
    }
    // Dying cells carry the dying pressure, dividing ones the scaled mechanics (defaults).
    let types: &BTreeMap<String, Mechanics> = &state.cell_types;
    let base = types["epithelial"];
    for c in &state.cells {
        let m = c.mechanics(types).unwrap();
        let expect = match c.fate {
            FateKind::Dying => Mechanics {
                pressure: -1.0,
                ..base
            },
            FateKind::Dividing => Mechanics {
                stiffness: 2.0 * base.stiffness,
                adhesion: 0.5 * base.adhesion,
                ..base
            },
            FateKind::Normal | FateKind::Protected => base,
        };
        assert_eq!(m, expect, "cell {} ({:?})", c.id, c.fate);
    }

    let with_file = assert_energies_match(&state, "turnover final state");

    // What version 1 could do: the types' mechanics for every cell. The
    // cells in transition make that miss by far more than the tolerance.
    let by_type: Vec<Mechanics> = state.cells.iter().map(|c| types[&c.cell_type]).collect();
    let v1 = recompute(&state, &by_type);
    let miss = (v1.total - state.total_energy).abs() / state.total_energy.abs();
    assert!(
        miss > 1e-4,
        "the types' mechanics give the file's energy too (miss {miss:e}): the test shows nothing"
    );
    assert!((with_file.total - state.total_energy).abs() < 1e-6 * (v1.total - state.total_energy).abs());
}

#[test]
fn a_once_shipped_version_1_state_is_read_and_gives_its_energy_back() {
    // Version 1 files hold no per-cell mechanics: every cell has its type's,
    // which is right for a state with no cell in transition (the relaxed state).
    // The fixture is the relaxed state shipped until session 17 (the previous
    // parameter set), byte for byte: the states shipped now are version 2.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/state-v1/relaxed.state.json");
    let state = read_state(&path);
    assert_eq!(state.version, 1);
    assert!(state
        .cells
        .iter()
        .all(|c| c.fate == FateKind::Normal && c.stiffness.is_none()));
    assert_energies_match(&state, "relaxed.state.json");
}

#[test]
fn an_unknown_version_is_refused_with_the_versions_this_build_reads() {
    let mut state =
        read_state(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/states/relaxed.state.json"));
    state.version = 3;
    let msg = state.check_header().unwrap_err().to_string();
    for v in tessera_core::state::STATE_VERSIONS_READ {
        assert!(msg.contains(&v.to_string()), "{msg}");
    }
    assert!(msg.contains('3'), "{msg}");
}
