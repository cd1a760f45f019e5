//! Drawing a laid-out chart with `plotters` and its SVG backend. Each layer
//! (background, bands, axes, one per series, titles, legend) is drawn by a
//! backend of its own and becomes one SVG group, so a reader (or a test)
//! can tell the legend from the data:
//!
//! ```text
//! <g id="background"> <g id="bands"> <g id="axes">
//! <g class="series"><title>label</title> … </g>   one per series with points
//! <g id="titles"> … <g id="x-title"> … <g id="y-title"> … </g>
//! <g id="legend">
//! ```
//!
//! plotters' SVG text is `<text>` elements with a font family, so nothing
//! here loads a font; sizes are px (plotters writes `size / 1.24`, hence the
//! factor below).

use super::axis::Axis;
use super::layout::{self, Anchor, Item, Layout, Rect, TextLine, SAMPLE, TICK, TICK_SIZE};
use super::spec::{Chart, Marker, Marks, Stroke};
use super::text::FONT_FAMILY;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::fmt::Write as _;
use std::ops::Range;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type Drawn = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// plotters writes a font size as `size / 1.24`.
const PLOTTERS_FONT_SCALE: f64 = 1.24;
/// Dash and gap of a dashed line, px.
const DASH: (i32, i32) = (7, 5);
const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
const GREY_TEXT: RGBColor = RGBColor(0x44, 0x44, 0x44);
const GRID: RGBColor = RGBColor(0xe4, 0xe4, 0xe4);
const FRAME: RGBColor = RGBColor(0xbb, 0xbb, 0xbb);

/// An axis for plotters: a linear range in scale units (log10 for a log
/// axis) whose key points are our ticks.
struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(axis: &Axis, ticks: &[(f64, String)]) -> Ticked {
        Ticked {
            lo: axis.lo,
            hi: axis.hi,
            ticks: ticks.iter().map(|t| t.0).collect(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let f = (v - self.lo) / (self.hi - self.lo);
        limit.0 + (f * f64::from(limit.1 - limit.0)).round() as i32
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }
    fn range(&self) -> Range<f64> {
        self.lo..self.hi
    }
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `#rrggbb` as a colour (grey if malformed).
fn rgb(hex: &str) -> RGBColor {
    let h = hex.trim_start_matches('#');
    let byte = |i: usize| h.get(i..i + 2).and_then(|b| u8::from_str_radix(b, 16).ok());
    match (h.len(), byte(0), byte(2), byte(4)) {
        (6, Some(r), Some(g), Some(b)) => RGBColor(r, g, b),
        _ => RGBColor(0x80, 0x80, 0x80),
    }
}

fn px(v: f64) -> i32 {
    v.round() as i32
}

/// Draw one layer with its own backend and return its SVG elements.
fn layer(size: (u32, u32), draw: impl FnOnce(&Area) -> Drawn) -> String {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, size).into_drawing_area();
        if let Err(e) = draw(&root).and_then(|()| root.present()) {
            tracing::warn!("chart layer not drawn completely: {e}");
        }
    }
    // The backend wraps the elements in an <svg> element of their own.
    let start = buf.find('\n').map_or(0, |i| i + 1);
    let end = buf.rfind("</svg>").unwrap_or(buf.len()).max(start);
    buf[start..end].to_string()
}

fn text(area: &Area, t: &TextLine, colour: &RGBColor) -> Drawn {
    let style = if t.bold {
        FontStyle::Bold
    } else {
        FontStyle::Normal
    };
    let font = FontDesc::new(FontFamily::Name(FONT_FAMILY), t.size * PLOTTERS_FONT_SCALE, style);
    let (h, v) = match t.anchor {
        Anchor::TopLeft => (HPos::Left, VPos::Top),
        Anchor::TopCentre | Anchor::Upwards => (HPos::Center, VPos::Top),
        Anchor::MiddleLeft => (HPos::Left, VPos::Center),
        Anchor::Middle => (HPos::Center, VPos::Center),
    };
    let mut ts = TextStyle::from(font).color(colour).pos(Pos::new(h, v));
    if t.anchor == Anchor::Upwards {
        ts = ts.transform(FontTransform::Rotate270);
    }
    area.draw(&Text::new(t.text.clone(), (px(t.x), px(t.y)), ts))
}

fn marker(area: &Area, (x, y): (i32, i32), m: Marker, c: &RGBColor) -> Drawn {
    let fill = c.filled();
    let stroke = c.stroke_width(2);
    match m {
        Marker::Circle => area.draw(&Circle::new((x, y), 3, fill)),
        Marker::Square => area.draw(&Rectangle::new([(x - 3, y - 3), (x + 3, y + 3)], fill)),
        Marker::TriangleUp => area.draw(&Polygon::new(
            vec![(x, y - 5), (x + 4, y + 3), (x - 4, y + 3)],
            fill,
        )),
        Marker::TriangleDown => area.draw(&Polygon::new(
            vec![(x, y + 5), (x + 4, y - 3), (x - 4, y - 3)],
            fill,
        )),
        Marker::Diamond => area.draw(&Polygon::new(
            vec![(x, y - 5), (x + 4, y), (x, y + 5), (x - 4, y)],
            fill,
        )),
        Marker::Cross => {
            area.draw(&PathElement::new(vec![(x - 4, y - 4), (x + 4, y + 4)], stroke))?;
            area.draw(&PathElement::new(vec![(x - 4, y + 4), (x + 4, y - 4)], stroke))
        }
        Marker::Plus => {
            area.draw(&PathElement::new(vec![(x - 5, y), (x + 5, y)], stroke))?;
            area.draw(&PathElement::new(vec![(x, y - 5), (x, y + 5)], stroke))
        }
    }
}

/// A polyline in the series' stroke.
fn line(area: &Area, points: Vec<(i32, i32)>, stroke: Stroke, style: ShapeStyle) -> Drawn {
    match stroke {
        Stroke::Solid => area.draw(&PathElement::new(points, style)),
        Stroke::Dashed => area.draw(&DashedPathElement::new(points, DASH.0, DASH.1, style)),
        Stroke::None => Ok(()),
    }
}

/// Pixel position of a data point, if drawable.
fn to_px(l: &Layout, (a, b): (f64, f64)) -> Option<(i32, i32)> {
    let (fx, fy) = (l.x.frac(a)?, l.y.frac(b)?);
    Some((
        px(l.plot.x0 + fx * (l.plot.x1 - l.plot.x0)),
        px(l.plot.y1 - fy * (l.plot.y1 - l.plot.y0)),
    ))
}

fn axes(area: &Area, l: &Layout) -> Drawn {
    let (w, h) = (f64::from(l.width), f64::from(l.height));
    let mut chart = ChartBuilder::on(area)
        .margin_top(px(l.plot.y0))
        .margin_right(px(w - l.plot.x1))
        .x_label_area_size(px(h - l.plot.y1))
        .y_label_area_size(px(l.plot.x0))
        .build_cartesian_2d(Ticked::new(&l.x, &l.x_ticks), Ticked::new(&l.y, &l.y_ticks))?;
    let label = |ticks: &[(f64, String)], v: f64| {
        ticks
            .iter()
            .find(|t| (t.0 - v).abs() <= 1e-9 * (1.0 + v.abs()))
            .map(|t| t.1.clone())
            .unwrap_or_default()
    };
    let fx = |v: &f64| label(&l.x_ticks, *v);
    let fy = |v: &f64| label(&l.y_ticks, *v);
    let tick_font = FontDesc::new(
        FontFamily::Name(FONT_FAMILY),
        TICK * PLOTTERS_FONT_SCALE,
        FontStyle::Normal,
    );
    chart
        .configure_mesh()
        .set_all_tick_mark_size(TICK_SIZE as i32)
        .bold_line_style(GRID.stroke_width(1))
        .light_line_style(TRANSPARENT)
        .axis_style(INK.stroke_width(1))
        .label_style(TextStyle::from(tick_font).color(&INK))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()?;
    let p = l.plot;
    area.draw(&Rectangle::new(
        [(px(p.x0), px(p.y0)), (px(p.x1), px(p.y1))],
        INK.stroke_width(1),
    ))
}

fn bands(area: &Area, chart: &Chart, l: &Layout) -> Drawn {
    for b in &chart.bands {
        let (Some(f0), Some(f1)) = (l.y.frac(b.y0), l.y.frac(b.y1)) else {
            continue;
        };
        let p = l.plot;
        let to_y = |f: f64| (p.y1 - f * (p.y1 - p.y0)).clamp(p.y0, p.y1);
        let (top, bottom) = (to_y(f0.max(f1)), to_y(f0.min(f1)));
        if bottom > top {
            area.draw(&Rectangle::new(
                [(px(p.x0), px(top)), (px(p.x1), px(bottom))],
                rgb(&b.colour).mix(0.35).filled(),
            ))?;
        }
    }
    Ok(())
}

fn series(area: &Area, chart: &Chart, l: &Layout, i: usize, drawable: usize) -> Drawn {
    let s = &chart.series[i];
    let (colour, shape) = chart.styles().swap_remove(i);
    let c = rgb(&colour);
    let style = c.stroke_width(s.width.round().max(1.0) as u32);
    let mut run: Vec<(i32, i32)> = Vec::new();
    for &p in &s.points {
        match to_px(l, p) {
            Some(q) => run.push(q),
            None if run.len() >= 2 => line(area, std::mem::take(&mut run), s.stroke, style)?,
            None => run.clear(),
        }
    }
    if run.len() >= 2 {
        line(area, run, s.stroke, style)?;
    }
    for k in layout::marked(chart, i, drawable) {
        if let Some(q) = to_px(l, s.points[k]) {
            marker(area, q, shape, &c)?;
        }
    }
    Ok(())
}

fn titles(area: &Area, l: &Layout) -> Drawn {
    for t in &l.titles {
        let colour = if t.bold { INK } else { GREY_TEXT };
        text(area, t, &colour)?;
    }
    if let Some(t) = &l.note {
        text(area, t, &RGBColor(0x88, 0x88, 0x88))?;
    }
    Ok(())
}

fn legend(area: &Area, chart: &Chart, l: &Layout, drawable: &[usize]) -> Drawn {
    let Some(legend) = &l.legend else {
        return Ok(());
    };
    let Rect { x0, y0, x1, y1 } = legend.frame;
    area.draw(&Rectangle::new(
        [(px(x0), px(y0)), (px(x1), px(y1))],
        FRAME.stroke_width(1),
    ))?;
    let styles = chart.styles();
    for e in &legend.entries {
        let (x, y) = (px(e.x), px(e.y));
        let len = SAMPLE as i32;
        match e.item {
            Item::Band(b) => {
                area.draw(&Rectangle::new(
                    [(x, y - 5), (x + len, y + 5)],
                    rgb(&chart.bands[b].colour).mix(0.35).filled(),
                ))?;
            }
            // A series with nothing to draw gets no sample, only its "(no points)" label.
            Item::Series(i) if !chart.series[i].key_only && drawable[i] == 0 => {}
            Item::Series(i) => {
                let s = &chart.series[i];
                let c = rgb(&styles[i].0);
                let style = c.stroke_width(s.width.round().max(1.0) as u32);
                match s.stroke {
                    Stroke::Solid => area.draw(&PathElement::new(vec![(x, y), (x + len, y)], style))?,
                    Stroke::Dashed => {
                        area.draw(&PathElement::new(vec![(x, y), (x + 12, y)], style))?;
                        area.draw(&PathElement::new(vec![(x + len - 12, y), (x + len, y)], style))?;
                    }
                    Stroke::None => {}
                }
                let shows_markers = match s.marks {
                    Marks::Never => s.stroke == Stroke::None || (!s.key_only && drawable[i] < 2),
                    Marks::Auto | Marks::Every => true,
                };
                if shows_markers {
                    marker(area, (x + len / 2, y), styles[i].1, &c)?;
                }
            }
        }
        for t in &e.lines {
            text(area, t, &INK)?;
        }
    }
    Ok(())
}

/// Render `chart` to an SVG document.
pub(crate) fn render(chart: &Chart) -> String {
    let l = layout::layout(chart);
    let size = (l.width, l.height);
    let drawable = layout::drawable(chart, &l.x, &l.y);
    let mut o = String::with_capacity(32 * 1024);
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#,
        w = l.width,
        h = l.height
    );
    let mut group = |open: &str, body: String| {
        if !body.trim().is_empty() {
            let _ = write!(o, "{open}\n{body}</g>\n");
        }
    };
    group(r#"<g id="background">"#, layer(size, |a| a.fill(&WHITE)));
    group(r#"<g id="bands">"#, layer(size, |a| bands(a, chart, &l)));
    group(r#"<g id="axes">"#, layer(size, |a| axes(a, &l)));
    for (i, s) in chart.series.iter().enumerate() {
        if drawable[i] == 0 {
            continue;
        }
        let open = if s.label.is_empty() {
            r#"<g class="series">"#.to_string()
        } else {
            format!(r#"<g class="series"><title>{}</title>"#, esc(&s.label))
        };
        group(&open, layer(size, |a| series(a, chart, &l, i, drawable[i])));
    }
    let mut t = layer(size, |a| titles(a, &l));
    for (id, lines) in [("x-title", &l.x_title), ("y-title", &l.y_title)] {
        let body = layer(size, |a| lines.iter().try_for_each(|line| text(a, line, &INK)));
        let _ = write!(t, "<g id=\"{id}\">\n{body}</g>\n");
    }
    group(r#"<g id="titles">"#, t);
    group(
        r#"<g id="legend">"#,
        layer(size, |a| legend(a, chart, &l, &drawable)),
    );
    o.push_str("</svg>\n");
    o
}
