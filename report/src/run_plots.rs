//! The plots of a run directory: from its files, one picture per
//! measurement observer present in `summary.json`:
//!
//! ```text
//! population.svg  N/N_start vs hours with the ±10 % band   (observer population)
//! turnover.svg    cumulative deaths and divisions vs hours (observer population)
//! speed.svg       speed vs hours                           (observer speed)
//! msd.svg         log-log MSD vs lag per window with fits  (observer msd, from msd.csv)
//! ```

use crate::chart::{fmt_sig, Band, Chart, Series, Stroke, PALETTE};
use crate::csv::Table;
use crate::files;
use crate::summary::{observer_summaries, ObserverSummaries};
use std::collections::BTreeMap;
use std::path::Path;

fn population_chart(ts: &Table, band: (f64, f64)) -> Chart {
    Chart {
        title: "Population".into(),
        subtitle: "number of cells relative to the start; homeostasis band ±10 %".into(),
        x_label: "time (h)".into(),
        y_label: "N / N_start (1)".into(),
        series: vec![Series::new(
            "N / N_start",
            ts.xy("hours", "n_cells_rel").unwrap_or_default(),
        )],
        bands: vec![Band {
            label: format!("{}–{} × N_start", fmt_sig(band.0, 3), fmt_sig(band.1, 3)),
            y0: band.0,
            y1: band.1,
            colour: "#9fd49f".into(),
        }],
        ..Chart::default()
    }
}

fn turnover_chart(ts: &Table, summary: Option<&BTreeMap<String, f64>>) -> Chart {
    let subtitle = match summary.and_then(|s| s.get("turnover")) {
        Some(t) => format!("turnover (deaths + divisions) / N_start = {}", fmt_sig(*t, 3)),
        None => "cumulative fate events".into(),
    };
    Chart {
        title: "Turnover".into(),
        subtitle,
        x_label: "time (h)".into(),
        y_label: "cumulative events (cells)".into(),
        series: vec![
            Series::new("deaths", ts.xy("hours", "deaths").unwrap_or_default()),
            Series::new("divisions", ts.xy("hours", "divisions").unwrap_or_default()),
        ],
        ..Chart::default()
    }
}

fn speed_chart(ts: &Table, summary: Option<&BTreeMap<String, f64>>) -> Chart {
    let mut series = vec![Series::new(
        "last interval at each sample",
        ts.xy("hours", "speed").unwrap_or_default(),
    )
    .colour("#9bb8d8")
    .marker(crate::chart::Marker::Square)
    .width(1.0)];
    if let Some(mean) = ts.xy("hours", "speed_mean") {
        // NaN where no interval ended since the previous row: join the others.
        let mean: Vec<(f64, f64)> = mean.into_iter().filter(|p| p.1.is_finite()).collect();
        series.push(Series::new(
            "mean of the intervals ending since the previous sample",
            mean,
        ));
    }
    let subtitle = match (
        summary.and_then(|s| s.get("mean")),
        summary.and_then(|s| s.get("interval_hours")),
    ) {
        (Some(m), Some(dt)) => format!(
            "instantaneous speed over {} h intervals; run mean {} µm/h",
            fmt_sig(*dt, 3),
            fmt_sig(*m, 3)
        ),
        _ => "instantaneous speed".into(),
    };
    Chart {
        title: "Cell speed".into(),
        subtitle,
        x_label: "time (h)".into(),
        y_label: "speed (µm/h)".into(),
        series,
        ..Chart::default()
    }
}

fn msd_chart(msd: &Table, summary: Option<&BTreeMap<String, f64>>) -> Chart {
    let mut windows: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    if let (Some(w), Some(t), Some(m)) = (msd.column("window"), msd.column("t_hours"), msd.column("msd")) {
        for ((w, t), m) in w.into_iter().zip(t).zip(m) {
            if w.is_finite() && w >= 0.0 {
                windows.entry(w as u64).or_default().push((t, m));
            }
        }
    }
    let mut series = Vec::new();
    for (i, (w, pts)) in windows.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let get = |k: &str| summary.and_then(|s| s.get(&format!("window{w}.{k}"))).copied();
        let start = get("start_hours")
            .map(|h| format!(" (from {} h)", fmt_sig(h, 3)))
            .unwrap_or_default();
        let fit = match (get("K_alpha"), get("alpha")) {
            (Some(k), Some(a)) if k.is_finite() && a.is_finite() => Some((k, a)),
            _ => None,
        };
        let label = match fit {
            Some((k, a)) => format!(
                "window {w}{start}: K_α = {} µm²/h^α, α = {}",
                fmt_sig(k, 3),
                fmt_sig(a, 3)
            ),
            None => format!("window {w}{start}: no fit"),
        };
        series.push(Series::new(label, pts.clone()).every_marker());
        if let Some((k, a)) = fit {
            let ts = pts.iter().map(|p| p.0).filter(|t| t.is_finite() && *t > 0.0);
            let (lo, hi) = ts.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
                (l.min(t), h.max(t))
            });
            if lo <= hi {
                let line = (0..=16)
                    .map(|j| {
                        let t = lo * (hi / lo).powf(j as f64 / 16.0);
                        (t, k * t.powf(a))
                    })
                    .collect();
                series.push(
                    Series::new("", line)
                        .colour(colour)
                        .dashed()
                        .no_markers()
                        .width(1.4),
                );
            }
        }
    }
    if series.iter().any(|s| s.stroke == Stroke::Dashed) {
        series.push(
            Series::key("least-squares fit MSD = K_α t^α")
                .colour("#555555")
                .dashed()
                .no_markers(),
        );
    }
    Chart {
        title: "Mean squared displacement".into(),
        subtitle: "per global time window, cells alive since the window start".into(),
        x_label: "lag t (h)".into(),
        y_label: "MSD (µm²)".into(),
        log_x: true,
        log_y: true,
        series,
        ..Chart::default()
    }
}

/// The plots of a run, from its files' contents: `timeseries.csv`, the
/// observer summaries and `msd.csv` (empty if absent). A plot is drawn only
/// when its observer is in `observers`.
pub fn render_plots(
    timeseries: &Table,
    observers: &ObserverSummaries,
    msd: &Table,
) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    if observers.contains_key("population") {
        out.push((
            files::POPULATION,
            population_chart(timeseries, (0.9, 1.1)).render(),
        ));
        out.push((
            files::TURNOVER,
            turnover_chart(timeseries, observers.get("population")).render(),
        ));
    }
    if observers.contains_key("speed") {
        out.push((
            files::SPEED,
            speed_chart(timeseries, observers.get("speed")).render(),
        ));
    }
    if observers.contains_key("msd") {
        out.push((files::MSD, msd_chart(msd, observers.get("msd")).render()));
    }
    out
}

/// Read a run directory (`timeseries.csv`, `summary.json`, `msd.csv`) and
/// return its plots as (file name, SVG text). Missing or unreadable files
/// give empty data (logged), never an error.
pub fn from_run_dir(dir: &Path) -> Vec<(&'static str, String)> {
    let read = |name: &str| match std::fs::read_to_string(dir.join(name)) {
        Ok(s) => s,
        Err(e) => {
            tracing::debug!(file = name, "not read for plots: {e}");
            String::new()
        }
    };
    let observers = observer_summaries(&read(files::SUMMARY));
    let ts = Table::parse(&read(files::TIMESERIES));
    let msd = Table::parse(&read(files::MSD_CSV));
    render_plots(&ts, &observers, &msd)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::summary::take_msd_curves;
    #[test]
    fn msd_curves_move_from_the_summary_into_a_table() {
        let mut obs: ObserverSummaries = BTreeMap::new();
        let m: BTreeMap<String, f64> = [
            ("window1.alpha", 0.8),
            ("window1.K_alpha", 2.0),
            ("curve.w1.i0.t_hours", 2.5),
            ("curve.w1.i0.msd", 4.0),
            ("curve.w1.i0.cells", 100.0),
            ("curve.w1.i10.t_hours", 25.0),
            ("curve.w1.i10.msd", 40.0),
            ("curve.w1.i10.cells", 99.0),
            ("curve.w1.i2.t_hours", 5.0),
            ("curve.w1.i2.msd", 8.0),
            ("curve.w1.i2.cells", 100.0),
            ("curve.w2.i0.t_hours", 2.5),
            ("curve.w2.i0.msd", 3.0),
            ("curve.w2.i0.cells", 90.0),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        obs.insert("msd".into(), m);
        let csv = take_msd_curves(&mut obs).unwrap();
        assert_eq!(
            csv,
            "window,t_hours,msd,cells\n1,2.5,4,100\n1,5,8,100\n1,25,40,99\n2,2.5,3,90\n"
        );
        assert_eq!(obs["msd"].len(), 2, "only the fit keys stay");
        let table = Table::parse(&csv);
        let svg = msd_chart(&table, obs.get("msd")).render();
        assert!(svg.contains("K_α = 2 µm²/h^α, α = 0.8"));
        assert!(svg.contains("window 2: no fit"));
        assert_eq!(take_msd_curves(&mut BTreeMap::new()), None);
    }

    #[test]
    fn plots_follow_the_observers_present() {
        let ts = Table::parse(
            "hours,n_cells_rel,deaths,divisions,speed,speed_mean\n0,1,0,0,NaN,NaN\n1,1.02,3,5,0.4,0.41\n",
        );
        assert_eq!(ts.rows.len(), 2);
        let mut obs: ObserverSummaries = BTreeMap::new();
        assert!(render_plots(&ts, &obs, &Table::default()).is_empty());
        obs.insert("population".into(), BTreeMap::new());
        obs.insert("speed".into(), BTreeMap::new());
        let names: Vec<&str> = render_plots(&ts, &obs, &Table::default())
            .into_iter()
            .map(|p| p.0)
            .collect();
        assert_eq!(names, [files::POPULATION, files::TURNOVER, files::SPEED]);
        obs.insert("msd".into(), BTreeMap::new());
        let plots = render_plots(&ts, &obs, &Table::parse(""));
        assert_eq!(plots.len(), 4);
        assert!(plots.iter().all(|(_, s)| s.starts_with("<svg")));
    }
}
