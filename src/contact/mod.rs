//! Every pair law of the crate, as pure functions (state in, force or update out), one file per
//! pair kind. The explicit DEM ([`crate::dynamics`]), the static solvers ([`crate::statics`]) and
//! the clump relaxation ([`crate::specimen`]) all call these; none restates a law.
//!
//! | file | pair | law | used by |
//! |---|---|---|---|
//! | [`ball_ball`](mod@self::ball_ball) | ball–ball | PFC linear contact bond: springs, bond strengths, Coulomb slip | DEM (the kernel mirrors it lane by lane), statics |
//! | [`ball_line`](mod@self::ball_line) | ball–wall line | gap `(x − p)·m − R`; wall spring with friction | DEM, statics, IDT set-up |
//! | [`ball_segment`](mod@self::ball_segment) | ball–wall segment | gap and normal of a finite plate (end caps as points) | DEM, statics, IDT set-up |
//! | [`pebble`](mod@self::pebble) | pebble–pebble, pebble–container | frictionless penalty `k·δ` | clump relaxation |
//!
//! # Sign convention (used everywhere in the crate)
//! The one page of conventions is `spec/conventions.md`; this is its contact part.
//!
//! **Ball–ball** contact `(i, j)`: `n` is the unit vector **from `i` to `j`** and
//! `t = (−n_y, n_x)` (`n` turned 90° anticlockwise). The relative displacement of `j` with respect
//! to `i` at the contact point is `δ = (u_j − u_i) − (R_i·ω_i + R_j·ω_j)·t` (PFC's linear-model
//! convention); `δ_n = δ·n` is positive when the balls separate, `δ_s = δ·t`.
//!
//! Forces are **tension positive**: `F_n = k_n·g` (`g = |x_j − x_i| − R_i − R_j`, total form)
//! is positive when it pulls the balls together, negative in compression; `F_s ← F_s + k_s·Δδ_s`
//! (incremental). The force exerted **on `i` by `j`** is `F_n·n + F_s·t`; on `j` it is the
//! opposite; the moment on `i` is `R_i·F_s` and on `j` is `R_j·F_s` (both anticlockwise
//! positive). Bonded: tension allowed, no slip, breaks when `F_n > T_f` or `|F_s| > S_f`;
//! unbonded: only when `g ≤ 0`, slip at `|F_s| = μ·|F_n|` ([`update_linear_bond`]).
//!
//! **Ball–wall** (lines and segments): the wall has an inward unit normal `m`; the contact normal
//! `n` points from the wall towards the ball (`n = m` for a line), the wall playing ball `i`
//! without rotation. The gap is `g = (x − p)·m − R` for a line ([`ball_wall`], positive when the
//! ball is clear), the distance to the nearest point of the plate for a segment
//! ([`ball_segment`](fn@ball_segment)). The normal force is `F_n = k_n·g`, **tension positive** again (bilateral for
//! the model's initial contacts, compression-only for later ones, [`wall_normal_force`]). A wall
//! with `friction > 0` also carries an incremental shear spring `k_s` with Coulomb slip at
//! `μ·|F_n|` in compression ([`wall_shear_force`]); a wall with `friction = 0` (every box scene)
//! carries normal force only. The force on the wall is `F_n·n + F_s·t`.
//!
//! **Pebbles** (clump relaxation): a penalty `F = k·δ` on the overlap `δ ≥ 0`, frictionless,
//! reported as a push magnitude ([`pebble_pair`], [`pebble_container`]).

pub mod ball_ball;
pub mod ball_line;
pub mod ball_segment;
pub mod pebble;

pub use self::ball_ball::{
    BallBall, BondCheck, BondStrength, ContactEvent, ContactLaw, ContactState, ball_ball, break_factor, check_bond,
    update_linear_bond,
};
pub use self::ball_line::{WallShear, ball_wall, wall_normal_force, wall_shear_force, wall_shear_increment};
pub use self::ball_segment::{ball_segment, wall_gap};
pub use self::pebble::{PebblePush, pebble_container, pebble_pair};
