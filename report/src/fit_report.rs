//! The fit report behind `tessera fit`: viscoelastic fits of a CSV column pair, written as a fit directory.
//!
//! ```text
//! <out>/fit.json   one object per model of Table 2 (see `fit_json`)
//! <out>/fit.svg    the data and the five fitted curves
//! ```
//!
//! The library side for other commands (e.g. a Table 3 builder that fits
//! many runs):
//!
//! ```no_run
//! use std::path::Path;
//! use tessera_report::fit_report::{fit_csv, write_fit_dir, FitSettings};
//! let settings = FitSettings {
//!     strain_rate: 2.0,             // nm/Iter
//!     energy_unit_pn_nm: 1.0,       // pN·nm per unit of the y column
//!     zero_at_first_row: true,      // t = x − x₀, E = y − y₀
//!     ..FitSettings::default()
//! };
//! let fit = fit_csv(Path::new("runs/compress/timeseries.csv"), "acceptances", "energy", &settings)?;
//! let maxwell = &fit.fits[0];
//! println!("μ = {} pN/nm, accepted {}", maxwell.param("mu").unwrap().value(), maxwell.accepted);
//! write_fit_dir(Path::new("runs/compress/fit"), false, &fit)?;
//! # Ok::<(), tessera_report::fit_report::FitReportError>(())
//! ```
//!
//! **CSV format.** A header row of column names, then rows of numbers,
//! separated by commas; fields may be double-quoted (`""` inside quotes is a
//! quote); blank lines are skipped; surrounding spaces are ignored. A row
//! with a different number of fields, an empty or unparsable number and an
//! unknown column name are errors with `file:line`, all reported together.
//! `NaN` and `inf` parse, and are then refused by the fit with their line.
//!
//! **JSON numbers.** JSON has no NaN or infinity; wherever a number is not
//! finite `fit.json` writes `null`: an unbounded confidence limit
//! (`[null, null]` is the interval (−∞, +∞)), the confidence interval of a
//! parameter fixed at its bound (`[null, null]`, with the parameter listed
//! in `fixed_at_bound`), a singular condition number.

use crate::chart::{fmt_sig, Chart, Series};
use crate::out_dir::{check_out_dir, create_dir, write_atomic, OutputError};
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tessera_fit::{fit_all, Estimate, FitError, FitOptions, ModelFit};

/// File names of a fit directory.
pub mod files {
    /// The fits.
    pub const FIT_JSON: &str = "fit.json";
    /// The picture.
    pub const FIT_SVG: &str = "fit.svg";
}

/// How a CSV column pair becomes a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSettings {
    /// ε̇, nm/Iter.
    pub strain_rate: f64,
    /// pN·nm per unit of the y column.
    pub energy_unit_pn_nm: f64,
    /// Measure t and E from the first row.
    pub zero_at_first_row: bool,
    /// Fit options (confidence, acceptance threshold, iteration cap, units).
    pub options: FitOptions,
}

impl Default for FitSettings {
    fn default() -> Self {
        FitSettings {
            strain_rate: 1.0,
            energy_unit_pn_nm: 1.0,
            zero_at_first_row: false,
            options: FitOptions::default(),
        }
    }
}

/// Why `tessera fit` failed.
#[derive(Debug, thiserror::Error)]
pub enum FitReportError {
    /// The CSV file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Problems in the CSV or the fit input, each as `file:line: …` where a line applies.
    #[error("{} problem(s):\n{}", .0.len(), .0.iter().map(|p| format!("  {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid(Vec<String>),
    /// The output directory is refused or cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

impl FitReportError {
    /// Whether the failure is the user's input (exit code 2) rather than the system (1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            FitReportError::Read { .. } | FitReportError::Invalid(_) => true,
            FitReportError::Output(e) => e.is_bad_input(),
        }
    }
}

/// Two numeric columns of a CSV file.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvColumns {
    /// The file.
    pub path: PathBuf,
    /// x values.
    pub x: Vec<f64>,
    /// y values.
    pub y: Vec<f64>,
    /// 1-based file line of each row.
    pub lines: Vec<usize>,
}

/// Split one CSV line into fields (double quotes group, `""` is a quote).
fn split_fields(line: &str) -> Vec<String> {
    let mut fields = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut cur).trim().to_string()),
            _ => cur.push(c),
        }
    }
    fields.push(cur.trim().to_string());
    fields
}

/// Parse CSV `text` (named `path` in messages) and take columns `x` and `y`.
/// Every problem is reported at once.
pub fn parse_csv_columns(path: &Path, text: &str, x: &str, y: &str) -> Result<CsvColumns, FitReportError> {
    match parse_rows(path, text, x, y) {
        (Some(c), problems) if problems.is_empty() => Ok(c),
        (_, problems) => Err(FitReportError::Invalid(problems)),
    }
}

/// The rows that parse (`None` if the header is unusable) and the problems of the others.
fn parse_rows(path: &Path, text: &str, x: &str, y: &str) -> (Option<CsvColumns>, Vec<String>) {
    let file = path.display();
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((header_at, header)) = lines.next() else {
        return (
            None,
            vec![format!(
                "{file}: the file is empty; expected a header row of column names"
            )],
        );
    };
    let columns = split_fields(header.trim_start_matches('\u{feff}'));
    let mut problems = Vec::new();
    let mut index = |name: &str, flag: &str| {
        let k = columns.iter().position(|c| c == name);
        if k.is_none() {
            problems.push(format!(
                "{file}:{}: unknown column `{name}` (--{flag}); the columns are: {}",
                header_at + 1,
                columns.join(", ")
            ));
        }
        k
    };
    let (kx, ky) = (index(x, "x"), index(y, "y"));
    let mut out = CsvColumns {
        path: path.to_path_buf(),
        x: Vec::new(),
        y: Vec::new(),
        lines: Vec::new(),
    };
    if let (Some(kx), Some(ky)) = (kx, ky) {
        for (at, line) in lines {
            let fields = split_fields(line);
            if fields.len() != columns.len() {
                problems.push(format!(
                    "{file}:{}: {} field(s), but the header has {}",
                    at + 1,
                    fields.len(),
                    columns.len()
                ));
                continue;
            }
            let mut number = |k: usize, name: &str| match fields[k].parse::<f64>() {
                Ok(v) => Some(v),
                Err(_) => {
                    problems.push(format!(
                        "{file}:{}: `{}` in column `{name}` is not a number",
                        at + 1,
                        fields[k]
                    ));
                    None
                }
            };
            if let (Some(a), Some(b)) = (number(kx, x), number(ky, y)) {
                out.x.push(a);
                out.y.push(b);
                out.lines.push(at + 1);
            }
        }
    }
    let usable = kx.is_some() && ky.is_some();
    (usable.then_some(out), problems)
}

/// Read `path` and take columns `x` and `y` (see [`parse_csv_columns`]).
pub fn read_csv_columns(path: &Path, x: &str, y: &str) -> Result<CsvColumns, FitReportError> {
    let text = std::fs::read_to_string(path).map_err(|source| FitReportError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_csv_columns(path, &text, x, y)
}

/// The fits of one CSV column pair, with the data as fitted.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvFit {
    /// The columns as read.
    pub columns: CsvColumns,
    /// Column names (x, y).
    pub names: (String, String),
    /// Times as fitted, Iter (`x`, or `x − x₀`).
    pub t: Vec<f64>,
    /// Energies as fitted, pN·nm (`y · scale`, or `(y − y₀) · scale`).
    pub energy: Vec<f64>,
    /// The settings used.
    pub settings: FitSettings,
    /// The five fits, in Table 2 order.
    pub fits: Vec<ModelFit>,
}

/// Fit the five models to columns `x` (time, Iter) and `y` (energy) of the
/// CSV at `path`. Problems of the file, of the data (NaN, inf, time not
/// increasing, too few points, constant energy) and of the settings are all
/// reported together, each with `file:line` where one applies.
pub fn fit_csv(path: &Path, x: &str, y: &str, settings: &FitSettings) -> Result<CsvFit, FitReportError> {
    let text = std::fs::read_to_string(path).map_err(|source| FitReportError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let (columns, mut problems) = parse_rows(path, &text, x, y);
    let scale = settings.energy_unit_pn_nm;
    if !(scale.is_finite() && scale > 0.0) {
        problems.push(format!(
            "--energy-unit-pn-nm = {scale}: expected a finite number > 0 (pN·nm per unit of y)"
        ));
    }
    let Some(columns) = columns else {
        return Err(FitReportError::Invalid(problems));
    };
    let (x0, y0) = match (settings.zero_at_first_row, columns.x.first(), columns.y.first()) {
        (true, Some(&a), Some(&b)) => (a, b),
        _ => (0.0, 0.0),
    };
    let t: Vec<f64> = columns.x.iter().map(|v| v - x0).collect();
    let energy: Vec<f64> = columns.y.iter().map(|v| (v - y0) * scale).collect();
    let located = |e: FitError| -> Vec<String> {
        let FitError::Invalid(ps) = e;
        ps.iter()
            .map(|p| match p.index().and_then(|i| columns.lines.get(i)) {
                Some(line) => format!("{}:{line}: {}", path.display(), p.message()),
                None => format!("{}: {p}", path.display()),
            })
            .collect()
    };
    if !problems.is_empty() {
        // Report the data's own problems too (checked on the unscaled values).
        let raw: Vec<f64> = columns.y.iter().map(|v| v - y0).collect();
        if let Err(e) = tessera_fit::validate(&t, &raw, settings.strain_rate, &settings.options) {
            problems.extend(located(e));
        }
        return Err(FitReportError::Invalid(problems));
    }
    let fits = fit_all(&t, &energy, settings.strain_rate, &settings.options)
        .map_err(|e| FitReportError::Invalid(located(e)))?;
    Ok(CsvFit {
        columns,
        names: (x.to_string(), y.to_string()),
        t,
        energy,
        settings: settings.clone(),
        fits,
    })
}

/// A JSON number, or `null` if not finite.
fn num(v: f64) -> Value {
    if v.is_finite() {
        json!(v)
    } else {
        Value::Null
    }
}

fn interval(ci: Option<(f64, f64)>) -> Value {
    match ci {
        Some((a, b)) => json!([num(a), num(b)]),
        None => json!([Value::Null, Value::Null]),
    }
}

fn estimate(e: &Estimate) -> Value {
    json!({"value": num(e.value), "ci95": interval(e.ci95), "unit": e.unit})
}

/// A JSON object whose keys keep the given order (the parameters in the
/// paper's order; serde_json's own map would sort them).
#[derive(Clone, Debug, PartialEq)]
pub struct Ordered(pub Vec<(&'static str, Value)>);

impl serde::Serialize for Ordered {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// The JSON object of one model fit, keys in this order: `model`, `name`,
/// `params` {name: value}, `ci95` {name: [low, high]}, `adj_r2`,
/// `accepted`, `reason` (null if accepted), `units` {name: unit},
/// `fixed_at_bound` [names], `tau_r` and `tau_r_hours` {value, ci95, unit},
/// `converted` {name: [{value, ci95, unit}]} (Pa, Pa·min, µN·Iter/nm,
/// nN·Iter/nm), `r2`, `sse` ((pN·nm)²), `n`, `strain_rate` (nm/Iter),
/// `condition_number`, `converged`, `iterations`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModelJson {
    model: u8,
    name: &'static str,
    params: Ordered,
    ci95: Ordered,
    adj_r2: Value,
    accepted: bool,
    reason: Option<String>,
    units: Ordered,
    fixed_at_bound: Vec<&'static str>,
    tau_r: Value,
    tau_r_hours: Value,
    converted: Ordered,
    r2: Value,
    sse: Value,
    n: usize,
    strain_rate: Value,
    condition_number: Value,
    converged: bool,
    iterations: usize,
}

/// The [`ModelJson`] of one fit.
pub fn model_json(f: &ModelFit) -> ModelJson {
    let by_param = |g: &dyn Fn(&tessera_fit::ParamFit) -> Value| {
        Ordered(f.params.iter().map(|p| (p.name, g(p))).collect())
    };
    ModelJson {
        model: f.model,
        name: f.name,
        params: by_param(&|p| num(p.value())),
        ci95: by_param(&|p| interval(p.estimate.ci95)),
        adj_r2: num(f.adj_r2),
        accepted: f.accepted,
        reason: f.reason.clone(),
        units: by_param(&|p| json!(p.estimate.unit)),
        fixed_at_bound: f.params.iter().filter(|p| p.at_bound).map(|p| p.name).collect(),
        tau_r: estimate(&f.tau_r),
        tau_r_hours: estimate(&f.tau_r_hours),
        converted: by_param(&|p| Value::Array(p.converted.iter().map(estimate).collect())),
        r2: num(f.r2),
        sse: num(f.sse),
        n: f.n,
        strain_rate: num(f.strain_rate),
        condition_number: num(f.condition_number),
        converged: f.converged,
        iterations: f.iterations,
    }
}

/// `fit.json`: a list with one object per model ([`model_json`]), pretty-printed.
pub fn fit_json(fits: &[ModelFit]) -> String {
    let list: Vec<ModelJson> = fits.iter().map(model_json).collect();
    let mut s = serde_json::to_string_pretty(&list).unwrap_or_default();
    s.push('\n');
    s
}

/// `fit.svg`: the data (markers, at most 400 of them) and the five fitted curves
/// (solid if accepted, dashed if not), energy in pN·nm against time in Iter.
pub fn fit_svg(fit: &CsvFit) -> String {
    let stride = fit.t.len().div_ceil(400).max(1);
    let data: Vec<(f64, f64)> = fit
        .t
        .iter()
        .zip(&fit.energy)
        .step_by(stride)
        .map(|(&a, &b)| (a, b))
        .collect();
    let mut series = vec![Series::new("data", data).scatter().colour("#999999")];
    let (t0, t1) = (
        fit.t.first().copied().unwrap_or(0.0),
        fit.t.last().copied().unwrap_or(1.0),
    );
    for f in &fit.fits {
        let curve: Vec<(f64, f64)> = (0..=200)
            .map(|k| {
                let t = t0 + (t1 - t0) * k as f64 / 200.0;
                (t, f.predict(t))
            })
            .collect();
        let label = headline(f);
        let s = Series::new(label, curve);
        series.push(if f.accepted { s } else { s.dashed() });
    }
    Chart {
        title: format!("Viscoelastic fits of {}", fit.columns.path.display()),
        subtitle: format!(
            "ε̇ = {} nm/Iter; dashed: not accepted (see fit.json reason)",
            fmt_sig(fit.settings.strain_rate, 4)
        ),
        x_label: format!("t = {} (Iter)", fit.names.0),
        y_label: format!("E = {} (pN·nm)", fit.names.1),
        series,
        ..Chart::default()
    }
    .render()
}

/// Write `fit.json` and `fit.svg` into `dir` (created if missing; refused if
/// not empty unless `force`). Returns the files written.
pub fn write_fit_dir(dir: &Path, force: bool, fit: &CsvFit) -> Result<Vec<PathBuf>, FitReportError> {
    check_out_dir(dir, force)?;
    create_dir(dir)?;
    let json_path = dir.join(files::FIT_JSON);
    let svg_path = dir.join(files::FIT_SVG);
    write_atomic(&json_path, fit_json(&fit.fits).as_bytes())?;
    write_atomic(&svg_path, fit_svg(fit).as_bytes())?;
    Ok(vec![json_path, svg_path])
}

/// `1 maxwell (adj R² 0.9990), accepted`: the legend entry and report line of a fit.
fn headline(f: &ModelFit) -> String {
    format!(
        "{} {} (adj R² {}), {}",
        f.model,
        f.name,
        fmt_sig(f.adj_r2, 4),
        if f.accepted { "ACCEPTED" } else { "not accepted" }
    )
}

fn fmt_estimate(e: &Estimate, none: &str) -> String {
    let ci = match e.ci95 {
        None => none.to_string(),
        Some((a, b)) if a.is_finite() && b.is_finite() => format!("[{}, {}]", fmt_sig(a, 4), fmt_sig(b, 4)),
        Some(_) => "[-inf, inf]".to_string(),
    };
    format!("{} {} {ci}", fmt_sig(e.value, 4), e.unit)
}

/// A plain-text report of the fits (what `tessera fit` prints).
pub fn report(fit: &CsvFit) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} points of {} vs {} at ε̇ = {} nm/Iter (energy × {} pN·nm{})",
        fit.t.len(),
        fit.names.1,
        fit.names.0,
        fmt_sig(fit.settings.strain_rate, 6),
        fmt_sig(fit.settings.energy_unit_pn_nm, 6),
        if fit.settings.zero_at_first_row {
            ", from the first row"
        } else {
            ""
        }
    );
    for f in &fit.fits {
        let _ = writeln!(s, "model {}", headline(f));
        for p in &f.params {
            let conv: Vec<String> = p
                .converted
                .iter()
                .map(|c| format!("{} {}", fmt_sig(c.value, 4), c.unit))
                .collect();
            let _ = writeln!(
                s,
                "    {:<5} {}  ({})",
                p.name,
                fmt_estimate(&p.estimate, "fixed at bound"),
                conv.join(", ")
            );
        }
        let _ = writeln!(
            s,
            "    tau_r {}  ({})",
            fmt_estimate(&f.tau_r, "undetermined"),
            fmt_estimate(&f.tau_r_hours, "undetermined")
        );
        if let Some(r) = &f.reason {
            let _ = writeln!(s, "    reason: {r}");
        }
    }
    s
}
