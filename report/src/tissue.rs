//! Hand-written SVG pictures of a tissue.
//!
//! Cells are filled by shape index `S = P/√A` (light = round, dark =
//! elongated) with one hue per cell type, phantom cells in flat dark grey
//! ([`PHANTOM_FILL`]), a colour bar per type on the right,
//! thin cell edges, generators as dots, the domain outline, a title line and a
//! µm scale bar. The y axis points up. Output is deterministic (fixed
//! precision, no timestamps).

use std::fmt::Write as _;
use tessera_core::engine::Engine;
use tessera_core::geometry::Vec2;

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

/// An SVG picture of the engine's tissue. `scenario` and `label` (e.g.
/// "initial", "final") go into the title line.
pub fn render(engine: &Engine, scenario: &str, label: &str) -> String {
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
    for &id in tess.ids() {
        let g = tess.geometry(id);
        if g.edges.is_empty() {
            continue;
        }
        let shape = g.perimeter / g.area.sqrt();
        let k = engine.cell(id).cell_type as usize;
        let fill = if types[k].phantom {
            PHANTOM_FILL.to_string()
        } else {
            cell_colour(k, shape)
        };
        o.push_str("<polygon points=\"");
        for (i, e) in g.edges.iter().enumerate() {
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

    // Legend: one colour bar per cell type present in the table.
    let lx = ml + pw + 30.0;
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
}
