//! `contact_inhibition`: an example Tessera plugin, built as a `cdylib`.
//!
//! The `contact_inhibition` fate rule: a cell divides only while it has
//! fewer than `max_neighbours` neighbouring cells (contact inhibition of
//! proliferation), and dies when it is much smaller than the mean cell. The
//! neighbour count is `CellView::neighbours`, the cells across the polygon's
//! edges: edges on the wall are not neighbours, so a cell on the wall is not
//! inhibited by the wall. With `n` the neighbour count, `A` the area and
//! `Ā` the mean area (current or relaxed, `mean`), per fate cycle
//!
//! ```math
//! p_\text{division} = \begin{cases} p_d & n < n_\text{max} \\ 0 & \text{otherwise} \end{cases}
//! \qquad
//! p_\text{death} = \begin{cases} q & A < f\,\bar A \\ 0 & \text{otherwise} \end{cases}
//! ```
//!
//! It also offers the `neighbour_count` observer: the mean neighbour count
//! and the share of cells on the wall over time, and per cell `neighbours`
//! and `on_wall`, to colour pictures by (`tessera run --colour neighbours`).
//!
//! **May depend on:** `tessera-abi` only, like every user plugin (plus
//! `abi_stable` for the export attribute and `serde` for its config).

// ANCHOR: config
use serde::{Deserialize, Serialize};
use tessera_abi::config::{Config, Problems};
use tessera_abi::{
    CellView, Configured, Entry, FateObject, FateOutput, ObserverObject, ObserverView, Plugin, Tissue,
    UserFateRule, UserObserver,
};

/// Which mean area "much smaller" compares with.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Mean {
    /// The mean area of the real cells now (follows the tissue).
    Current,
    /// `A_m` of the relaxed tissue, fixed when the rule is attached.
    Relaxed,
}

/// The `config` of the rule; a field left out takes its default.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Settings {
    /// A cell divides only with fewer neighbouring cells than this.
    pub max_neighbours: u32,
    /// Division probability per fate cycle of a cell that may divide, `p_d`.
    pub division: f64,
    /// Death probability per fate cycle of a cell much smaller than the mean, `q`.
    pub death: f64,
    /// "Much smaller": area below this fraction `f` of the mean area.
    pub small: f64,
    /// Which mean: `current` or `relaxed`.
    pub mean: Mean,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_neighbours: 6,
            division: 0.1,
            death: 0.5,
            small: 0.5,
            mean: Mean::Current,
        }
    }
}

impl Config for Settings {
    fn check(&self, p: &mut Problems) {
        if self.max_neighbours == 0 {
            p.push("max_neighbours", "must be ≥ 1 (with 0 no cell could ever divide)");
        }
        p.probability("division", self.division);
        p.probability("death", self.death);
        p.in_range("small", self.small, 0.0, 1.0, "of the mean area");
    }
    fn docs() -> &'static [(&'static str, &'static str, &'static str)] {
        &[
            (
                "max_neighbours",
                "cells",
                "divide only with fewer neighbouring cells than this",
            ),
            (
                "division",
                "1/cycle",
                "division probability p_d of a cell that may divide",
            ),
            (
                "death",
                "1/cycle",
                "death probability q of a cell much smaller than the mean",
            ),
            (
                "small",
                "1",
                "much smaller: area below this fraction f of the mean",
            ),
            ("mean", "", "current (the tissue now) or relaxed (A_m, fixed)"),
        ]
    }
}
// ANCHOR_END: config

// ANCHOR: rule
/// The rule behind the interface.
pub struct ContactInhibition(pub Settings);

impl Configured for ContactInhibition {
    type Config = Settings;
    fn new(s: Settings) -> Self {
        ContactInhibition(s)
    }
}

impl UserFateRule for ContactInhibition {
    fn probabilities(&self, cell: &CellView<'_>, tissue: &Tissue) -> Result<FateOutput, String> {
        let s = &self.0;
        let mean = match s.mean {
            Mean::Current => tissue.mean_area,
            Mean::Relaxed => tissue.relaxed_mean_area,
        };
        let inhibited = cell.neighbour_count() >= s.max_neighbours as usize;
        Ok(FateOutput {
            death: if cell.area < s.small * mean { s.death } else { 0.0 },
            division: if inhibited { 0.0 } else { s.division },
        })
    }
}
// ANCHOR_END: rule

// ANCHOR: observer
/// `neighbour_count`: columns `mean_neighbours` (mean neighbour count of the
/// real cells) and `wall_share` (share of real cells touching the wall);
/// per cell `neighbours` and `on_wall` (1 or 0). Keeps no state.
#[derive(Default)]
pub struct NeighbourCount;

impl Configured for NeighbourCount {
    type Config = ();
    fn new(_: ()) -> Self {
        NeighbourCount
    }
}

impl UserObserver for NeighbourCount {
    fn columns(&self) -> Vec<String> {
        vec!["mean_neighbours".into(), "wall_share".into()]
    }
    fn sample(&mut self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        let real: Vec<&CellView<'_>> = input.cells.iter().filter(|c| !c.phantom).collect();
        let n = real.len().max(1) as f64;
        let neighbours: usize = real.iter().map(|c| c.neighbour_count()).sum();
        let on_wall = real.iter().filter(|c| c.touches_wall()).count();
        Ok(vec![neighbours as f64 / n, on_wall as f64 / n])
    }
    fn cell_columns(&self) -> Vec<String> {
        vec!["neighbours".into(), "on_wall".into()]
    }
    fn cell_values(&self, input: &ObserverView<'_>) -> Result<Vec<f64>, String> {
        Ok(input
            .cells
            .iter()
            .flat_map(|c| [c.neighbour_count() as f64, f64::from(u8::from(c.touches_wall()))])
            .collect())
    }
    fn save_state(&self) -> Result<Option<Vec<u8>>, String> {
        Ok(None)
    }
}
// ANCHOR_END: observer

// ANCHOR: plugin
/// The models of this library.
pub struct ContactPlugin;

impl Plugin for ContactPlugin {
    const FATE_RULES: &'static [Entry<FateObject>] = &[Entry::fate::<ContactInhibition>(
        "contact_inhibition",
        "divide only with fewer than max_neighbours neighbouring cells; die when much smaller than the mean",
    )];
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[Entry::observer::<NeighbourCount>(
        "neighbour_count",
        "mean neighbour count and share of cells on the wall",
    )];
}

/// The root module Tessera loads.
#[abi_stable::export_root_module]
pub fn tessera_plugin_root() -> tessera_abi::TesseraPlugin_Ref {
    tessera_abi::root_module::<ContactPlugin>()
}
// ANCHOR_END: plugin

#[cfg(test)]
mod tests {
    use super::*;
    use tessera_abi::config::parse;
    use tessera_abi::Neighbour;

    fn cell<'a>(neighbours: &'a [Neighbour], area: f64) -> CellView<'a> {
        CellView {
            neighbours: neighbours.into(),
            area,
            ..CellView::default()
        }
    }

    #[test]
    fn divides_only_below_the_neighbour_limit_and_dies_when_small() {
        let rule = ContactInhibition(Settings::default());
        let tissue = Tissue {
            mean_area: 100.0,
            relaxed_mean_area: 40.0,
            ..Tissue::default()
        };
        let five = [Neighbour::default(); 5];
        let six = [Neighbour::default(); 6];
        let p = |n: &[Neighbour], area| rule.probabilities(&cell(n, area), &tissue).unwrap();
        assert_eq!(
            p(&five, 100.0),
            FateOutput {
                death: 0.0,
                division: 0.1
            }
        );
        assert_eq!(
            p(&six, 100.0),
            FateOutput {
                death: 0.0,
                division: 0.0
            }
        );
        // Below half the current mean (50 µm²) a cell may die; at 50 it may not.
        assert_eq!(p(&six, 49.9).death, 0.5);
        assert_eq!(p(&six, 50.0).death, 0.0);
        // Against the relaxed mean (40 µm²: half is 20) the same cell lives.
        let relaxed = ContactInhibition(Settings {
            mean: Mean::Relaxed,
            ..Settings::default()
        });
        assert_eq!(
            relaxed.probabilities(&cell(&six, 49.9), &tissue).unwrap().death,
            0.0
        );
    }

    #[test]
    fn config_is_checked_field_by_field() {
        let s: Settings = parse("(max_neighbours: 7, mean: relaxed)").unwrap();
        assert_eq!((s.max_neighbours, s.mean, s.division), (7, Mean::Relaxed, 0.1));
        let e = parse::<Settings>("(max_neighbours: 6.5, mean: median, death: 2)").unwrap_err();
        let fields: Vec<&str> = e.problems.iter().map(|p| p.0.as_str()).collect();
        assert_eq!(fields, ["max_neighbours", "mean", "death"], "{e}");
        let text = e.to_string();
        assert!(text.contains("expected a whole number"), "{text}");
        assert!(text.contains("current") && text.contains("relaxed"), "{text}");
    }
}
