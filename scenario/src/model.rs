//! The file format: a [`Scenario`] and its sections, with the defaults the
//! parser fills in (documented field by field in [`crate::fields`]).

use crate::params::ParamMap;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tessera_core::cell::Mechanics;
pub use tessera_core::engine::ReferenceArea;
use tessera_core::engine::{CollectiveCount, PickOrder};
use tessera_core::fate::FateConfig;
use tessera_core::geometry::TessellationKind;

/// Largest number of initial cells a scenario may ask for: 10⁷, set by
/// memory ([`MAX_CELLS_REASON`]). `scenarios/large_tissue.ron` runs 10⁶.
pub const MAX_CELLS: u64 = 10_000_000;

/// Why [`MAX_CELLS`] is 10⁷, as the error says it (measured: the book's
/// Performance page, "Large tissues").
pub const MAX_CELLS_REASON: &str = "memory: a run of 10⁶ cells with \
     `monte_carlo.tessellation: kinetic` peaks at about 1.4 GB resident (checkpoints included), so 10⁷ \
     cells need about 14 GB, what a workstation holds (spade needs more)";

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
    /// state, the default), `FromState(path: …)` (those of a state file, e.g. the
    /// initial optimisation's end) or `Values(area: µm², perimeter: µm, shape: 1)`.
    #[serde(default)]
    pub reference_means: MeansSpec,
    /// `A_0` of Eq. 1 and of the area rule: `TracksDomain` (domain area / N,
    /// recomputed; the default) or `Fixed` (that of the initial state).
    #[serde(default)]
    pub reference_area: ReferenceArea,
    /// A relaxation stage before the protocol: `None` (the default) or
    /// `Acceptances(n)` / `Proposals(n)` of the start state under this
    /// scenario's mechanics with fate off and the boundary held still
    /// ([`crate::relaxation`]). Left out of the resolved scenario at its
    /// default, so that the digest of a scenario without it is unchanged.
    #[serde(default, skip_serializing_if = "is_default")]
    pub relaxation: Relaxation,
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
    /// SHA-256 the library file must have (lowercase hex); the resolved
    /// scenario records it, and a library that changed is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sha256: Option<String>,
}

impl PluginRef {
    /// A built-in plugin with default parameters.
    pub fn builtin(name: &str) -> PluginRef {
        PluginRef {
            path: None,
            name: name.to_string(),
            params: ParamMap::default(),
            config: None,
            sha256: None,
        }
    }
    /// The `none` fate rule.
    pub fn none() -> PluginRef {
        PluginRef::builtin("none")
    }
}

/// Where the fate rules' `X_m` come from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MeansSpec {
    /// All-cell means of the initial state (for a run that starts from a relaxed state).
    #[default]
    FromInitial,
    /// All-cell means (real cells) of a saved state, e.g. the end of the
    /// initial optimisation, whatever state the run starts from; the path is
    /// relative to the scenario file's directory.
    FromState {
        /// Path of the state file (`final.state.json` of an earlier run).
        path: String,
    },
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

/// The relaxation stage (scenario field `relaxation`; see [`crate::relaxation`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Relaxation {
    /// No relaxation: the protocol starts from the start state as it is.
    #[default]
    None,
    /// Relax for this many accepted configurations (at most
    /// `stop.max_iterations` proposals), ≥ 1.
    Acceptances(u64),
    /// Relax for this many proposals, accepted or not, ≥ 1.
    Proposals(u64),
}

impl Relaxation {
    /// The name a scenario writes, with its count: `None`, `Acceptances(10000)`.
    pub fn label(self) -> String {
        match self {
            Relaxation::None => "None".to_string(),
            Relaxation::Acceptances(n) => format!("Acceptances({n})"),
            Relaxation::Proposals(n) => format!("Proposals({n})"),
        }
    }

    /// The option written `text` (`None`, `Acceptances(<n>)`, `Proposals(<n>)`).
    pub fn from_label(text: &str) -> Option<Relaxation> {
        let text = text.trim();
        if text == "None" {
            return Some(Relaxation::None);
        }
        let (name, rest) = text.split_once('(')?;
        let n: u64 = rest.strip_suffix(')')?.trim().replace('_', "").parse().ok()?;
        match name.trim() {
            "Acceptances" => Some(Relaxation::Acceptances(n)),
            "Proposals" => Some(Relaxation::Proposals(n)),
            _ => None,
        }
    }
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
    /// The order cells are picked in: `uniform` (the paper's) or `sweep`.
    /// Left out of the resolved scenario at its default, so that the digest
    /// of a scenario that does not name it is what it was before it existed.
    #[serde(default, skip_serializing_if = "is_default")]
    pub pick: PickOrder,
    /// The triangulation behind the tessellation: `spade` or `kinetic`
    /// (left out at its default, like `pick`).
    #[serde(default, skip_serializing_if = "is_default")]
    pub tessellation: TessellationKind,
    /// How many cells a collective proposal moves: `rounded` (max(1,
    /// round(fraction · N)), the default) or `stochastic` (⌊fN⌋ or ⌊fN⌋ + 1
    /// with mean exactly fN); left out at its default, like `pick`.
    #[serde(default, skip_serializing_if = "is_default")]
    pub collective_count: CollectiveCount,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Colour the pictures' cells by this per-cell quantity (`sides`,
    /// `neighbours`, `age`, … or a per-cell quantity an observer reports)
    /// instead of the shape index; `None`: the shape index.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<String>,
    /// Acceptances between frames (`frames/frame_<acceptance>.vtu`,
    /// `tissue.pvd`, `cells.csv`), ≥ 1; absent: no frames.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<u64>,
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
            colour: None,
            frames: None,
        }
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
}

/// Re-typing the cells of a state into two types.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TypeAssignment {
    /// Exactly `round(fraction · N)` cells, drawn uniformly at random (a
    /// seeded shuffle), get `first`; the others get `second`.
    Mixed {
        /// Type name of the drawn cells.
        first: String,
        /// Type name of the rest.
        second: String,
        /// Fraction of `first`, in [0, 1] (paper: 0.5).
        fraction: f64,
    },
    /// The `round(fraction · N)` cells with the smallest generator `x` (ties
    /// by id) get `first`, the others `second`: every `first` cell lies left
    /// of every `second` cell.
    Segregated {
        /// Type name of the left cells (paper: the stiff ones).
        first: String,
        /// Type name of the right cells.
        second: String,
        /// Fraction of `first`, in [0, 1] (paper: 0.5).
        fraction: f64,
    },
}

impl TypeAssignment {
    /// `(first, second, fraction)`.
    pub fn parts(&self) -> (&str, &str, f64) {
        match self {
            TypeAssignment::Mixed {
                first,
                second,
                fraction,
            }
            | TypeAssignment::Segregated {
                first,
                second,
                fraction,
            } => (first, second, *fraction),
        }
    }
}

/// Filling the part of the boundary's domain that the state does not cover.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhantomFill {
    /// Type of the new cells (normally one with `phantom: true`).
    pub cell_type: String,
}
