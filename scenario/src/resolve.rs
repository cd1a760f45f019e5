//! Scenario files (RON): parsing, validation and resolution into an engine setup.
//!
//! A scenario is read in three steps:
//!
//! 1. [`parse_str`] turns RON text into a [`Scenario`] (syntax and shape only;
//!    errors are `path:line:column: message`).
//! 2. [`Scenario::resolve`] looks every plugin up in the registry, checks every
//!    value and collects **all** problems into one [`ScenarioError::Invalid`].
//! 3. The result is a [`Loaded`] scenario: an [`EngineSetup`] with a seeded RNG
//!    and placed cells, the observers, the fate rule and the [`RunConfig`], plus
//!    the *resolved* scenario (every default and plugin parameter filled in)
//!    that [`Loaded::resolved_ron`] serialises back to RON.
//!
//! [`load`] and [`load_with`] do all three for a file.

use crate::initial::{assign_types, fill_outside, PhantomFill, TypeAssignment};
use crate::locate::{Locator, Position};
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};
use tessera_core::cell::{CellRecord, CellType, CellTypeId, Mechanics};
use tessera_core::engine::{Engine, EngineError, EngineSetup, MonteCarloConfig, MoveScheme};
use tessera_core::fate::{FateConfig, FateRule, FateSetup, ReferenceMeans};
use tessera_core::geometry::{Polygon, Vec2};
use tessera_core::observer::Observer;
use tessera_core::registry::{Params, PluginInfo, Registry};
use tessera_core::run::{Convergence, RunConfig};
use tessera_core::state::TissueState;

/// Largest number of initial cells a scenario may ask for.
pub const MAX_CELLS: u64 = 100_000;

// ---------------------------------------------------------------------------
// The file format
// ---------------------------------------------------------------------------

/// A whole scenario file. See `scenarios/initial_optimization.ron` for a
/// commented example.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name; also the default output directory `runs/<name>`.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Seed of the one simulation RNG.
    pub seed: u64,
    /// The domain and its walls.
    pub boundary: PluginRef,
    /// Cell types by name, with their mechanics (Eq. 1) and phantom flag.
    pub cell_types: BTreeMap<String, TypeSpec>,
    /// Where the initial cells come from.
    pub initial: Initial,
    /// Energy terms, summed per cell.
    pub energy: Vec<PluginRef>,
    /// Death and division rule (default `none`).
    #[serde(default = "PluginRef::none")]
    pub fate: PluginRef,
    /// Death-and-division cycle: period, transition, mechanics of marked cells,
    /// daughter protection and the population band (defaults: `FateConfig::default()`).
    #[serde(default)]
    pub fate_cycle: FateConfig,
    /// `X_m` for the fate rules: `FromInitial` (the all-cell means of the initial
    /// state, the default) or `Values(area: µm², perimeter: µm, shape: 1)`.
    #[serde(default)]
    pub reference_means: MeansSpec,
    /// Measurements (default none).
    #[serde(default)]
    pub observers: Vec<PluginRef>,
    /// Monte Carlo parameters.
    pub monte_carlo: MonteCarlo,
    /// Stopping rule.
    pub stop: Stop,
    /// Output options.
    #[serde(default)]
    pub output: OutputOptions,
}

/// One cell type in a scenario: the Eq. 1 parameters of [`Mechanics`] and
/// whether the type is a phantom (see [`CellType::phantom`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TypeSpec {
    /// Cortex stiffness `k` (ε/µm²), ≥ 0.
    pub stiffness: f64,
    /// Adhesion `γ` (ε/µm), ≥ 0.
    pub adhesion: f64,
    /// Pressure coefficient `λ` (ε); negative for phantoms.
    pub pressure: f64,
    /// Phantom cells never die or divide and are not counted in N_start.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub phantom: bool,
}

impl TypeSpec {
    /// The mechanics part.
    pub fn mechanics(&self) -> Mechanics {
        Mechanics {
            stiffness: self.stiffness,
            adhesion: self.adhesion,
            pressure: self.pressure,
        }
    }
}

/// A plugin: a built-in by registered name with optional `params`, written
/// `(name: "area", params: (...))`, or a model of a user plugin library,
/// written `plugin(path: "libclock_fate.so", name: "clock", config: (...))`
/// (the `plugin` prefix is optional; `path` is what makes it a library).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "plugin", deny_unknown_fields)]
pub struct PluginRef {
    /// Plugin library file (relative to the scenario's directory); `None` for a built-in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
    /// Registered name (see `tessera plugins`), or the model's name in the library.
    pub name: String,
    /// Parameter values of a built-in; missing ones take their defaults.
    #[serde(default, skip_serializing_if = "ParamMap::is_empty")]
    pub params: ParamMap,
    /// Configuration of a library model, handed to it as RON text; it validates it itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Box<ron::value::RawValue>>,
}

impl PluginRef {
    /// A built-in plugin with default parameters.
    pub fn builtin(name: &str) -> PluginRef {
        PluginRef {
            path: None,
            name: name.to_string(),
            params: ParamMap::default(),
            config: None,
        }
    }
    /// The `none` fate rule.
    pub fn none() -> PluginRef {
        PluginRef::builtin("none")
    }
}

/// Plugin parameters. Written either struct-like, `(width: 300.0)`, or as a
/// map, `{"width": 300.0}`; integers are accepted as numbers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamMap(pub BTreeMap<String, f64>);

impl ParamMap {
    /// No parameters given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de> Deserialize<'de> for ParamMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ParamMap;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("parameters as `(name: number, ...)` or `{\"name\": number, ...}`")
            }
            fn visit_unit<E: de::Error>(self) -> Result<ParamMap, E> {
                Ok(ParamMap::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamMap, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(key) = map.next_key::<String>()? {
                    let value = map.next_value::<Number>()?.0;
                    if out.insert(key.clone(), value).is_some() {
                        return Err(de::Error::custom(format!("parameter `{key}` is given twice")));
                    }
                }
                Ok(ParamMap(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A number that may be written as an integer or a float.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Parameter names are `&'static str` in the registry; serialising struct-like
/// RON needs static field names, so other names are interned (bounded leak:
/// one allocation per distinct name per process).
fn static_name(name: &str) -> &'static str {
    use std::sync::{Mutex, OnceLock};
    static NAMES: OnceLock<Mutex<BTreeSet<&'static str>>> = OnceLock::new();
    let mut set = NAMES
        .get_or_init(|| Mutex::new(BTreeSet::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(s) = set.get(name) {
        return s;
    }
    let s: &'static str = Box::leak(name.to_string().into_boxed_str());
    set.insert(s);
    s
}

impl Serialize for ParamMap {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let idents = self.0.keys().all(|k| crate::locate::is_identifier(k));
        if idents {
            let mut st = s.serialize_struct("Params", self.0.len())?;
            for (k, v) in &self.0 {
                st.serialize_field(static_name(k), v)?;
            }
            st.end()
        } else {
            s.collect_map(self.0.iter())
        }
    }
}

/// Where the fate rules' `X_m` come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MeansSpec {
    /// All-cell means of the initial state (for a run that starts from a relaxed state).
    #[default]
    FromInitial,
    /// Given values.
    Values {
        /// `A_m` (µm²).
        area: f64,
        /// `P_m` (µm).
        perimeter: f64,
        /// `S_m` (1).
        shape: f64,
    },
}

/// Where the initial cells come from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Initial {
    /// `count` generators uniformly at random in the domain, all of one type.
    Random {
        /// Number of cells (1 ..= [`MAX_CELLS`]).
        count: u64,
        /// Cell type name (a key of `cell_types`).
        cell_type: String,
    },
    /// Cells of a saved state (`final.state.json` of an earlier run); the path
    /// is relative to the scenario file's directory. Types are matched by name
    /// against `cell_types`, whose mechanics win over the state's.
    FromState {
        /// Path of the state file.
        path: String,
        /// Re-type the state's cells: `Mixed(first:, second:, fraction:)` or
        /// `Segregated(first:, second:, fraction:)` (see [`TypeAssignment`]).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        types: Option<TypeAssignment>,
        /// Fill the part of the boundary's domain outside the state's domain
        /// with cells of `cell_type` at the state's density: `(cell_type: "phantom")`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        phantoms: Option<PhantomFill>,
    },
}

/// Monte Carlo parameters (see `tessera_core::engine::MonteCarloConfig`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonteCarlo {
    /// Effective temperature `k_B T` (ε), > 0.
    pub temperature: f64,
    /// How cells are picked per proposal.
    #[serde(default = "default_scheme")]
    pub scheme: Scheme,
    /// Mean of the exponential step length (µm), > 0.
    #[serde(default = "default_mean_step")]
    pub mean_step: f64,
    /// Physical time of one acceptance (minutes), > 0.
    #[serde(default = "default_minutes")]
    pub minutes_per_acceptance: f64,
}

/// Move scheme.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Scheme {
    /// `max(1, round(fraction · N))` cells move together (the paper: 0.01).
    Collective {
        /// Fraction in (0, 1].
        fraction: f64,
    },
    /// One cell per proposal.
    Single,
}

fn default_scheme() -> Scheme {
    Scheme::Collective { fraction: 0.01 }
}
fn default_mean_step() -> f64 {
    0.5
}
fn default_minutes() -> f64 {
    1.5
}

/// Stopping rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// Hard cap on iterations (proposals), ≥ 1.
    pub max_iterations: u64,
    /// Stop after this many accepted configurations (optional; the paper's time axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_acceptances: Option<u64>,
    /// Stop early when the energy changes by less than `rel_change` over `window` iterations.
    #[serde(default)]
    pub convergence: Option<ConvergenceSpec>,
}

/// The convergence test.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceSpec {
    /// Iterations between comparisons, ≥ 1.
    pub window: u64,
    /// Relative change threshold (e.g. 0.005 = 0.5 %), > 0.
    pub rel_change: f64,
}

/// Output options.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputOptions {
    /// Iterations between time-series rows, ≥ 1.
    #[serde(default = "default_sample_every")]
    pub sample_every: u64,
    /// Write `initial.svg` and `final.svg`.
    #[serde(default = "default_true")]
    pub pictures: bool,
    /// Acceptances between checkpoints (`checkpoint.bin`, for `tessera resume`); 0 turns them off.
    #[serde(default = "default_checkpoint_every")]
    pub checkpoint_every: u64,
    /// Seconds of wall time before the first checkpoint is written (s, ≥ 0):
    /// runs shorter than this write none. 0 checkpoints from the start.
    #[serde(default = "default_checkpoint_after")]
    pub checkpoint_after_seconds: f64,
}

fn default_sample_every() -> u64 {
    1000
}
fn default_checkpoint_every() -> u64 {
    100_000
}
fn default_checkpoint_after() -> f64 {
    60.0
}
fn default_true() -> bool {
    true
}

impl Default for OutputOptions {
    fn default() -> Self {
        OutputOptions {
            sample_every: default_sample_every(),
            pictures: true,
            checkpoint_every: default_checkpoint_every(),
            checkpoint_after_seconds: default_checkpoint_after(),
        }
    }
}

// ---------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------

/// One problem found while validating a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    /// Field path, e.g. `cell_types.epithelial.stiffness` or `energy[1].name`.
    pub field: String,
    /// Where in the scenario file, when it could be found.
    pub position: Option<Position>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(p) = self.position {
            write!(f, "{}:{}: ", p.line, p.col)?;
        }
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// Why a scenario could not be loaded. Every variant is bad input.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario file could not be read.
    #[error("{}: cannot read scenario file: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The RON is malformed or has the wrong shape.
    #[error("{}:{line}:{col}: {message}", path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// Column (1-based).
        col: usize,
        /// What was expected.
        message: String,
    },
    /// The scenario parsed but some values are invalid; all problems are listed.
    #[error("{}", format_invalid(path, problems))]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

fn format_invalid(path: &Path, problems: &[Problem]) -> String {
    let n = problems.len();
    let mut s = format!(
        "{}: invalid scenario, {n} problem{}:",
        path.display(),
        if n == 1 { "" } else { "s" }
    );
    for p in problems {
        s.push_str("\n  ");
        s.push_str(&path.display().to_string());
        s.push(':');
        s.push_str(&p.to_string());
    }
    s
}

impl ScenarioError {
    /// The problems of an [`ScenarioError::Invalid`] error (empty otherwise).
    pub fn problems(&self) -> &[Problem] {
        match self {
            ScenarioError::Invalid { problems, .. } => problems,
            _ => &[],
        }
    }
}

// ---------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------

fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parse scenario text. `path` is used in messages (and nothing else).
pub fn parse_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
    ron_options()
        .from_str::<Scenario>(text)
        .map_err(|e| ScenarioError::Syntax {
            path: path.to_path_buf(),
            line: e.span.start.line.max(1),
            col: e.span.start.col.max(1),
            message: describe_ron_error(&e.code),
        })
}

fn describe_ron_error(e: &ron::Error) -> String {
    let msg = e.to_string();
    match e {
        ron::Error::Eof => "unexpected end of file (is a closing `)`, `]` or `}` missing?)".to_string(),
        ron::Error::ExpectedComma => "expected a comma `,` between fields or items".to_string(),
        ron::Error::TrailingCharacters => {
            "unexpected text after the end of the scenario (an extra `)`?)".to_string()
        }
        _ => msg,
    }
}

/// Values replaced on the command line before resolution.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Replaces `seed`.
    pub seed: Option<u64>,
    /// Replaces `stop.max_iterations`.
    pub max_iterations: Option<u64>,
}

impl Scenario {
    /// Apply command-line overrides.
    pub fn apply(&mut self, o: &Overrides) {
        if let Some(s) = o.seed {
            self.seed = s;
        }
        if let Some(n) = o.max_iterations {
            self.stop.max_iterations = n;
        }
    }
}

/// Read, parse and resolve a scenario file with the built-in plugins.
pub fn load(path: &Path) -> Result<Loaded, ScenarioError> {
    load_with(path, &Overrides::default(), &tessera_plugins::builtin_registry())
}

/// Read, parse, apply `overrides` and resolve against `registry`.
pub fn load_with(path: &Path, overrides: &Overrides, registry: &Registry) -> Result<Loaded, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    load_str(&text, path, base, overrides, registry)
}

/// Parse and resolve scenario text; `path` names it in messages, `base_dir`
/// anchors relative paths (`FromState`).
pub fn load_str(
    text: &str,
    path: &Path,
    base_dir: &Path,
    overrides: &Overrides,
    registry: &Registry,
) -> Result<Loaded, ScenarioError> {
    load_str_edited(text, path, base_dir, registry, |s| s.apply(overrides))
}

/// Like [`load_str`], with an arbitrary `edit` of the parsed scenario before
/// resolution (campaigns that vary a parameter); problems keep their line:col.
pub fn load_str_edited(
    text: &str,
    path: &Path,
    base_dir: &Path,
    registry: &Registry,
    edit: impl FnOnce(&mut Scenario),
) -> Result<Loaded, ScenarioError> {
    let mut scenario = parse_str(text, path)?;
    edit(&mut scenario);
    let locator = Locator::new(text);
    scenario.resolve(base_dir, registry).map_err(|mut problems| {
        for p in &mut problems {
            if p.position.is_none() {
                p.position = locator.find(&p.field);
            }
        }
        // In file order; unlocated problems last (the sort is stable).
        problems.sort_by_key(|p| p.position.map_or((usize::MAX, usize::MAX), |q| (q.line, q.col)));
        ScenarioError::Invalid {
            path: path.to_path_buf(),
            problems,
        }
    })
}

// ---------------------------------------------------------------------------
// Resolution
// ---------------------------------------------------------------------------

/// A scenario resolved into everything a run needs.
pub struct Loaded {
    /// The scenario with every default and plugin parameter filled in.
    pub resolved: Scenario,
    /// Engine input: boundary, energy terms, cell types, placed cells, MC config, seeded RNG.
    pub setup: EngineSetup,
    /// The observers, in scenario order, with their registered names.
    pub observers: Vec<Box<dyn Observer>>,
    /// Registered names of the observers (same order as `observers`).
    pub observer_names: Vec<String>,
    /// The fate rule.
    pub fate: Box<dyn FateRule>,
    /// Whether the rule is `none` (then no fate cycle runs at all).
    pub fate_is_none: bool,
    /// Fate cycle parameters.
    pub fate_cycle: FateConfig,
    /// Where `X_m` comes from.
    pub reference_means: MeansSpec,
    /// Stopping and sampling.
    pub run_config: RunConfig,
    /// Directory the scenario's relative paths were resolved against.
    pub base_dir: PathBuf,
}

impl fmt::Debug for Loaded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Loaded")
            .field("resolved", &self.resolved)
            .field("cells", &self.setup.cells.len())
            .field("observers", &self.observer_names)
            .field("run_config", &self.run_config)
            .finish_non_exhaustive()
    }
}

impl Loaded {
    /// The resolved scenario as RON text (parses back into the same scenario).
    pub fn resolved_ron(&self) -> String {
        self.resolved.to_ron()
    }
    /// The domain the cells start in.
    pub fn domain(&self) -> Polygon {
        self.setup.boundary.initial_domain()
    }
}

impl Scenario {
    /// Serialise to pretty RON with a `Scenario` struct name.
    pub fn to_ron(&self) -> String {
        let cfg = ron::ser::PrettyConfig::new()
            .depth_limit(2)
            .indentor("    ".to_string())
            .new_line("\n".to_string());
        // Serialising plain data to a String cannot fail.
        let body = match ron::ser::to_string_pretty(self, cfg) {
            Ok(b) => b,
            Err(e) => {
                tracing::error!("cannot serialise the resolved scenario: {e}");
                String::new()
            }
        };
        format!(
            "// Resolved by tessera {}: every default and plugin parameter filled in.\nScenario{body}\n",
            env!("CARGO_PKG_VERSION")
        )
    }

    /// Check everything and build the run input; every problem is reported.
    pub fn resolve(&self, base_dir: &Path, registry: &Registry) -> Result<Loaded, Vec<Problem>> {
        let mut problems = Vec::new();
        let mut push = |field: String, message: String| {
            problems.push(Problem {
                field,
                position: None,
                message,
            })
        };
        let mut resolved = self.clone();

        // Name: used as a directory name.
        if self.name.is_empty() {
            push("name".into(), "must not be empty".into());
        } else if self.name.starts_with('.')
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'))
        {
            push(
                "name".into(),
                format!(
                    "`{}` must consist of letters, digits, `_`, `-` and `.` (not first), since it names the output directory",
                    self.name
                ),
            );
        }

        // Plugins.
        if self.boundary.path.is_some() {
            push(
                "boundary.path".into(),
                "boundaries cannot come from a plugin library (only energy terms, fate rules and observers can)"
                    .into(),
            );
        }
        let boundary = resolve_plugin(
            &self.boundary,
            "boundary",
            registry
                .boundary(&self.boundary.name)
                .map(|e| (e.info, e.factory)),
            &mut resolved.boundary,
            &mut push,
        );
        let mut energy_terms = Vec::new();
        for (i, r) in self.energy.iter().enumerate() {
            let field = format!("energy[{i}]");
            let t = match library(r, &field, base_dir, &mut push) {
                Some((path, config)) => dylib_model(
                    crate::dylib::energy_term(&path, &r.name, config),
                    &field,
                    &mut push,
                ),
                None => resolve_plugin(
                    r,
                    &field,
                    registry.energy(&r.name).map(|e| (e.info, e.factory)),
                    &mut resolved.energy[i],
                    &mut push,
                ),
            };
            energy_terms.extend(t);
        }
        let mut seen = BTreeSet::new();
        for r in &self.energy {
            if !seen.insert(&r.name) {
                tracing::warn!(
                    "energy term `{}` is listed more than once; it counts each time",
                    r.name
                );
            }
        }
        if self.energy.is_empty() {
            tracing::warn!("no energy terms: every move will be accepted");
        }
        let fate = match library(&self.fate, "fate", base_dir, &mut push) {
            Some((path, config)) => dylib_model(
                crate::dylib::fate_rule(&path, &self.fate.name, config),
                "fate",
                &mut push,
            ),
            None => resolve_plugin(
                &self.fate,
                "fate",
                registry.fate(&self.fate.name).map(|e| (e.info, e.factory)),
                &mut resolved.fate,
                &mut push,
            ),
        };
        for msg in self.fate_cycle.problems() {
            push("fate_cycle".into(), msg);
        }
        if let MeansSpec::Values {
            area,
            perimeter,
            shape,
        } = self.reference_means
        {
            for (name, v) in [("area", area), ("perimeter", perimeter), ("shape", shape)] {
                if !(v > 0.0 && v.is_finite()) {
                    push(
                        format!("reference_means.{name}"),
                        format!("must be > 0 and finite, got {v}"),
                    );
                }
            }
        }
        let mut observers = Vec::new();
        for (i, r) in self.observers.iter().enumerate() {
            let field = format!("observers[{i}]");
            let o = match library(r, &field, base_dir, &mut push) {
                Some((path, config)) => {
                    dylib_model(crate::dylib::observer(&path, &r.name, config), &field, &mut push)
                }
                None => resolve_plugin(
                    r,
                    &field,
                    registry.observer(&r.name).map(|e| (e.info, e.factory)),
                    &mut resolved.observers[i],
                    &mut push,
                ),
            };
            observers.extend(o);
        }
        let term_names: Vec<String> = self.energy.iter().map(|r| r.name.clone()).collect();
        for o in &mut observers {
            o.prepare(&tessera_core::observer::RunDescription::new(&term_names));
        }

        // Cell types.
        if self.cell_types.is_empty() {
            push(
                "cell_types".into(),
                "at least one cell type must be defined".into(),
            );
        }
        if self.cell_types.len() > CellTypeId::MAX as usize {
            push(
                "cell_types".into(),
                format!("at most {} cell types are supported", CellTypeId::MAX),
            );
        }
        let mut cell_types = Vec::new();
        for (name, spec) in &self.cell_types {
            let m = &spec.mechanics();
            let f = |q: &str| format!("cell_types.{name}.{q}");
            if name.is_empty() {
                push("cell_types".into(), "a cell type name must not be empty".into());
            }
            for (field, what) in m.problems() {
                push(f(field), what);
            }
            cell_types.push(CellType {
                name: name.clone(),
                mechanics: *m,
                phantom: spec.phantom,
            });
        }
        let defined = || {
            if self.cell_types.is_empty() {
                "none".to_string()
            } else {
                self.cell_types.keys().cloned().collect::<Vec<_>>().join(", ")
            }
        };

        // Monte Carlo.
        let scheme = match self.monte_carlo.scheme {
            Scheme::Collective { fraction } => MoveScheme::Collective { fraction },
            Scheme::Single => MoveScheme::Single,
        };
        let monte_carlo = MonteCarloConfig {
            temperature: self.monte_carlo.temperature,
            scheme,
            mean_step: self.monte_carlo.mean_step,
            minutes_per_acceptance: self.monte_carlo.minutes_per_acceptance,
        };
        for p in monte_carlo.problems() {
            let field = if p.starts_with("temperature") {
                "monte_carlo.temperature"
            } else if p.starts_with("mean_step") {
                "monte_carlo.mean_step"
            } else if p.starts_with("minutes_per_acceptance") {
                "monte_carlo.minutes_per_acceptance"
            } else if p.contains("fraction") {
                "monte_carlo.scheme.fraction"
            } else {
                "monte_carlo"
            };
            push(field.into(), p);
        }

        // Stop and output.
        if self.stop.max_iterations == 0 {
            push("stop.max_iterations".into(), "must be ≥ 1".into());
        }
        if let Some(c) = self.stop.convergence {
            if c.window == 0 {
                push("stop.convergence.window".into(), "must be ≥ 1 iteration".into());
            }
            if !(c.rel_change > 0.0 && c.rel_change.is_finite()) {
                push(
                    "stop.convergence.rel_change".into(),
                    format!("must be > 0 and finite, got {}", c.rel_change),
                );
            }
        }
        if self.output.sample_every == 0 {
            push("output.sample_every".into(), "must be ≥ 1 iteration".into());
        }
        let after = self.output.checkpoint_after_seconds;
        if !(after >= 0.0 && after.is_finite()) {
            push(
                "output.checkpoint_after_seconds".into(),
                format!("must be ≥ 0 s and finite, got {after}"),
            );
        }

        // Initial cells.
        let domain = boundary.as_ref().map(|b| b.initial_domain());
        let mut rng = tessera_core::rng_from_seed(self.seed);
        let mut cells = Vec::new();
        match &self.initial {
            Initial::Random { count, cell_type } => {
                let mut ok = true;
                if *count == 0 {
                    push("initial.count".into(), "must be ≥ 1 cell".into());
                    ok = false;
                } else if *count > MAX_CELLS {
                    push(
                        "initial.count".into(),
                        format!("must be at most {MAX_CELLS}, got {count}"),
                    );
                    ok = false;
                }
                let type_index = cell_types.iter().position(|t| &t.name == cell_type);
                if type_index.is_none() {
                    push(
                        "initial.cell_type".into(),
                        format!(
                            "cell type `{cell_type}` is not defined; defined types: {}",
                            defined()
                        ),
                    );
                    ok = false;
                }
                if let (true, Some(domain), Some(t)) = (ok, &domain, type_index) {
                    match tessera_core::placement::uniform_random(domain, *count as usize, &mut rng) {
                        Ok(points) => {
                            cells = points
                                .into_iter()
                                .enumerate()
                                .map(|(i, p)| (record(i as u32, t as CellTypeId), p))
                                .collect();
                        }
                        Err(e) => push("initial.count".into(), e.to_string()),
                    }
                }
            }
            Initial::FromState {
                path,
                types,
                phantoms,
            } => {
                let full = base_dir.join(path);
                match read_state(&full) {
                    Err(msg) => push("initial.path".into(), msg),
                    Ok(state) => {
                        // With `phantoms` the domains differ on purpose.
                        let compare = domain.as_ref().filter(|_| phantoms.is_none());
                        check_state_domain(&state, &full, compare, &mut push);
                        // With `types` every cell is re-typed, so the state's own names need not be defined.
                        let lookup: Vec<CellType> = match types {
                            Some(_) => state
                                .cell_types
                                .iter()
                                .map(|(n, m)| CellType::new(n.clone(), *m))
                                .collect(),
                            None => cell_types.clone(),
                        };
                        match state.initial_cells(&lookup) {
                            Err(e) => push("initial.path".into(), format!("{}: {e}", full.display())),
                            Ok(c) => {
                                if c.len() as u64 > MAX_CELLS {
                                    push(
                                        "initial.path".into(),
                                        format!("{}: more than {MAX_CELLS} cells", full.display()),
                                    );
                                } else if let Some(domain) = &domain {
                                    let outside: Vec<String> = c
                                        .iter()
                                        .filter(|(_, p)| !domain.contains(*p))
                                        .take(5)
                                        .map(|(r, p)| format!("cell {} at ({}, {})", r.id, p.x, p.y))
                                        .collect();
                                    if outside.is_empty() {
                                        cells = c;
                                        derive_initial(
                                            &mut cells,
                                            &state,
                                            Some(domain),
                                            &cell_types,
                                            types.as_ref(),
                                            phantoms.as_ref(),
                                            &mut rng,
                                            &mut push,
                                        );
                                    } else {
                                        push(
                                            "initial.path".into(),
                                            format!(
                                                "{}: cells lie outside the boundary's domain: {}",
                                                full.display(),
                                                outside.join(", ")
                                            ),
                                        );
                                    }
                                } else {
                                    // No domain (the boundary is invalid): still check the options.
                                    cells = c;
                                    derive_initial(
                                        &mut cells,
                                        &state,
                                        None,
                                        &cell_types,
                                        types.as_ref(),
                                        phantoms.as_ref(),
                                        &mut rng,
                                        &mut push,
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }

        if !problems.is_empty() {
            return Err(problems);
        }
        let (Some(boundary), Some(fate)) = (boundary, fate) else {
            // Unreachable: a missing plugin always pushes a problem.
            return Err(vec![Problem {
                field: "boundary".into(),
                position: None,
                message: "could not be built".into(),
            }]);
        };
        tracing::info!(
            name = %self.name,
            seed = self.seed,
            cells = cells.len(),
            "scenario resolved"
        );
        Ok(Loaded {
            resolved,
            setup: EngineSetup {
                boundary,
                energy_terms,
                cell_types,
                cells,
                monte_carlo,
                rng,
            },
            observers,
            observer_names: self.observers.iter().map(|o| o.name.clone()).collect(),
            fate,
            fate_is_none: self.fate.name == "none" && self.fate.path.is_none(),
            fate_cycle: self.fate_cycle,
            reference_means: self.reference_means,
            base_dir: base_dir.to_path_buf(),
            run_config: RunConfig {
                max_iterations: self.stop.max_iterations,
                max_acceptances: self.stop.max_acceptances,
                convergence: self.stop.convergence.map(|c| Convergence {
                    window: c.window,
                    rel_change: c.rel_change,
                }),
                sample_every: self.output.sample_every,
            },
        })
    }
}

/// Apply `FromState`'s `types` and `phantoms` options to the state's cells.
#[allow(clippy::too_many_arguments)]
fn derive_initial(
    cells: &mut Vec<(CellRecord, Vec2)>,
    state: &TissueState,
    domain: Option<&Polygon>,
    types: &[CellType],
    assignment: Option<&TypeAssignment>,
    phantoms: Option<&PhantomFill>,
    rng: &mut tessera_core::SimRng,
    push: &mut impl FnMut(String, String),
) {
    let defined = || {
        types
            .iter()
            .map(|t| t.name.clone())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let index = |name: &str, field: &str, push: &mut dyn FnMut(String, String)| {
        let i = types.iter().position(|t| t.name == name);
        if i.is_none() {
            push(
                field.to_string(),
                format!("cell type `{name}` is not defined; defined types: {}", defined()),
            );
        }
        i.map(|i| i as CellTypeId)
    };
    if let Some(a) = assignment {
        let (first, second, fraction) = a.parts();
        let f = index(first, "initial.types.first", push);
        let s = index(second, "initial.types.second", push);
        let ok_fraction = (0.0..=1.0).contains(&fraction);
        if !ok_fraction {
            push(
                "initial.types.fraction".into(),
                format!("must be in [0, 1], got {fraction}"),
            );
        }
        if let (Some(f), Some(s), true) = (f, s, ok_fraction) {
            let segregated = matches!(a, TypeAssignment::Segregated { .. });
            assign_types(cells, segregated, f, s, fraction, rng);
        }
    }
    if let Some(fill) = phantoms {
        let (Some(t), Some(domain)) = (index(&fill.cell_type, "initial.phantoms.cell_type", push), domain)
        else {
            return;
        };
        let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
        let Ok(covered) = Polygon::new(vertices) else {
            return; // reported by check_state_domain
        };
        let density = cells.len() as f64 / covered.area();
        let next = cells.iter().map(|(r, _)| r.id).max().map_or(0, |m| m + 1);
        match fill_outside(domain, &covered, density, t, next, rng) {
            Ok(extra) => {
                tracing::info!(phantoms = extra.len(), "domain beyond the state filled");
                cells.extend(extra);
            }
            Err(e) => push("initial.phantoms".into(), e),
        }
    }
}

/// Attach the scenario's fate rule to a freshly built engine (no-op for `none`).
pub fn attach_fate(
    engine: &mut Engine,
    rule: Box<dyn FateRule>,
    is_none: bool,
    config: FateConfig,
    means: MeansSpec,
) -> Result<(), EngineError> {
    if is_none {
        return Ok(());
    }
    let means = match means {
        // Real cells only: phantoms are placeholders, not tissue.
        MeansSpec::FromInitial => {
            ReferenceMeans::of_cells(engine.tessellation(), |id| !engine.is_phantom(id))
        }
        MeansSpec::Values {
            area,
            perimeter,
            shape,
        } => ReferenceMeans {
            area,
            perimeter,
            shape,
        },
    };
    tracing::info!(?means, "fate rule attached");
    engine.set_fate(FateSetup { rule, config, means })
}

fn record(id: u32, cell_type: CellTypeId) -> CellRecord {
    CellRecord {
        id,
        cell_type,
        parent: None,
        birth: 0,
    }
}

/// For a library model (`path` given): the library file and the config text
/// (`()` when none is given). `None` for a built-in; misplaced `params` or
/// `config` are reported.
fn library<'a>(
    r: &'a PluginRef,
    field: &str,
    base_dir: &Path,
    push: &mut impl FnMut(String, String),
) -> Option<(PathBuf, &'a str)> {
    match &r.path {
        None => {
            if r.config.is_some() {
                push(
                    format!("{field}.config"),
                    "`config` is for plugin libraries (give `path`); built-in plugins take `params`".into(),
                );
            }
            None
        }
        Some(path) => {
            if !r.params.is_empty() {
                push(
                    format!("{field}.params"),
                    "a plugin library takes its settings in `config`, not `params`".into(),
                );
            }
            let config = r.config.as_ref().map_or("()", |c| c.get_ron());
            Some((base_dir.join(path), config))
        }
    }
}

/// A built library model, or its error pushed at the field it is about.
fn dylib_model<T>(
    built: Result<T, crate::dylib::DylibError>,
    field: &str,
    push: &mut impl FnMut(String, String),
) -> Option<T> {
    built
        .map_err(|e| push(format!("{field}.{}", e.field()), e.to_string()))
        .ok()
}

/// Look a plugin up, check its parameters, build it; fill the resolved params.
fn resolve_plugin<F, T>(
    r: &PluginRef,
    field: &str,
    found: Result<(PluginInfo, F), tessera_core::registry::RegistryError>,
    resolved: &mut PluginRef,
    push: &mut impl FnMut(String, String),
) -> Option<T>
where
    F: Fn(&Params) -> Result<T, Vec<String>>,
{
    let (info, factory) = match found {
        Ok(x) => x,
        Err(e) => {
            push(format!("{field}.name"), e.to_string());
            return None;
        }
    };
    let params = match Params::resolve(&info, &r.params.0) {
        Ok(p) => p,
        Err(errs) => {
            for e in errs {
                let declared = info
                    .params
                    .iter()
                    .find(|p| e.contains(&format!("`{}.{}`", info.name, p.name)))
                    .map(|p| p.name.to_string());
                let unknown = r.params.0.keys().find(|k| e.contains(&format!("`{k}`"))).cloned();
                let key = match declared.or(unknown) {
                    Some(name) => format!("{field}.params.{name}"),
                    None => format!("{field}.params"),
                };
                push(key, e);
            }
            return None;
        }
    };
    resolved.params = ParamMap(params.values().clone());
    match factory(&params) {
        Ok(t) => Some(t),
        Err(errs) => {
            for e in errs {
                push(field.to_string(), e);
            }
            None
        }
    }
}

/// Read and parse a state file; the error names the file.
pub fn read_state(path: &Path) -> Result<TissueState, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read state file: {e}", path.display()))?;
    let state: TissueState = serde_json::from_str(&text).map_err(|e| {
        format!(
            "{}:{}:{}: invalid state file: {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    state
        .check_header()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(state)
}

fn check_state_domain(
    state: &TissueState,
    path: &Path,
    domain: Option<&Polygon>,
    push: &mut impl FnMut(String, String),
) {
    let vertices: Vec<Vec2> = state.domain.iter().map(|&[x, y]| Vec2::new(x, y)).collect();
    match Polygon::new(vertices) {
        Err(e) => push(
            "initial.path".into(),
            format!(
                "{}: the state's domain is not a valid polygon: {e}",
                path.display()
            ),
        ),
        Ok(p) => {
            if let Some(d) = domain {
                if p.vertices() != d.vertices() {
                    tracing::warn!(
                        "{}: the state's domain differs from the scenario boundary's; using the boundary",
                        path.display()
                    );
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MIN: &str = r#"Scenario(
        name: "t", seed: 3,
        boundary: (name: "box_walls", params: (width: 50, height: 40.0)),
        cell_types: { "a": (stiffness: 1.0, adhesion: 1.0, pressure: 1.0) },
        initial: Random(count: 10, cell_type: "a"),
        energy: [(name: "perimeter_elasticity")],
        monte_carlo: (temperature: 1.0),
        stop: (max_iterations: 10, convergence: (window: 5, rel_change: 0.1)),
    )"#;

    #[test]
    fn params_accept_struct_and_map_syntax() {
        let s = parse_str(MIN, Path::new("t.ron")).unwrap();
        assert_eq!(s.boundary.params.0["width"], 50.0);
        let text = MIN.replace("(width: 50, height: 40.0)", r#"{"width": 50.0}"#);
        let s = parse_str(&text, Path::new("t.ron")).unwrap();
        assert_eq!(s.boundary.params.0.len(), 1);
        assert_eq!(s.stop.convergence.unwrap().window, 5);
    }

    #[test]
    fn resolved_round_trips() {
        let reg = tessera_plugins::builtin_registry();
        let l = load_str(
            MIN,
            Path::new("t.ron"),
            Path::new("."),
            &Overrides::default(),
            &reg,
        )
        .unwrap();
        let text = l.resolved_ron();
        assert!(text.contains("height: 40.0"), "{text}");
        let back = parse_str(&text, Path::new("r.ron")).unwrap();
        assert_eq!(back, l.resolved);
        assert_eq!(l.setup.cells.len(), 10);
    }
}
