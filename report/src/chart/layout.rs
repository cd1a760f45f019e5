//! Where everything of a chart goes, decided before anything is drawn: the
//! canvas is sized from the text it must hold (titles wrapped to its width,
//! margins from the tick labels, the legend below the plot in as many
//! columns as fit), so no text is clipped and the legend covers no data.
//!
//! ```text
//!  PAD  title (bold, wrapped)
//!       subtitle (wrapped)
//!  ┌y┐  ┌──────────────── plot ────────────────┐
//!  │t│ ticks                                   │
//!  │i│  │                                      │
//!  └─┘  └──────────────────────────────────────┘
//!         x tick labels
//!                   x title
//!       ┌ legend: entries in columns ──────────┐
//!       └──────────────────────────────────────┘  PAD
//! ```

use super::axis::Axis;
use super::spec::{Chart, Marks, Stroke, MARK_ALL_UP_TO};
use super::text::{width, wrap};

/// Font sizes, px.
pub(crate) const TITLE: f64 = 17.0;
pub(crate) const SUBTITLE: f64 = 13.0;
pub(crate) const AXIS_TITLE: f64 = 14.0;
pub(crate) const TICK: f64 = 12.0;
pub(crate) const LEGEND: f64 = 12.0;
pub(crate) const NOTE: f64 = 16.0;

/// Line spacing, em.
const LINE: f64 = 1.3;
/// Outer padding, px.
const PAD: f64 = 12.0;
/// Default and smallest canvas width, px.
const MIN_WIDTH: f64 = 760.0;
/// Smallest plot width, px.
const MIN_PLOT_WIDTH: f64 = 440.0;
/// Plot height, px.
const PLOT_HEIGHT: f64 = 360.0;
/// Tick mark length, px; plotters puts the tick labels twice as far from the axis.
pub(crate) const TICK_SIZE: f64 = 6.0;
/// Legend: inner padding, sample length, gap before the label, gap between columns, px.
const LEGEND_PAD: f64 = 8.0;
pub(crate) const SAMPLE: f64 = 32.0;
const SAMPLE_GAP: f64 = 6.0;
const COLUMN_GAP: f64 = 22.0;

/// A rectangle, px, `x0 ≤ x1`, `y0 ≤ y1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

/// How a line of text hangs from its anchor point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Anchor {
    /// Left edge, top.
    TopLeft,
    /// Centre, top.
    TopCentre,
    /// Centre, top, rotated to read upwards (the y title).
    Upwards,
    /// Left edge, middle of the line.
    MiddleLeft,
    /// Centre, middle of the line.
    Middle,
}

/// One line of text at a point.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TextLine {
    pub text: String,
    pub x: f64,
    pub y: f64,
    pub size: f64,
    pub bold: bool,
    pub anchor: Anchor,
}

/// What a legend entry stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Item {
    Band(usize),
    Series(usize),
}

/// One legend entry: the sample's centre line and the label's lines.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Entry {
    pub item: Item,
    /// Left end of the sample, px.
    pub x: f64,
    /// Vertical centre of the sample and of the first label line, px.
    pub y: f64,
    pub lines: Vec<TextLine>,
}

/// The legend: its frame and entries.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Legend {
    pub frame: Rect,
    pub entries: Vec<Entry>,
}

/// Everything's place.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Layout {
    pub width: u32,
    pub height: u32,
    pub plot: Rect,
    pub x: Axis,
    pub y: Axis,
    /// (scale position, label) of the ticks that are drawn.
    pub x_ticks: Vec<(f64, String)>,
    pub y_ticks: Vec<(f64, String)>,
    pub titles: Vec<TextLine>,
    pub x_title: Vec<TextLine>,
    pub y_title: Vec<TextLine>,
    /// "no data", when nothing can be drawn.
    pub note: Option<TextLine>,
    pub legend: Option<Legend>,
}

/// The height of a line of text at `size`.
fn line_height(size: f64) -> f64 {
    LINE * size
}

/// Every `k`-th tick, with the smallest `k` that leaves `gap(k)` ≥ 0.
fn thin(ticks: Vec<(f64, String)>, fits: impl Fn(&[(f64, String)]) -> bool) -> Vec<(f64, String)> {
    for k in 1..ticks.len().max(2) {
        let kept: Vec<(f64, String)> = ticks.iter().step_by(k).cloned().collect();
        if fits(&kept) {
            return kept;
        }
    }
    ticks.into_iter().take(1).collect()
}

/// The number of drawable points of each series.
pub(crate) fn drawable(chart: &Chart, x: &Axis, y: &Axis) -> Vec<usize> {
    chart
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .filter(|&&(a, b)| x.scale(a).is_some() && y.scale(b).is_some())
                .count()
        })
        .collect()
}

/// Indices of the points of series `index` that get a marker, among its
/// `n` points (all of them, drawable or not).
pub(crate) fn marked(chart: &Chart, index: usize, drawable: usize) -> Vec<usize> {
    let s = &chart.series[index];
    let n = s.points.len();
    let every = match s.marks {
        Marks::Every => true,
        Marks::Never => drawable < 2 || s.stroke == Stroke::None,
        Marks::Auto => drawable <= MARK_ALL_UP_TO || s.stroke == Stroke::None,
    };
    if every {
        return (0..n).collect();
    }
    if s.marks == Marks::Never {
        return Vec::new();
    }
    // About MARK_ALL_UP_TO / 2 evenly spread points, the phase shifted by
    // the golden ratio from series to series.
    let count = MARK_ALL_UP_TO / 2;
    let stride = n as f64 / count as f64;
    let phase = (index as f64 * 0.618_033_988_749_895).fract();
    (0..count)
        .map(|j| (((j as f64 + phase) * stride) as usize).min(n - 1))
        .collect()
}

/// The label of a legend entry: a series with nothing to draw says so.
fn entry_label(chart: &Chart, item: Item, drawable: &[usize]) -> String {
    match item {
        Item::Band(i) => chart.bands[i].label.clone(),
        Item::Series(i) => {
            let s = &chart.series[i];
            if !s.key_only && drawable[i] == 0 {
                format!("{} (no points)", s.label)
            } else {
                s.label.clone()
            }
        }
    }
}

/// Lay `chart` out.
pub(crate) fn layout(chart: &Chart) -> Layout {
    let xs = chart.series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let x = Axis::from_values(xs, chart.log_x);
    let ys = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .chain(chart.bands.iter().flat_map(|b| [b.y0, b.y1]));
    let y = Axis::from_values(ys, chart.log_y);
    let drawable = drawable(chart, &x, &y);

    // Left margin: the y title (rotated, wrapped to the plot height), then the y tick labels.
    let y_lines = wrap(&chart.y_label, AXIS_TITLE, false, PLOT_HEIGHT);
    let y_title_w = y_lines.len() as f64 * line_height(AXIS_TITLE);
    let y_ticks = thin(y.ticks(), |t| {
        let step = t
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).abs())
            .fold(f64::INFINITY, f64::min);
        step * PLOT_HEIGHT / (y.hi - y.lo) >= line_height(TICK) + 4.0
    });
    let y_tick_w = y_ticks
        .iter()
        .map(|t| width(&t.1, TICK, false))
        .fold(0.0, f64::max);
    let x0 = PAD + y_title_w + 8.0 + y_tick_w + 2.0 * TICK_SIZE;

    // Right margin: half of the widest x tick label (the last is centred on the edge).
    let x_all = x.ticks();
    let half_label = x_all
        .iter()
        .map(|t| width(&t.1, TICK, false) / 2.0)
        .fold(0.0, f64::max);
    let right = (half_label + PAD).max(2.0 * PAD);
    let w = MIN_WIDTH.max(x0 + MIN_PLOT_WIDTH + right).ceil();
    let x1 = w - right;
    let x_ticks = thin(x_all, |t| {
        t.windows(2).all(|p| {
            let gap = (p[1].0 - p[0].0).abs() * (x1 - x0) / (x.hi - x.lo);
            gap >= (width(&p[0].1, TICK, false) + width(&p[1].1, TICK, false)) / 2.0 + 10.0
        })
    });

    // Titles, wrapped to the canvas.
    let mut titles = Vec::new();
    let mut top = PAD;
    for (text, size, bold) in [(&chart.title, TITLE, true), (&chart.subtitle, SUBTITLE, false)] {
        if text.is_empty() {
            continue;
        }
        for line in wrap(text, size, bold, w - 2.0 * PAD) {
            titles.push(TextLine {
                text: line,
                x: PAD,
                y: top,
                size,
                bold,
                anchor: Anchor::TopLeft,
            });
            top += line_height(size);
        }
    }
    let plot = Rect {
        x0,
        y0: top + 10.0,
        x1,
        y1: top + 10.0 + PLOT_HEIGHT,
    };

    // Below the plot: tick labels, the x title, the legend.
    let mut below = plot.y1 + 2.0 * TICK_SIZE + line_height(TICK) + 6.0;
    let mut x_title = Vec::new();
    for line in wrap(&chart.x_label, AXIS_TITLE, false, w - 2.0 * PAD) {
        x_title.push(TextLine {
            text: line,
            x: (plot.x0 + plot.x1) / 2.0,
            y: below,
            size: AXIS_TITLE,
            bold: false,
            anchor: Anchor::TopCentre,
        });
        below += line_height(AXIS_TITLE);
    }
    let n = y_lines.len() as f64;
    let y_title = y_lines
        .into_iter()
        .enumerate()
        .map(|(i, text)| TextLine {
            text,
            // Rotated lines stack left to right; the first line is the top one read upwards.
            x: PAD + 0.2 * AXIS_TITLE + (i as f64) * line_height(AXIS_TITLE),
            y: (plot.y0 + plot.y1) / 2.0,
            size: AXIS_TITLE,
            bold: false,
            anchor: Anchor::Upwards,
        })
        .collect::<Vec<_>>();
    debug_assert!(n * line_height(AXIS_TITLE) <= y_title_w + 1e-9);

    let items: Vec<Item> = (0..chart.bands.len())
        .filter(|&i| !chart.bands[i].label.is_empty())
        .map(Item::Band)
        .chain(
            (0..chart.series.len())
                .filter(|&i| !chart.series[i].label.is_empty())
                .map(Item::Series),
        )
        .collect();
    let legend = if items.is_empty() {
        None
    } else {
        let top = below + 10.0;
        let l = legend(chart, &items, &drawable, w, &plot, top);
        below = l.frame.y1;
        Some(l)
    };
    let height = (below + PAD).ceil();
    let note = (drawable.iter().all(|&d| d == 0)).then(|| TextLine {
        text: "no data".into(),
        x: (plot.x0 + plot.x1) / 2.0,
        y: (plot.y0 + plot.y1) / 2.0,
        size: NOTE,
        bold: false,
        anchor: Anchor::Middle,
    });
    Layout {
        width: w as u32,
        height: height as u32,
        plot,
        x,
        y,
        x_ticks,
        y_ticks,
        titles,
        x_title,
        y_title,
        note,
        legend,
    }
}

/// The legend below the plot: entries in balanced columns, filled top to
/// bottom, as many columns as the canvas width holds; a label too long for
/// one column of the full width is wrapped.
fn legend(chart: &Chart, items: &[Item], drawable: &[usize], w: f64, plot: &Rect, top: f64) -> Legend {
    let inner = w - 2.0 * PAD - 2.0 * LEGEND_PAD;
    let label_max = inner - SAMPLE - SAMPLE_GAP;
    let labels: Vec<Vec<String>> = items
        .iter()
        .map(|&it| wrap(&entry_label(chart, it, drawable), LEGEND, false, label_max))
        .collect();
    let entry_w: Vec<f64> = labels
        .iter()
        .map(|ls| SAMPLE + SAMPLE_GAP + ls.iter().map(|l| width(l, LEGEND, false)).fold(0.0, f64::max))
        .collect();
    let col_w = entry_w.iter().copied().fold(0.0, f64::max);
    let n = items.len();
    let fit = (((inner + COLUMN_GAP) / (col_w + COLUMN_GAP)).floor() as usize).clamp(1, n);
    let rows = n.div_ceil(fit);
    let cols = n.div_ceil(rows);
    let row_lines: Vec<usize> = (0..rows)
        .map(|r| {
            (0..cols)
                .filter_map(|c| labels.get(c * rows + r).map(Vec::len))
                .max()
                .unwrap_or(1)
        })
        .collect();
    let frame_w = cols as f64 * col_w + (cols - 1) as f64 * COLUMN_GAP + 2.0 * LEGEND_PAD;
    let centre = (plot.x0 + plot.x1) / 2.0;
    let fx0 = (centre - frame_w / 2.0).clamp(PAD, w - PAD - frame_w);
    let lh = LINE * LEGEND;
    let mut row_top = Vec::with_capacity(rows);
    let mut y = top + LEGEND_PAD * 0.75;
    for lines in &row_lines {
        row_top.push(y);
        y += *lines as f64 * lh + 2.0;
    }
    let frame = Rect {
        x0: fx0,
        y0: top,
        x1: fx0 + frame_w,
        y1: y + LEGEND_PAD * 0.75 - 2.0,
    };
    let entries = items
        .iter()
        .zip(labels)
        .enumerate()
        .map(|(i, (&item, lines))| {
            let (c, r) = (i / rows, i % rows);
            let ex = fx0 + LEGEND_PAD + c as f64 * (col_w + COLUMN_GAP);
            let ey = row_top[r] + lh / 2.0;
            let lines = lines
                .into_iter()
                .enumerate()
                .map(|(k, text)| TextLine {
                    text,
                    x: ex + SAMPLE + SAMPLE_GAP,
                    y: ey + k as f64 * lh,
                    size: LEGEND,
                    bold: false,
                    anchor: Anchor::MiddleLeft,
                })
                .collect();
            Entry {
                item,
                x: ex,
                y: ey,
                lines,
            }
        })
        .collect();
    Legend { frame, entries }
}
