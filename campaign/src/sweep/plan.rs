//! From a sweep file to a [`Plan`]: every field checked, the design's
//! points drawn, each point's scenario resolved and validated, its id derived
//! from the resolved scenario, and the task table (one run per point and
//! seed). Every problem is collected before anything is written.

use super::design::{grid, latin_hypercube, map_unit, spaced};
use super::file::{self, Design, Item, SweepFile, Values, Vary};
use super::sobol::{shifted, sobol, MAX_DIMENSIONS};
use super::{Located, SweepError};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use tessera_core::checkpoint::fnv1a;
use tessera_core::registry::{ParamValue, Registry};
use tessera_scenario::locate::Locator;
use tessera_scenario::{Initial, Loaded, PathKind, PluginRef, Problem, Scenario, SetError};

/// Most runs one sweep may plan.
pub const MAX_RUNS: usize = 100_000;

/// The `summary.json` numbers a sweep can collect besides observer values.
pub const SUMMARY_VALUES: &[&str] = &[
    "iterations",
    "acceptances",
    "hours",
    "final_energy",
    "final_energy_from_scratch",
    "energy_relative_difference",
    "reference_area",
    "n_cells",
    "stats.proposals",
    "stats.accepted",
    "stats.rejected_metropolis",
    "stats.rejected_outside",
    "stats.rejected_coincident",
    "stats.rejected_degenerate",
    "stats.repositioned",
    "stats.domain_updates_refused",
];

/// One point of the design: its values and its resolved scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Stable id: a digest of the point's resolved scenario with the seed left out.
    pub id: String,
    /// The varied parameters' values, in the order of [`Plan::parameters`].
    pub values: Vec<Item>,
}

/// One run: a point with a seed, in its run directory. The task table that
/// every executor works through.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Task {
    /// Position in the table, from 0 (the results' row order).
    pub index: usize,
    /// The point's id.
    pub point: String,
    /// The run's seed.
    pub seed: u64,
    /// The run directory, relative to the sweep directory.
    pub run_dir: PathBuf,
    /// The `tessera run` command line of the run (without the program),
    /// with paths relative to the sweep directory.
    pub args: Vec<String>,
}

/// A checked sweep: its parameters, points and tasks. Written to
/// `plan.json` in the sweep directory, with each point's scenario in
/// `points/<id>.ron`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The sweep's name.
    pub name: String,
    /// The varied parameters' paths (the results' columns).
    pub parameters: Vec<String>,
    /// The collected `summary.json` values (the results' columns).
    pub collect: Vec<String>,
    /// Whether the points form a full grid (then charts can be heat maps).
    pub grid: bool,
    /// Whether each point is a reproduction of the paper (a campaign sweep,
    /// [`super::campaign`]) rather than one scenario.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub campaign: bool,
    /// The points, in design order.
    pub points: Vec<Point>,
    /// The runs, point by point, seed by seed.
    pub tasks: Vec<Task>,
    /// Each point's scenario text (`points/<id>.ron`), in point order.
    #[serde(skip)]
    pub scenarios: Vec<String>,
}

/// Where the point scenario of `id` is, relative to the sweep directory.
pub fn point_file(id: &str) -> PathBuf {
    Path::new("points").join(format!("{id}.ron"))
}

/// The run directory of a point and seed, relative to the sweep directory.
pub fn run_dir(id: &str, seed: u64) -> PathBuf {
    Path::new("runs").join(format!("{id}-s{seed}"))
}

pub(super) struct Checker<'a> {
    sweep_path: &'a Path,
    locator: Locator,
    problems: Vec<Located>,
}

impl Checker<'_> {
    pub(super) fn push(&mut self, field: &str, message: impl Into<String>) {
        let problem = Problem {
            field: field.to_string(),
            position: self.locator.find(field),
            message: message.into(),
        };
        self.problems.push(Located {
            file: self.sweep_path.to_path_buf(),
            problem,
        });
    }
}

/// A problem found while resolving one point.
enum PointProblem {
    /// At a field of the sweep file (the values of a varied parameter).
    Sweep { field: String, message: String },
    /// In the base scenario (with its position there).
    Base(Problem),
}

/// Read and check the sweep file at `path` and plan it: every problem of the
/// file, of its base scenario and of every point's scenario is reported
/// together ([`SweepError::Invalid`]); nothing is written.
pub fn plan(path: &Path, registry: &Registry) -> Result<Plan, SweepError> {
    let text = tessera_scenario::read_text(path)?;
    let sweep: SweepFile = tessera_scenario::parse_ron(&text, path)?;
    let mut ck = Checker {
        sweep_path: path,
        locator: Locator::new(&text),
        problems: Vec::new(),
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    if let Some(c) = &sweep.campaign {
        return plan_campaign(&sweep, c, dir, ck);
    }
    if sweep.base.is_empty() {
        ck.push(
            "base",
            "give the base scenario (`base: \"../scenarios/….ron\"`) or a `campaign`",
        );
        return Err(invalid(ck.problems));
    }
    let base_path = dir.join(&sweep.base);
    let base = read_base(&base_path, registry, &mut ck);
    let seeds = check_seeds(&sweep, base.as_ref().map(|b| b.1.resolved.seed), &mut ck);
    let base_set = base.as_ref().map(|b| check_set(&sweep, &b.1.resolved, &mut ck));
    let columns = check_vary(&sweep, base_set.as_ref(), &mut ck);
    if let Some((_, loaded)) = &base {
        check_collect(&sweep.collect, &loaded.observer_names, &mut ck);
    }
    let (Some((base_text, _)), Some(columns), true) = (base, columns, ck.problems.is_empty()) else {
        return Err(invalid(ck.problems));
    };
    if columns.len().saturating_mul(seeds.len()) > MAX_RUNS {
        ck.push(
            "design",
            format!(
                "{} points × {} seeds is more than {MAX_RUNS} runs",
                columns.len(),
                seeds.len()
            ),
        );
        return Err(invalid(ck.problems));
    }
    let base_dir = base_path.parent().unwrap_or(Path::new(".")).to_path_buf();
    let first_seed = seeds.first().copied().unwrap_or(0);
    let (mut points, mut scenarios) = (Vec::new(), Vec::new());
    let mut seen = BTreeSet::new();
    let mut reported = BTreeSet::new();
    for values in columns {
        match resolve_point(&sweep, &values, &base_text, &base_path, &base_dir, registry) {
            Ok(mut resolved) => {
                resolved.seed = 0;
                let id = format!("{:016x}", fnv1a(resolved.to_ron().as_bytes()));
                if seen.insert(id.clone()) {
                    resolved.seed = first_seed;
                    scenarios.push(format!(
                        "// Point {id} of the sweep `{}`: {}.\n// Rerun one of its runs with \
                         `tessera run points/{id}.ron --seed S --out DIR` (the seeds are in plan.json).\n{}",
                        sweep.name,
                        describe(&sweep, &values),
                        resolved.to_ron()
                    ));
                    points.push(Point { id, values });
                }
            }
            Err(problems) => {
                for p in problems {
                    match p {
                        PointProblem::Sweep { field, message } => {
                            if reported.insert(format!("{field}: {message}")) {
                                ck.push(&field, format!("{message} (at {})", describe(&sweep, &values)));
                            }
                        }
                        PointProblem::Base(problem) => {
                            if reported.insert(problem.to_string()) {
                                ck.problems.push(Located {
                                    file: base_path.clone(),
                                    problem,
                                });
                            }
                        }
                    }
                }
            }
        }
    }
    if !ck.problems.is_empty() {
        return Err(invalid(ck.problems));
    }
    let mut tasks = Vec::new();
    for p in &points {
        for &seed in &seeds {
            let rd = run_dir(&p.id, seed);
            let args = vec![
                "run".to_string(),
                point_file(&p.id).display().to_string(),
                "--seed".to_string(),
                seed.to_string(),
                "--out".to_string(),
                rd.display().to_string(),
            ];
            tasks.push(Task {
                index: tasks.len(),
                point: p.id.clone(),
                seed,
                run_dir: rd,
                args,
            });
        }
    }
    Ok(Plan {
        name: sweep.name.clone(),
        parameters: sweep.vary.iter().map(|v| v.path.clone()).collect(),
        collect: sweep.collect.clone(),
        grid: matches!(sweep.design, Design::Grid),
        campaign: false,
        points,
        tasks,
        scenarios,
    })
}

/// A campaign sweep: the varied values checked against the whole set of
/// the reproduction's scenarios (the `set` values with the first point, and
/// each parameter's extreme values), then one reproduction per point.
fn plan_campaign(
    sweep: &SweepFile,
    c: &file::Campaign,
    dir: &Path,
    mut ck: Checker<'_>,
) -> Result<Plan, SweepError> {
    use super::campaign;
    if !sweep.base.is_empty() {
        ck.push(
            "base",
            "a campaign sweep has no base scenario: its points run the whole set",
        );
    }
    if sweep.replicates.is_some_and(|r| r != 1) || sweep.seeds.is_some() {
        ck.push(
            if sweep.seeds.is_some() { "seeds" } else { "replicates" },
            "a campaign point runs its replicates inside one reproduction, judged together: write `campaign: Reproduce(replicates: n)`",
        );
    }
    let (mode, replicates, scenarios) = campaign::settings(c, dir);
    if replicates == 0 {
        ck.push("campaign", "zero replicates: a reproduction needs at least one");
    }
    for (i, v) in sweep.collect.iter().enumerate() {
        if let Some(m) = campaign::bad_collect(v) {
            ck.push(&format!("collect[{i}]"), m);
        }
    }
    // Kinds of the paths (counts are rounded in sampled designs): from a
    // scenario of the set that has the path.
    let probe = tessera_scenario::parse_str(
        &std::fs::read_to_string(scenarios.join("compression_perimeter.ron")).unwrap_or_default(),
        Path::new("compression_perimeter.ron"),
    )
    .ok();
    let Some(columns) = check_vary(sweep, None, &mut ck) else {
        return Err(invalid(ck.problems));
    };
    let kinds: Vec<PathKind> = sweep
        .vary
        .iter()
        .zip(columns.first().cloned().unwrap_or_default())
        .map(|(v, x)| {
            let path = v
                .path
                .split_once("].")
                .map_or(v.path.clone(), |(_, rest)| format!("fate.{rest}"));
            let x: ParamValue = match x {
                Item::Number(_) => ParamValue::Number(1.0),
                name => (&name).into(),
            };
            probe
                .clone()
                .and_then(|mut p| p.set_path(&path, &x).ok())
                .unwrap_or(PathKind::Number)
        })
        .collect();
    let columns: Vec<Vec<Item>> = columns
        .into_iter()
        .map(|values| {
            values
                .into_iter()
                .zip(&kinds)
                .map(|(x, k)| match x {
                    Item::Number(v) if *k == PathKind::Count => Item::Number(v.round()),
                    other => other,
                })
                .collect()
        })
        .collect();
    // The set with the first point, then each parameter at its extremes.
    let first = columns.first().cloned().unwrap_or_default();
    let mut trials = vec![first.clone()];
    for j in 0..first.len() {
        for pick in [
            columns.iter().min_by(|a, b| cmp_item(&a[j], &b[j])),
            columns.iter().max_by(|a, b| cmp_item(&a[j], &b[j])),
        ]
        .into_iter()
        .flatten()
        {
            let mut t = first.clone();
            t[j] = pick[j].clone();
            if !trials.contains(&t) {
                trials.push(t);
            }
        }
    }
    // Each problem at the parameter it names (once per parameter), or at
    // `set` / `vary` with the point it was found at.
    let mut reported = BTreeSet::new();
    for t in &trials {
        for m in campaign::problems(mode, replicates, &scenarios, campaign::point_edits(sweep, t)) {
            let names = |p: &str| m.contains(&format!("`{p}="));
            if let Some(j) = sweep.vary.iter().position(|v| names(&v.path)) {
                let field = if m.contains("applies to no scenario") || m.contains("no rule") {
                    format!("vary[{j}].path")
                } else {
                    format!("vary[{j}].values")
                };
                if reported.insert(field.clone()) {
                    ck.push(&field, m);
                }
            } else if let Some(k) = sweep.set.keys().find(|k| names(k)) {
                if reported.insert(k.clone()) {
                    ck.push(&format!("set.{k}"), m);
                }
            } else if reported.insert(m.clone()) {
                ck.push("vary", format!("{m} (at {})", describe(sweep, t)));
            }
        }
    }
    if !ck.problems.is_empty() {
        return Err(invalid(ck.problems));
    }
    Ok(campaign_plan(sweep, c, dir, columns))
}

/// The plan of a campaign sweep from its checked points.
fn campaign_plan(sweep: &SweepFile, c: &file::Campaign, sweep_dir: &Path, columns: Vec<Vec<Item>>) -> Plan {
    use super::campaign::{point_edits, settings, CampaignPoint};
    let (mode, replicates, scenarios) = settings(c, sweep_dir);
    let mut points = Vec::new();
    let mut texts = Vec::new();
    let mut tasks = Vec::new();
    for values in columns {
        let point = CampaignPoint {
            mode,
            replicates,
            scenarios: scenarios.display().to_string(),
            set: point_edits(sweep, &values)
                .into_iter()
                .map(|e| (e.path, e.value))
                .collect(),
        };
        let body = ron::ser::to_string_pretty(&point, ron::ser::PrettyConfig::default()).unwrap_or_default();
        let id = format!("{:016x}", tessera_core::checkpoint::fnv1a(body.as_bytes()));
        if points.iter().any(|p: &Point| p.id == id) {
            continue;
        }
        let rd = run_dir(&id, 1);
        tasks.push(Task {
            index: tasks.len(),
            point: id.clone(),
            seed: 1,
            run_dir: rd.clone(),
            args: point.args(&rd),
        });
        texts.push(format!(
            "// Point {id} of the sweep `{}`: a reproduction of the paper with these edits.\n\
             // Rerun it with `tessera {}`.\n{body}\n",
            sweep.name,
            point
                .args(Path::new("DIR"))
                .iter()
                .map(|a| shell_quoted(a))
                .collect::<Vec<_>>()
                .join(" ")
        ));
        points.push(Point { id, values });
    }
    Plan {
        name: sweep.name.clone(),
        parameters: sweep.vary.iter().map(|v| v.path.clone()).collect(),
        collect: sweep.collect.clone(),
        grid: matches!(sweep.design, Design::Grid),
        campaign: true,
        points,
        tasks,
        scenarios: texts,
    }
}

fn cmp_item(a: &Item, b: &Item) -> std::cmp::Ordering {
    match (a, b) {
        (Item::Number(x), Item::Number(y)) => x.total_cmp(y),
        (x, y) => x.to_string().cmp(&y.to_string()),
    }
}

fn invalid(mut problems: Vec<Located>) -> SweepError {
    problems.sort_by(|a, b| {
        let key = |l: &Located| {
            l.problem
                .position
                .map_or((usize::MAX, usize::MAX), |q| (q.line, q.col))
        };
        a.file.cmp(&b.file).then(key(a).cmp(&key(b)))
    });
    SweepError::Invalid { problems }
}

/// `path = value, …` of a point, for messages and the point file's header.
fn describe(sweep: &SweepFile, values: &[Item]) -> String {
    let parts: Vec<String> = sweep
        .vary
        .iter()
        .zip(values)
        .map(|(v, x)| format!("{} = {x}", v.path))
        .collect();
    parts.join(", ")
}

/// The base scenario's text and its resolution; its problems are the sweep's.
fn read_base(path: &Path, registry: &Registry, ck: &mut Checker<'_>) -> Option<(String, Loaded)> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            ck.push(
                "base",
                format!("cannot read the base scenario {}: {e}", path.display()),
            );
            return None;
        }
    };
    let base_dir = path.parent().unwrap_or(Path::new("."));
    match tessera_scenario::load_str(&text, path, base_dir, &Default::default(), registry) {
        Ok(l) => Some((text, l)),
        Err(tessera_scenario::ScenarioError::Invalid { problems, .. }) => {
            for problem in problems {
                ck.problems.push(Located {
                    file: path.to_path_buf(),
                    problem,
                });
            }
            None
        }
        Err(e) => {
            ck.push("base", format!("the base scenario is not valid: {e}"));
            None
        }
    }
}

/// The base scenario with the sweep's `set` values, each checked.
fn check_set(sweep: &SweepFile, base: &Scenario, ck: &mut Checker<'_>) -> Scenario {
    let mut s = base.clone();
    for (path, v) in set_order(sweep) {
        if let Err(e) = s.set_path(path, &v.into()) {
            ck.push(&format!("set.{path}"), e.to_string());
        }
    }
    s
}

/// The `set` values, a plugin's `name` first (it clears the plugin's parameters).
fn set_order(sweep: &SweepFile) -> Vec<(&str, &Item)> {
    let mut v: Vec<(&str, &Item)> = sweep.set.iter().map(|(k, v)| (k.as_str(), v)).collect();
    v.sort_by_key(|(k, _)| !k.ends_with(".name"));
    v
}

/// The seeds of every point's runs.
fn check_seeds(sweep: &SweepFile, base_seed: Option<u64>, ck: &mut Checker<'_>) -> Vec<u64> {
    match (sweep.replicates, &sweep.seeds) {
        (Some(_), Some(_)) => {
            ck.push("seeds", "give `replicates` or `seeds`, not both");
            Vec::new()
        }
        (_, Some(seeds)) => {
            if seeds.is_empty() {
                ck.push("seeds", "no seeds: a sweep needs at least one run per point");
            }
            let distinct: BTreeSet<u64> = seeds.iter().copied().collect();
            if distinct.len() != seeds.len() {
                ck.push("seeds", "a seed is listed twice: its runs would be the same run");
            }
            seeds.clone()
        }
        (n, None) => {
            let n = n.unwrap_or(1);
            if n == 0 {
                ck.push(
                    "replicates",
                    "zero replicates: a sweep needs at least one run per point",
                );
            }
            let first = base_seed.unwrap_or(0);
            (0..n).map_while(|k| first.checked_add(k)).collect()
        }
    }
}

/// The values of every point, in design order, after checking every varied
/// parameter against the base scenario.
fn check_vary(sweep: &SweepFile, base: Option<&Scenario>, ck: &mut Checker<'_>) -> Option<Vec<Vec<Item>>> {
    if sweep.vary.is_empty() {
        ck.push(
            "vary",
            "nothing varies: give at least one `(path: \"monte_carlo.temperature\", values: List([0.5, 1.0]))`",
        );
        return None;
    }
    let sampled = !matches!(sweep.design, Design::Grid | Design::Zip);
    let before = ck.problems.len();
    let mut paths = BTreeSet::new();
    // Grid: each parameter's list; sampled: each parameter's range.
    let mut lists: Vec<Vec<Item>> = Vec::new();
    let mut ranges: Vec<Dim> = Vec::new();
    for (i, v) in sweep.vary.iter().enumerate() {
        let (fp, fv) = (format!("vary[{i}].path"), format!("vary[{i}].values"));
        if !paths.insert(v.path.as_str()) {
            ck.push(&fp, format!("`{}` is varied twice", v.path));
        }
        let list: Vec<Item> = match &v.values {
            Values::List(items) => {
                if items.is_empty() {
                    ck.push(&fv, "an empty list: give at least one value");
                }
                // In a sampled design a list is a categorical dimension: the
                // unit interval split into equal parts, one per item.
                items.clone()
            }
            Values::Linear { from, to, count } | Values::Log { from, to, count } => {
                let log = matches!(v.values, Values::Log { .. });
                let mut ok = true;
                if !(from.is_finite() && to.is_finite()) {
                    ck.push(&fv, format!("the range ends must be finite, got {from} and {to}"));
                    ok = false;
                } else if log && !(*from > 0.0 && *to > 0.0) {
                    ck.push(
                        &fv,
                        format!("a `Log` range needs both ends > 0, got {from} and {to}"),
                    );
                    ok = false;
                }
                match (sampled, count) {
                    (false, None) => {
                        ck.push(&fv, "a grid needs `count`, the number of values of the range");
                        ok = false;
                    }
                    (false, Some(0)) => {
                        ck.push(&fv, "an empty range: `count` must be ≥ 1");
                        ok = false;
                    }
                    (false, Some(c)) if *c > 1 && from == to => {
                        ck.push(
                            &fv,
                            format!("a range from {from} to {to} gives the same value {c} times"),
                        );
                        ok = false;
                    }
                    (true, Some(_)) => {
                        ck.push(&fv, "a sampled design draws its own values: leave `count` out");
                    }
                    (true, None) if from == to => {
                        ck.push(&fv, format!("an empty range: from {from} to {to}"));
                        ok = false;
                    }
                    _ => {}
                }
                if !ok {
                    Vec::new()
                } else if sampled {
                    vec![Item::Number(*from), Item::Number(*to)]
                } else {
                    spaced(*from, *to, count.unwrap_or(1), log)
                        .into_iter()
                        .map(Item::Number)
                        .collect()
                }
            }
        };
        let mut kind = PathKind::Number;
        if let Some(base) = base {
            for item in &list {
                match base.clone().set_path(&v.path, &item.into()) {
                    Ok(k) => kind = k,
                    Err(SetError::NoSuchPath(m)) => {
                        ck.push(&fp, m);
                        break;
                    }
                    Err(SetError::BadValue(m)) if sampled && kind == PathKind::Count => {
                        // Sampled counts are rounded; only the kind matters here.
                        let _ = m;
                    }
                    Err(SetError::BadValue(m)) => ck.push(&fv, m),
                }
            }
        }
        match &v.values {
            Values::Linear { from, to, .. } => ranges.push(Dim::Range(*from, *to, false, kind)),
            Values::Log { from, to, .. } => ranges.push(Dim::Range(*from, *to, true, kind)),
            Values::List(items) => ranges.push(Dim::Items(items.clone())),
        }
        lists.push(list);
    }
    let points = match sweep.design {
        Design::Grid => {
            let sizes: Vec<usize> = lists.iter().map(Vec::len).collect();
            if sizes.contains(&0) {
                return None;
            }
            if sizes
                .iter()
                .try_fold(1usize, |a, &n| a.checked_mul(n))
                .is_none_or(|n| n > MAX_RUNS)
            {
                ck.push("vary", format!("the grid has more than {MAX_RUNS} points"));
                return None;
            }
            grid(&sizes)
                .into_iter()
                .map(|idx| {
                    idx.iter()
                        .enumerate()
                        .map(|(j, &k)| lists[j][k].clone())
                        .collect()
                })
                .collect()
        }
        Design::Zip if ck.problems.len() > before => return None,
        Design::Zip => zipped(&lists, &sweep.vary, ck)?,
        Design::LatinHypercube { points, .. } | Design::Sobol { points, .. } => {
            let dims = sweep.vary.len();
            if points == 0 {
                ck.push("design", "zero points: a sampled design needs `points` ≥ 1");
            } else if points as usize > MAX_RUNS {
                ck.push("design", format!("more than {MAX_RUNS} points"));
            }
            if matches!(sweep.design, Design::Sobol { .. }) && dims > MAX_DIMENSIONS {
                ck.push(
                    "design",
                    format!("`Sobol` supports up to {MAX_DIMENSIONS} parameters, {dims} vary; use `LatinHypercube`"),
                );
            }
            if ck.problems.len() > before || ranges.len() != dims {
                return None;
            }
            let unit = match sweep.design {
                Design::LatinHypercube { seed, .. } => latin_hypercube(points as usize, dims, seed),
                Design::Sobol { seed: Some(seed), .. } => shifted(points as usize, dims, seed),
                _ => sobol(points as usize, dims),
            };
            unit.into_iter()
                .map(|u| {
                    u.iter()
                        .zip(&ranges)
                        .map(|(&u, dim)| match dim {
                            Dim::Range(from, to, log, kind) => {
                                let x = map_unit(*from, *to, u, *log);
                                Item::Number(if *kind == PathKind::Count { x.round() } else { x })
                            }
                            Dim::Items(items) => {
                                let k = ((u * items.len() as f64) as usize).min(items.len() - 1);
                                items[k].clone()
                            }
                        })
                        .collect()
                })
                .collect()
        }
    };
    (ck.problems.len() == before).then_some(points)
}

/// The points of a `Zip` design: the i-th value of every list, or the
/// problem when the lists are not equally long (every length named).
fn zipped(lists: &[Vec<Item>], vary: &[Vary], ck: &mut Checker<'_>) -> Option<Vec<Vec<Item>>> {
    let n = lists.first().map_or(0, Vec::len);
    if lists.iter().any(|l| l.len() != n) {
        let lengths: Vec<String> = lists
            .iter()
            .zip(vary)
            .map(|(l, v)| format!("{} for `{}`", l.len(), v.path))
            .collect();
        ck.push(
            "design",
            format!(
                "`Zip` takes the i-th value of every parameter, so every list must be equally long; they have {}",
                lengths.join(", ")
            ),
        );
        return None;
    }
    if n == 0 {
        return None;
    }
    if n > MAX_RUNS {
        ck.push("design", format!("more than {MAX_RUNS} points"));
        return None;
    }
    Some(
        (0..n)
            .map(|i| lists.iter().map(|l| l[i].clone()).collect())
            .collect(),
    )
}

/// One dimension of a sampled design: a range, or a list of categories.
enum Dim {
    /// `from`, `to`, log, the path's kind.
    Range(f64, f64, bool, PathKind),
    /// Equal shares of the unit interval.
    Items(Vec<Item>),
}

/// Each collected value must be a number `summary.json` holds.
fn check_collect(collect: &[String], observers: &[String], ck: &mut Checker<'_>) {
    let mut seen = BTreeSet::new();
    for (i, c) in collect.iter().enumerate() {
        let field = format!("collect[{i}]");
        if !seen.insert(c.as_str()) {
            ck.push(&field, format!("`{c}` is collected twice"));
        }
        if SUMMARY_VALUES.contains(&c.as_str()) {
            continue;
        }
        match c.strip_prefix("observers.").map(|r| r.split_once('.')) {
            Some(Some((name, key))) if !key.is_empty() => {
                if !observers.iter().any(|o| o == name) {
                    let list = if observers.is_empty() {
                        "it has none".to_string()
                    } else {
                        format!("it has `{}`", observers.join("`, `"))
                    };
                    ck.push(
                        &field,
                        format!("the base scenario has no observer `{name}`; {list}"),
                    );
                }
            }
            _ => {
                let valid: Vec<String> = SUMMARY_VALUES.iter().map(|v| format!("`{v}`")).collect();
                ck.push(
                    &field,
                    format!(
                        "`{c}` is not a value of summary.json; valid: {}, `observers.<observer>.<key>`",
                        valid.join(", ")
                    ),
                );
            }
        }
    }
}

/// The resolved scenario of one point (its relative paths made absolute, so
/// that the point file runs from anywhere), or its problems.
fn resolve_point(
    sweep: &SweepFile,
    values: &[Item],
    base_text: &str,
    base_path: &Path,
    base_dir: &Path,
    registry: &Registry,
) -> Result<Scenario, Vec<PointProblem>> {
    let mut set_errors = Vec::new();
    // A plugin's `name` first: it clears the plugin's parameters.
    let mut order: Vec<usize> = (0..sweep.vary.len()).collect();
    order.sort_by_key(|&i| !sweep.vary[i].path.ends_with(".name"));
    let result = tessera_scenario::load_str_edited(base_text, base_path, base_dir, registry, |s| {
        for (path, v) in set_order(sweep) {
            // Checked against the base already.
            let _ = s.set_path(path, &v.into());
        }
        for &i in &order {
            let v: ParamValue = (&values[i]).into();
            if let Err(e) = s.set_path(&sweep.vary[i].path, &v) {
                set_errors.push(PointProblem::Sweep {
                    field: format!("vary[{i}].values"),
                    message: e.to_string(),
                });
            }
        }
    });
    if !set_errors.is_empty() {
        return Err(set_errors);
    }
    let problems = match result {
        // What `tessera run` checks before its first iteration too (the
        // engine built, the fate rule attached): no sweep submits a doomed run.
        Ok(loaded) => {
            let mut s = loaded.resolved.clone();
            match tessera_runner::check(loaded) {
                Ok(()) => {
                    absolutize(&mut s, base_dir);
                    return Ok(s);
                }
                Err(e) => vec![tessera_runner::check_problem(&e, base_text)],
            }
        }
        Err(e) => {
            let problems = e.problems().to_vec();
            if problems.is_empty() {
                return Err(vec![PointProblem::Sweep {
                    field: "base".into(),
                    message: e.to_string(),
                }]);
            }
            problems
        }
    };
    Err(problems
        .into_iter()
        .map(|p| {
            let varied = sweep.vary.iter().position(|v| {
                let plugin = v.path.strip_suffix(".name").unwrap_or(&v.path);
                p.field == v.path || p.field.starts_with(&format!("{plugin}."))
            });
            let set = sweep
                .set
                .keys()
                .find(|k| p.field == **k || p.field.starts_with(&format!("{k}.")));
            if let (None, Some(k)) = (varied, set) {
                return PointProblem::Sweep {
                    field: format!("set.{k}"),
                    message: p.message,
                };
            }
            match varied {
                Some(i) => PointProblem::Sweep {
                    field: format!("vary[{i}].values"),
                    message: format!("{}: {}", p.field, p.message),
                },
                None => PointProblem::Base(p),
            }
        })
        .collect())
}

/// Relative paths (the state file, plugin libraries) made absolute.
fn absolutize(s: &mut Scenario, base_dir: &Path) {
    let abs = |p: &mut String| {
        let full = base_dir.join(&*p);
        *p = std::fs::canonicalize(&full).unwrap_or(full).display().to_string();
    };
    if let Initial::FromState { path, .. } = &mut s.initial {
        abs(path);
    }
    if let tessera_scenario::MeansSpec::FromState { path } = &mut s.reference_means {
        abs(path);
    }
    let plugins: Vec<&mut PluginRef> = std::iter::once(&mut s.boundary)
        .chain(std::iter::once(&mut s.fate))
        .chain(s.energy.iter_mut())
        .chain(s.observers.iter_mut())
        .collect();
    for p in plugins {
        if let Some(lib) = &mut p.path {
            abs(lib);
        }
    }
}

/// `arg` as a POSIX shell reads it back: as it is when it holds nothing the
/// shell would interpret, else in single quotes (`'relaxation=Acceptances(10000)'`,
/// `'cell_types.*.adhesion=30'`), so that a point's command line can be pasted.
fn shell_quoted(arg: &str) -> String {
    let plain = !arg.is_empty()
        && arg
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        arg.to_string()
    } else {
        format!("'{}'", arg.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::shell_quoted;

    #[test]
    fn command_lines_quote_what_the_shell_would_read() {
        assert_eq!(shell_quoted("--set"), "--set");
        assert_eq!(
            shell_quoted("monte_carlo.temperature=30.5"),
            "monte_carlo.temperature=30.5"
        );
        assert_eq!(
            shell_quoted("relaxation=Acceptances(10000)"),
            "'relaxation=Acceptances(10000)'"
        );
        assert_eq!(
            shell_quoted("cell_types.*.adhesion=30"),
            "'cell_types.*.adhesion=30'"
        );
        assert_eq!(
            shell_quoted("fate[perimeter].params.p0=x"),
            "'fate[perimeter].params.p0=x'"
        );
        assert_eq!(shell_quoted("it's"), r"'it'\''s'");
    }
}
