//! Resolution: every plugin looked up (or loaded from its library), every
//! value checked, every problem collected; the result is a [`Loaded`]
//! scenario, everything a run needs.

use crate::error::Problem;
use crate::model::{Initial, MeansSpec, PluginRef, Scenario, Scheme};
use crate::params::ParamMap;
use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};
use tessera_core::cell::{CellType, CellTypeId};
use tessera_core::engine::{Engine, EngineError, EngineSetup, MonteCarloConfig, MoveScheme};
use tessera_core::fate::{FateConfig, FateRule, FateSetup, ReferenceMeans};
use tessera_core::geometry::Polygon;
use tessera_core::observer::Observer;
use tessera_core::registry::{Params, PluginInfo, Registry};
use tessera_core::run::{Convergence, RunConfig};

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
    /// Where `X_m` comes from (`FromInitial` or `Values`: a `FromState` is
    /// read during resolution and arrives here as the `Values` it gave).
    pub reference_means: MeansSpec,
    /// Stopping and sampling.
    pub run_config: RunConfig,
    /// Directory the scenario's relative paths were resolved against.
    pub base_dir: PathBuf,
    /// Every model from a plugin library, in scenario order (energy, fate, observers).
    pub libraries: Vec<LibraryModel>,
}

/// A model from a plugin library, as a reproducible run records it.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct LibraryModel {
    /// The scenario field of the reference (`fate`, `energy[3]`, `observers[2]`).
    pub field: String,
    /// The model's name in the library.
    pub name: String,
    /// The library file, absolute, symbolic links resolved.
    pub path: PathBuf,
    /// SHA-256 of the file (lowercase hex).
    pub sha256: String,
    /// The interface version the library implements.
    pub interface_version: u32,
    /// The model's config with every default filled in (as the plugin
    /// resolved it; for a plugin that reads its config itself, as written).
    pub config: String,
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
        let mut libraries = Vec::new();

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
                    tessera_loader::energy_term(&path, &r.name, config),
                    &field,
                    &mut resolved.energy[i],
                    &mut libraries,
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
                tessera_loader::fate_rule(&path, &self.fate.name, config),
                "fate",
                &mut resolved.fate,
                &mut libraries,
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
        for msg in self.relaxation_problems() {
            push("relaxation".into(), msg);
        }
        if let MeansSpec::Values {
            area,
            perimeter,
            shape,
        } = self.reference_means.clone()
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
                Some((path, config)) => dylib_model(
                    tessera_loader::observer(&path, &r.name, config),
                    &field,
                    &mut resolved.observers[i],
                    &mut libraries,
                    &mut push,
                ),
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
            pick: self.monte_carlo.pick,
            tessellation: self.monte_carlo.tessellation,
            collective_count: self.monte_carlo.collective_count,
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
        if self.output.frames == Some(0) {
            push(
                "output.frames".into(),
                "must be ≥ 1 acceptance (leave it out for no frames)".into(),
            );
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
        let cells = crate::initial::initial_cells(
            &self.initial,
            base_dir,
            &domain,
            &cell_types,
            defined,
            &mut rng,
            &mut push,
        );

        let reference_means = match &self.reference_means {
            MeansSpec::FromState { path } => {
                match crate::means::means_of_state(&base_dir.join(path), &cell_types) {
                    Ok(m) => MeansSpec::Values {
                        area: m.area,
                        perimeter: m.perimeter,
                        shape: m.shape,
                    },
                    Err(e) => {
                        push("reference_means.FromState.path".into(), e);
                        MeansSpec::FromInitial
                    }
                }
            }
            other => other.clone(),
        };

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
        absolute_paths(&mut resolved, base_dir);
        Ok(Loaded {
            resolved,
            setup: EngineSetup {
                boundary,
                energy_terms,
                cell_types,
                cells,
                monte_carlo,
                rng,
                reference_area: self.reference_area,
            },
            observers,
            observer_names: self.observers.iter().map(|o| o.name.clone()).collect(),
            fate,
            fate_is_none: self.fate.name == "none" && self.fate.path.is_none(),
            fate_cycle: self.fate_cycle,
            reference_means,
            base_dir: base_dir.to_path_buf(),
            libraries,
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
        // Read during resolution (`Loaded::reference_means` holds its values);
        // a caller that builds a `MeansSpec` itself gets the state's means here.
        MeansSpec::FromState { path } => {
            return Err(EngineError::Config(vec![format!(
            "reference_means FromState({path}) must be resolved into values first (Scenario::resolve does)"
        )]))
        }
    };
    tracing::info!(?means, "fate rule attached");
    engine.set_fate(FateSetup { rule, config, means })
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

/// A built library model, recorded (its file's hash and its resolved config
/// go into the resolved scenario and `libraries`), or its errors pushed at
/// the fields they are about. A `sha256` the scenario pins must match.
fn dylib_model<T>(
    built: Result<tessera_loader::Built<T>, tessera_loader::DylibError>,
    field: &str,
    resolved: &mut PluginRef,
    libraries: &mut Vec<LibraryModel>,
    push: &mut impl FnMut(String, String),
) -> Option<T> {
    let b = match built {
        Ok(b) => b,
        Err(e) => {
            for (sub, message) in e.problems() {
                push(format!("{field}.{sub}"), message);
            }
            return None;
        }
    };
    if let Some(pinned) = &resolved.sha256 {
        if *pinned != b.file.sha256 {
            push(
                format!("{field}.sha256"),
                format!(
                    "{}: the library changed: its SHA-256 is {}, the scenario expects {pinned} \
                     (rebuild the library it was, or remove `sha256` to accept this one)",
                    b.file.path.display(),
                    b.file.sha256
                ),
            );
            return None;
        }
    }
    resolved.sha256 = Some(b.file.sha256.clone());
    match ron::value::RawValue::from_boxed_ron(b.resolved_config.clone().into_boxed_str()) {
        Ok(raw) => resolved.config = Some(raw),
        Err(e) => tracing::warn!("the resolved config of {field} is not RON ({e}); kept as written"),
    }
    libraries.push(LibraryModel {
        field: field.to_string(),
        name: resolved.name.clone(),
        path: b.file.path,
        sha256: b.file.sha256,
        interface_version: b.interface_version,
        config: b.resolved_config,
    });
    Some(b.model)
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

/// The resolved scenario runs from anywhere (its run directory, a sweep
/// point's directory): every file it names (the initial state, the state of
/// `reference_means`, plugin libraries) becomes absolute, against the
/// scenario's directory, with symbolic links resolved where the file exists.
fn absolute_paths(sc: &mut Scenario, base_dir: &Path) {
    let absolute = |p: &mut String| {
        let full = base_dir.join(&*p);
        let full = std::fs::canonicalize(&full).unwrap_or(full);
        *p = full.display().to_string();
    };
    if let Initial::FromState { path, .. } = &mut sc.initial {
        absolute(path);
    }
    if let MeansSpec::FromState { path } = &mut sc.reference_means {
        absolute(path);
    }
    let refs = std::iter::once(&mut sc.boundary)
        .chain(std::iter::once(&mut sc.fate))
        .chain(sc.energy.iter_mut())
        .chain(sc.observers.iter_mut());
    for r in refs {
        if let Some(path) = &mut r.path {
            absolute(path);
        }
    }
}
