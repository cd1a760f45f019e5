//! The interface-2 views of a cell and the tissue, built from the core's
//! contexts: neighbours from the polygon's edges (`CellGeometry::edges`,
//! the public tessellation API), the wall length, the centroid (the
//! engine's when it maintains it, else the same formula on the polygon),
//! and the interface-1 inputs for plugins of version 1.

use tessera_abi::{CellSnapshot, CellView, FateInput, FateState, Neighbour, ObserverInput, Tissue};
use tessera_core::engine::FateStatus;
use tessera_core::fate::{FateContext, ReferenceMeans};
use tessera_core::geometry::{CellGeometry, CellId, Neighbor, Vec2};
use tessera_core::observer::ObserverContext;
use tessera_core::quantity::centroid;

/// The cells across the edges of `g` (one entry per neighbour, shared lengths
/// summed, counter-clockwise from the first edge), appended to `out`, and the
/// total wall length. `info` gives a neighbour's type and phantom flag.
pub(crate) fn neighbours(
    g: &CellGeometry,
    info: impl Fn(CellId) -> (u16, bool),
    out: &mut Vec<Neighbour>,
) -> f64 {
    let start = out.len();
    let mut wall = 0.0;
    for (across, length) in g.sides() {
        match across {
            Neighbor::Wall(_) => wall += length,
            Neighbor::Cell(j) => match out[start..].iter_mut().find(|n| n.id == j) {
                Some(n) => n.shared_length += length,
                None => {
                    let (cell_type, phantom) = info(j);
                    out.push(Neighbour {
                        id: j,
                        cell_type,
                        phantom,
                        shared_length: length,
                    });
                }
            },
        }
    }
    wall
}

fn fate_state(s: FateStatus) -> (FateState, u64) {
    match s {
        FateStatus::Normal => (FateState::Normal, 0),
        FateStatus::Dying { ends } => (FateState::Dying, ends),
        FateStatus::Dividing { ends } => (FateState::Dividing, ends),
    }
}

/// The tissue for a fate call.
pub(crate) fn fate_tissue(ctx: &FateContext<'_>) -> Tissue {
    let nan = ReferenceMeans {
        area: f64::NAN,
        perimeter: f64::NAN,
        shape: f64::NAN,
    };
    let (current, cells) = ctx
        .tissue
        .map_or((nan, 0), |t| (t.current_means, t.real_cells as u32));
    Tissue {
        now: ctx.now,
        cells,
        mean_area: current.area,
        mean_perimeter: current.perimeter,
        mean_shape: current.shape,
        relaxed_mean_area: ctx.means.area,
        relaxed_mean_perimeter: ctx.means.perimeter,
        relaxed_mean_shape: ctx.means.shape,
        reference_area: ctx.reference_area,
    }
}

/// The cell a fate rule is asked about; `buf` receives its neighbours.
pub(crate) fn fate_cell<'a>(ctx: &FateContext<'a>, buf: &'a mut Vec<Neighbour>) -> CellView<'a> {
    let c = ctx.cell;
    let g = ctx.geometry;
    buf.clear();
    let wall = neighbours(
        g,
        |j| {
            ctx.tissue.map_or((0, false), |t| {
                (t.record(j).map_or(0, |r| r.cell_type), t.is_phantom(j))
            })
        },
        buf,
    );
    let pos = ctx
        .tissue
        .and_then(|t| t.position(c.id))
        .unwrap_or(Vec2::new(f64::NAN, f64::NAN));
    let centre = ctx.centroid.unwrap_or_else(|| centroid(g));
    let (fate, fate_ends) = fate_state(ctx.tissue.map_or(FateStatus::Normal, |t| t.status(c.id)));
    let protected = ctx.tissue.is_some_and(|t| t.is_protected(c.id));
    CellView {
        id: c.id,
        cell_type: c.cell_type,
        phantom: false,
        has_parent: c.parent.is_some(),
        parent: c.parent.unwrap_or(0),
        birth: c.birth,
        age: ctx.now.saturating_sub(c.birth),
        x: pos.x,
        y: pos.y,
        centroid_x: centre.x,
        centroid_y: centre.y,
        area: g.area,
        perimeter: g.perimeter,
        sides: g.edge_count() as u32,
        neighbours: buf.as_slice().into(),
        wall_length: wall,
        stiffness: ctx.mechanics.stiffness,
        adhesion: ctx.mechanics.adhesion,
        pressure: ctx.mechanics.pressure,
        fate,
        fate_ends,
        protected,
        term_energies: ctx.term_energies.unwrap_or(&[]).into(),
    }
}

/// The interface-1 input of a fate call (unchanged since version 1).
pub(crate) fn fate_input_v1(ctx: &FateContext<'_>) -> FateInput {
    let c = ctx.cell;
    FateInput {
        id: c.id,
        cell_type: c.cell_type,
        has_parent: c.parent.is_some(),
        parent: c.parent.unwrap_or(0),
        birth: c.birth,
        now: ctx.now,
        area: ctx.geometry.area,
        perimeter: ctx.geometry.perimeter,
        sides: ctx.geometry.edge_count() as u32,
        stiffness: ctx.mechanics.stiffness,
        adhesion: ctx.mechanics.adhesion,
        pressure: ctx.mechanics.pressure,
        mean_area: ctx.means.area,
        mean_perimeter: ctx.means.perimeter,
        mean_shape: ctx.means.shape,
        reference_area: ctx.reference_area,
    }
}

/// The interface-1 cells of an observer sample.
pub(crate) fn snapshot_v1(ctx: &ObserverContext<'_>) -> Vec<CellSnapshot> {
    let tess = ctx.tessellation();
    tess.ids()
        .iter()
        .map(|&id| {
            let r = ctx.cell(id);
            let g = tess.geometry(id);
            let p = tess.position(id).unwrap_or_default();
            CellSnapshot {
                id,
                cell_type: r.cell_type,
                birth: r.birth,
                x: p.x,
                y: p.y,
                area: g.area,
                perimeter: g.perimeter,
            }
        })
        .collect()
}

/// The interface-1 observer input.
pub(crate) fn observer_input_v1<'a>(
    ctx: &ObserverContext<'_>,
    cells: &'a [CellSnapshot],
) -> ObserverInput<'a> {
    ObserverInput {
        acceptances: ctx.acceptances(),
        iterations: ctx.iterations(),
        hours: ctx.hours(),
        total_energy: ctx.total_energy(),
        cells: cells.into(),
    }
}

/// Everything an interface-2 observer sample is made of: the neighbours of
/// every cell in one buffer, and per cell its view without the slices.
pub(crate) struct Sample {
    neighbours: Vec<Neighbour>,
    ranges: Vec<(usize, usize)>,
    cells: Vec<CellView<'static>>,
    pub(crate) tissue: Tissue,
    acceptances: u64,
    iterations: u64,
    hours: f64,
    total_energy: f64,
}

impl Sample {
    /// Gather the sample of the engine behind `ctx`.
    pub(crate) fn of(ctx: &ObserverContext<'_>) -> Sample {
        let engine = ctx.engine();
        let tess = ctx.tessellation();
        let now = ctx.acceptances();
        let mut neighbours = Vec::new();
        let mut ranges = Vec::with_capacity(tess.len());
        let mut cells = Vec::with_capacity(tess.len());
        for &id in tess.ids() {
            let r = ctx.cell(id);
            let g = tess.geometry(id);
            let start = neighbours.len();
            let wall = neighbours_of(ctx, g, &mut neighbours);
            ranges.push((start, neighbours.len()));
            let pos = tess.position(id).unwrap_or(Vec2::new(f64::NAN, f64::NAN));
            let centre = ctx.centroid(id).unwrap_or_else(|| centroid(g));
            let m = ctx.mechanics(id);
            let (fate, fate_ends) = fate_state(engine.fate_status(id));
            cells.push(CellView {
                id,
                cell_type: r.cell_type,
                phantom: engine.is_phantom(id),
                has_parent: r.parent.is_some(),
                parent: r.parent.unwrap_or(0),
                birth: r.birth,
                age: now.saturating_sub(r.birth),
                x: pos.x,
                y: pos.y,
                centroid_x: centre.x,
                centroid_y: centre.y,
                area: g.area,
                perimeter: g.perimeter,
                sides: g.edge_count() as u32,
                neighbours: (&[][..]).into(),
                wall_length: wall,
                stiffness: m.stiffness,
                adhesion: m.adhesion,
                pressure: m.pressure,
                fate,
                fate_ends,
                protected: engine.is_protected(id),
                term_energies: (&[][..]).into(),
            });
        }
        let current = ReferenceMeans::of_cells(tess, |id| !engine.is_phantom(id));
        let relaxed = engine.reference_means().unwrap_or(ReferenceMeans {
            area: f64::NAN,
            perimeter: f64::NAN,
            shape: f64::NAN,
        });
        Sample {
            neighbours,
            ranges,
            cells,
            tissue: Tissue {
                now,
                cells: engine.real_population() as u32,
                mean_area: current.area,
                mean_perimeter: current.perimeter,
                mean_shape: current.shape,
                relaxed_mean_area: relaxed.area,
                relaxed_mean_perimeter: relaxed.perimeter,
                relaxed_mean_shape: relaxed.shape,
                reference_area: engine.reference_area(),
            },
            acceptances: now,
            iterations: ctx.iterations(),
            hours: ctx.hours(),
            total_energy: ctx.total_energy(),
        }
    }

    /// The views with their slices, borrowing from `self` and `ctx`.
    pub(crate) fn views<'a>(&'a self, ctx: &ObserverContext<'a>) -> Vec<CellView<'a>> {
        self.cells
            .iter()
            .zip(&self.ranges)
            .map(|(c, &(a, b))| CellView {
                neighbours: self.neighbours[a..b].into(),
                term_energies: ctx.term_energies(c.id).unwrap_or(&[]).into(),
                ..*c
            })
            .collect()
    }

    /// The observer input over `views`.
    pub(crate) fn input<'a>(&self, views: &'a [CellView<'a>]) -> tessera_abi::ObserverView<'a> {
        tessera_abi::ObserverView {
            acceptances: self.acceptances,
            iterations: self.iterations,
            hours: self.hours,
            total_energy: self.total_energy,
            tissue: self.tissue,
            cells: views.into(),
        }
    }
}

fn neighbours_of(ctx: &ObserverContext<'_>, g: &CellGeometry, out: &mut Vec<Neighbour>) -> f64 {
    let engine = ctx.engine();
    neighbours(
        g,
        |j| {
            let t = if ctx.tessellation().contains(j) {
                ctx.cell(j).cell_type
            } else {
                0
            };
            (t, engine.is_phantom(j))
        },
        out,
    )
}
