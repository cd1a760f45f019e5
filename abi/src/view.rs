//! What a fate rule and an observer of interface version 2 see: one
//! [`CellView`] per cell (its polygon, its neighbours across its edges, the
//! wall it touches, its position and centroid, its age and fate state), the
//! [`Tissue`] around it (time, current means, the relaxed means `X_m`,
//! `A_0`), and for an observer the whole [`ObserverView`]. Appended in
//! version 2; the version-1 inputs (`data.rs`) are unchanged.
//!
//! The book's "Write your own rule" has the table of every field with its
//! unit and whether it is fixed or changes during a run.

use abi_stable::std_types::RSlice;
use abi_stable::StableAbi;

/// A neighbouring cell: one that shares an edge of the polygon.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq)]
pub struct Neighbour {
    /// Its stable id.
    pub id: u32,
    /// Its cell type index.
    pub cell_type: u16,
    /// Whether it is a phantom (a placeholder for empty space).
    pub phantom: bool,
    /// Length of the shared edge (µm; summed if the two share more than one piece).
    pub shared_length: f64,
}

/// Where a cell is in its fate.
#[repr(u8)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FateState {
    /// Not marked (the only state a fate rule is asked about).
    #[default]
    Normal,
    /// Marked for death: shrinking until `fate_ends`, then deleted.
    Dying,
    /// Marked for division: rounding up until `fate_ends`, then replaced by two daughters.
    Dividing,
}

/// One cell, as a fate rule (for the cell it is asked about) and an
/// observer (for every cell) see it. Lengths in µm, areas in µm², times in
/// acceptances, mechanics in the units of Eq. 1.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct CellView<'a> {
    /// Stable cell id (never reused in a run).
    pub id: u32,
    /// Cell type index (the order of the scenario's `cell_types`).
    pub cell_type: u16,
    /// Whether the cell is a phantom (fate rules are never asked about phantoms).
    pub phantom: bool,
    /// Whether the cell was born by division (then `parent` is its mother).
    pub has_parent: bool,
    /// Mother cell id (0 when `has_parent` is false).
    pub parent: u32,
    /// Birth time (acceptances; 0 for the initial cells).
    pub birth: u64,
    /// Age `now − birth` (acceptances).
    pub age: u64,
    /// Generator position x (µm).
    pub x: f64,
    /// Generator position y (µm).
    pub y: f64,
    /// Centroid of the clipped polygon, x (µm).
    pub centroid_x: f64,
    /// Centroid of the clipped polygon, y (µm).
    pub centroid_y: f64,
    /// Area of the clipped Voronoi polygon (µm²).
    pub area: f64,
    /// Perimeter, wall edges included (µm).
    pub perimeter: f64,
    /// Number of polygon edges, wall edges included.
    pub sides: u32,
    /// The neighbouring cells (those sharing an edge), counter-clockwise; `neighbours.len()` is the neighbour count.
    pub neighbours: RSlice<'a, Neighbour>,
    /// Total length of the polygon's edges on the domain boundary (µm); 0 for an interior cell.
    pub wall_length: f64,
    /// Effective cortex stiffness `k` (ε/µm²; doubled while dividing, by default).
    pub stiffness: f64,
    /// Effective adhesion `γ` (ε/µm; halved while dividing, by default).
    pub adhesion: f64,
    /// Effective pressure coefficient `λ` (ε; negative while dying).
    pub pressure: f64,
    /// Fate state.
    pub fate: FateState,
    /// When the current death or division happens, on the fate clock
    /// (acceptances; proposals under `fate_cycle.clock: Proposals`; 0 when `Normal`).
    pub fate_ends: u64,
    /// A newborn cell that cannot be marked for death yet (`fate_cycle.protect_cycles`).
    pub protected: bool,
    /// Each energy term's share of the cell's energy (ε), in the order of the
    /// scenario's `energy` list, if the model declared [`Needs::TERM_ENERGIES`]; else empty.
    pub term_energies: RSlice<'a, f64>,
}

impl CellView<'_> {
    /// Number of neighbouring cells (edges on the wall do not count).
    pub fn neighbour_count(&self) -> usize {
        self.neighbours.len()
    }
    /// Whether any edge lies on the domain boundary.
    pub fn touches_wall(&self) -> bool {
        self.wall_length > 0.0
    }
    /// Shape index `P/√A` (1).
    pub fn shape(&self) -> f64 {
        self.perimeter / self.area.sqrt()
    }
}

impl Default for CellView<'_> {
    /// A round interior cell of area 100 µm² with no neighbours listed (for tests).
    fn default() -> Self {
        CellView {
            id: 0,
            cell_type: 0,
            phantom: false,
            has_parent: false,
            parent: 0,
            birth: 0,
            age: 0,
            x: 0.0,
            y: 0.0,
            centroid_x: 0.0,
            centroid_y: 0.0,
            area: 100.0,
            perimeter: 37.224,
            sides: 6,
            neighbours: RSlice::from_slice(&[]),
            wall_length: 0.0,
            stiffness: 1.0,
            adhesion: 24.0,
            pressure: 1.0,
            fate: FateState::Normal,
            fate_ends: 0,
            protected: false,
            term_energies: RSlice::from_slice(&[]),
        }
    }
}

/// The tissue at the moment of a call: time, population and means.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug, PartialEq)]
pub struct Tissue {
    /// Current time (acceptances).
    pub now: u64,
    /// Real (non-phantom) cells now.
    pub cells: u32,
    /// Mean area of the real cells now (µm²); follows the tissue.
    pub mean_area: f64,
    /// Mean perimeter of the real cells now (µm).
    pub mean_perimeter: f64,
    /// Mean shape index `P/√A` of the real cells now (1).
    pub mean_shape: f64,
    /// `A_m` of `X_m`, the relaxed tissue's mean area (µm²), fixed when the
    /// fate rule is attached (the paper's reference; `reference_means`).
    /// `NaN` for an observer in a run without a fate rule.
    pub relaxed_mean_area: f64,
    /// `P_m`, the relaxed mean perimeter (µm); fixed.
    pub relaxed_mean_perimeter: f64,
    /// `S_m`, the relaxed mean shape index (1); fixed.
    pub relaxed_mean_shape: f64,
    /// `A_0 = domain area / N` (µm², N counting phantoms); changes with every death and division.
    pub reference_area: f64,
}

impl Default for Tissue {
    /// A tissue of 100 cells of 100 µm² at time 0, relaxed means equal to the current ones (for tests).
    fn default() -> Self {
        Tissue {
            now: 0,
            cells: 100,
            mean_area: 100.0,
            mean_perimeter: 37.224,
            mean_shape: 3.7224,
            relaxed_mean_area: 100.0,
            relaxed_mean_perimeter: 37.224,
            relaxed_mean_shape: 3.7224,
            reference_area: 100.0,
        }
    }
}

/// The running simulation as an observer of interface version 2 sees it.
#[repr(C)]
#[derive(StableAbi, Clone, Copy, Debug)]
pub struct ObserverView<'a> {
    /// Accepted configurations so far (the time axis).
    pub acceptances: u64,
    /// Proposals so far.
    pub iterations: u64,
    /// Physical time (hours).
    pub hours: f64,
    /// Total energy (ε).
    pub total_energy: f64,
    /// Time, population and means.
    pub tissue: Tissue,
    /// Every live cell (phantoms included), in ascending id order.
    pub cells: RSlice<'a, CellView<'a>>,
}

/// The optional per-cell quantities a model reads, declared by its `needs()`
/// (a bit set, the host's `Quantities`): the engine maintains them only when
/// some model declares them.
#[repr(transparent)]
#[derive(StableAbi, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Needs(pub u32);

impl Needs {
    /// Nothing optional (the default).
    pub const NONE: Needs = Needs(0);
    /// The centroid of every cell, maintained by the engine (a model always
    /// gets `centroid_x/y`; declaring this makes the engine keep them instead
    /// of computing them for each call).
    pub const CENTROID: Needs = Needs(1 << 1);
    /// Each energy term's share of every cell's energy (`CellView::term_energies`).
    pub const TERM_ENERGIES: Needs = Needs(1 << 2);
    /// Both sets together.
    pub const fn union(self, other: Needs) -> Needs {
        Needs(self.0 | other.0)
    }
    /// Whether every member of `other` is in `self`.
    pub const fn contains(self, other: Needs) -> bool {
        self.0 & other.0 == other.0
    }
}

impl std::ops::BitOr for Needs {
    type Output = Needs;
    fn bitor(self, rhs: Needs) -> Needs {
        self.union(rhs)
    }
}
