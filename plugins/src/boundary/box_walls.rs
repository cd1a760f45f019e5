//! Fixed rectangular walls: the domain `[0, width] × [0, height]` (µm).
//!
//! Edges against the wall have no adhesion; a move that would take a
//! generator outside is rejected by the engine.

use tessera_core::boundary::Boundary;
use tessera_core::geometry::Polygon;
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "box_walls",
    description: "fixed rectangular walls [0, width] × [0, height]",
    params: &[
        ParamSpec::new("width", 300.0, "µm", "box width").at_least(1e-6),
        ParamSpec::new("height", 300.0, "µm", "box height").at_least(1e-6),
    ],
};

/// Fixed box.
#[derive(Clone, Debug)]
pub struct BoxWalls {
    domain: Polygon,
}

impl BoxWalls {
    /// A `width × height` box with its lower-left corner at the origin (µm).
    pub fn new(width: f64, height: f64) -> Result<Self, Vec<String>> {
        Polygon::rectangle(0.0, 0.0, width, height)
            .map(|domain| BoxWalls { domain })
            .map_err(|e| vec![format!("box_walls: {e}")])
    }
}

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Boundary>, Vec<String>> {
    Ok(Box::new(BoxWalls::new(p.get("width"), p.get("height"))?))
}

impl Boundary for BoxWalls {
    fn initial_domain(&self) -> Polygon {
        self.domain.clone()
    }
}
