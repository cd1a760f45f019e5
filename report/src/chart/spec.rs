//! What a chart shows: titles, axes with units, series and bands. No
//! drawing here; [`super::render`] turns a [`Chart`] into SVG.

/// Colours given to successive series that do not choose one: ten dark
/// hues, distinguishable from each other and readable on white.
pub const PALETTE: [&str; 10] = [
    "#1f5fa8", "#d1495b", "#2a9d4b", "#e08a00", "#7b4fa8", "#16a3b5", "#8c5a3c", "#555555", "#c2399a",
    "#7a8b1f",
];

/// The shape drawn at a series' points.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Marker {
    /// A filled disc.
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle, point up.
    TriangleUp,
    /// A filled diamond.
    Diamond,
    /// A filled triangle, point down.
    TriangleDown,
    /// A diagonal cross (two strokes).
    Cross,
    /// An upright cross (two strokes).
    Plus,
}

/// Markers given to successive series that do not choose one. Seven
/// shapes against ten colours: the (colour, marker) pairs of the first 70
/// series are all different.
pub const MARKERS: [Marker; 7] = [
    Marker::Circle,
    Marker::Square,
    Marker::TriangleUp,
    Marker::Diamond,
    Marker::TriangleDown,
    Marker::Cross,
    Marker::Plus,
];

/// The line joining a series' points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stroke {
    /// A solid line.
    #[default]
    Solid,
    /// A dashed line.
    Dashed,
    /// No line: the points are marked only (a scatter plot).
    None,
}

/// Which points get a marker.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Marks {
    /// Every point of a short series (up to [`MARK_ALL_UP_TO`] drawable
    /// points); about [`MARK_ALL_UP_TO`] evenly spread points of a longer
    /// one, shifted from series to series so that curves lying on top of
    /// each other still show each series' markers.
    #[default]
    Auto,
    /// Every point.
    Every,
    /// None (only for series without a label, such as a fit drawn beside
    /// its data; a series with too few points for a line is marked anyway).
    Never,
}

/// A series with at most this many drawable points gets a marker at each.
pub const MARK_ALL_UP_TO: usize = 24;

/// One series of a chart.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text; empty: not in the legend.
    pub label: String,
    /// (x, y) points in data units, joined in order. A non-finite point (or
    /// a non-positive one on a log axis) breaks the line.
    pub points: Vec<(f64, f64)>,
    /// Colour (`#rrggbb`); `None`: the next colour of [`PALETTE`].
    pub colour: Option<String>,
    /// Marker shape; `None`: the next shape of [`MARKERS`] (a circle for a
    /// series that chose its colour).
    pub marker: Option<Marker>,
    /// Which points are marked.
    pub marks: Marks,
    /// The line.
    pub stroke: Stroke,
    /// Line width, px.
    pub width: f64,
    /// A legend entry only, with no points of its own (e.g. "dashed: the
    /// fits" for a set of unlabelled fit lines).
    pub key_only: bool,
}

impl Series {
    /// A solid line with markers, in the next palette colour and shape.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            colour: None,
            marker: None,
            marks: Marks::Auto,
            stroke: Stroke::Solid,
            width: 1.8,
            key_only: false,
        }
    }
    /// A legend entry without points, drawn in this series' style.
    pub fn key(label: impl Into<String>) -> Series {
        Series {
            key_only: true,
            ..Series::new(label, Vec::new())
        }
    }
    /// A dashed line.
    pub fn dashed(mut self) -> Series {
        self.stroke = Stroke::Dashed;
        self
    }
    /// Markers only, at every point.
    pub fn scatter(mut self) -> Series {
        self.stroke = Stroke::None;
        self.marks = Marks::Every;
        self
    }
    /// A marker at every point.
    pub fn every_marker(mut self) -> Series {
        self.marks = Marks::Every;
        self
    }
    /// No markers (only for an unlabelled series: a labelled one needs its
    /// marker to be told apart in the legend).
    pub fn no_markers(mut self) -> Series {
        self.marks = Marks::Never;
        self
    }
    /// This colour instead of the palette's.
    pub fn colour(mut self, colour: impl Into<String>) -> Series {
        self.colour = Some(colour.into());
        self
    }
    /// This marker shape instead of the next one.
    pub fn marker(mut self, marker: Marker) -> Series {
        self.marker = Some(marker);
        self
    }
    /// Line width, px.
    pub fn width(mut self, width: f64) -> Series {
        self.width = width;
        self
    }
}

/// A shaded horizontal band `y0 ≤ y ≤ y1` across the plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Band {
    /// Legend text; empty for none.
    pub label: String,
    /// Lower edge (data units).
    pub y0: f64,
    /// Upper edge (data units).
    pub y1: f64,
    /// Fill colour (drawn at 35 % opacity).
    pub colour: String,
}

/// A line chart. The axis titles carry their unit in parentheses, `(1)`
/// for a dimensionless quantity.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chart {
    /// Title; wrapped to the canvas width.
    pub title: String,
    /// Smaller second title (may be empty); wrapped to the canvas width.
    pub subtitle: String,
    /// x-axis title, with unit.
    pub x_label: String,
    /// y-axis title, with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Series, drawn in order (later ones on top).
    pub series: Vec<Series>,
    /// Shaded bands, drawn under the series.
    pub bands: Vec<Band>,
}

impl Chart {
    /// A chart with logarithmic axes.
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

    /// The colour and marker of every series: its own where it chose one;
    /// otherwise the `k`-th palette colour and marker shape, `k` counting
    /// the series before it that did not choose a colour.
    pub fn styles(&self) -> Vec<(String, Marker)> {
        let mut slot = 0;
        self.series
            .iter()
            .map(|s| match &s.colour {
                Some(c) => (c.clone(), s.marker.unwrap_or(Marker::Circle)),
                None => {
                    let k = slot;
                    slot += 1;
                    (
                        PALETTE[k % PALETTE.len()].to_string(),
                        s.marker.unwrap_or(MARKERS[k % MARKERS.len()]),
                    )
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_styles_differ_and_chosen_colours_keep_the_slots() {
        let mut series: Vec<Series> = (0..70).map(|i| Series::new(format!("s{i}"), vec![])).collect();
        let chart = Chart {
            series: series.clone(),
            ..Chart::default()
        };
        let styles = chart.styles();
        let distinct: std::collections::BTreeSet<_> = styles.iter().collect();
        assert_eq!(distinct.len(), 70, "70 automatic series, 70 different styles");
        series.insert(1, Series::new("", vec![]).colour(PALETTE[0]));
        let chart = Chart {
            series,
            ..Chart::default()
        };
        let styles = chart.styles();
        assert_eq!(styles[1], (PALETTE[0].to_string(), Marker::Circle));
        assert_eq!(
            styles[2],
            (PALETTE[1].to_string(), MARKERS[1]),
            "the chosen colour took no slot"
        );
    }
}
