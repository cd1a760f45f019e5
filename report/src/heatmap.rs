//! [`HeatMap`]: a deterministic SVG heat map of a value over a grid of two
//! parameters — one coloured cell per grid point with its value written in
//! it, labelled rows and columns, and a colour bar. Missing values (`None`,
//! non-finite) are grey cells marked `—`.

use crate::chart::fmt_sig;
use std::fmt::Write as _;

/// A heat map. `cells[i][j]` is the value at row `y_ticks[i]` (rows go up
/// the picture) and column `x_ticks[j]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeatMap {
    /// Title line.
    pub title: String,
    /// Second, smaller title line (may be empty).
    pub subtitle: String,
    /// Title of the columns' parameter.
    pub x_label: String,
    /// Title of the rows' parameter.
    pub y_label: String,
    /// Title of the colour bar (the value, with its unit).
    pub value_label: String,
    /// Column labels, left to right.
    pub x_ticks: Vec<String>,
    /// Row labels, bottom to top.
    pub y_ticks: Vec<String>,
    /// Values by row, then column.
    pub cells: Vec<Vec<Option<f64>>>,
}

/// Stops of the colour scale (viridis, low to high).
const STOPS: [(f64, f64, f64); 5] = [
    (68.0, 1.0, 84.0),
    (59.0, 82.0, 139.0),
    (33.0, 145.0, 140.0),
    (94.0, 201.0, 98.0),
    (253.0, 231.0, 37.0),
];

/// The colour of `t` in [0, 1].
fn colour(t: f64) -> String {
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |x: f64, y: f64| (x + f * (y - x)).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const ML: f64 = 110.0;
const MT: f64 = 62.0;
const MB: f64 = 62.0;
const BAR: f64 = 110.0;

impl HeatMap {
    /// Render to an SVG document.
    pub fn render(&self) -> String {
        let (nx, ny) = (self.x_ticks.len().max(1), self.y_ticks.len().max(1));
        let cw = (560.0 / nx as f64).clamp(40.0, 120.0);
        let ch = (380.0 / ny as f64).clamp(28.0, 90.0);
        let (pw, ph) = (cw * nx as f64, ch * ny as f64);
        let (w, h) = (ML + pw + BAR, MT + ph + MB);
        let finite = self
            .cells
            .iter()
            .flatten()
            .filter_map(|v| v.filter(|x| x.is_finite()));
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
        let t = |v: f64| if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{w:.0}" height="{h:.0}" fill="white"/>"#);
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="24" text-anchor="middle" font-size="16">{}</text>"#,
            w / 2.0,
            esc(&self.title)
        );
        if !self.subtitle.is_empty() {
            let _ = writeln!(
                s,
                r##"<text x="{:.1}" y="42" text-anchor="middle" font-size="12" fill="#555">{}</text>"##,
                w / 2.0,
                esc(&self.subtitle)
            );
        }
        for i in 0..ny {
            // Row 0 at the bottom.
            let y = MT + ph - (i + 1) as f64 * ch;
            for j in 0..nx {
                let x = ML + j as f64 * cw;
                let v = self
                    .cells
                    .get(i)
                    .and_then(|r| r.get(j))
                    .copied()
                    .flatten()
                    .filter(|v| v.is_finite());
                let (fill, label, ink) = match v {
                    Some(v) => {
                        let tv = t(v);
                        (
                            colour(tv),
                            fmt_sig(v, 3),
                            if tv > 0.6 { "black" } else { "white" },
                        )
                    }
                    None => ("#cccccc".to_string(), "—".to_string(), "black"),
                };
                let _ = writeln!(
                    s,
                    r#"<rect x="{x:.1}" y="{y:.1}" width="{cw:.1}" height="{ch:.1}" fill="{fill}" stroke="white"/>"#
                );
                let _ = writeln!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" fill="{ink}">{}</text>"#,
                    x + cw / 2.0,
                    y + ch / 2.0 + 4.0,
                    esc(&label)
                );
            }
            let label = self.y_ticks.get(i).map_or("", String::as_str);
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"#,
                ML - 6.0,
                y + ch / 2.0 + 4.0,
                esc(label)
            );
        }
        for (j, label) in self.x_ticks.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                ML + (j as f64 + 0.5) * cw,
                MT + ph + 18.0,
                esc(label)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="13">{}</text>"#,
            ML + pw / 2.0,
            MT + ph + 44.0,
            esc(&self.x_label)
        );
        let (yx, yy) = (24.0, MT + ph / 2.0);
        let _ = writeln!(
            s,
            r#"<text x="{yx:.1}" y="{yy:.1}" text-anchor="middle" font-size="13" transform="rotate(-90 {yx:.1} {yy:.1})">{}</text>"#,
            esc(&self.y_label)
        );
        // The colour bar: ten steps from the lowest value (bottom) to the highest.
        let bx = ML + pw + 24.0;
        let steps = 10;
        let sh = ph / steps as f64;
        for k in 0..steps {
            let y = MT + ph - (k + 1) as f64 * sh;
            let _ = writeln!(
                s,
                r#"<rect x="{bx:.1}" y="{y:.1}" width="16" height="{sh:.2}" fill="{}"/>"#,
                colour((k as f64 + 0.5) / steps as f64)
            );
        }
        if lo.is_finite() {
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}">{}</text>"#,
                bx + 20.0,
                MT + ph,
                esc(&fmt_sig(lo, 3))
            );
            let _ = writeln!(
                s,
                r#"<text x="{:.1}" y="{:.1}">{}</text>"#,
                bx + 20.0,
                MT + 10.0,
                esc(&fmt_sig(hi, 3))
            );
        }
        let (vx, vy) = (bx + 8.0, MT - 10.0);
        let _ = writeln!(
            s,
            r#"<text x="{vx:.1}" y="{vy:.1}" text-anchor="middle">{}</text>"#,
            esc(&self.value_label)
        );
        s.push_str("</svg>\n");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_runs_from_the_lowest_to_the_highest_value() {
        assert_eq!(colour(0.0), "#440154");
        assert_eq!(colour(1.0), "#fde725");
        let m = HeatMap {
            title: "t".into(),
            x_ticks: vec!["a".into(), "b".into()],
            y_ticks: vec!["1".into()],
            cells: vec![vec![Some(2.0), Some(5.0)]],
            ..HeatMap::default()
        };
        let svg = m.render();
        assert!(
            svg.contains(r##"fill="#440154" stroke"##),
            "lowest cell darkest: {svg}"
        );
        assert!(
            svg.contains(r##"fill="#fde725" stroke"##),
            "highest cell brightest"
        );
        assert_eq!(svg, m.render(), "deterministic");
    }

    #[test]
    fn missing_values_are_grey_and_an_empty_map_renders() {
        let m = HeatMap {
            x_ticks: vec!["a".into()],
            y_ticks: vec!["1".into()],
            cells: vec![vec![None]],
            ..HeatMap::default()
        };
        assert!(m.render().contains("#cccccc"));
        assert!(HeatMap::default().render().ends_with("</svg>\n"));
    }
}
