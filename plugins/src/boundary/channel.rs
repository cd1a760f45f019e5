//! A box with a channel on its right side (paper, Methods "Expansion
//! Configuration"): the box `[0, width] × [0, height]` and, centred on its
//! right wall, the channel `[width, width + length] × [y_0, y_0 + w_c]` with
//!
//! ```math
//! w_c = f \cdot \text{height}, \qquad y_0 = (\text{height} - w_c) / 2,
//! ```
//!
//! where `f` is `width_fraction` (paper: 1/3). Fields: `width`, `height`
//! (µm), `width_fraction` (1), `length` (µm). The domain is one simple,
//! non-convex polygon; the tessellation clips every cell to it. Edges against
//! the walls have no adhesion; a move that would take a generator outside is
//! rejected by the engine. The channel mouth is the line `x = width`.

use tessera_core::boundary::Boundary;
use tessera_core::geometry::{Polygon, Vec2};
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "channel",
    description: "box [0, width] × [0, height] with a channel of width width_fraction·height and length `length` centred on its right wall",
    params: &[
        ParamSpec::new("width", 300.0, "µm", "box width; the channel mouth is at x = width").at_least(1e-6),
        ParamSpec::new("height", 300.0, "µm", "box height").at_least(1e-6),
        ParamSpec::new("width_fraction", 1.0 / 3.0, "1", "channel width / box height (paper: 1/3)")
            .range(1e-6, 0.999),
        ParamSpec::new("length", 200.0, "µm", "channel length along x").at_least(1e-6),
    ],
};

/// The channel geometry (µm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelShape {
    /// Box width; the mouth is at `x = width` (µm).
    pub width: f64,
    /// Box height (µm).
    pub height: f64,
    /// Channel width / box height (1).
    pub width_fraction: f64,
    /// Channel length (µm).
    pub length: f64,
}

impl ChannelShape {
    /// `(y_0, y_1)`: the channel's lower and upper walls (µm).
    pub fn channel_span(&self) -> (f64, f64) {
        let wc = self.width_fraction * self.height;
        let y0 = (self.height - wc) / 2.0;
        (y0, y0 + wc)
    }

    /// The domain polygon, counter-clockwise from the origin.
    pub fn polygon(&self) -> Result<Polygon, Vec<String>> {
        let (w, h, l) = (self.width, self.height, self.length);
        let (y0, y1) = self.channel_span();
        Polygon::new(vec![
            Vec2::new(0.0, 0.0),
            Vec2::new(w, 0.0),
            Vec2::new(w, y0),
            Vec2::new(w + l, y0),
            Vec2::new(w + l, y1),
            Vec2::new(w, y1),
            Vec2::new(w, h),
            Vec2::new(0.0, h),
        ])
        .map_err(|e| vec![format!("channel: {e}")])
    }
}

/// Fixed walls of the box-with-channel domain.
#[derive(Clone, Debug)]
pub struct Channel {
    domain: Polygon,
}

impl Channel {
    /// Build the domain.
    pub fn new(shape: ChannelShape) -> Result<Self, Vec<String>> {
        Ok(Channel {
            domain: shape.polygon()?,
        })
    }
}

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Boundary>, Vec<String>> {
    Ok(Box::new(Channel::new(ChannelShape {
        width: p.get("width"),
        height: p.get("height"),
        width_fraction: p.get("width_fraction"),
        length: p.get("length"),
    })?))
}

impl Boundary for Channel {
    fn initial_domain(&self) -> Polygon {
        self.domain.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_channel_has_the_expected_area_and_mouth() {
        let shape = ChannelShape {
            width: 300.0,
            height: 300.0,
            width_fraction: 1.0 / 3.0,
            length: 200.0,
        };
        let poly = shape.polygon().unwrap();
        // Box 300 × 300 plus channel 200 × 100 (hand-computed).
        assert!(
            (poly.area() - (90_000.0 + 20_000.0)).abs() < 1e-6,
            "{}",
            poly.area()
        );
        assert!(!poly.is_convex());
        let (y0, y1) = shape.channel_span();
        assert!((y0 - 100.0).abs() < 1e-9 && (y1 - 200.0).abs() < 1e-9);
        assert!(poly.contains(Vec2::new(450.0, 150.0)));
        assert!(!poly.contains(Vec2::new(450.0, 50.0)));
        assert!(!poly.contains(Vec2::new(501.0, 150.0)));
    }
}
