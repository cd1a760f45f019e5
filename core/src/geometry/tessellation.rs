//! The incrementally updated, domain-clipped Voronoi tessellation: one
//! interface over the triangulation backends.

use super::change::{KineticCounts, MoveCounts, MoveError, PreviewCells, Proposal};
use super::kinetic::KineticTessellation;
use super::polygon::Polygon;
use super::spade_tess::SpadeTessellation;
use super::vec2::Vec2;
use super::{CellGeometry, CellId};
use serde::{Deserialize, Serialize};

/// Which triangulation keeps a [`Tessellation`] up to date. Both give the
/// same cells (to rounding) for the same generators; they differ in speed
/// and in the bits of the last digits, so a run's results depend on the
/// choice.
/// A scenario names one (`monte_carlo.tessellation: spade | kinetic`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TessellationKind {
    /// spade's Delaunay triangulation: a vertex moved in place when a
    /// filtered test certifies that nothing changes, removed and
    /// re-inserted otherwise.
    #[default]
    Spade,
    /// Our own triangulation: in place, Lawson flips from a local stack, or
    /// removal and re-insertion, with exact predicates and an undo journal.
    Kinetic,
}

impl TessellationKind {
    /// Every kind, in the order of their names.
    pub const ALL: [TessellationKind; 2] = [TessellationKind::Spade, TessellationKind::Kinetic];

    /// The stable name (`spade`, `kinetic`).
    pub fn name(self) -> &'static str {
        match self {
            TessellationKind::Spade => "spade",
            TessellationKind::Kinetic => "kinetic",
        }
    }

    /// The kind of a name, if any.
    pub fn from_name(name: &str) -> Option<TessellationKind> {
        TessellationKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Domain-clipped Voronoi tessellation of a set of generators (µm), kept up
/// to date under moves, insertions and removals, with transactional
/// [`commit`](Tessellation::commit) / [`revert`](Tessellation::revert).
///
/// The cell of generator `i` is
///
/// ```math
/// C_i = D \cap \{\mathbf x : |\mathbf x - \mathbf p_i| \le |\mathbf x - \mathbf p_j|\ \forall j\},
/// ```
///
/// computed by clipping the domain `D` with the bisectors of the Delaunay
/// neighbours of `i` (see [`clip_cell`](super::clip_cell)).
///
/// Maps from id to cell data are `Vec`-indexed (memory grows with the
/// largest id ever used, 4 bytes per id), no hashing, so everything is
/// deterministic. It serialises (for checkpoints) with the triangulation as
/// it is, so a restored tessellation walks it in the same order and
/// computes bit-identical geometry.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tessellation {
    inner: Inner,
}

// One per engine, called on every proposal: not boxed, to save the
// pointer chase.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize, Deserialize)]
enum Inner {
    Spade(SpadeTessellation),
    Kinetic(KineticTessellation),
}

/// Calls the same method on whichever backend there is.
macro_rules! each {
    ($self:expr, $t:ident => $e:expr) => {
        match &$self.inner {
            Inner::Spade($t) => $e,
            Inner::Kinetic($t) => $e,
        }
    };
    (mut $self:expr, $t:ident => $e:expr) => {
        match &mut $self.inner {
            Inner::Spade($t) => $e,
            Inner::Kinetic($t) => $e,
        }
    };
}

impl Tessellation {
    /// Builds the tessellation of `generators` (id, position in µm) in
    /// `domain` with the default backend ([`TessellationKind::Spade`]). All
    /// positions must be finite, inside the closed domain and pairwise
    /// distinct; ids must be distinct (they may be sparse).
    pub fn new(domain: Polygon, generators: &[(CellId, Vec2)]) -> Result<Tessellation, MoveError> {
        Tessellation::with_kind(TessellationKind::default(), domain, generators)
    }

    /// [`Tessellation::new`] with the given backend.
    pub fn with_kind(
        kind: TessellationKind,
        domain: Polygon,
        generators: &[(CellId, Vec2)],
    ) -> Result<Tessellation, MoveError> {
        let inner = match kind {
            TessellationKind::Spade => Inner::Spade(SpadeTessellation::new(domain, generators)?),
            TessellationKind::Kinetic => Inner::Kinetic(KineticTessellation::new(domain, generators)?),
        };
        Ok(Tessellation { inner })
    }

    /// A tessellation around a kinetic backend (tests build broken ones).
    #[cfg(test)]
    pub(crate) fn from_kinetic(k: KineticTessellation) -> Tessellation {
        Tessellation {
            inner: Inner::Kinetic(k),
        }
    }

    /// Which backend this is.
    pub fn kind(&self) -> TessellationKind {
        match self.inner {
            Inner::Spade(_) => TessellationKind::Spade,
            Inner::Kinetic(_) => TessellationKind::Kinetic,
        }
    }

    /// How the moves of the kinetic backend went (in place, flipped,
    /// re-inserted; flips); `None` for spade.
    pub fn kinetic_counts(&self) -> Option<KineticCounts> {
        match &self.inner {
            Inner::Spade(_) => None,
            Inner::Kinetic(t) => Some(t.kinetic_counts()),
        }
    }

    /// Consistency of a deserialised tessellation (a checkpoint); no
    /// transaction may be open.
    pub fn validate(&self) -> Result<(), String> {
        each!(self, t => t.validate())
    }

    /// The domain polygon.
    pub fn domain(&self) -> &Polygon {
        each!(self, t => t.domain())
    }

    /// Number of live cells.
    pub fn len(&self) -> usize {
        each!(self, t => t.len())
    }

    /// Whether there are no cells.
    pub fn is_empty(&self) -> bool {
        each!(self, t => t.is_empty())
    }

    /// Whether `id` is a live cell.
    pub fn contains(&self, id: CellId) -> bool {
        each!(self, t => t.contains(id))
    }

    /// Generator position of `id` (µm), `None` if unknown.
    pub fn position(&self, id: CellId) -> Option<Vec2> {
        each!(self, t => t.position(id))
    }

    /// Live ids, ascending.
    pub fn ids(&self) -> &[CellId] {
        each!(self, t => t.ids())
    }

    /// The cached clipped Voronoi cell of `id`; always up to date.
    ///
    /// # Panics
    /// If `id` is not a live cell.
    pub fn geometry(&self, id: CellId) -> &CellGeometry {
        each!(self, t => t.geometry(id))
    }

    /// Delaunay neighbours of `id` (counter-clockwise around it), written into
    /// `out` after clearing it. Empty for an unknown id. For cocircular
    /// generators this may include neighbours sharing only a Voronoi vertex.
    pub fn neighbors(&self, id: CellId, out: &mut Vec<CellId>) {
        each!(self, t => t.neighbors(id, out))
    }

    /// Live cells whose geometry was recomputed by the changes since the last
    /// [`commit`](Self::commit) / [`revert`](Self::revert): ascending, without
    /// duplicates; removed cells are not listed. Every cell whose geometry
    /// changed is listed.
    pub fn affected(&self) -> &[CellId] {
        each!(self, t => t.affected())
    }

    /// Moves generators, in order (µm). Affected cells are the moved cells
    /// and their Delaunay neighbours before and after each move. Geometry is
    /// recomputed once at the end. On error nothing changed (moves already
    /// applied by this call are rolled back). Moves are applied in sequence,
    /// so a target equal to the current position of a cell moved later in the
    /// same call is [`MoveError::Coincident`].
    pub fn move_cells(&mut self, moves: &[(CellId, Vec2)]) -> Result<(), MoveError> {
        each!(mut self, t => t.move_cells(moves))
    }

    /// The single move of `id` to `p` (µm), decided before it is written
    /// where it can be. With the kinetic backend, a move certified in place
    /// in a convex domain whose changed polygons all come from the fast
    /// paths changes nothing: [`Proposal::Previewed`], the new polygons are
    /// in [`preview`](Self::preview), [`apply_preview`](Self::apply_preview)
    /// writes the move (committed at once), and any other change drops it.
    /// Otherwise (always with spade) the move is made as
    /// [`move_cells`](Self::move_cells) makes it: [`Proposal::Moved`], commit
    /// or revert. Either way the stored result is bit for bit the same.
    /// Errors, with nothing changed, as `move_cells` does.
    pub fn propose_move(&mut self, id: CellId, p: Vec2) -> Result<Proposal, MoveError> {
        match &mut self.inner {
            Inner::Spade(t) => t.move_cells(&[(id, p)]).map(|()| Proposal::Moved),
            Inner::Kinetic(t) => t.propose_move(id, p),
        }
    }

    /// The new polygons of the previewed move, ascending by id: the moved
    /// cell and every neighbour whose polygon changes (empty when no preview
    /// is held).
    pub fn preview(&self) -> PreviewCells<'_> {
        match &self.inner {
            Inner::Spade(_) => PreviewCells::none(),
            Inner::Kinetic(t) => t.preview(),
        }
    }

    /// Writes the previewed move, if one is held, and commits it.
    pub fn apply_preview(&mut self) {
        if let Inner::Kinetic(t) = &mut self.inner {
            t.apply_preview();
        }
    }

    /// How the moves made so far went (see [`MoveCounts`]).
    pub fn move_counts(&self) -> MoveCounts {
        each!(self, t => t.move_counts())
    }

    /// Adds a cell with generator at `pos` (µm). Affected: the new cell and its
    /// Delaunay neighbours.
    pub fn insert_cell(&mut self, id: CellId, pos: Vec2) -> Result<(), MoveError> {
        each!(mut self, t => t.insert_cell(id, pos))
    }

    /// Removes a cell. Affected: its former Delaunay neighbours.
    pub fn remove_cell(&mut self, id: CellId) -> Result<(), MoveError> {
        each!(mut self, t => t.remove_cell(id))
    }

    /// Accepts all changes since the last commit/revert; clears
    /// [`affected`](Self::affected).
    pub fn commit(&mut self) {
        each!(mut self, t => t.commit())
    }

    /// Undoes every change since the last commit. Afterwards positions, ids
    /// and every cached [`CellGeometry`] are bit-identical to the state at the
    /// last commit (saved copies are restored, nothing is recomputed). The
    /// Delaunay triangulation may differ in the choice of diagonals of
    /// cocircular generators.
    pub fn revert(&mut self) {
        each!(mut self, t => t.revert())
    }

    /// Replaces the domain (e.g. a moving wall) and recomputes every cell
    /// (all become affected). Part of the current transaction: `revert`
    /// restores the old domain. Errs, with nothing changed, if a generator
    /// would lie outside the new domain (the lowest such id is reported).
    pub fn set_domain(&mut self, domain: Polygon) -> Result<(), MoveError> {
        each!(mut self, t => t.set_domain(domain))
    }

    /// Re-triangulates from scratch and recomputes every cell (all become
    /// affected; `revert` restores the previous cached geometry).
    pub fn rebuild(&mut self) {
        each!(mut self, t => t.rebuild())
    }
}
