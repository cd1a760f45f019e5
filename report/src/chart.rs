//! [`Chart`]: a small generic SVG line-chart writer — axes with ticks and
//! labels, axis titles with units, several series with a legend, optional
//! logarithmic axes, dashed lines and shaded horizontal bands. Output is
//! deterministic (fixed precision, no timestamps); non-finite points (and
//! non-positive ones on a log axis) break a line instead of breaking the
//! picture, and a chart without data still renders its frame.

use std::fmt::Write as _;

/// Colours of successive series.
pub const PALETTE: [&str; 8] = [
    "#1f5fa8", "#d1495b", "#2a9d4b", "#e08a00", "#7b4fa8", "#16a3b5", "#8c5a3c", "#555555",
];

/// Where the legend box goes inside the plot area.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LegendPos {
    /// The corner that covers the fewest data points (ties: top left, top
    /// right, bottom right, bottom left).
    #[default]
    Auto,
    /// Upper left corner.
    TopLeft,
    /// Upper right corner.
    TopRight,
    /// Lower right corner.
    BottomRight,
    /// Lower left corner.
    BottomLeft,
}

/// One line of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// (x, y) points in data units, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// Stroke colour.
    pub colour: String,
    /// Stroke width (px).
    pub width: f64,
    /// Dashed stroke.
    pub dashed: bool,
    /// Draw a small circle at every point.
    pub markers: bool,
}

impl Series {
    /// A solid line of width 1.8.
    pub fn line(label: impl Into<String>, colour: &str, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            colour: colour.to_string(),
            width: 1.8,
            dashed: false,
            markers: false,
        }
    }
    /// Make the line dashed.
    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }
    /// Mark the points.
    pub fn with_markers(mut self) -> Series {
        self.markers = true;
        self
    }
    /// Set the stroke width.
    pub fn with_width(mut self, width: f64) -> Series {
        self.width = width;
        self
    }
}

/// A shaded horizontal band `y0 ≤ y ≤ y1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// Legend text; empty for none.
    pub label: String,
    /// Lower edge (data units).
    pub y0: f64,
    /// Upper edge (data units).
    pub y1: f64,
    /// Fill colour.
    pub colour: String,
}

/// A line chart.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chart {
    /// Title line.
    pub title: String,
    /// Second, smaller title line (may be empty).
    pub subtitle: String,
    /// x-axis title, with unit.
    pub x_label: String,
    /// y-axis title, with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Lines.
    pub series: Vec<Series>,
    /// Shaded bands (drawn under the lines).
    pub bands: Vec<Band>,
    /// Legend placement.
    pub legend: LegendPos,
}

const WIDTH: f64 = 760.0;
const HEIGHT: f64 = 500.0;
const ML: f64 = 86.0;
const MR: f64 = 24.0;
const MT: f64 = 62.0;
const MB: f64 = 62.0;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A number with about `sig` significant digits, deterministic and short
/// (`1.23e-5` style outside 1e-3 … 1e6). Non-finite values print as `NaN`/`inf`.
pub fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&e) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as i32 - 1 - e).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One axis: data range, scale and ticks.
#[derive(Clone, Debug, PartialEq)]
struct Axis {
    log: bool,
    /// Range in scale units (log10 of the data for a log axis).
    lo: f64,
    hi: f64,
}

impl Axis {
    fn scale(&self, v: f64) -> Option<f64> {
        if !v.is_finite() || (self.log && v <= 0.0) {
            return None;
        }
        Some(if self.log { v.log10() } else { v })
    }

    /// Fraction 0..1 along the axis.
    fn frac(&self, v: f64) -> Option<f64> {
        let s = self.scale(v)?;
        Some((s - self.lo) / (self.hi - self.lo))
    }

    fn from_values(values: impl Iterator<Item = f64>, log: bool) -> Axis {
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        let probe = Axis {
            log,
            lo: 0.0,
            hi: 1.0,
        };
        for v in values {
            if let Some(s) = probe.scale(v) {
                lo = lo.min(s);
                hi = hi.max(s);
            }
        }
        if lo > hi {
            (lo, hi) = (0.0, 1.0);
        } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
            let pad = if log { 0.5 } else { (lo.abs() * 0.1).max(0.5) };
            (lo, hi) = (lo - pad, hi + pad);
        } else {
            let pad = 0.04 * (hi - lo);
            // A linear axis over non-negative data starts at 0 when that costs little.
            if !log && lo >= 0.0 && lo < 0.25 * (hi - lo) {
                lo = 0.0;
            } else {
                lo -= pad;
            }
            hi += pad;
        }
        Axis { log, lo, hi }
    }

    /// (scale position, label) of the ticks.
    fn ticks(&self) -> Vec<(f64, String)> {
        if self.log {
            let (a, b) = (self.lo.floor() as i64, self.hi.ceil() as i64);
            let decades: Vec<i64> = (a..=b)
                .filter(|&k| (k as f64) >= self.lo && (k as f64) <= self.hi)
                .collect();
            let mut out = Vec::new();
            let mults: &[f64] = if decades.len() >= 3 {
                &[1.0]
            } else {
                &[1.0, 2.0, 5.0]
            };
            for k in a..=b {
                for &m in mults {
                    let s = (m * 10f64.powi(k as i32)).log10();
                    if s >= self.lo - 1e-9 && s <= self.hi + 1e-9 {
                        out.push((s, fmt_sig(10f64.powf(s), 2)));
                    }
                }
            }
            if out.len() < 2 {
                // Less than a factor 2 of range: fall back to linear ticks of the data.
                let lin = Axis {
                    log: false,
                    lo: 10f64.powf(self.lo),
                    hi: 10f64.powf(self.hi),
                };
                return lin
                    .ticks()
                    .into_iter()
                    .filter(|(v, _)| *v > 0.0)
                    .map(|(v, l)| (v.log10(), l))
                    .collect();
            }
            return out;
        }
        let step = nice_step((self.hi - self.lo) / 5.0);
        let first = (self.lo / step).ceil() as i64;
        let last = (self.hi / step).floor() as i64;
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        (first..=last.min(first + 50))
            .map(|i| {
                let v = i as f64 * step;
                let v = if v == 0.0 { 0.0 } else { v }; // no "-0"
                let label = if v.abs() >= 1e6 {
                    fmt_sig(v, 3)
                } else {
                    format!("{v:.decimals$}")
                };
                (v, label)
            })
            .collect()
    }
}

/// Pixel positions along a series' polyline, every ≈ 4 px, so that a long
/// straight segment through a region counts as covering it.
fn densify(
    points: &[(f64, f64)],
    px: &impl Fn(f64) -> Option<f64>,
    py: &impl Fn(f64) -> Option<f64>,
) -> Vec<(f64, f64)> {
    let pix: Vec<Option<(f64, f64)>> = points.iter().map(|&(a, b)| Some((px(a)?, py(b)?))).collect();
    let mut out = Vec::new();
    for (i, p) in pix.iter().enumerate() {
        let Some((u, v)) = *p else { continue };
        out.push((u, v));
        if let Some(Some((u2, v2))) = pix.get(i + 1) {
            let steps = (((u2 - u).hypot(v2 - v)) / 4.0).min(400.0) as usize;
            for k in 1..steps {
                let f = k as f64 / steps as f64;
                out.push((u + f * (u2 - u), v + f * (v2 - v)));
            }
        }
    }
    out
}

/// 1, 2 or 5 times a power of ten, near `target` (axis ticks, scale bars).
pub fn nice_step(target: f64) -> f64 {
    if !(target.is_finite() && target > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(target.log10().floor());
    let m = target / p;
    let n = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    n * p
}

impl Chart {
    /// A chart with logarithmic axes and the legend at its default place.
    pub fn log_log(
        title: impl Into<String>,
        subtitle: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series>,
    ) -> Chart {
        Chart {
            title: title.into(),
            subtitle: subtitle.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: true,
            log_y: true,
            series,
            ..Chart::default()
        }
    }

    /// Render to an SVG document.
    pub fn render(&self) -> String {
        let (pw, ph) = (WIDTH - ML - MR, HEIGHT - MT - MB);
        let xs = self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
        let x = Axis::from_values(xs, self.log_x);
        let ys = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .chain(self.bands.iter().flat_map(|b| [b.y0, b.y1]));
        let y = Axis::from_values(ys, self.log_y);
        let px = |v: f64| x.frac(v).map(|f| ML + f * pw);
        let py = |v: f64| y.frac(v).map(|f| MT + (1.0 - f) * ph);
        let has_data = self
            .series
            .iter()
            .any(|s| s.points.iter().any(|&(a, b)| px(a).is_some() && py(b).is_some()));

        let mut o = String::with_capacity(16 * 1024);
        let _ = writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH:.0}" height="{HEIGHT:.0}" viewBox="0 0 {WIDTH:.0} {HEIGHT:.0}" font-family="Helvetica, Arial, sans-serif">"#
        );
        let _ = writeln!(o, r##"<rect width="100%" height="100%" fill="#ffffff"/>"##);
        let _ = writeln!(
            o,
            r#"<defs><clipPath id="plot-area"><rect x="{ML:.2}" y="{MT:.2}" width="{pw:.2}" height="{ph:.2}"/></clipPath></defs>"#
        );
        let _ = writeln!(
            o,
            r##"<text x="{ML:.0}" y="26" font-size="17" font-weight="bold" fill="#222">{}</text>"##,
            esc(&self.title)
        );
        if !self.subtitle.is_empty() {
            let _ = writeln!(
                o,
                r##"<text x="{ML:.0}" y="46" font-size="13" fill="#444">{}</text>"##,
                esc(&self.subtitle)
            );
        }

        // Bands.
        for b in &self.bands {
            let (Some(a), Some(c)) = (py(b.y0), py(b.y1)) else {
                continue;
            };
            let (top, bottom) = (a.min(c).max(MT), a.max(c).min(MT + ph));
            if bottom > top {
                let _ = writeln!(
                    o,
                    r#"<rect x="{ML:.2}" y="{top:.2}" width="{pw:.2}" height="{:.2}" fill="{}" fill-opacity="0.35"/>"#,
                    bottom - top,
                    b.colour
                );
            }
        }

        // Grid, ticks and labels.
        o.push_str(r##"<g font-size="12" fill="#333">"##);
        o.push('\n');
        for (s, label) in x.ticks() {
            let xp = ML + (s - x.lo) / (x.hi - x.lo) * pw;
            let _ = writeln!(
                o,
                r##"<line x1="{xp:.2}" y1="{MT:.2}" x2="{xp:.2}" y2="{:.2}" stroke="#e4e4e4" stroke-width="1"/><line x1="{xp:.2}" y1="{:.2}" x2="{xp:.2}" y2="{:.2}" stroke="#222" stroke-width="1"/><text x="{xp:.2}" y="{:.2}" text-anchor="middle">{}</text>"##,
                MT + ph,
                MT + ph,
                MT + ph + 5.0,
                MT + ph + 19.0,
                esc(&label)
            );
        }
        for (s, label) in y.ticks() {
            let yp = MT + (1.0 - (s - y.lo) / (y.hi - y.lo)) * ph;
            let _ = writeln!(
                o,
                r##"<line x1="{ML:.2}" y1="{yp:.2}" x2="{:.2}" y2="{yp:.2}" stroke="#e4e4e4" stroke-width="1"/><line x1="{:.2}" y1="{yp:.2}" x2="{ML:.2}" y2="{yp:.2}" stroke="#222" stroke-width="1"/><text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"##,
                ML + pw,
                ML - 5.0,
                ML - 8.0,
                yp + 4.0,
                esc(&label)
            );
        }
        o.push_str("</g>\n");
        let _ = writeln!(
            o,
            r##"<rect x="{ML:.2}" y="{MT:.2}" width="{pw:.2}" height="{ph:.2}" fill="none" stroke="#222" stroke-width="1.2"/>"##
        );
        let _ = writeln!(
            o,
            r##"<text x="{:.2}" y="{:.2}" font-size="14" text-anchor="middle" fill="#222">{}</text>"##,
            ML + pw / 2.0,
            HEIGHT - 16.0,
            esc(&self.x_label)
        );
        let (yx, yy) = (22.0, MT + ph / 2.0);
        let _ = writeln!(
            o,
            r##"<text x="{yx:.2}" y="{yy:.2}" font-size="14" text-anchor="middle" fill="#222" transform="rotate(-90 {yx:.2} {yy:.2})">{}</text>"##,
            esc(&self.y_label)
        );

        // Series.
        o.push_str(
            r#"<g clip-path="url(#plot-area)" fill="none" stroke-linejoin="round" stroke-linecap="round">"#,
        );
        o.push('\n');
        for s in &self.series {
            let dash = if s.dashed {
                r#" stroke-dasharray="7,5""#
            } else {
                ""
            };
            let mut segment: Vec<(f64, f64)> = Vec::new();
            let flush = |segment: &mut Vec<(f64, f64)>, o: &mut String| {
                if segment.len() >= 2 {
                    o.push_str("<polyline points=\"");
                    for (i, (a, b)) in segment.iter().enumerate() {
                        if i > 0 {
                            o.push(' ');
                        }
                        let _ = write!(o, "{a:.2},{b:.2}");
                    }
                    let _ = writeln!(
                        o,
                        r#"" stroke="{}" stroke-width="{:.2}"{dash}/>"#,
                        s.colour, s.width
                    );
                }
                segment.clear();
            };
            for &(a, b) in &s.points {
                match (px(a), py(b)) {
                    (Some(u), Some(v)) => segment.push((u, v)),
                    _ => flush(&mut segment, &mut o),
                }
            }
            flush(&mut segment, &mut o);
            if s.markers {
                for &(a, b) in &s.points {
                    if let (Some(u), Some(v)) = (px(a), py(b)) {
                        let _ = writeln!(
                            o,
                            r#"<circle cx="{u:.2}" cy="{v:.2}" r="2.8" fill="{}" stroke="none"/>"#,
                            s.colour
                        );
                    }
                }
            }
        }
        o.push_str("</g>\n");
        if !has_data {
            let _ = writeln!(
                o,
                r##"<text x="{:.2}" y="{:.2}" font-size="16" text-anchor="middle" fill="#888">no data</text>"##,
                ML + pw / 2.0,
                MT + ph / 2.0
            );
        }

        // Legend.
        let entries: Vec<(&str, String)> = self
            .bands
            .iter()
            .filter(|b| !b.label.is_empty())
            .map(|b| ("band", b.label.clone()))
            .chain(
                self.series
                    .iter()
                    .filter(|s| !s.label.is_empty())
                    .map(|s| ("line", s.label.clone())),
            )
            .collect();
        if !entries.is_empty() {
            let longest = entries.iter().map(|(_, l)| l.chars().count()).max().unwrap_or(0) as f64;
            let (bw, bh) = (
                (46.0 + 6.6 * longest).min(pw - 16.0),
                10.0 + 19.0 * entries.len() as f64,
            );
            let corner = |pos: LegendPos| match pos {
                LegendPos::TopLeft | LegendPos::Auto => (ML + 10.0, MT + 10.0),
                LegendPos::TopRight => (ML + pw - 10.0 - bw, MT + 10.0),
                LegendPos::BottomRight => (ML + pw - 10.0 - bw, MT + ph - 10.0 - bh),
                LegendPos::BottomLeft => (ML + 10.0, MT + ph - 10.0 - bh),
            };
            let pos = if self.legend == LegendPos::Auto {
                let covered = |pos: LegendPos| {
                    let (x0, y0) = corner(pos);
                    self.series
                        .iter()
                        .flat_map(|s| densify(&s.points, &px, &py))
                        .filter(|&(u, v)| {
                            u >= x0 - 4.0 && u <= x0 + bw + 4.0 && v >= y0 - 4.0 && v <= y0 + bh + 4.0
                        })
                        .count()
                };
                let order = [
                    LegendPos::TopLeft,
                    LegendPos::TopRight,
                    LegendPos::BottomRight,
                    LegendPos::BottomLeft,
                ];
                let counts: Vec<usize> = order.iter().map(|&p| covered(p)).collect();
                let best = counts.iter().copied().min().unwrap_or(0);
                order[counts.iter().position(|&c| c == best).unwrap_or(0)]
            } else {
                self.legend
            };
            let (bx, by) = corner(pos);
            let _ = writeln!(
                o,
                r##"<rect x="{bx:.2}" y="{by:.2}" width="{bw:.2}" height="{bh:.2}" fill="#ffffff" fill-opacity="0.88" stroke="#bbbbbb"/>"##
            );
            let (mut bands, mut lines) = (
                self.bands.iter().filter(|b| !b.label.is_empty()),
                self.series.iter(),
            );
            for (i, (kind, label)) in entries.iter().enumerate() {
                let ly = by + 19.0 * (i as f64 + 1.0);
                let (x0, x1) = (bx + 8.0, bx + 36.0);
                if *kind == "band" {
                    if let Some(b) = bands.next() {
                        let _ = writeln!(
                            o,
                            r#"<rect x="{x0:.2}" y="{:.2}" width="28" height="10" fill="{}" fill-opacity="0.35"/>"#,
                            ly - 9.0,
                            b.colour
                        );
                    }
                } else if let Some(s) = lines.by_ref().find(|s| !s.label.is_empty()) {
                    let dash = if s.dashed {
                        r#" stroke-dasharray="7,5""#
                    } else {
                        ""
                    };
                    let _ = writeln!(
                        o,
                        r#"<line x1="{x0:.2}" y1="{:.2}" x2="{x1:.2}" y2="{:.2}" stroke="{}" stroke-width="{:.2}"{dash}/>"#,
                        ly - 4.0,
                        ly - 4.0,
                        s.colour,
                        s.width
                    );
                    if s.markers {
                        let _ = writeln!(
                            o,
                            r#"<circle cx="{:.2}" cy="{:.2}" r="2.8" fill="{}"/>"#,
                            (x0 + x1) / 2.0,
                            ly - 4.0,
                            s.colour
                        );
                    }
                }
                let _ = writeln!(
                    o,
                    r##"<text x="{:.2}" y="{ly:.2}" font-size="12" fill="#222">{}</text>"##,
                    x1 + 6.0,
                    esc(label)
                );
            }
        }
        o.push_str("</svg>\n");
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_formatting_is_short_and_stable() {
        assert_eq!(fmt_sig(0.5312, 3), "0.531");
        assert_eq!(fmt_sig(125000.0, 3), "125000");
        assert_eq!(fmt_sig(2.0, 3), "2");
        assert_eq!(fmt_sig(1.0e-5, 2), "1.0e-5");
        assert_eq!(fmt_sig(-0.25, 2), "-0.25");
        assert_eq!(fmt_sig(f64::NAN, 3), "NaN");
        assert_eq!(fmt_sig(0.0, 3), "0");
    }

    #[test]
    fn linear_ticks_are_round_and_cover_the_range() {
        let a = Axis {
            log: false,
            lo: 0.0,
            hi: 10.0,
        };
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0", "2", "4", "6", "8", "10"]);
        let a = Axis {
            log: false,
            lo: 0.87,
            hi: 1.13,
        };
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0.90", "0.95", "1.00", "1.05", "1.10"]);
    }

    #[test]
    fn log_ticks_are_decades_or_1_2_5() {
        let a = Axis::from_values([0.1, 1000.0].into_iter(), true);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["0.1", "1", "10", "100", "1000"]);
        let a = Axis::from_values([1.5, 8.0].into_iter(), true);
        let t: Vec<String> = a.ticks().into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["2", "5"]);
    }

    #[test]
    fn degenerate_charts_still_render() {
        let empty = Chart::default().render();
        assert!(empty.starts_with("<svg") && empty.ends_with("</svg>\n") && empty.contains("no data"));
        let one = Chart {
            log_x: true,
            log_y: true,
            series: vec![
                Series::line("one point", "#000", vec![(1.0, 1.0)]),
                Series::line(
                    "bad",
                    "#000",
                    vec![(f64::NAN, 1.0), (-1.0, 0.0), (f64::INFINITY, 2.0)],
                ),
            ],
            ..Chart::default()
        }
        .render();
        assert!(!one.contains("NaN") && !one.contains("inf"), "{one}");
        assert!(!one.contains("<polyline"), "a single point draws no line");
    }

    #[test]
    fn lines_break_at_gaps_and_legend_lists_labelled_series() {
        let c = Chart {
            series: vec![
                Series::line(
                    "a",
                    "#f00",
                    vec![(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 1.0), (4.0, 0.0)],
                ),
                Series::line("", "#0f0", vec![(0.0, 1.0), (4.0, 1.0)]).dashed(),
            ],
            bands: vec![Band {
                label: "band & <b>".into(),
                y0: 0.2,
                y1: 0.4,
                colour: "#ccc".into(),
            }],
            ..Chart::default()
        };
        let s = c.render();
        assert_eq!(s.matches("<polyline").count(), 3);
        assert!(s.contains("stroke-dasharray"));
        assert!(s.contains("band &amp; &lt;b&gt;"));
        assert!(s.contains(">a</text>"), "labelled series in the legend");
        assert_eq!(c.render(), s, "deterministic");
    }
}
