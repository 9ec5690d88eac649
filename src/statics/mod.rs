//! The static oracle: linear small-strain stiffness solve of a [`Model`](crate::model::Model) with
//! faer's sparse Cholesky factorisation, and periodic-cell homogenisation of the infinite lattices, and the sequentially linear analysis of a
//! bonded model with unilateral contacts (the rate-free static path of an IDT).
//!
//! Degrees of freedom per ball: `u_x`, `u_y` and — only when some contact has `k_s > 0` — the
//! rotation, carried as the arc length `a = R·ω` (m) so that every unknown has the unit of length
//! and the matrix stays well scaled for any radius. The reference state is stress-free: every
//! spring is at rest in the model's initial geometry.

mod assemble;
mod homogenise;
mod path;

pub use self::assemble::{Assembly, RotationDofs, StaticSolution, assemble, factor, gear_mode_pins, solve};
pub use self::homogenise::{Homogenised, homogenise};
pub use self::path::{PathBreak, PathEnd, PathEvent, PathPoint, PathResult, PathSpec, PathStop, sequentially_linear};
