//! Line charts: a [`Chart`] says what to show (titles, axes with units,
//! series, bands); [`Chart::render`] lays it out and draws it with
//! `plotters`' SVG backend.
//!
//! What every chart promises (checked by [`inspect`] in the tests of every
//! chart the project writes):
//!
//! - **The legend covers no data.** It goes below the plot, in as many
//!   columns as fit.
//! - **No text is clipped.** The canvas is sized from the text it holds,
//!   measured with DejaVu Sans' advance widths ([`text`]); titles, long
//!   axis titles and legend labels are wrapped, and tick labels thinned
//!   until they do not touch.
//! - **Every series can be seen and told apart**: each gets its own colour
//!   and marker shape ([`PALETTE`], [`MARKERS`]) unless it chooses one,
//!   markers on every point of a short series and on a shifted subset of a
//!   long one (so curves on top of each other still show), and a series
//!   with nothing to draw says "(no points)" in the legend.
//! - **Deterministic output**: the same chart gives the same bytes.
//!   Non-finite points (and non-positive ones on a log axis) break a line
//!   instead of breaking the picture; a chart without data says "no data".
//!
//! The SVG needs no font file: text is `<text>` in the font family
//! [`FONT_FAMILY`]; each layer is a group (`background`, `bands`, `axes`,
//! one `series` group per series with its label as `<title>`, `titles`
//! with `x-title` and `y-title`, `legend`).

mod axis;
mod draw;
#[cfg(feature = "inspect")]
pub mod inspect;
mod layout;
mod spec;
pub mod text;

pub use axis::{fmt_sig, nice_step};
pub use spec::{Band, Chart, Marker, Marks, Series, Stroke, MARKERS, MARK_ALL_UP_TO, PALETTE};
pub use text::FONT_FAMILY;

impl Chart {
    /// Render to an SVG document.
    pub fn render(&self) -> String {
        draw::render(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_charts_still_render() {
        let empty = Chart::default().render();
        assert!(empty.starts_with("<svg") && empty.ends_with("</svg>\n"));
        assert!(empty.contains("no data"));
        let one = Chart {
            log_x: true,
            log_y: true,
            series: vec![
                Series::new("one point", vec![(1.0, 1.0)]),
                Series::new("bad", vec![(f64::NAN, 1.0), (-1.0, 0.0), (f64::INFINITY, 2.0)]),
            ],
            ..Chart::default()
        }
        .render();
        assert!(!one.contains("NaN") && !one.contains("inf"), "{one}");
        let series = one
            .split(r#"<g class="series">"#)
            .nth(1)
            .unwrap()
            .split("</g>")
            .next()
            .unwrap();
        assert!(
            !series.contains("<polyline"),
            "a single point draws no line: {series}"
        );
        assert!(series.contains("<circle"), "but a marker: {series}");
        assert!(one.contains("bad (no points)"), "{one}");
    }

    #[test]
    fn lines_break_at_gaps_and_the_legend_lists_labelled_series() {
        let c = Chart {
            series: vec![
                Series::new(
                    "a",
                    vec![(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 1.0), (4.0, 0.0)],
                )
                .no_markers(),
                Series::new("", vec![(0.0, 1.0), (4.0, 1.0)]).no_markers(),
            ],
            bands: vec![Band {
                label: "band & <b>".into(),
                y0: 0.2,
                y1: 0.4,
                colour: "#cccccc".into(),
            }],
            ..Chart::default()
        };
        let s = c.render();
        let series: Vec<&str> = s.split(r#"<g class="series">"#).skip(1).collect();
        assert_eq!(series.len(), 2);
        assert_eq!(
            series[0]
                .split("</g>")
                .next()
                .unwrap()
                .matches("<polyline")
                .count(),
            2
        );
        assert_eq!(
            series[1]
                .split("</g>")
                .next()
                .unwrap()
                .matches("<polyline")
                .count(),
            1
        );
        assert!(s.contains("band &amp; &lt;b&gt;"));
        let legend = s.split(r#"<g id="legend">"#).nth(1).unwrap();
        assert!(
            legend.contains("a\n</text>") && !legend.contains("(no points)"),
            "{legend}"
        );
        assert_eq!(c.render(), s, "deterministic");
    }
}
