//! The explicit, deterministic DEM solver (issue 4): PFC-style staggered central-difference
//! integration (forces → velocities → positions, translation and rotation, velocities half a step
//! out of phase), the contact-bond law of [`crate::contact`], Cundall local damping, rigid walls
//! with prescribed positions, cell-grid contact detection behind a Verlet skin, energy bookkeeping
//! and stability checks.
//!
//! Walls (the lead's twin convention): the model's initial ball–wall contacts are linear
//! *bilateral* springs that never break (the static oracle treats them so: they carry tension in
//! confined tension); contacts with a wall that form later are compression-only. All wall contacts
//! are frictionless. Walls are infinite lines.
//!
//! Time step: the staggered central difference is stable for `ω_max·dt < 2`; local damping scales
//! the force at the highest mode by `1 + α`, so the limit is `ω_max·dt·√(1 + α) < 2`. We bound
//! `ω_max² ≤ λ_bound` by Gershgorin's theorem on the mass-scaled stiffness (summing each contact's
//! element rows), so `dt_crit = 2/√((1 + α)·λ_bound)` is *guaranteed* stable (≤ the true critical
//! step); `[dem] dt_s` above it is refused. It is recomputed whenever new contacts form.
//!
//! Single-threaded and deterministic by construction: fixed iteration orders (contacts sorted by
//! `(i, j)`), no hashing, no time-dependent decisions.

pub mod bench;
mod params;
mod search;
mod simulation;
mod state;
mod timestep;

pub use self::params::DemParams;
pub use self::simulation::{Balance, Contact, Counters, Energy, Simulation, WallBody, WallLink};
pub use self::state::{Bodies, State};
