//! Hand-written SVG pictures of a tissue.
//!
//! Cells are filled by shape index `S = P/√A` (light = round, dark =
//! elongated) with one hue per cell type, or by any per-cell quantity
//! ([`Colouring`]: one of [`CELL_QUANTITIES`] or what an observer reports,
//! on one sequential scale, [`value_colour`]), phantom cells in flat dark grey
//! ([`PHANTOM_FILL`]), a colour bar per type (or the quantity's scale) on the right,
//! thin cell edges, generators as dots, the domain outline, a title line and a
//! µm scale bar. The y axis points up. Output is deterministic (fixed
//! precision, no timestamps).

use std::fmt::Write as _;
use tessera_core::engine::{Engine, FateStatus};
use tessera_core::geometry::{Neighbor, Vec2};

/// Shape-index range of the colour scale (a circle is 2√π ≈ 3.545, a regular
/// hexagon ≈ 3.722, a square 4).
pub const SHAPE_RANGE: (f64, f64) = (3.5, 4.7);

/// Fill of phantom cells (the paper's Figure 4 draws them black).
pub const PHANTOM_FILL: &str = "#3c3c3c";

/// Hue (degrees) of cell type `k`.
fn hue(k: usize) -> f64 {
    const HUES: [f64; 6] = [212.0, 24.0, 140.0, 285.0, 350.0, 52.0];
    HUES[k % HUES.len()] + 17.0 * (k / HUES.len()) as f64
}

fn hsl_to_hex(h: f64, s: f64, l: f64) -> String {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = (h.rem_euclid(360.0)) / 60.0;
    let x = c * (1.0 - (hp % 2.0 - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let to = |v: f64| ((v + m).clamp(0.0, 1.0) * 255.0).round() as u8;
    format!("#{:02x}{:02x}{:02x}", to(r), to(g), to(b))
}

/// Fill colour for a cell of type `k` with shape index `shape`.
pub fn cell_colour(k: usize, shape: f64) -> String {
    if !shape.is_finite() {
        return "#bbbbbb".to_string();
    }
    let t = ((shape - SHAPE_RANGE.0) / (SHAPE_RANGE.1 - SHAPE_RANGE.0)).clamp(0.0, 1.0);
    ramp(k, t)
}

fn ramp(k: usize, t: f64) -> String {
    // Lightness from 90 % (round) to 30 % (elongated); saturation rises a little.
    hsl_to_hex(hue(k), 0.55 + 0.25 * t, 0.90 - 0.60 * t)
}

/// A round scale-bar length, about a fifth of `span`.
fn nice_length(span: f64) -> f64 {
    crate::chart::nice_step(span / 5.0)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn fmt_len(v: f64) -> String {
    if v >= 1.0 && v.fract() == 0.0 {
        format!("{v:.0}")
    } else {
        format!("{v}")
    }
}

/// The per-cell quantities every run can colour its cells by, with their meanings.
pub const CELL_QUANTITIES: &[(&str, &str)] = &[
    ("shape", "shape index P/√A"),
    ("area", "area (µm²)"),
    ("perimeter", "perimeter (µm)"),
    ("sides", "polygon edges, wall edges included"),
    ("neighbours", "neighbouring cells (edges shared with cells)"),
    ("wall_length", "length of the edges on the domain boundary (µm)"),
    ("age", "acceptances since birth"),
    ("fate", "0 normal, 1 dying, 2 dividing"),
    ("energy", "the cell's energy (ε)"),
    ("type", "cell type index"),
];

/// Quantity `name` of [`CELL_QUANTITIES`] for every live cell, in
/// `Tessellation::ids` order; `None` for another name.
pub fn cell_quantity(engine: &Engine, name: &str) -> Option<Vec<f64>> {
    let tess = engine.tessellation();
    let now = engine.stats().accepted;
    let one = |id| {
        let g = tess.geometry(id);
        let cells = || {
            let mut seen: Vec<u32> = Vec::new();
            for e in g.edges() {
                if let Neighbor::Cell(j) = e.neighbor {
                    if !seen.contains(&j) {
                        seen.push(j);
                    }
                }
            }
            seen.len() as f64
        };
        match name {
            "shape" => g.perimeter / g.area.sqrt(),
            "area" => g.area,
            "perimeter" => g.perimeter,
            "sides" => g.edge_count() as f64,
            "neighbours" => cells(),
            "wall_length" => g
                .edges()
                .filter(|e| matches!(e.neighbor, Neighbor::Wall(_)))
                .map(|e| e.length)
                .sum(),
            "age" => now.saturating_sub(engine.cell(id).birth) as f64,
            "fate" => match engine.fate_status(id) {
                FateStatus::Normal => 0.0,
                FateStatus::Dying { .. } => 1.0,
                FateStatus::Dividing { .. } => 2.0,
            },
            "energy" => engine.cell_energy(id),
            _ => f64::from(engine.cell(id).cell_type),
        }
    };
    CELL_QUANTITIES
        .iter()
        .any(|(n, _)| *n == name)
        .then(|| tess.ids().iter().map(|&id| one(id)).collect())
}

/// Cells coloured by a per-cell quantity instead of the shape index.
#[derive(Clone, Copy, Debug)]
pub struct Colouring<'a> {
    /// Its name (the legend's title).
    pub name: &'a str,
    /// One value per live cell, in `Tessellation::ids` order (`NaN`: none).
    pub values: &'a [f64],
}

/// The range `[min, max]` of the finite values, `None` if there are none.
pub fn value_range(values: &[f64]) -> Option<(f64, f64)> {
    values
        .iter()
        .filter(|v| v.is_finite())
        .fold(None, |r, &v| match r {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// The fill of `v` on one sequential scale over `[lo, hi]` (dark violet,
/// blue, green, yellow: perceptually ordered, readable in grey), light grey
/// for a value that is not finite.
pub fn value_colour(v: f64, lo: f64, hi: f64) -> String {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    if !v.is_finite() {
        return "#d0d0d0".to_string();
    }
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The distinct values when there are few and all are whole numbers (a
/// legend of swatches then reads better than a scale).
fn discrete_values(values: &[f64]) -> Option<Vec<f64>> {
    let mut d: Vec<f64> = Vec::new();
    for &v in values.iter().filter(|v| v.is_finite()) {
        if v.fract() != 0.0 {
            return None;
        }
        if !d.contains(&v) {
            d.push(v);
            if d.len() > 12 {
                return None;
            }
        }
    }
    d.sort_by(f64::total_cmp);
    Some(d)
}

/// The legend of a [`Colouring`], at `(lx, top)`, `bar_h` high.
fn colouring_legend(o: &mut String, c: &Colouring<'_>, lx: f64, top: f64, bar_h: f64) {
    let Some((lo, hi)) = value_range(c.values) else {
        let _ = writeln!(
            o,
            r##"<text x="{lx:.2}" y="{:.2}" font-size="11" fill="#333">no values</text>"##,
            top + 12.0
        );
        return;
    };
    if let Some(d) = discrete_values(c.values) {
        for (i, v) in d.iter().enumerate() {
            let y = top + i as f64 * 22.0;
            let _ = writeln!(
                o,
                r##"<rect x="{lx:.2}" y="{y:.2}" width="18" height="18" fill="{}" stroke="#444" stroke-width="0.6"/><text x="{:.2}" y="{:.2}" font-size="12" fill="#333">{v}</text>"##,
                value_colour(*v, lo, hi),
                lx + 25.0,
                y + 13.5
            );
        }
        return;
    }
    o.push_str("<defs>\n<linearGradient id=\"quantity\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">\n");
    for i in 0..=10 {
        let t = i as f64 / 10.0;
        let _ = writeln!(
            o,
            r#"<stop offset="{t:.1}" stop-color="{}"/>"#,
            value_colour(lo + t * (hi - lo), lo, hi)
        );
    }
    o.push_str("</linearGradient>\n</defs>\n");
    let _ = writeln!(
        o,
        r##"<rect x="{lx:.2}" y="{top:.2}" width="18" height="{bar_h:.2}" fill="url(#quantity)" stroke="#444" stroke-width="0.6"/>"##
    );
    for i in 0..=4 {
        let t = i as f64 / 4.0;
        let ty = top + bar_h * (1.0 - t);
        let _ = writeln!(
            o,
            r##"<text x="{:.2}" y="{:.2}" font-size="11" fill="#333">{}</text>"##,
            lx + 25.0,
            ty + 4.0,
            fmt_tick(lo + t * (hi - lo))
        );
    }
}

fn fmt_tick(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-2) {
        format!("{v:.2e}")
    } else {
        format!("{}", (v * 100.0).round() / 100.0)
    }
}

/// An SVG picture of the engine's tissue. `scenario` and `label` (e.g.
/// "initial", "final") go into the title line.
pub fn render(engine: &Engine, scenario: &str, label: &str) -> String {
    render_coloured(engine, scenario, label, None)
}

/// [`render`], with the cells coloured by a per-cell quantity when `colouring` is given.
pub fn render_coloured(
    engine: &Engine,
    scenario: &str,
    label: &str,
    colouring: Option<&Colouring<'_>>,
) -> String {
    let tess = engine.tessellation();
    let domain = tess.domain();
    let (lo, hi) = domain.bounding_box();
    let (w, h) = ((hi.x - lo.x).max(1e-9), (hi.y - lo.y).max(1e-9));
    let plot = 720.0;
    let s = plot / w.max(h);
    let (pw, ph) = (w * s, h * s);
    let (ml, mt, mb, legend) = (24.0, 58.0, 56.0, 170.0);
    let width = ml + pw + 24.0 + legend;
    let height = mt + ph + mb;
    let tx = |p: Vec2| (ml + (p.x - lo.x) * s, mt + (hi.y - p.y) * s);

    let mut o = String::with_capacity(64 * 1024 + tess.len() * 160);
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="Helvetica, Arial, sans-serif">"#
    );
    let _ = writeln!(o, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);

    // Title.
    let st = engine.stats();
    let _ = writeln!(
        o,
        r##"<text x="{ml}" y="26" font-size="17" font-weight="bold" fill="#222">{} — {}</text>"##,
        esc(scenario),
        esc(label)
    );
    let _ = writeln!(
        o,
        r##"<text x="{ml}" y="46" font-size="13" fill="#444">{} cells · {} acceptances · {:.2} h · E = {:.2} ε</text>"##,
        tess.len(),
        st.accepted,
        engine.hours(),
        engine.total_energy()
    );

    // Cells.
    let types = engine.cell_types();
    let _ = writeln!(
        o,
        r##"<g stroke="#2b2b2b" stroke-width="0.6" stroke-linejoin="round">"##
    );
    let range = colouring.and_then(|c| value_range(c.values));
    for (i, &id) in tess.ids().iter().enumerate() {
        let g = tess.geometry(id);
        if g.edge_count() == 0 {
            continue;
        }
        let shape = g.perimeter / g.area.sqrt();
        let k = engine.cell(id).cell_type as usize;
        let fill = if types[k].phantom {
            PHANTOM_FILL.to_string()
        } else if let Some(c) = colouring {
            let (lo, hi) = range.unwrap_or((0.0, 1.0));
            value_colour(c.values.get(i).copied().unwrap_or(f64::NAN), lo, hi)
        } else {
            cell_colour(k, shape)
        };
        o.push_str("<polygon points=\"");
        for (i, e) in g.edges().enumerate() {
            let (x, y) = tx(e.a);
            if i > 0 {
                o.push(' ');
            }
            let _ = write!(o, "{x:.2},{y:.2}");
        }
        let _ = writeln!(o, "\" fill=\"{fill}\"/>");
    }
    o.push_str("</g>\n");

    // Generators.
    let _ = writeln!(o, r##"<g fill="#1a1a1a" fill-opacity="0.75">"##);
    for &id in tess.ids() {
        if let Some(p) = tess.position(id) {
            let (x, y) = tx(p);
            let _ = writeln!(o, r#"<circle cx="{x:.2}" cy="{y:.2}" r="1.3"/>"#);
        }
    }
    o.push_str("</g>\n");

    // Domain outline.
    o.push_str("<polygon points=\"");
    for (i, v) in domain.vertices().iter().enumerate() {
        let (x, y) = tx(*v);
        if i > 0 {
            o.push(' ');
        }
        let _ = write!(o, "{x:.2},{y:.2}");
    }
    o.push_str("\" fill=\"none\" stroke=\"#000\" stroke-width=\"2\"/>\n");

    // Scale bar.
    let len = nice_length(w);
    let (x0, y0) = (ml, mt + ph + 30.0);
    let x1 = x0 + len * s;
    let _ = writeln!(
        o,
        r##"<g stroke="#000" stroke-width="2"><line x1="{x0:.2}" y1="{y0:.2}" x2="{x1:.2}" y2="{y0:.2}"/><line x1="{x0:.2}" y1="{:.2}" x2="{x0:.2}" y2="{:.2}"/><line x1="{x1:.2}" y1="{:.2}" x2="{x1:.2}" y2="{:.2}"/></g>"##,
        y0 - 5.0,
        y0 + 5.0,
        y0 - 5.0,
        y0 + 5.0
    );
    let _ = writeln!(
        o,
        r##"<text x="{:.2}" y="{:.2}" font-size="13" text-anchor="middle" fill="#222">{} µm</text>"##,
        (x0 + x1) / 2.0,
        y0 + 19.0,
        fmt_len(len)
    );

    let lx = ml + pw + 30.0;
    if let Some(c) = colouring {
        let _ = writeln!(
            o,
            r##"<text x="{lx:.2}" y="{:.2}" font-size="13" font-weight="bold" fill="#222">{}</text>"##,
            mt + 12.0,
            esc(c.name)
        );
        colouring_legend(&mut o, c, lx, mt + 34.0, (ph - 60.0).clamp(60.0, 400.0));
        o.push_str("</svg>\n");
        return o;
    }
    // Legend: one colour bar per cell type present in the table.
    let _ = writeln!(
        o,
        r##"<text x="{lx:.2}" y="{:.2}" font-size="13" font-weight="bold" fill="#222">shape index P/√A</text>"##,
        mt + 12.0
    );
    let shown: Vec<usize> = (0..types.len()).take(6).collect();
    let bar_h = ((ph - 40.0) / shown.len().max(1) as f64 - 34.0).clamp(60.0, 300.0);
    let bar_w = 18.0;
    let mut y = mt + 34.0;
    o.push_str("<defs>\n");
    for &k in &shown {
        let _ = writeln!(o, r#"<linearGradient id="ramp{k}" x1="0" y1="1" x2="0" y2="0">"#);
        for i in 0..=10 {
            let t = i as f64 / 10.0;
            let _ = writeln!(o, r#"<stop offset="{t:.1}" stop-color="{}"/>"#, ramp(k, t));
        }
        o.push_str("</linearGradient>\n");
    }
    o.push_str("</defs>\n");
    for &k in &shown {
        let _ = writeln!(
            o,
            r##"<text x="{lx:.2}" y="{:.2}" font-size="12" fill="#222">{}</text>"##,
            y + 2.0,
            esc(&types[k].name)
        );
        let top = y + 10.0;
        if types[k].phantom {
            let _ = writeln!(
                o,
                r##"<rect x="{lx:.2}" y="{top:.2}" width="{bar_w}" height="{bar_w}" fill="{PHANTOM_FILL}" stroke="#444" stroke-width="0.6"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#333">phantom</text>"##,
                lx + bar_w + 7.0,
                top + 13.0
            );
            y = top + bar_w + 30.0;
            continue;
        }
        let _ = writeln!(
            o,
            r##"<rect x="{lx:.2}" y="{top:.2}" width="{bar_w}" height="{bar_h:.2}" fill="url(#ramp{k})" stroke="#444" stroke-width="0.6"/>"##
        );
        let (a, b) = SHAPE_RANGE;
        let mut v = 3.6;
        while v <= b + 1e-9 {
            let ty = top + bar_h * (1.0 - (v - a) / (b - a));
            let _ = writeln!(
                o,
                r##"<line x1="{:.2}" y1="{ty:.2}" x2="{:.2}" y2="{ty:.2}" stroke="#444" stroke-width="0.8"/><text x="{:.2}" y="{:.2}" font-size="11" fill="#333">{v:.1}</text>"##,
                lx + bar_w,
                lx + bar_w + 4.0,
                lx + bar_w + 7.0,
                ty + 4.0
            );
            v += 0.2;
        }
        // The regular hexagon, for reference.
        let hex = 2.0 * 12f64.sqrt().sqrt();
        let ty = top + bar_h * (1.0 - (hex - a) / (b - a));
        let _ = writeln!(
            o,
            r##"<line x1="{lx:.2}" y1="{ty:.2}" x2="{:.2}" y2="{ty:.2}" stroke="#000" stroke-width="1" stroke-dasharray="2,2"/><text x="{:.2}" y="{:.2}" font-size="10" fill="#555">hexagon</text>"##,
            lx + bar_w,
            lx + bar_w + 34.0,
            ty + 3.5
        );
        y = top + bar_h + 30.0;
    }
    if types.len() > shown.len() {
        let _ = writeln!(
            o,
            r##"<text x="{lx:.2}" y="{y:.2}" font-size="11" fill="#555">+{} more types</text>"##,
            types.len() - shown.len()
        );
    }
    o.push_str("</svg>\n");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_hex_and_ordered() {
        assert_eq!(hsl_to_hex(0.0, 1.0, 0.5), "#ff0000");
        assert_eq!(cell_colour(0, f64::NAN), "#bbbbbb");
        assert_ne!(cell_colour(0, 3.7), cell_colour(1, 3.7));
        assert_eq!(nice_length(300.0), 50.0);
        assert_eq!(nice_length(100.0), 20.0);
    }

    #[test]
    fn the_value_scale_is_ordered_and_ends_at_its_stops() {
        assert_eq!(value_colour(0.0, 0.0, 1.0), "#440154");
        assert_eq!(value_colour(1.0, 0.0, 1.0), "#fde725");
        assert_eq!(value_colour(7.0, 0.0, 1.0), "#fde725", "clamped");
        assert_eq!(value_colour(f64::NAN, 0.0, 1.0), "#d0d0d0");
        // Lightness (the green channel) rises along the scale.
        let green = |v: f64| u8::from_str_radix(&value_colour(v, 0.0, 1.0)[3..5], 16).unwrap();
        assert!((0..10).all(|i| green(i as f64 / 10.0) < green((i + 1) as f64 / 10.0)));
        assert_eq!(value_range(&[3.0, f64::NAN, -1.0, 2.0]), Some((-1.0, 3.0)));
        assert_eq!(value_range(&[f64::NAN]), None);
        assert_eq!(discrete_values(&[6.0, 5.0, 6.0, 7.0]), Some(vec![5.0, 6.0, 7.0]));
        assert_eq!(discrete_values(&[6.5]), None);
    }
}
