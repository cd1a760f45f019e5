//! The kinetic tessellation's own invariants: its polygons are a function
//! of the mesh (a checkpoint round trip, which recomputes them, gives the
//! same bits and the same future), and a decoder refuses tampered meshes.

use super::*;
use crate::geometry::change::Proposal;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_tessellation(rng: &mut ChaCha8Rng, n: usize, l: f64) -> KineticTessellation {
    let gens: Vec<(CellId, Vec2)> = (0..n)
        .map(|i| {
            (
                i as CellId,
                Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l)),
            )
        })
        .collect();
    KineticTessellation::new(Polygon::rectangle(0.0, 0.0, l, l).unwrap(), &gens).unwrap()
}

/// Bits of every live cell's position and polygon.
fn bits(t: &KineticTessellation) -> Vec<(CellId, Vec<u64>)> {
    t.ids()
        .iter()
        .map(|&id| {
            let g = t.geometry(id);
            let p = t.position(id).unwrap();
            let mut b = vec![
                p.x.to_bits(),
                p.y.to_bits(),
                g.area.to_bits(),
                g.perimeter.to_bits(),
            ];
            for e in g.edges() {
                let n = match e.neighbor {
                    crate::geometry::Neighbor::Cell(j) => u64::from(j),
                    crate::geometry::Neighbor::Wall(k) => u64::from(k) | 1 << 40,
                };
                b.extend([
                    n,
                    e.a.x.to_bits(),
                    e.a.y.to_bits(),
                    e.b.x.to_bits(),
                    e.b.y.to_bits(),
                    e.length.to_bits(),
                ]);
            }
            (id, b)
        })
        .collect()
}

/// A `k` × `k` square lattice of generators 10 µm apart (from 5 µm), ids
/// row by row.
fn square_lattice(k: usize) -> Vec<(CellId, Vec2)> {
    let mut gens = Vec::new();
    for i in 0..k {
        for j in 0..k {
            gens.push((
                (i * k + j) as CellId,
                Vec2::new(5.0 + 10.0 * i as f64, 5.0 + 10.0 * j as f64),
            ));
        }
    }
    gens
}

/// Random small and large moves (most in place, patched), insertions and
/// removals, committed or reverted.
fn churn(t: &mut KineticTessellation, rng: &mut ChaCha8Rng, l: f64, steps: usize, next_id: &mut CellId) {
    for _ in 0..steps {
        let ids = t.ids().to_vec();
        match rng.random_range(0..20u32) {
            0 => {
                let p = Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l));
                if t.insert_cell(*next_id, p).is_ok() {
                    *next_id += 1;
                }
            }
            1 if ids.len() > 3 => {
                t.remove_cell(ids[rng.random_range(0..ids.len())]).unwrap();
            }
            _ => {
                let id = ids[rng.random_range(0..ids.len())];
                let s = [0.2, 0.5, 2.0][rng.random_range(0..3usize)];
                let p = t.position(id).unwrap() + Vec2::new(rng.random_range(-s..s), rng.random_range(-s..s));
                let p = Vec2::new(p.x.clamp(0.0, l), p.y.clamp(0.0, l));
                let _ = t.move_cells(&[(id, p)]);
            }
        }
        if rng.random_bool(0.6) {
            t.commit();
        } else {
            t.revert();
        }
    }
}

#[test]
fn polygons_are_a_function_of_the_mesh_and_survive_a_round_trip() {
    let l = 120.0;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut t = random_tessellation(&mut rng, 144, l);
    let mut next_id = 1000;
    churn(&mut t, &mut rng, l, 5000, &mut next_id);
    assert!(
        t.counts.in_place > 1000 && t.counts.flipped > 100 && t.counts.reinserted > 10,
        "{:?}",
        t.counts
    );
    // Recomputing every polygon from the mesh changes no bit.
    let mut fresh = t.clone();
    fresh.recompute_all_geometry();
    assert_eq!(bits(&fresh), bits(&t));
    // A checkpoint round trip (which recomputes them) neither; and both
    // copies go on identically.
    let bytes = postcard::to_stdvec(&t).unwrap();
    let mut back: KineticTessellation = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(bits(&back), bits(&t));
    let mut rng2 = rng.clone();
    let mut next2 = next_id;
    churn(&mut t, &mut rng, l, 500, &mut next_id);
    churn(&mut back, &mut rng2, l, 500, &mut next2);
    assert_eq!(bits(&back), bits(&t));
    t.validate().unwrap();
}

#[test]
fn decoding_refuses_a_tampered_mesh() {
    let l = 60.0;
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let t = random_tessellation(&mut rng, 40, l);
    let good = postcard::to_stdvec(&t).unwrap();
    postcard::from_bytes::<KineticTessellation>(&good)
        .unwrap()
        .validate()
        .unwrap();
    // Swap two vertices of an interior triangle (clockwise), point a
    // neighbour reference elsewhere, move a generator far off, list a cell
    // twice: each is an error, not a tessellation.
    type Tamper = Box<dyn Fn(&mut KineticTessellation)>;
    let tampered: Vec<Tamper> = vec![
        Box::new(|t| {
            let k = (0..t.mesh.tri.len())
                .find(|&k| t.mesh.tri[k].v.iter().all(|&v| v >= SENTINELS))
                .unwrap();
            t.mesh.tri[k].v.swap(0, 1);
        }),
        Box::new(|t| {
            let k = (0..t.mesh.tri.len())
                .find(|&k| t.mesh.tri[k].v.iter().all(|&v| v >= SENTINELS))
                .unwrap();
            t.mesh.tri[k].n[1] = t.mesh.tri[k].n[2];
        }),
        Box::new(|t| {
            t.mesh.pos[10] += Vec2::new(25.0, 17.0);
        }),
        Box::new(|t| {
            t.vid[12] = t.vid[11];
        }),
        Box::new(|t| {
            t.mesh.vtri[9] = t.mesh.vtri[8];
        }),
    ];
    for (k, f) in tampered.iter().enumerate() {
        let mut bad = t.clone();
        f(&mut bad);
        let bytes = postcard::to_stdvec(&bad).unwrap();
        let back = postcard::from_bytes::<KineticTessellation>(&bytes);
        assert!(
            back.is_err() || back.unwrap().validate().is_err(),
            "tampering {k} was not detected"
        );
    }
}

/// A checkpoint whose kinetic mesh was tampered with (an inverted triangle)
/// and whose checksum was then computed afresh is refused by the decoder,
/// with the reason; the untampered one decodes.
#[test]
fn a_checkpoint_with_a_tampered_mesh_and_a_fixed_up_checksum_is_an_error() {
    use crate::cell::{CellRecord, Mechanics};
    use crate::checkpoint::{Checkpoint, CheckpointError, EngineSnapshot, LoopState, PluginState};
    use crate::geometry::Tessellation;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let good = random_tessellation(&mut rng, 30, 50.0);
    let n = 30;
    let cp = |t: KineticTessellation| Checkpoint {
        run: LoopState::default(),
        engine: EngineSnapshot {
            tess: Tessellation::from_kinetic(t),
            type_names: vec!["a".into()],
            records: (0..n)
                .map(|id| {
                    Some(CellRecord {
                        id,
                        cell_type: 0,
                        parent: None,
                        birth: 0,
                    })
                })
                .collect(),
            mechanics: vec![
                Mechanics {
                    stiffness: 1.0,
                    adhesion: 1.0,
                    pressure: 1.0
                };
                n as usize
            ],
            energies: vec![0.0; n as usize],
            total: 0.0,
            reference_area: 1.0,
            phantoms: 0,
            rng: crate::rng_from_seed(1),
            stats: Default::default(),
            full_rebuild: false,
            sweep: 0,
            fate: None,
            failure: None,
            boundary: None,
        },
        observers: Vec::new(),
        extra: PluginState::default(),
    };
    assert!(Checkpoint::from_bytes(&cp(good.clone()).to_bytes().unwrap()).is_ok());
    let mut bad = good;
    let k = (0..bad.mesh.tri.len())
        .find(|&k| bad.mesh.tri[k].v.iter().all(|&v| v >= SENTINELS))
        .unwrap();
    bad.mesh.tri[k].v.swap(1, 2);
    // to_bytes computes the checksum of the tampered body.
    match Checkpoint::from_bytes(&cp(bad).to_bytes().unwrap()) {
        Err(CheckpointError::Codec(m)) => assert!(m.contains("kinetic"), "{m}"),
        other => panic!("a tampered mesh decoded: {:?}", other.map(|_| ())),
    }
}

/// Moves of `k` distinct random cells of `t` by up to `scale` µm in x and
/// y, kept in the square `[0, l]²`.
fn random_moves(
    t: &KineticTessellation,
    rng: &mut ChaCha8Rng,
    k: usize,
    scale: f64,
    l: f64,
) -> Vec<(CellId, Vec2)> {
    let ids = t.ids();
    let mut moves = Vec::new();
    while moves.len() < k {
        let id = ids[rng.random_range(0..ids.len())];
        if moves.iter().any(|m: &(CellId, Vec2)| m.0 == id) {
            continue;
        }
        let q = t.position(id).unwrap();
        let to = q + Vec2::new(rng.random_range(-scale..scale), rng.random_range(-scale..scale));
        moves.push((id, Vec2::new(to.x.clamp(0.0, l), to.y.clamp(0.0, l))));
    }
    moves
}

/// Asserts that every polygon of `t` is bit for bit what a rebuild of every
/// polygon from the mesh gives, then commits or reverts (at random).
fn equals_a_rebuild_then_closes(t: &mut KineticTessellation, rng: &mut ChaCha8Rng, what: &str) {
    let mut fresh = t.clone();
    fresh.recompute_all_geometry();
    assert_eq!(bits(t), bits(&fresh), "{what}");
    if rng.random_bool(0.5) {
        t.commit();
    } else {
        t.revert();
    }
}

/// After every move on a square lattice (cocircular: zero-length edges
/// dropped, appearing when a cell moves by 1e-9 µm) and every collective
/// move of five cells, the patched and rebuilt polygons are bit for bit
/// what a rebuild of every polygon from the mesh gives.
#[test]
fn patches_equal_rebuilds_bit_for_bit_after_every_move() {
    let gens = square_lattice(12);
    let mut t = KineticTessellation::new(Polygon::rectangle(0.0, 0.0, 120.0, 120.0).unwrap(), &gens).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for step in 0..3000 {
        let k = if step % 4 == 3 { 5 } else { 1 };
        let moves = random_moves(&t, &mut rng, k, [1e-9, 1e-3, 1.0][step % 3], 120.0);
        if t.move_cells(&moves).is_ok() {
            equals_a_rebuild_then_closes(&mut t, &mut rng, &format!("step {step}: {moves:?}"));
        }
    }
    assert!(
        t.counts.flipped > 100 && t.counts.in_place > 1000,
        "{:?}",
        t.counts
    );
}

/// On a random tissue, where a fifth of the cells touch the walls: after
/// every previewed move written, every move made the transactional way
/// and every collective move of five cells, each polygon is bit for bit
/// what a rebuild of every polygon from the mesh gives; many of the
/// patches kept a far end where an edge meets a wall.
#[test]
fn patches_at_the_walls_equal_rebuilds_bit_for_bit() {
    let l = 100.0;
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut t = random_tessellation(&mut rng, 300, l);
    let at_walls = cell::FAR_ENDS_AT_WALLS.with(|n| n.get());
    let mut previews = 0;
    for step in 0..3000 {
        let k = if step % 4 == 3 { 5 } else { 1 };
        let moves = random_moves(&t, &mut rng, k, [1e-6, 0.3, 1.0][step % 3], l);
        let made = if k == 1 {
            t.propose_move(moves[0].0, moves[0].1)
        } else {
            t.move_cells(&moves).map(|()| Proposal::Moved)
        };
        match made {
            Ok(Proposal::Previewed) => {
                previews += 1;
                t.apply_preview();
            }
            Ok(Proposal::Moved) => {}
            Err(_) => continue,
        }
        equals_a_rebuild_then_closes(&mut t, &mut rng, &format!("step {step}: {moves:?}"));
    }
    let at_walls = cell::FAR_ENDS_AT_WALLS.with(|n| n.get()) - at_walls;
    // Seed 31 gives 1 716 previews and 1 630 patches with a far end at a
    // wall; the bounds only make sure that both paths ran.
    assert!(previews > 1000 && at_walls > 300, "{previews} {at_walls}");
}

/// A re-layout after every commit changes nothing: two copies making the
/// same insertions, removals and moves (committed or reverted), one laid
/// out again each time, hold the same bits throughout; the laid-out one is
/// valid and has no free slots left.
#[test]
fn relayout_changes_no_bit() {
    let l = 100.0;
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut a = random_tessellation(&mut rng, 100, l);
    let mut b = a.clone();
    let mut next_id = 500;
    for step in 0..3000 {
        let ids = a.ids().to_vec();
        let op = rng.random_range(0..10u32);
        let r =
            |t: &mut KineticTessellation, rng: &mut ChaCha8Rng, next_id: CellId| -> Result<(), MoveError> {
                match op {
                    0 | 1 => t.insert_cell(
                        next_id,
                        Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l)),
                    ),
                    2 if ids.len() > 10 => t.remove_cell(ids[rng.random_range(0..ids.len())]),
                    _ => {
                        let id = ids[rng.random_range(0..ids.len())];
                        let s = [0.3, 3.0][rng.random_range(0..2usize)];
                        let p = t.position(id).unwrap()
                            + Vec2::new(rng.random_range(-s..s), rng.random_range(-s..s));
                        t.move_cells(&[(id, Vec2::new(p.x.clamp(0.0, l), p.y.clamp(0.0, l)))])
                    }
                }
            };
        let mut rng_b = rng.clone();
        let ra = r(&mut a, &mut rng, next_id);
        let rb = r(&mut b, &mut rng_b, next_id);
        assert_eq!(ra, rb, "step {step}");
        if op < 2 && ra.is_ok() {
            next_id += 1;
        }
        if rng.random_bool(0.7) {
            a.commit();
            b.commit();
        } else {
            a.revert();
            b.revert();
        }
        b.relayout();
        assert_eq!(bits(&a), bits(&b), "step {step}");
    }
    b.validate().unwrap();
    assert!(b.vfree.is_empty() && b.mesh.free.is_empty());
    assert!(
        !a.vfree.is_empty() || !a.mesh.free.is_empty(),
        "the run made no holes to lay out"
    );
}

/// Every polygon against a fresh spade tessellation of the same generators.
fn matches_spade(t: &KineticTessellation, what: &str) {
    let gens: Vec<(CellId, Vec2)> = t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect();
    let s = crate::geometry::Tessellation::new(t.domain().clone(), &gens).unwrap();
    for &id in t.ids() {
        let (a, b) = (t.geometry(id), s.geometry(id));
        assert!(
            (a.area - b.area).abs() <= 1e-9 * b.area.max(1.0),
            "{what}: cell {id}"
        );
        assert!(
            (a.perimeter - b.perimeter).abs() <= 1e-9 * b.perimeter.max(1.0),
            "{what}: cell {id}"
        );
    }
}

/// A domain grown past what the sentinels allow gets a new mesh with new
/// sentinels; a revert puts the old mesh back bit for bit.
#[test]
fn a_grown_domain_gets_new_sentinels() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let mut t = random_tessellation(&mut rng, 60, 50.0);
    let before = bits(&t);
    let old_sentinels = t.mesh.pos[..4].to_vec();
    t.set_domain(Polygon::rectangle(0.0, 0.0, 5000.0, 5000.0).unwrap())
        .unwrap();
    assert_ne!(t.mesh.pos[..4], old_sentinels[..], "the sentinels must move");
    matches_spade(&t, "grown");
    t.revert();
    assert_eq!(bits(&t), before);
    assert_eq!(t.mesh.pos[..4], old_sentinels[..]);
    t.validate().unwrap();
    t.set_domain(Polygon::rectangle(0.0, 0.0, 5000.0, 5000.0).unwrap())
        .unwrap();
    t.commit();
    t.validate().unwrap();
    matches_spade(&t, "grown, committed");
}

/// When the exact predicates cannot be relied on (never seen; forced
/// here), a move, an insertion and a removal fall back to a fresh mesh:
/// the result is valid and spade's, and a revert is exact.
#[test]
fn unreliable_predicates_fall_back_to_a_fresh_mesh() {
    let l = 50.0;
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    let mut t = random_tessellation(&mut rng, 60, l);
    let before = bits(&t);
    let ids = t.ids().to_vec();
    // A far move: removal (whose hole filling fails), insertion, flips.
    t.mesh.fail_next = true;
    let p = t.position(ids[5]).unwrap();
    t.move_cells(&[(ids[5], Vec2::new(l - p.x, l - p.y))]).unwrap();
    assert_eq!(t.kinetic_counts().rebuilds, 1);
    matches_spade(&t, "move");
    t.revert();
    assert_eq!(bits(&t), before);
    t.mesh.fail_next = true;
    t.insert_cell(999, Vec2::new(12.3, 45.6)).unwrap();
    matches_spade(&t, "insert");
    t.commit();
    t.validate().unwrap();
    // A move in place (no flip, no hole) leaves the failure for the removal.
    t.mesh.fail_next = true;
    t.move_cells(&[(ids[7], t.position(ids[7]).unwrap() + Vec2::new(0.01, 0.0))])
        .unwrap();
    assert_eq!(t.kinetic_counts().rebuilds, 2);
    t.remove_cell(ids[9]).unwrap();
    matches_spade(&t, "move and remove");
    t.commit();
    t.validate().unwrap();
    assert_eq!(t.kinetic_counts().rebuilds, 3);
}

/// A previewed move is bit for bit the transactional one: for random
/// single-cell moves (steps of 1e-9, 1e-3, 0.3 and 3 µm, so that previews
/// are held, refused for flips and re-insertions, and made for cells at the
/// walls) on a random tissue and on a square lattice (cocircular
/// generators, zero-length edges), with random insertions and removals in
/// between, a copy makes the same move with `move_cells`. A move made the
/// transactional way by `propose_move` leaves the copy's bits. A preview lists
/// exactly the cells the copy reports affected, each with the polygon the
/// copy now holds; applying it leaves every position and polygon with the
/// copy's bits after its commit; a preview that is dropped (by a revert or
/// a commit) changes no bit.
#[test]
fn a_preview_is_the_committed_move_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(29);
    let l = 100.0;
    let lattice = square_lattice(10);
    let tissues = [
        random_tessellation(&mut rng, 300, l),
        KineticTessellation::new(Polygon::rectangle(0.0, 0.0, l, l).unwrap(), &lattice).unwrap(),
    ];
    let (mut held, mut refused, mut at_walls) = (0, 0, 0);
    for mut t in tissues {
        let mut next_id = 1000;
        for step in 0..4000 {
            if step % 50 == 49 {
                churn(&mut t, &mut rng, l, 5, &mut next_id);
                t.commit();
            }
            let ids = t.ids().to_vec();
            let id = ids[rng.random_range(0..ids.len())];
            let scale = [1e-9, 1e-3, 0.3, 3.0][step % 4];
            let p = t.position(id).unwrap();
            let to = p + Vec2::new(rng.random_range(-scale..scale), rng.random_range(-scale..scale));
            let to = Vec2::new(to.x.clamp(0.0, l), to.y.clamp(0.0, l));
            let before = bits(&t);
            let mut copy = t.clone();
            let proposal = t.propose_move(id, to).unwrap();
            copy.move_cells(&[(id, to)]).unwrap();
            if proposal == Proposal::Moved {
                // Made the transactional way, reusing the classification.
                refused += 1;
                assert_eq!(t.preview().len(), 0);
                assert_eq!(t.affected(), copy.affected(), "step {step}");
                assert_eq!(bits(&t), bits(&copy), "step {step}");
                t.commit();
                copy.commit();
                assert_eq!(bits(&t), bits(&copy), "step {step}");
                continue;
            }
            assert_eq!(
                bits(&t),
                before,
                "step {step}: a preview changed the tessellation"
            );
            held += 1;
            let listed: Vec<CellId> = t.preview().map(|c| c.0).collect();
            assert_eq!(listed, copy.affected(), "step {step}");
            for (cid, g) in t.preview() {
                assert_eq!(g, copy.geometry(cid), "step {step}: cell {cid}");
                if g.touches_wall() {
                    at_walls += 1;
                }
            }
            if rng.random_bool(0.5) {
                t.apply_preview();
                copy.commit();
                assert_eq!(bits(&t), bits(&copy), "step {step}");
                t.validate().unwrap();
            } else {
                // Dropped (by a revert or a commit with nothing open).
                if rng.random_bool(0.5) {
                    t.revert();
                } else {
                    t.commit();
                }
                t.apply_preview();
                assert_eq!(bits(&t), before, "step {step}: a dropped preview wrote");
            }
        }
        matches_spade(&t, "after previews");
    }
    // Seed 29 gives 6 298 previews, 1 702 moves made the transactional way
    // and 11 291 previewed wall polygons; the bounds only make sure that
    // every path ran.
    assert!(
        held > 5000 && refused > 1000 && at_walls > 5000,
        "{held} {refused} {at_walls}"
    );
}
