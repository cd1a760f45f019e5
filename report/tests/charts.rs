//! Charts a person can read: every chart of a gallery built to stress the
//! layout (long titles and labels, many series, huge and tiny numbers,
//! log axes, gaps, empty series, curves on top of each other) passes
//! `chart::inspect`, and the inspector finds the faults it is for, in
//! hand-made pictures and in the chart the old renderer wrote for the book.
//!
//! `TESSERA_CHART_GALLERY=DIR cargo test -p tessera-report --test charts`
//! also writes the gallery to DIR, to look at.

use tessera_report::chart::inspect::{inspect, parse};
use tessera_report::chart::{Band, Chart, Marker, Series};

fn wave(n: usize, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..n).map(|i| (i as f64, f(i as f64))).collect()
}

fn gallery() -> Vec<(&'static str, Chart)> {
    let long = "homeostasis_equilibrated_none, N = 900; 4 replicates vs 4 × 6000 sweeps of collective 1 %, 0.5 µm; lags 1–20 and a few more words to need a third line perhaps";
    let mut out = vec![
        (
            "many_series_log",
            Chart::log_log(
                "Speed against accuracy: α of the MSD",
                long,
                "wall time per replicate (s)",
                "RMS error of the α of the MSD (1)",
                (0..12)
                    .map(|k| {
                        let pts = (0..4)
                            .map(|i| (0.1 * 3f64.powi(i) * (1.0 + k as f64 / 7.0), 0.002 * (k + 1) as f64 + 0.001 * i as f64))
                            .collect();
                        let s = Series::new(format!("method {k}, a label of some length"), pts);
                        if k % 3 == 2 {
                            s.dashed()
                        } else {
                            s
                        }
                    })
                    .chain([
                        Series::new("single, 0.5 µm, full rebuild", vec![(33.9, 0.016)]).dashed(),
                        Series::new("collective 20 %, 0.5 µm", vec![]),
                    ])
                    .collect(),
            ),
        ),
        (
            "big_numbers",
            Chart {
                title: "Viscoelastic fits of /a/very/long/path/to/some/run/directory/with/a/name/timeseries.csv that does not fit".into(),
                subtitle: "ε̇ = 2 nm/Iter; dashed: not accepted (see fit.json reason)".into(),
                x_label: "t = acceptances (Iter)".into(),
                y_label: "E = energy_change (pN·nm)".into(),
                series: std::iter::once(
                    Series::new("data", wave(201, |t| 3.3e7 * (1.0 - (-t / 40.0).exp()) * (1.0 + 0.02 * (t * 12.9898).sin())))
                        .scatter()
                        .colour("#999999"),
                )
                .chain((1..=5).map(|m| {
                    let s = Series::new(
                        format!("{m} model_{m}_with_a_long_name (adj R² 0.9988), not accepted"),
                        wave(201, |t| 3.3e7 * (1.0 - (-t / 40.0).exp())),
                    );
                    if m == 1 {
                        s
                    } else {
                        s.dashed()
                    }
                }))
                .collect(),
                ..Chart::default()
            },
        ),
        (
            "negative_and_band",
            Chart {
                title: "Population".into(),
                subtitle: "number of cells relative to the start; homeostasis band ±10 %".into(),
                x_label: "time (h)".into(),
                y_label: "a y-axis title that is far too long to fit beside the plot on one line, so it wraps (1)".into(),
                series: vec![
                    Series::new("N / N_start", wave(500, |t| 1.0 + 0.2 * (t / 30.0).sin())),
                    Series::new("with gaps", wave(500, |t| if (t as usize) % 50 < 5 { f64::NAN } else { -0.5 + t / 1000.0 })),
                ],
                bands: vec![Band {
                    label: "0.9–1.1 × N_start".into(),
                    y0: 0.9,
                    y1: 1.1,
                    colour: "#9fd49f".into(),
                }],
                ..Chart::default()
            },
        ),
        (
            "tiny_numbers",
            Chart {
                title: "Tiny".into(),
                x_label: "x (m)".into(),
                y_label: "y (m²)".into(),
                series: vec![
                    Series::new("a", wave(30, |t| 1e-7 * t)),
                    Series::new("b", wave(30, |t| 2e-7 * t)).marker(Marker::Cross),
                ],
                ..Chart::default()
            },
        ),
        (
            "empty",
            Chart {
                title: "Nothing".into(),
                x_label: "x (1)".into(),
                y_label: "y (1)".into(),
                series: vec![Series::new("nothing here", vec![(f64::NAN, 1.0)])],
                ..Chart::default()
            },
        ),
        (
            "log_short_range",
            Chart::log_log(
                "Less than a factor 2",
                "",
                "rate (nm/Iter)",
                "τ_r (Iter)",
                vec![
                    Series::new("area", vec![(1.5, 2.0), (1.7, 2.5), (2.0, 2.2)]),
                    Series::new("one point", vec![(1.6, 2.1)]),
                    Series::key("key only").colour("#555555").dashed().no_markers(),
                ],
            ),
        ),
    ];
    // The same curve five times: every copy must still show.
    out.push((
        "identical_curves",
        Chart {
            title: "Five identical fits".into(),
            x_label: "t (Iter)".into(),
            y_label: "E (pN·nm)".into(),
            series: (1..=5)
                .map(|m| Series::new(format!("fit {m}"), wave(201, |t| t * t)))
                .collect(),
            ..Chart::default()
        },
    ));
    out
}

#[test]
fn every_gallery_chart_passes_the_inspection() {
    let dir = std::env::var_os("TESSERA_CHART_GALLERY").map(std::path::PathBuf::from);
    let mut failed = Vec::new();
    for (name, chart) in gallery() {
        let svg = chart.render();
        if let Some(d) = &dir {
            std::fs::create_dir_all(d).unwrap();
            std::fs::write(d.join(format!("{name}.svg")), &svg).unwrap();
        }
        let problems = inspect(&svg);
        if !problems.is_empty() {
            failed.push(format!("{name}:\n  {}", problems.join("\n  ")));
        }
        assert_eq!(chart.render(), svg, "{name}: deterministic");
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}

#[test]
fn identical_curves_each_show_their_own_markers() {
    let (_, chart) = gallery().into_iter().find(|g| g.0 == "identical_curves").unwrap();
    let c = parse(&chart.render()).unwrap();
    let at: Vec<std::collections::BTreeSet<(i64, i64)>> = c
        .series
        .iter()
        .map(|s| {
            s.marks
                .iter()
                .filter(|m| m.kind != "segment")
                .map(|m| (m.bbox.x0.round() as i64, m.bbox.y0.round() as i64))
                .collect()
        })
        .collect();
    assert_eq!(at.len(), 5);
    for (i, a) in at.iter().enumerate() {
        assert!(a.len() >= 8, "series {i} has {} markers", a.len());
        for b in &at[i + 1..] {
            assert!(
                a.intersection(b).count() * 2 < a.len(),
                "markers of two copies coincide"
            );
        }
    }
}

#[test]
fn a_series_without_points_says_so_and_the_text_grows_the_canvas() {
    let (_, chart) = gallery().into_iter().find(|g| g.0 == "many_series_log").unwrap();
    let c = parse(&chart.render()).unwrap();
    assert!(c
        .texts
        .iter()
        .any(|t| t.group == "legend" && t.text == "collective 20 %, 0.5 µm (no points)"));
    let subtitle_lines = c.texts.iter().filter(|t| t.group == "titles").count();
    assert!(
        subtitle_lines >= 3,
        "title + wrapped subtitle: {subtitle_lines} lines"
    );
    assert_eq!(c.series.len(), 13, "one group per series with points");
}

/// A minimal chart SVG in the renderer's structure.
fn doc(body: &str) -> String {
    format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100" viewBox="0 0 200 100">
<g id="titles"><g id="x-title"><text x="100" y="80" font-size="10">x (s)</text></g><g id="y-title"><text x="2" y="50" font-size="10">y (m)</text></g></g>
{body}</svg>"#
    )
}

#[test]
fn the_inspector_finds_each_fault() {
    let clean =
        doc(r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>"##);
    assert_eq!(inspect(&clean), Vec::<String>::new());
    let cases = [
        (
            "legend over a point",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<g id="legend"><rect x="40" y="40" width="30" height="20" fill="none" stroke="#bbbbbb"/></g>"##,
            "the legend",
        ),
        (
            "legend over a line",
            r##"<g class="series"><title>a</title><polyline points="10,10 190,90" stroke="#ff0000" stroke-width="2" fill="none"/></g>
<g id="legend"><rect x="95" y="45" width="10" height="10" fill="none" stroke="#bbbbbb"/></g>"##,
            "the legend",
        ),
        (
            "text beyond the right edge",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<text x="150" y="10" font-size="12">a subtitle that runs off</text>"##,
            "leaves the",
        ),
        (
            "rotated text beyond the top",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<text x="100" y="20" dy="0.76em" text-anchor="middle" font-size="12" transform="rotate(270, 100, 20)">long rotated text</text>"##,
            "leaves the",
        ),
        (
            "overlapping texts",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<text x="120" y="30" font-size="10">one</text><text x="125" y="32" font-size="10">two</text>"##,
            "overlap",
        ),
        (
            "invisible series",
            r##"<g class="series"><title>a</title><polyline points="10,10 50,50" stroke="#ff0000" stroke-width="0" fill="none"/></g>"##,
            "draws nothing visible",
        ),
        (
            "two series alike",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<g class="series"><title>b</title><circle cx="60" cy="60" r="3" fill="#ff0000"/></g>"##,
            "of an earlier series",
        ),
        (
            "text over a point",
            r##"<g class="series"><title>a</title><circle cx="50" cy="50" r="3" fill="#ff0000"/></g>
<text x="40" y="53" font-size="10">label</text>"##,
            "covers a circle",
        ),
    ];
    for (what, body, expect) in cases {
        let problems = inspect(&doc(body));
        assert!(
            problems.iter().any(|p| p.contains(expect)),
            "{what}: expected a problem with {expect:?}, got {problems:?}"
        );
    }
    let no_unit = clean.replace("x (s)", "x");
    assert!(inspect(&no_unit).iter().any(|p| p.contains("no unit")));
}

#[test]
fn the_old_book_chart_fails_the_inspection() {
    // `book/src/images/accuracy_alpha.svg` as the hand-written renderer drew
    // it (commit 90ff88b): its subtitle runs off the canvas.
    let old = include_str!("data/old_accuracy_alpha.svg");
    let problems = inspect(old);
    assert!(
        problems
            .iter()
            .any(|p| p.contains("homeostasis_equilibrated_none") && p.contains("leaves the")),
        "{problems:#?}"
    );
}
