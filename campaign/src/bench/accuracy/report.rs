//! The report of the accuracy benchmark: the Markdown table, the four
//! charts of CPU time against error, and the files they go into.

use super::{methods, AccuracyOptions, Report};
use tessera_core::engine::PickOrder;
use tessera_report::chart::{fmt_sig, Chart, Series};
use tessera_report::out_dir::create_dir;
use tessera_report::{write_atomic, OutputError};

/// Chart files, what they show and its unit, in the order of [`Point::rms`].
pub const CHARTS: [(&str, &str, &str); 4] = [
    ("accuracy_shape_mean.svg", "mean shape index", "1"),
    ("accuracy_shape_sd.svg", "sd of the shape index", "1"),
    ("accuracy_energy.svg", "energy per cell", "ε"),
    ("accuracy_alpha.svg", "α of the MSD", "1"),
];

/// The four charts: (file, SVG), CPU time against RMS error, one series
/// per method (its own colour and marker; solid: the move schemes and the
/// kinetic engine, thick; dashed: the full rebuild and the kinetic engine
/// with sweep picks).
pub fn charts(r: &Report) -> Vec<(&'static str, String)> {
    CHARTS
        .iter()
        .enumerate()
        .map(|(i, &(file, what, unit))| {
            let series = methods()
                .iter()
                .map(|m| {
                    let pts = r
                        .points
                        .iter()
                        .filter(|p| p.method == m.label && p.rms[i] > 0.0 && p.rms[i].is_finite())
                        .map(|p| (p.cpu_s, p.rms[i]))
                        .collect();
                    // Each method its own colour and marker; the kinetic
                    // engine thick, the full rebuild and the kinetic engine
                    // with sweep picks dashed.
                    let s = Series::new(m.label.clone(), pts);
                    let s = if m.family == "engine" { s.width(3.6) } else { s };
                    if m.family == "scheme" || (m.family == "engine" && m.pick == PickOrder::Uniform) {
                        s
                    } else {
                        s.dashed()
                    }
                })
                .collect();
            let window = if i == 3 {
                format!("; lags 1–{}", r.budgets.window)
            } else {
                String::new()
            };
            let chart = Chart::log_log(
                format!("Speed against accuracy: {what}"),
                format!(
                    "{}, N = {}; {} replicates vs {} × {} sweeps of {}{window}",
                    r.scenario_name,
                    r.n,
                    r.reference_replicates,
                    r.reference_replicates,
                    r.budgets.reference,
                    r.reference_method
                ),
                "CPU time per replicate (s, its thread's clock)",
                format!("RMS error of the {what} ({unit})"),
                series,
            );
            (file, chart.render())
        })
        .collect()
}

/// The table as Markdown.
pub fn table(r: &Report) -> String {
    // Not finite: α could not be fitted (no accepted move in the window).
    let pm = |v: f64, e: f64, d: usize| {
        if v.is_finite() {
            format!("{} ± {}", fmt_sig(v, d), fmt_sig(e, 1))
        } else {
            "–".to_string()
        }
    };
    let lags: Vec<String> = r.budgets.lags.iter().map(u64::to_string).collect();
    let mut s = format!(
        "Scenario `{}` ({}, N = {}). One sweep = N cell-move attempts. MSD lags (sweeps): {}.\n\n\
         Reference ({}, {} × {} sweeps): shape mean {}, shape sd {}, energy/cell {} ε, α {}; \
         MSD {} µm² at 1 sweep, {} µm² at {} sweeps\n\n",
        r.scenario.display(),
        r.scenario_name,
        r.n,
        lags.join(", "),
        r.reference_method,
        r.reference_replicates,
        r.budgets.reference,
        pm(r.reference.shape_mean, r.reference_se.shape_mean, 5),
        pm(r.reference.shape_sd, r.reference_se.shape_sd, 4),
        pm(r.reference.energy_per_cell, r.reference_se.energy_per_cell, 5),
        pm(r.reference.alpha, r.reference_se.alpha, 4),
        pm(r.reference.msd_first, r.reference_se.msd_first, 4),
        pm(r.reference.msd_last, r.reference_se.msd_last, 4),
        r.budgets.window,
    );
    s.push_str(
        "| method | sweeps | CPU s | RMS err shape mean | RMS err shape sd | RMS err energy/cell (ε) | RMS err α | α − α_ref | MSD/ref at 1, W sweeps |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for p in &r.points {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {}, {} |\n",
            p.method,
            p.sweeps,
            fmt_sig(p.cpu_s, 3),
            pm(p.rms[0], p.se[0], 2),
            pm(p.rms[1], p.se[1], 2),
            pm(p.rms[2], p.se[2], 2),
            pm(p.rms[3], p.se[3], 2),
            pm(p.alpha_bias, p.alpha_bias_se, 2),
            fmt_sig(p.msd_ratio[0], 3),
            fmt_sig(p.msd_ratio[1], 3),
        ));
    }
    s.push_str(&format!(
        "\nObservers: {} proposals of the reference method with none took {} s of CPU, with all five built-in observers {} s ({}×).\n",
        r.observers_proposals,
        fmt_sig(r.observers_cost.0, 3),
        fmt_sig(r.observers_cost.1, 3),
        fmt_sig(r.observers_cost.1 / r.observers_cost.0, 3)
    ));
    s
}

/// Create `a.out` and write `accuracy.md` (the table, with the
/// measurement's `wall_seconds`), `accuracy.json` (the [`Report`]) and the
/// charts into it; returns the Markdown.
pub fn write_report(a: &AccuracyOptions, report: &Report, wall_seconds: f64) -> Result<String, OutputError> {
    create_dir(&a.out)?;
    let md = format!(
        "# Speed against accuracy\n\nTotal wall time {:.0} s{}.\n\n{}",
        wall_seconds,
        if a.quick { " (--quick)" } else { "" },
        table(report)
    );
    let json = serde_json::to_string_pretty(report).unwrap_or_default();
    write_atomic(&a.out.join("accuracy.md"), md.as_bytes())?;
    write_atomic(&a.out.join("accuracy.json"), json.as_bytes())?;
    for (file, svg) in charts(report) {
        write_atomic(&a.out.join(file), svg.as_bytes())?;
    }
    Ok(md)
}
