//! The sweep file (RON): a base scenario, the parameters to vary as field
//! paths into it, a design, replicates and the `summary.json` values to
//! collect. A commented example is `sweeps/adhesion_temperature.ron`; the
//! book's sweep reference documents every field.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tessera_core::registry::ParamValue;

/// A whole sweep file, written `Sweep(...)`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(rename = "Sweep", deny_unknown_fields)]
pub struct SweepFile {
    /// Name; also the default output directory `runs/<name>`.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The base scenario, relative to the sweep file's directory (not with `campaign`).
    #[serde(default)]
    pub base: String,
    /// A campaign instead of a base scenario: every point is a whole
    /// reproduction of the paper with the point's values in every scenario
    /// ([`super::campaign`]).
    #[serde(default)]
    pub campaign: Option<Campaign>,
    /// Values set in every point's scenario before the varied ones, by field
    /// path: `{"stop.max_acceptances": 20000}` (shorter runs of a shipped scenario).
    #[serde(default)]
    pub set: BTreeMap<String, Item>,
    /// The parameters to vary, in the order of the results' columns.
    pub vary: Vec<Vary>,
    /// How the points are chosen (default `Grid`).
    #[serde(default)]
    pub design: Design,
    /// Runs per point, with seeds `seed`, `seed + 1`, … of the base scenario (default 1).
    #[serde(default)]
    pub replicates: Option<u64>,
    /// The seeds of each point's runs, instead of `replicates`.
    #[serde(default)]
    pub seeds: Option<Vec<u64>>,
    /// `summary.json` values to collect: `n_cells`, `final_energy`, `hours`,
    /// `stats.accepted`, `observers.<observer>.<key>`.
    #[serde(default)]
    pub collect: Vec<String>,
}

/// The campaign a sweep's points run.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Campaign {
    /// `tessera reproduce` with the point's edits.
    Reproduce {
        /// How much of the paper's set (default `Screen`).
        #[serde(default)]
        mode: CampaignMode,
        /// Replicates (seeds 1, 2, …) of every stage, judged together by
        /// the claims (default 1).
        #[serde(default = "one")]
        replicates: u64,
        /// The shipped scenarios' directory, relative to the sweep file
        /// (default `../scenarios`).
        #[serde(default = "scenarios_dir")]
        scenarios: String,
    },
}

fn one() -> u64 {
    1
}

fn scenarios_dir() -> String {
    "../scenarios".into()
}

/// A reproduction's mode (`tessera reproduce`, `--quick`, `--screen`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CampaignMode {
    /// The shipped scenarios, full length.
    Full,
    /// Every stage shorter, fate cycles shortened with the runs.
    Quick,
    /// The calibration screen: `Quick`'s lengths, compressions of 3 × 10⁴
    /// Iter, the fate cycle as set.
    #[default]
    Screen,
    /// Two rules and a few hundred acceptances per run: a smoke test of
    /// the pipeline (seconds).
    Tiny,
}

/// One varied parameter.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// Field path into the scenario, as validation messages write it.
    pub path: String,
    /// Its values.
    pub values: Values,
}

/// A number or a name in a `List`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Item {
    /// A number.
    Number(f64),
    /// A name (a plugin, a choice's option), quoted.
    Name(String),
}

impl std::fmt::Display for Item {
    /// Numbers in the shortest form that reads back exactly; names as they are.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Item::Number(v) => write!(f, "{v}"),
            Item::Name(n) => f.write_str(n),
        }
    }
}

impl From<&Item> for ParamValue {
    fn from(i: &Item) -> ParamValue {
        match i {
            Item::Number(v) => ParamValue::Number(*v),
            Item::Name(n) => ParamValue::Name(n.clone()),
        }
    }
}

/// The values of one parameter.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Values {
    /// These values (numbers, or quoted names).
    List(Vec<Item>),
    /// `count` evenly spaced values from `from` to `to` (both included); in a
    /// sampled design, no `count`: the range to sample uniformly.
    Linear {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (grid only).
        #[serde(default)]
        count: Option<u64>,
    },
    /// Like `Linear`, evenly spaced in log (both ends > 0).
    Log {
        /// First value.
        from: f64,
        /// Last value.
        to: f64,
        /// Number of values (grid only).
        #[serde(default)]
        count: Option<u64>,
    },
}

/// How the points are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Design {
    /// Every combination of the parameters' values (the first varies slowest).
    #[default]
    Grid,
    /// `points` points, one in each of `points` equal strata of every range,
    /// drawn with `seed`.
    LatinHypercube {
        /// Number of points, ≥ 1.
        points: u64,
        /// Seed of the draw.
        seed: u64,
    },
    /// Chosen points: the i-th point takes the i-th value of every
    /// parameter (each a `List`, or a range with `count`; all equally
    /// long), as a confirmation stage lists the points a search picked.
    Zip,
    /// The first `points` points of the Sobol sequence over the ranges;
    /// with a `seed`, digitally shifted by a random shift drawn with it (a
    /// scrambled design that keeps the sequence's balance).
    Sobol {
        /// Number of points, ≥ 1 (a power of two balances it best).
        points: u64,
        /// Seed of the random digital shift (none: the plain sequence).
        #[serde(default)]
        seed: Option<u64>,
    },
}
