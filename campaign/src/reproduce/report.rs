//! The report writer: `report.md` (every stage's tables and figures beside
//! the paper's values, then every comparison), `report.json` (the
//! [`Report`]), `timing.json` (wall times) and the figures (`*.svg`).

use super::execute::Finished;
use super::tables::{md_table, Aggregate};
use super::verdict::{Comparison, Verdict};
use super::{channel, compression, homeostasis, initial, sorting};
use super::{Config, Mode, Report, ReproduceError, RunRecord, Stage, STAGES};
use crate::claims;
use crate::rheology;
use std::fmt::Write as _;
use std::path::Path;
use tessera_report::chart::{Chart, Series};
use tessera_report::csv::Table;
use tessera_report::files;
use tessera_report::write_atomic;

fn time_series_chart(
    out: &Path,
    runs: &[RunRecord],
    stage: Stage,
    column: &str,
    title: &str,
    y_label: &str,
) -> Option<String> {
    let series: Vec<Series> = runs
        .iter()
        .filter(|r| r.stage == stage && r.seed == 1 && r.error.is_none())
        .filter_map(|r| {
            let text = std::fs::read_to_string(out.join(&r.dir).join(files::TIMESERIES)).ok()?;
            let pts = Table::parse(&text).xy("acceptances", column)?;
            let pts = pts.into_iter().filter(|p| p.1.is_finite()).collect();
            Some(Series::new(r.rule.clone(), pts))
        })
        .collect();
    if series.is_empty() {
        return None;
    }
    let chart = Chart {
        title: title.into(),
        subtitle: "seed 1 of each rule".into(),
        x_label: "acceptances (Iter)".into(),
        y_label: y_label.into(),
        series,
        ..Chart::default()
    };
    Some(chart.render())
}
fn comparisons_md(cs: &[Comparison], stage: Option<Stage>) -> String {
    let rows: Vec<Vec<String>> = cs
        .iter()
        .filter(|c| stage.is_none_or(|s| c.stage == s))
        .map(|c| {
            let mut row = Vec::new();
            if stage.is_none() {
                row.push(c.stage.key().to_string());
            }
            row.extend([
                c.claim.clone(),
                c.paper.clone(),
                c.ours.clone(),
                format!("**{}**", c.verdict.word()),
            ]);
            row
        })
        .collect();
    if stage.is_none() {
        md_table(&["stage", "compared", "paper", "ours", "verdict"], &rows)
    } else {
        md_table(&["compared", "paper", "ours", "verdict"], &rows)
    }
}
fn report_markdown(cfg: &Config, report: &Report, figures: &[(Stage, String)], wall: f64) -> String {
    let a = Aggregate { runs: &report.runs };
    let rules = cfg.mode.rules();
    let mut s = String::from("# Reproduction of Reddy & Katira: ours beside the paper\n\n");
    let _ = writeln!(
        s,
        "**The paper's qualitative claims: {}.** Each is decided by a criterion fixed in \
         `campaign/src/claims/` ([The paper's claims](#the-papers-claims)).\n",
        claims::score_line(&report.claims)
    );
    let failed = report.runs.iter().filter(|r| r.error.is_some()).count();
    let _ = writeln!(
        s,
        "Mode **{:?}**, {} replicate(s) per scenario (sweep: {}), {} runs ({} failed), wall time {:.0} s \
         on {} thread(s). Stages whose scenarios start from a state file start from the **shipped states** in \
         `scenarios/states/` (the end states of the shipped scenarios with seed 1), not from this run's \
         earlier stages, so all runs go into one parallel pool.\n",
        report.mode,
        report.replicates,
        report.sweep_replicates,
        report.runs.len(),
        failed,
        wall,
        cfg.jobs.unwrap_or_else(rayon::current_num_threads)
    );
    if cfg.mode != Mode::Full {
        let f: Vec<String> = report.fractions.iter().map(|(k, v)| format!("{k} {v}")).collect();
        let cycle = if cfg.mode.scales_fate_cycle() {
            "The fate cycle is shortened with every run, compressions included, so a reduced run sees as many \
             fate cycles as the full one. Reduced runs are smoke tests of the pipeline; their comparisons say \
             little about the model."
        } else {
            "The fate cycle is not shortened: every experiment runs the one schedule its scenarios (and the \
             edits below) set — the calibration screen (book, \"Calibration\")."
        };
        let _ = writeln!(
            s,
            "Reduced run lengths (fraction of the shipped scenario's acceptances, sampling and MSD \
             window): {}. Rules: {}; sweep rates: {:?} nm/Iter. {cycle}\n",
            f.join(", "),
            rules.join(", "),
            cfg.mode.rates()
        );
    }
    if !cfg.edits.is_empty() {
        let e: Vec<String> = cfg.edits.iter().map(|e| format!("`{}`", e.arg())).collect();
        let _ = writeln!(
            s,
            "Edits applied to every scenario of the set that has the path: {}.\n",
            e.join(", ")
        );
    }
    let counts = |v: Verdict| report.comparisons.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        s,
        "Verdicts: {} agree, {} partly, {} disagree, {} not measured.\n",
        counts(Verdict::Agree),
        counts(Verdict::Partly),
        counts(Verdict::Disagree),
        counts(Verdict::NotMeasured)
    );
    let _ = writeln!(
        s,
        "## The paper's claims\n\n{}: the paper's words, the criterion that decides each (fixed before \
         any calibration), our numbers. Exact values are compared stage by stage below.\n\n{}",
        claims::score_line(&report.claims),
        claims::markdown(&report.claims)
    );
    for stage in STAGES {
        let _ = writeln!(s, "## {}\n", stage.title());
        let body = match stage {
            Stage::Initial => initial::section(&a),
            Stage::Homeostasis => homeostasis::section(&a, &rules),
            Stage::Table3 => rheology::table3_markdown(&report.table3),
            Stage::Sweep => compression::sweep_section(&report.sweep),
            Stage::Channel => channel::section(&a, &rules),
            Stage::Demixing | Stage::Mixing => sorting::section(&a, stage, &rules),
        };
        s.push_str(&body);
        s.push('\n');
        for (_, file) in figures.iter().filter(|f| f.0 == stage) {
            let _ = writeln!(s, "![{file}]({file})\n");
        }
        let _ = writeln!(
            s,
            "Beside the paper:\n\n{}",
            comparisons_md(&report.comparisons, Some(stage))
        );
        for r in report.runs.iter().filter(|r| r.stage == stage) {
            if let Some(e) = &r.error {
                let _ = writeln!(s, "- failed: `{}` — {e}", r.dir);
            }
        }
        s.push('\n');
    }
    let _ = writeln!(
        s,
        "## Every comparison\n\n{}",
        comparisons_md(&report.comparisons, None)
    );
    s
}

pub(crate) fn write_report(
    cfg: &Config,
    report: &Report,
    finished: &[Finished],
    wall: f64,
    relaxations: Option<super::Relaxations>,
) -> Result<Vec<String>, ReproduceError> {
    let mut files: Vec<(Stage, String, String)> = Vec::new();
    let charts = [
        (
            Stage::Homeostasis,
            "homeostasis_population.svg",
            "n_cells_rel",
            "Population under each rule (Fig. 2A)",
            "N / N_start (1)",
        ),
        (
            Stage::Channel,
            "channel_lead_distance.svg",
            "lead_distance",
            "Leading-cell distance past the mouth (Fig. 4)",
            "distance (µm)",
        ),
        (
            Stage::Demixing,
            "demixing_segregation.svg",
            "segregation",
            "Segregation S, initially mixed (Fig. 5C)",
            "S (1)",
        ),
        (
            Stage::Mixing,
            "mixing_interface.svg",
            "interface_length",
            "Stiff–soft interface, initially segregated (Fig. 5F)",
            "interface length (µm)",
        ),
    ];
    for (stage, file, col, title, y) in charts {
        if let Some(svg) = time_series_chart(&cfg.out, &report.runs, stage, col, title, y) {
            files.push((stage, file.into(), svg));
        }
    }
    if let Some(svg) = compression::table3_vs_paper(&report.table3) {
        files.push((Stage::Table3, "table3_vs_paper.svg".into(), svg));
    }
    if !report.sweep.is_empty() {
        for (file, svg) in rheology::sweep_charts(&report.sweep) {
            files.push((Stage::Sweep, file.into(), svg));
        }
    }
    let figures: Vec<(Stage, String)> = files.iter().map(|f| (f.0, f.1.clone())).collect();
    let md = report_markdown(cfg, report, &figures, wall);
    let json = serde_json::to_string_pretty(report).unwrap_or_default();
    let timing: Vec<serde_json::Value> = finished
        .iter()
        .map(|f| serde_json::json!({ "dir": f.record.dir, "seconds": f.seconds }))
        .collect();
    let mut timing = serde_json::json!({ "wall_seconds": wall, "runs": timing });
    if let Some(r) = relaxations {
        timing["relaxations"] = serde_json::json!(r);
    }
    let timing = serde_json::to_string_pretty(&timing).unwrap_or_default();
    let mut written = Vec::new();
    let mut put = |name: &str, text: &str| -> Result<(), ReproduceError> {
        write_atomic(&cfg.out.join(name), text.as_bytes())?;
        written.push(name.to_string());
        Ok(())
    };
    for (_, name, svg) in &files {
        put(name, svg)?;
    }
    put(super::REPORT_JSON, &json)?;
    put("timing.json", &timing)?;
    put("report.md", &md)?;
    Ok(written)
}
