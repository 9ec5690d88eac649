//! The explicit, deterministic DEM solver (issue 4): PFC-style staggered central-difference
//! integration (forces → velocities → positions, translation and rotation, velocities half a step
//! out of phase), the ball–ball contact-bond law of [`crate::contact::ball_ball`](mod@crate::contact::ball_ball), Cundall local damping, rigid walls
//! (lines or finite segments) with prescribed positions or velocities or a stress servo, cell-grid contact detection behind a Verlet skin, energy bookkeeping
//! and stability checks.
//!
//! Walls (the lead's twin convention): the model's initial ball–wall contacts are linear
//! *bilateral* springs that never break (the static oracle treats them so: they carry tension in
//! confined tension); contacts with a wall that form later are compression-only. A wall with
//! `friction > 0` also carries a shear spring with Coulomb slip (DEM only; every box scene's walls
//! are frictionless). The laws are [`crate::contact::ball_line`] and
//! [`crate::contact::ball_segment`](mod@crate::contact::ball_segment): walls are infinite lines unless the model gives a segment
//! (then the end caps act as points, see [`wall_gap`]); a wall moves by prescribed position,
//! prescribed velocity or a stress servo ([`Servo`]).
//!
//! Time step: the staggered central difference is stable for `ω_max·dt < 2`; local damping scales
//! the force at the highest mode by `1 + α`, so the limit is `ω_max·dt·√(1 + α) < 2`. We bound
//! `ω_max² ≤ λ_bound` by Gershgorin's theorem on the mass-scaled stiffness (summing each contact's
//! element rows), so `dt_crit = 2/√((1 + α)·λ_bound)` is *guaranteed* stable (≤ the true critical
//! step); `[dem] dt_s` above it is refused. It is recomputed whenever new contacts form.
//!
//! # Files, one job each
//! | file | job |
//! |---|---|
//! | `simulation.rs` | [`Simulation`]: set-up and renumbering, the step, queries and accessors (it composes the others) |
//! | `walls.rs` | [`WallBody`], [`WallLink`], drives ([`WallDrive`], [`Servo`]) and the ball–wall force pass |
//! | `diagnostics.rs` | [`Energy`], [`Counters`], [`Balance`], break and ejection records, [`StepProfile`], blow-up checks, [`Simulation::digest`] |
//! | `search.rs` | the neighbour search: cell grid ([`CellGrid`]), the Verlet list merge, wall candidates, ejection |
//! | `timestep.rs` | [`critical_step`] (the free function `lab` uses) and the step reduction |
//! | `workspace.rs` | the step's private buffers and between-step bookkeeping |
//! | `kernel/` | the fused force–integrate pass, SIMD lanes of the ball–ball law |
//! | `state.rs`, `params.rs`, `rigid.rs`, `bench.rs` | ball arrays, [`DemParams`], rigid bodies of the clump DEM, benchmarks |
//!
//! Single-threaded and deterministic by construction: fixed iteration orders (contacts sorted by
//! `(i, j)`), no hashing, no time-dependent decisions.
//!
//! # Performance
//! A step is three passes: clear the force arrays, the contact loop (forces, scattered to `j`
//! and accumulated in registers for the run of equal `i`), and the integrator. The contact loop
//! goes in blocks of 64 contacts: first the geometry of the block (`d = √(dx² + dy²)`, `n = d·(1/d)`),
//! then the law. All of it is scalar `f64` with plain IEEE operations in a fixed order, so the
//! result does not depend on the CPU (no runtime feature dispatch, no fused multiply–add).
//! Measured with `hcpdem bench-dem --balls 100000 --steps 300` (99,960 balls, 298,613 bonds) on a
//! shared 2-core AMD EPYC box (load ≈ 3.4): about 1.5e7 ball-steps per CPU-second, 70 % in the
//! contact loop, 22 % in the integrator. On this machine the kernel is largely memory-bound once
//! the model exceeds the caches: a 5,000-ball lattice (cache-resident) runs at about 1.8e7; each
//! step streams the 40-byte [`Contact`]s in and out (≈ 24 MB for 100k balls) and the nine ball
//! arrays twice.

pub mod bench;
mod diagnostics;
mod kernel;
mod params;
mod rigid;
mod search;
mod simulation;
mod state;
mod timestep;
mod walls;
mod workspace;

pub use self::diagnostics::{Balance, BreakRecord, Counters, EjectionRecord, Energy, StepProfile};
pub use self::kernel::{MemoryFigures, SimdPath};
pub use self::params::DemParams;
pub use self::rigid::{RigidState, local_damping};
pub use self::search::CellGrid;
pub use self::simulation::{Contact, Simulation};
pub use self::state::{Bodies, State};
pub use self::timestep::{MIN_DT_REDUCTION, critical_step};
pub use self::walls::{Servo, WallBody, WallDrive, WallLink};
pub use crate::contact::wall_gap;
