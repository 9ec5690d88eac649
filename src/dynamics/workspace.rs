//! The step's private workspace: buffers of the neighbour search, reused so that a step allocates
//! nothing, and the bookkeeping the Verlet criterion and the wall work need between steps.

use super::search::Grid;
use super::simulation::Contact;
use super::walls::WallBody;

/// Buffers and between-step bookkeeping of [`super::Simulation::step`].
#[derive(Debug, Clone)]
pub(super) struct Workspace {
    /// The cell grid's buffers.
    pub(super) grid: Grid,
    /// Candidate pairs of the last search.
    pub(super) pairs: Vec<(u32, u32)>,
    /// The current contacts in canonical order while a search merges (before the first search:
    /// the model's contacts).
    pub(super) scratch: Vec<Contact>,
    /// The contacts the last search kept, in canonical `(i, j)` order (the layout's order).
    pub(super) merged: Vec<Contact>,
    /// Largest ball travel since the last search, m.
    pub(super) travel_m: f64,
    /// Largest wall travel since the last search, m.
    pub(super) wall_travel_m: f64,
    /// Wall points at the last search, m.
    pub(super) wall_at_search_m: Vec<[f64; 2]>,
    /// Wall forces of the previous step, N (trapezoidal wall work).
    pub(super) prev_wall_force_n: Vec<[f64; 2]>,
    /// Wall points of the previous step, m.
    pub(super) prev_wall_point_m: Vec<[f64; 2]>,
}

impl Workspace {
    /// Empty buffers for `walls`, with the model's `contacts` waiting for the first search.
    pub(super) fn new(walls: &[WallBody], contacts: Vec<Contact>) -> Self {
        Workspace {
            grid: Grid::default(),
            pairs: Vec::new(),
            scratch: contacts,
            merged: Vec::new(),
            travel_m: 0.0,
            wall_travel_m: 0.0,
            wall_at_search_m: walls.iter().map(|w| w.point_m).collect(),
            prev_wall_force_n: vec![[0.0; 2]; walls.len()],
            prev_wall_point_m: walls.iter().map(|w| w.point_m).collect(),
        }
    }
}
