use super::in_place::{links_stay_delaunay, Link};
use super::*;
use rand::{RngExt, SeedableRng};

/// The in-place test on a hand-made star: a regular hexagon link around
/// the origin, each link edge with an apex far outside. The centre and
/// small moves keep every triangle and circle valid; a move past a link
/// edge, or one that puts an apex on a circle (cocircular, uncertain),
/// must re-triangulate.
#[test]
fn links_stay_delaunay_on_a_hexagon_star() {
    let p = |x: f64, y: f64| Point2::new(x, y);
    let ring: Vec<Point2<f64>> = (0..6)
        .map(|k| {
            let t = k as f64 * std::f64::consts::FRAC_PI_3;
            p(t.cos(), t.sin())
        })
        .collect();
    let star = |apex_r: f64| -> Vec<Link> {
        (0..6)
            .map(|k| {
                let t = (k as f64 + 0.5) * std::f64::consts::FRAC_PI_3;
                (
                    ring[k],
                    ring[(k + 1) % 6],
                    Some(p(apex_r * t.cos(), apex_r * t.sin())),
                )
            })
            .collect()
    };
    let far = star(3.0);
    assert!(links_stay_delaunay(p(0.0, 0.0), &far));
    assert!(links_stay_delaunay(p(0.05, -0.03), &far));
    // Across the link edge between ring[0] and ring[1]: a triangle flips.
    assert!(!links_stay_delaunay(p(0.95, 0.6), &far));
    // Apexes just outside the centre's circles (far point at 2/√3 ≈ 1.155):
    // valid at the centre; 0.3 toward a link edge, that edge's circle
    // reaches out to 1.308 and swallows its apex at 1.2.
    let near = star(1.2);
    assert!(links_stay_delaunay(p(0.0, 0.0), &near));
    let u = std::f64::consts::FRAC_PI_6;
    assert!(!links_stay_delaunay(p(0.3 * u.cos(), 0.3 * u.sin()), &near));
    // Apexes on the circles (up to rounding): uncertain, so re-triangulate.
    let on_circle = star(2.0 / 3f64.sqrt());
    assert!(!links_stay_delaunay(p(0.0, 0.0), &on_circle));
    // Fewer than three triangles is never an interior star.
    assert!(!links_stay_delaunay(p(0.0, 0.0), &far[..2]));
}

/// A large tessellation re-lays out its triangulation on commit after
/// enough churn; geometry is untouched and later moves stay correct.
#[test]
fn relayout_keeps_geometry_and_later_moves_exact() {
    let n = RELAYOUT_MIN_CELLS + 100;
    let l = (n as f64 * 100.0).sqrt();
    let domain = Polygon::rectangle(0.0, 0.0, l, l).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut pts = Vec::with_capacity(n);
    while pts.len() < n {
        pts.push(Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l)));
    }
    crate::geometry::sort_hilbert(&mut pts, Vec2::ZERO, Vec2::new(l, l));
    let gens: Vec<(CellId, Vec2)> = pts.iter().enumerate().map(|(i, &p)| (i as CellId, p)).collect();
    let mut t = SpadeTessellation::new(domain.clone(), &gens).unwrap();
    let mut relayouts = 0;
    // Each far move is one removal and one insertion.
    for _ in 0..(n + 200) {
        let id = rng.random_range(0..n) as CellId;
        let to = Vec2::new(rng.random_range(0.0..l), rng.random_range(0.0..l));
        if t.move_cells(&[(id, to)]).is_ok() {
            let churn = t.churn;
            t.commit();
            if t.churn < churn {
                relayouts += 1;
            }
        }
    }
    assert!(relayouts >= 1);
    let geoms: Vec<CellGeometry> = t.ids().iter().map(|&id| t.geometry(id).clone()).collect();
    let now: Vec<(CellId, Vec2)> = t.ids().iter().map(|&id| (id, t.position(id).unwrap())).collect();
    let fresh = SpadeTessellation::new(domain, &now).unwrap();
    for (k, &id) in t.ids().iter().enumerate() {
        let (g, f) = (&geoms[k], fresh.geometry(id));
        assert!((g.area - f.area).abs() <= 1e-9 * f.area.max(1.0), "cell {id}");
        assert!(
            (g.perimeter - f.perimeter).abs() <= 1e-9 * f.perimeter.max(1.0),
            "cell {id}"
        );
    }
    // Moves after the re-layout: revert is bit-identical.
    let id = 17;
    let p = t.position(id).unwrap();
    t.move_cells(&[(id, p + Vec2::new(0.3, -0.2))]).unwrap();
    t.revert();
    for (k, &id) in t.ids().iter().enumerate() {
        assert_eq!(t.geometry(id), &geoms[k]);
    }
}
