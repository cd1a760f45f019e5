//! The documentation of every scenario field outside plugin parameters:
//! path, default, unit and meaning. `tessera plugins` prints it and the
//! book's scenario reference is generated from it (`tests/suite/reference.rs`),
//! which also checks it against the scenario structs: every field they
//! serialise has an entry, every entry is a field, and every default is the
//! value the parser fills in.
//!
//! Paths: `a.b` is field `b` of section `a`; `<name>` is a map key chosen by
//! the scenario (a cell-type name); `Variant` is an enum alternative, written
//! `Variant(...)` in RON; `<plugin>` stands for any plugin reference
//! (`boundary`, `energy[i]`, `fate`, `observers[i]`).

/// One documented scenario field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FieldDoc {
    /// Field path, e.g. `monte_carlo.mean_step` or `initial.Random.count`.
    pub path: &'static str,
    /// The value used when the field is left out, in RON; `None` if required
    /// (or, for a field inside an enum alternative, required when that
    /// alternative is chosen).
    pub default: Option<&'static str>,
    /// Unit (`"1"` for a dimensionless number, shown as nothing; `"—"` for
    /// text, lists and sections).
    pub unit: &'static str,
    /// Meaning and valid range.
    pub description: &'static str,
}

const fn f(
    path: &'static str,
    default: Option<&'static str>,
    unit: &'static str,
    description: &'static str,
) -> FieldDoc {
    FieldDoc {
        path,
        default,
        unit,
        description,
    }
}

/// Every scenario field outside plugin parameters, in file order.
pub const FIELDS: &[FieldDoc] = &[
    f("name", None, "—", "run name; the default output directory is `runs/<name>`"),
    f("description", Some("\"\""), "—", "free text"),
    f("seed", None, "—", "seed of the one simulation RNG (placement, Monte Carlo, fate draws); `tessera run --seed` overrides it"),
    f("boundary", None, "—", "the domain and its walls: a boundary plugin (see the plugin tables)"),
    f("cell_types", None, "—", "map from a type name to its mechanics; at least one"),
    f("cell_types.<name>.stiffness", None, "ε/µm²", "cortex stiffness k in ½k(P − 2√(πA))²; ≥ 0"),
    f("cell_types.<name>.adhesion", None, "ε/µm", "adhesion coefficient γ; an interface uses the lower of its two cells' values; ≥ 0"),
    f("cell_types.<name>.pressure", None, "ε", "internal pressure coefficient λ in −λ log(A/A_0); finite (negative for phantoms)"),
    f("cell_types.<name>.phantom", Some("false"), "bool", "a placeholder type that never dies or divides and is not counted in N_start"),
    f("initial", None, "—", "where the initial cells come from: `Random(...)` or `FromState(...)`"),
    f("initial.Random.count", None, "cells", "number of generators placed uniformly at random in the domain; 1 ..= 10000000, set by memory: a kinetic run of 10⁶ cells peaks at about 1.4 GB resident, checkpoints included, so 10⁷ cells need about 14 GB (spade more); see Performance"),
    f("initial.Random.cell_type", None, "—", "their type, a key of `cell_types`"),
    f("initial.FromState.path", None, "—", "a `final.state.json` of an earlier run, relative to the scenario's directory; types are matched by name, `cell_types` mechanics win"),
    f("initial.FromState.types", Some("None"), "—", "re-type the state's cells: `Mixed(...)` or `Segregated(...)`"),
    f("initial.FromState.types.Mixed.first", None, "—", "type of round(fraction · N) cells drawn uniformly at random"),
    f("initial.FromState.types.Mixed.second", None, "—", "type of the other cells"),
    f("initial.FromState.types.Mixed.fraction", None, "1", "fraction of `first`; in [0, 1] (paper: 0.5)"),
    f("initial.FromState.types.Segregated.first", None, "—", "type of the round(fraction · N) cells with the smallest x"),
    f("initial.FromState.types.Segregated.second", None, "—", "type of the other cells"),
    f("initial.FromState.types.Segregated.fraction", None, "1", "fraction of `first`; in [0, 1] (paper: 0.5)"),
    f("initial.FromState.phantoms", Some("None"), "—", "fill the part of the boundary's domain outside the state's domain at the state's density"),
    f("initial.FromState.phantoms.cell_type", None, "—", "type of the filling cells (normally one with `phantom: true`)"),
    f("energy", None, "—", "energy terms (plugins), summed per cell: Eq. 1 is `perimeter_elasticity`, `adhesion`, `pressure`"),
    f("fate", Some("(name: \"none\")"), "—", "the death and division rule (a fate plugin)"),
    f("fate_cycle.cycle", Some("100"), "ticks", "N_cycle: every unmarked cell is tested by the rule every this many ticks of `clock`; ≥ 1"),
    f("fate_cycle.transition", Some("20"), "ticks", "ticks of `clock` from marking to death or division; ≥ 0"),
    f("fate_cycle.dying_pressure", Some("-1"), "ε", "pressure coefficient λ of a dying cell; ≤ 0"),
    f("fate_cycle.dividing_stiffness_factor", Some("2"), "1", "stiffness multiplier of a dividing cell; ≥ 1"),
    f("fate_cycle.dividing_adhesion_factor", Some("0.5"), "1", "adhesion multiplier of a dividing cell; in [0, 1]"),
    f("fate_cycle.protect_cycles", Some("2"), "cycles", "a newborn cell cannot be marked for death for this many cycles"),
    f("fate_cycle.daughter_position", Some("0.25"), "1", "daughters sit at this fraction and its complement of the mother's longest diagonal; in (0, 0.5)"),
    f("fate_cycle.population_min", Some("0.5"), "1", "the run stops when N / N_start falls below this; in [0, 1)"),
    f("fate_cycle.population_max", Some("2"), "1", "the run stops when N / N_start rises above this; > 1"),
    f("fate_cycle.clock", Some("Acceptances"), "—", "what `cycle`, `transition` and `protect_cycles` count (reading R1): `Acceptances` or `Proposals`"),
    f("fate_cycle.clock.Acceptances", None, "—", "a tick is an accepted configuration, the paper's time axis"),
    f("fate_cycle.clock.Proposals", None, "—", "a tick is a proposal (an iteration), accepted or not"),
    f("fate_cycle.draw", Some("Sequential"), "—", "how a cell's death and division probabilities become a decision: `Sequential` or `Exclusive`"),
    f("fate_cycle.draw.Sequential", None, "—", "death drawn first, division only if death was not: P(division) = (1 − p_death) p_division"),
    f("fate_cycle.draw.Exclusive", None, "—", "one draw, disjoint events: P(death) = p_death, P(division) = min(p_division, 1 − p_death)"),
    f("reference_means", Some("FromInitial"), "—", "X_m of the fate rules (reading R8): `FromInitial`, `FromState(...)` or `Values(...)`"),
    f("reference_means.FromInitial", None, "—", "the all-cell means of area, perimeter and shape index of the run's initial state"),
    f("reference_means.FromState.path", None, "—", "the same means of the real cells of a state file (e.g. the initial optimisation's `final.state.json`), relative to the scenario's directory"),
    f("reference_means.Values.area", None, "µm²", "A_m"),
    f("reference_means.Values.perimeter", None, "µm", "P_m"),
    f("reference_means.Values.shape", None, "1", "S_m (shape index P/√A)"),
    f("reference_area", Some("TracksDomain"), "—", "A_0 of Eq. 1's pressure term and of the area rule's X_0 (reading R7): `TracksDomain` or `Fixed`"),
    f("reference_area.TracksDomain", None, "—", "domain area / N (phantoms included), recomputed after every death, division and wall move"),
    f("reference_area.Fixed", None, "—", "domain area / N of the run's initial state, kept for the whole run (a compression then stores density energy)"),
    f("relaxation", Some("None"), "—", "a relaxation stage before the protocol (issue 22): `None` (none, the shipped behaviour; left out of the resolved scenario), `Acceptances(n)` or `Proposals(n)`; needs `initial: FromState`. The state file's cells (before `types` and `phantoms`) relax in the state's own domain under this scenario's mechanics, with fate off and the boundary held still, on their own random stream; then the protocol runs from the relaxed state, clock at 0, exactly as a run from `relaxation.state.json` with the option off. Writes `relaxation.csv` (the engine's columns; not in `timeseries.csv`) and `relaxation.state.json`; a re-typed start relaxes as the assignment's `first` type"),
    f("relaxation.Acceptances", None, "acceptances", "relax for n accepted configurations (at most `stop.max_iterations` proposals); ≥ 1"),
    f("relaxation.Proposals", None, "iterations", "relax for n proposals, accepted or not; ≥ 1"),
    f("observers", Some("[]"), "—", "measurements (observer plugins) for `timeseries.csv` and `summary.json`"),
    f("monte_carlo.temperature", None, "ε", "effective temperature k_BT in min(1, exp(−ΔE/k_BT)); > 0"),
    f("monte_carlo.scheme", Some("Collective(fraction: 0.01)"), "—", "how cells are picked per proposal: `Collective(...)` or `Single`"),
    f("monte_carlo.scheme.Collective.fraction", None, "1", "max(1, round(fraction · N)) distinct cells move together; in (0, 1] (paper: 0.01)"),
    f("monte_carlo.scheme.Single", None, "—", "one cell per proposal"),
    f("monte_carlo.mean_step", Some("0.5"), "µm", "mean of the exponential step length; > 0"),
    f("monte_carlo.minutes_per_acceptance", Some("1.5"), "min", "physical time of one accepted configuration; > 0"),
    f("monte_carlo.pick", Some("uniform"), "—", "the order cells are picked in: `uniform` (every proposal picks its cells uniformly at random; the paper's) or `sweep` (cells take turns in id order, which follows a Hilbert curve, so consecutive moves touch neighbouring memory; a collective proposal moves the next max(1, round(fraction · N)) cells). Allowed with every scheme, backend and boundary: a sweep picks cells whatever the state, so it keeps the stationary distribution, but it changes the dynamics per acceptance, so the paper's scenarios keep `uniform`; see Performance"),
    f("monte_carlo.collective_count", Some("rounded"), "—", "how many cells a collective proposal moves when fraction · N is not whole: `rounded` (max(1, round(fraction · N)); a cell's move rate per acceptance then jumps by about ±6 % where fraction · N crosses a half-integer) or `stochastic` (⌊fN⌋, or ⌊fN⌋ + 1 with probability fN − ⌊fN⌋: the mean is exactly fN at every N; one draw per proposal); the paper: \"~1% of the cells are randomly chosen\"; see Model"),
    f("monte_carlo.tessellation", Some("spade"), "—", "the triangulation that keeps the Voronoi cells up to date: `spade` (the spade crate's) or `kinetic` (our own, faster, and about half spade's memory on large tissues); the same cells to rounding, so the two give statistically equal runs that differ in the last digits; see Performance"),
    f("stop.max_iterations", None, "iterations", "hard cap on proposals; ≥ 1; `tessera run --iterations` overrides it"),
    f("stop.max_acceptances", Some("None"), "acceptances", "stop after this many accepted configurations (the paper's time axis)"),
    f("stop.convergence", Some("None"), "—", "stop early when the energy settles: `Some((window: .., rel_change: ..))`"),
    f("stop.convergence.window", None, "iterations", "iterations between comparisons; ≥ 1"),
    f("stop.convergence.rel_change", None, "1", "stop when |E(t) − E(t − window)| < rel_change · |E(t − window)|; > 0"),
    f("output.sample_every", Some("1000"), "iterations", "iterations between time-series rows; ≥ 1"),
    f("output.pictures", Some("true"), "bool", "write `initial.svg` and `final.svg`"),
    f("output.checkpoint_every", Some("100000"), "acceptances", "acceptances between checkpoints (`checkpoint.bin`, for `tessera resume`); 0 turns them off"),
    f("output.frames", Some("None"), "acceptances", "acceptances between frames: `frames/frame_<acceptance>.vtu` and a row per cell in `cells.csv`, with `tissue.pvd` listing them for ParaView; absent: none; ≥ 1"),
    f("output.checkpoint_after_seconds", Some("60"), "s", "wall time before the first checkpoint: shorter runs write none; 0 checkpoints from the start; ≥ 0"),
    f("output.colour", Some("None"), "—", "colour the pictures' cells by a per-cell quantity (`sides`, `neighbours`, `age`, …, or one an observer reports) instead of the shape index"),
    f("<plugin>.name", None, "—", "a registered plugin name (see the plugin tables), or a model's name in a library"),
    f("<plugin>.params", Some("()"), "—", "parameters of a built-in, `(width: 300.0)`; missing ones take their defaults"),
    f("<plugin>.path", Some("None"), "—", "a plugin library file (relative to the scenario's directory); makes the reference a library model"),
    f("<plugin>.config", Some("None"), "—", "configuration of a library model, handed to it as RON text"),
    f("<plugin>.sha256", Some("None"), "—", "SHA-256 the library file must have; the resolved scenario records it, and a changed library is refused"),
];

/// The field table as text, one field a line (for `tessera plugins`).
pub fn fields_text() -> String {
    let mut o = String::new();
    for d in FIELDS {
        let default = d
            .default
            .map_or("required".to_string(), |v| format!("default {v}"));
        let unit = match d.unit {
            tessera_core::registry::DIMENSIONLESS => String::new(),
            u => format!(", unit {u}"),
        };
        o.push_str(&format!("  {:<44} {default}{unit}: {}\n", d.path, d.description));
    }
    o
}
