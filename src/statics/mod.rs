//! The static oracle: linear small-strain stiffness solve of a [`Model`](crate::model::Model) with
//! faer's sparse Cholesky factorisation, and periodic-cell homogenisation of the infinite lattices, and the sequentially linear analysis of a
//! bonded model with unilateral contacts (the rate-free static path of an IDT).
//!
//! Degrees of freedom per ball: `u_x`, `u_y` and — only when some contact has `k_s > 0` — the
//! rotation, carried as the arc length `a = R·ω` (m) so that every unknown has the unit of length
//! and the matrix stays well scaled for any radius. The reference state is stress-free: every
//! spring is at rest in the model's initial geometry.
//!
//! # Sequentially linear analysis
//! Sequentially linear analysis: the rate-free static path of a bonded model under a prescribed
//! wall displacement `δ`, with unilateral (compression-only) contacts, up to the first bond break
//! or beyond the peak.
//!
//! Between two events the model is linear in `δ`: with the contact statuses fixed, the balls'
//! displacements are affine, `u(δ) = u₀ + δ·u₁` (two solves with one factorisation; `u₀` carries
//! the initial gaps of the unilateral contacts). The next event is the smallest `δ` at which
//! - a bonded contact reaches its tensile (`F_n = T_f`) or shear (`|F_s| = S_f`) strength,
//! - an open unilateral contact closes (gap 0), or
//! - a closed one opens (force 0).
//!
//! At that `δ` the status changes and the model is re-solved *at the same `δ`*; bonds now
//! overstressed break one at a time (the most overstressed first), each followed by a re-solve,
//! and unilateral statuses are corrected likewise, until the state is consistent (a cascade at
//! fixed displacement: the quasi-static limit of a displacement-controlled test). Then the path
//! continues.
//!
//! Simplifications (stated once): small displacements (the geometry and contact frames are the
//! initial ones); a broken bond becomes a compression-only normal spring about its initial gap, with
//! no shear and no friction (the DEM keeps Coulomb friction); only the model's initial ball–ball
//! contacts exist (no contact forms between balls that were not neighbours); walls are rigid and
//! frictionless, their candidate contacts are the balls within `candidate_gap_m` of them at the
//! start (and the model's bilateral wall contacts, which never open). A specimen held only by frictionless walls has rigid-body modes across the loading axis:
//! they are removed by the model's supports ([`crate::model::Model::fixed`]), which both oracles
//! hold; the support reactions are reported.
//!
//! The sparsity pattern holds every candidate contact (inactive ones as explicit zeros), so the
//! symbolic Cholesky factorisation is computed once and each event costs one numeric one. Every
//! unknown also gets a spring to ground of `1e-12·k_n,min`, so that a fragment whose bonds have all
//! broken stays put instead of making the stiffness singular (its effect on the loaded structure is
//! of that relative size).
//!
//! # Compression-only contacts
//! [`solve`] reads every contact of the model as a linear spring pair about the initial geometry.
//! A model with unbonded ball–ball contacts or unilateral wall contacts has its small-strain
//! static answer from [`solve_unilateral`]: those contacts touch at the start and are
//! compression-only and frictionless (a normal spring `k_n·min(δ_n, 0)`, no shear), found by an
//! active-set iteration over [`solve`] (the energy is convex, so the answer does not depend on the
//! loading path).

mod assemble;
mod homogenise;
mod path;
mod unilateral;

pub use self::assemble::{Assembly, RotationDofs, StaticSolution, assemble, factor, gear_mode_pins, solve};
pub use self::homogenise::{Homogenised, homogenise};
pub use self::path::{PathBreak, PathEnd, PathEvent, PathPoint, PathResult, PathSpec, PathStop, sequentially_linear};
pub use self::unilateral::{UnilateralSolution, has_unilateral, solve_unilateral};
