//! Structural checks of a rendered chart, from its SVG alone (feature
//! `inspect`, for tests): [`inspect`] parses the document and lists every
//! problem a reader would see.
//!
//! - a text's extent (its advance widths in DejaVu Sans, the font's ascent
//!   and descent, its anchor and rotation) leaves the canvas, or overlaps
//!   another text or a data mark;
//! - the legend's bounding box meets a data mark (a line segment's, a
//!   marker's box);
//! - a labelled series draws nothing visible (no segment of a line at least
//!   1 px wide, no marker), or looks like another (same colours, marker
//!   shapes and dash);
//! - an axis title has no unit in parentheses.
//!
//! It reads what the SVG says (coordinates, anchors, font sizes,
//! transforms), not how the chart was laid out, so a layout bug shows.

use super::text::{width, ASCENT, DESCENT};
use roxmltree::{Document, Node};
use std::collections::BTreeSet;

/// A box, px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bbox {
    /// Left.
    pub x0: f64,
    /// Top.
    pub y0: f64,
    /// Right.
    pub x1: f64,
    /// Bottom.
    pub y1: f64,
}

impl Bbox {
    fn of(points: &[(f64, f64)], pad: f64) -> Bbox {
        let mut b = Bbox {
            x0: f64::INFINITY,
            y0: f64::INFINITY,
            x1: f64::NEG_INFINITY,
            y1: f64::NEG_INFINITY,
        };
        for &(x, y) in points {
            b.x0 = b.x0.min(x - pad);
            b.y0 = b.y0.min(y - pad);
            b.x1 = b.x1.max(x + pad);
            b.y1 = b.y1.max(y + pad);
        }
        b
    }
    fn union(self, o: Bbox) -> Bbox {
        Bbox {
            x0: self.x0.min(o.x0),
            y0: self.y0.min(o.y0),
            x1: self.x1.max(o.x1),
            y1: self.y1.max(o.y1),
        }
    }
    /// Whether the interiors overlap.
    pub fn meets(&self, o: &Bbox) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
    fn within(&self, w: f64, h: f64) -> bool {
        self.x0 >= 0.0 && self.y0 >= 0.0 && self.x1 <= w && self.y1 <= h
    }
}

/// One `<text>` and its extent.
#[derive(Clone, Debug, PartialEq)]
pub struct TextBox {
    /// The text.
    pub text: String,
    /// Its extent.
    pub bbox: Bbox,
    /// The id of the nearest enclosing group with one (`titles`, `legend`, …).
    pub group: String,
}

/// A drawn shape of a series.
#[derive(Clone, Debug, PartialEq)]
pub struct Mark {
    /// Its box (a line segment's, widened by half the stroke).
    pub bbox: Bbox,
    /// `segment`, `circle`, `square`, `triangle-up`, `triangle-down`, `diamond` or `polygon`.
    pub kind: &'static str,
    /// Its colour.
    pub colour: String,
}

/// One `<g class="series">`.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesMarks {
    /// Its `<title>` (the legend label), empty if none.
    pub label: String,
    /// What it draws.
    pub marks: Vec<Mark>,
    /// Number of polylines it draws (a dashed line is many).
    pub polylines: usize,
}

/// What a chart SVG contains.
#[derive(Clone, Debug, PartialEq)]
pub struct Inspection {
    /// Canvas width, px.
    pub width: f64,
    /// Canvas height, px.
    pub height: f64,
    /// Every text.
    pub texts: Vec<TextBox>,
    /// The series groups.
    pub series: Vec<SeriesMarks>,
    /// The legend group's box (its frame, samples and labels), if any.
    pub legend: Option<Bbox>,
    /// The text of the `x-title` and of the `y-title` group (lines joined by a space).
    pub axis_titles: Vec<String>,
}

fn num(n: Node, a: &str) -> f64 {
    n.attribute(a).and_then(|v| v.trim().parse().ok()).unwrap_or(0.0)
}

fn points(n: Node) -> Vec<(f64, f64)> {
    n.attribute("points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| {
            let (a, b) = p.split_once(',')?;
            Some((a.parse().ok()?, b.parse().ok()?))
        })
        .collect()
}

fn group_id(n: Node) -> String {
    n.ancestors()
        .find_map(|a| a.attribute("id"))
        .unwrap_or("")
        .to_string()
}

/// The extent of a `<text>` element as plotters writes it.
fn text_box(n: Node, content: &str) -> Bbox {
    let (x, y) = (num(n, "x"), num(n, "y"));
    let size = num(n, "font-size");
    let bold = n.attribute("font-weight") == Some("bold");
    let w = width(content, size, bold);
    let baseline = match n.attribute("dy").unwrap_or("0") {
        "0.76em" => y + 0.76 * size,
        "0.5ex" => y + 0.25 * size,
        "-0.5ex" => y - 0.25 * size,
        other => y + other.trim_end_matches("px").parse::<f64>().unwrap_or(0.0),
    };
    let (l, r) = match n.attribute("text-anchor").unwrap_or("start") {
        "middle" => (x - w / 2.0, x + w / 2.0),
        "end" => (x - w, x),
        _ => (x, x + w),
    };
    let corners = [
        (l, baseline - ASCENT * size),
        (r, baseline - ASCENT * size),
        (l, baseline + DESCENT * size),
        (r, baseline + DESCENT * size),
    ];
    // rotate(angle, cx, cy), the only transform plotters writes on text.
    let rotated: Vec<(f64, f64)> = match n.attribute("transform").and_then(|t| {
        let args = t.strip_prefix("rotate(")?.strip_suffix(')')?;
        let v: Vec<f64> = args.split(',').filter_map(|a| a.trim().parse().ok()).collect();
        (v.len() == 3).then(|| (v[0], v[1], v[2]))
    }) {
        Some((deg, cx, cy)) => {
            let (s, c) = deg.to_radians().sin_cos();
            corners
                .iter()
                .map(|&(px, py)| {
                    let (dx, dy) = (px - cx, py - cy);
                    (cx + dx * c - dy * s, cy + dx * s + dy * c)
                })
                .collect()
        }
        None => corners.to_vec(),
    };
    Bbox::of(&rotated, 0.0)
}

fn colour_of(n: Node) -> String {
    let fill = n.attribute("fill").unwrap_or("none");
    let c = if fill != "none" {
        fill
    } else {
        n.attribute("stroke").unwrap_or("none")
    };
    c.to_ascii_lowercase()
}

fn polygon_kind(p: &[(f64, f64)]) -> &'static str {
    let b = Bbox::of(p, 0.0);
    let cy = (b.y0 + b.y1) / 2.0;
    match p.len() {
        4 => "diamond",
        3 if p.iter().filter(|q| q.1 < cy).count() == 1 => "triangle-up",
        3 => "triangle-down",
        _ => "polygon",
    }
}

/// The marks of a series group.
fn series_marks(g: Node) -> SeriesMarks {
    let label = g
        .children()
        .find(|c| c.has_tag_name("title"))
        .and_then(|t| t.text())
        .unwrap_or("")
        .trim()
        .to_string();
    let mut marks = Vec::new();
    let mut polylines = 0;
    for n in g.descendants().filter(|n| n.is_element()) {
        let opacity = n.attribute("opacity").and_then(|o| o.parse().ok()).unwrap_or(1.0);
        if opacity <= 0.0 {
            continue;
        }
        let colour = colour_of(n);
        match n.tag_name().name() {
            "polyline" | "line" => {
                let pts = if n.has_tag_name("line") {
                    vec![(num(n, "x1"), num(n, "y1")), (num(n, "x2"), num(n, "y2"))]
                } else {
                    points(n)
                };
                let sw = n
                    .attribute("stroke-width")
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(1.0);
                if sw < 1.0 {
                    continue;
                }
                polylines += 1;
                for s in pts.windows(2) {
                    if s[0] != s[1] {
                        marks.push(Mark {
                            bbox: Bbox::of(s, sw / 2.0),
                            kind: "segment",
                            colour: colour.clone(),
                        });
                    }
                }
            }
            "circle" if num(n, "r") >= 2.0 => {
                let (cx, cy, r) = (num(n, "cx"), num(n, "cy"), num(n, "r"));
                marks.push(Mark {
                    bbox: Bbox::of(&[(cx, cy)], r),
                    kind: "circle",
                    colour,
                });
            }
            "rect" if num(n, "width") >= 3.0 && num(n, "height") >= 3.0 => {
                let (x, y) = (num(n, "x"), num(n, "y"));
                marks.push(Mark {
                    bbox: Bbox::of(&[(x, y), (x + num(n, "width"), y + num(n, "height"))], 0.0),
                    kind: "square",
                    colour,
                });
            }
            "polygon" => {
                let p = points(n);
                if p.len() >= 3 {
                    marks.push(Mark {
                        bbox: Bbox::of(&p, 0.0),
                        kind: polygon_kind(&p),
                        colour,
                    });
                }
            }
            _ => {}
        }
    }
    SeriesMarks {
        label,
        marks,
        polylines,
    }
}

/// Parse a chart SVG.
pub fn parse(svg: &str) -> Result<Inspection, String> {
    let doc = Document::parse(svg).map_err(|e| format!("not XML: {e}"))?;
    let root = doc.root_element();
    let (width, height) = (num(root, "width"), num(root, "height"));
    let mut texts = Vec::new();
    let mut axis_titles: Vec<(String, String)> = Vec::new();
    for n in root.descendants().filter(|n| n.has_tag_name("text")) {
        let content = n.text().unwrap_or("").trim().to_string();
        if content.is_empty() {
            continue;
        }
        let group = group_id(n);
        if group == "x-title" || group == "y-title" {
            match axis_titles.iter_mut().find(|t| t.0 == group) {
                Some(t) => {
                    t.1.push(' ');
                    t.1.push_str(&content);
                }
                None => axis_titles.push((group.clone(), content.clone())),
            }
        }
        texts.push(TextBox {
            bbox: text_box(n, &content),
            text: content,
            group,
        });
    }
    let series = root
        .descendants()
        .filter(|n| n.has_tag_name("g") && n.attribute("class") == Some("series"))
        .map(series_marks)
        .collect();
    let legend = root
        .descendants()
        .find(|n| n.has_tag_name("g") && n.attribute("id") == Some("legend"))
        .and_then(|g| {
            let mut b: Option<Bbox> = None;
            let mut add = |x: Bbox| b = Some(b.map_or(x, |y| y.union(x)));
            for n in g.descendants().filter(|n| n.is_element()) {
                match n.tag_name().name() {
                    "rect" => {
                        let (x, y) = (num(n, "x"), num(n, "y"));
                        add(Bbox::of(
                            &[(x, y), (x + num(n, "width"), y + num(n, "height"))],
                            0.0,
                        ));
                    }
                    "polyline" | "polygon" => add(Bbox::of(&points(n), 1.0)),
                    "circle" => add(Bbox::of(&[(num(n, "cx"), num(n, "cy"))], num(n, "r"))),
                    _ => {}
                }
            }
            for t in texts.iter().filter(|t| t.group == "legend") {
                add(t.bbox);
            }
            b
        });
    Ok(Inspection {
        width,
        height,
        texts,
        series,
        legend,
        axis_titles: axis_titles.into_iter().map(|t| t.1).collect(),
    })
}

/// Every problem of the chart `svg` (empty: none). Texts may touch within
/// `slack` px (rounding of positions to whole pixels).
pub fn inspect(svg: &str) -> Vec<String> {
    let c = match parse(svg) {
        Ok(c) => c,
        Err(e) => return vec![e],
    };
    let slack = 0.5;
    let shrink = |b: &Bbox| Bbox {
        x0: b.x0 + slack,
        y0: b.y0 + slack,
        x1: b.x1 - slack,
        y1: b.y1 - slack,
    };
    let mut problems = Vec::new();
    let show = |b: &Bbox| format!("[{:.1}, {:.1}] × [{:.1}, {:.1}]", b.x0, b.x1, b.y0, b.y1);
    for t in &c.texts {
        if !shrink(&t.bbox).within(c.width, c.height) {
            problems.push(format!(
                "text {:?} at {} leaves the {}×{} canvas",
                t.text,
                show(&t.bbox),
                c.width,
                c.height
            ));
        }
    }
    for (i, a) in c.texts.iter().enumerate() {
        for b in &c.texts[i + 1..] {
            if shrink(&a.bbox).meets(&shrink(&b.bbox)) {
                problems.push(format!(
                    "texts {:?} {} and {:?} {} overlap",
                    a.text,
                    show(&a.bbox),
                    b.text,
                    show(&b.bbox)
                ));
            }
        }
    }
    let marks: Vec<(&str, &Mark)> = c
        .series
        .iter()
        .flat_map(|s| s.marks.iter().map(move |m| (s.label.as_str(), m)))
        .collect();
    if let Some(legend) = &c.legend {
        if let Some((label, m)) = marks.iter().find(|(_, m)| m.bbox.meets(legend)) {
            problems.push(format!(
                "the legend {} covers a {} of series {label:?} at {}",
                show(legend),
                m.kind,
                show(&m.bbox)
            ));
        }
    }
    for t in c.texts.iter().filter(|t| t.text != "no data") {
        if let Some((label, m)) = marks.iter().find(|(_, m)| shrink(&t.bbox).meets(&m.bbox)) {
            problems.push(format!(
                "text {:?} {} covers a {} of series {label:?} at {}",
                t.text,
                show(&t.bbox),
                m.kind,
                show(&m.bbox)
            ));
        }
    }
    let mut looks = BTreeSet::new();
    for s in c.series.iter().filter(|s| !s.label.is_empty()) {
        if s.marks.is_empty() {
            problems.push(format!("series {:?} draws nothing visible", s.label));
        }
        let colours: BTreeSet<&str> = s.marks.iter().map(|m| m.colour.as_str()).collect();
        let kinds: BTreeSet<&str> = s
            .marks
            .iter()
            .map(|m| m.kind)
            .filter(|k| *k != "segment")
            .collect();
        let dashed = s.polylines > 3 * s.marks.iter().filter(|m| m.kind != "segment").count().max(1);
        if !looks.insert((colours, kinds, dashed)) {
            problems.push(format!(
                "series {:?} has the colours, markers and dash of an earlier series",
                s.label
            ));
        }
    }
    for t in &c.axis_titles {
        let unit = t
            .rfind('(')
            .is_some_and(|i| t.ends_with(')') && i + 1 < t.len() - 1);
        if !unit {
            problems.push(format!("axis title {t:?} has no unit in parentheses"));
        }
    }
    if c.axis_titles.len() < 2 {
        problems.push(format!("{} axis title(s), expected 2", c.axis_titles.len()));
    }
    problems
}
