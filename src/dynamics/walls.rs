//! Walls and their drives: the solver's rigid walls (lines or segments), how they move (prescribed
//! position, prescribed velocity, stress servo), and the ball–wall force pass, which applies the
//! pair laws of [`crate::contact::ball_line`] and [`crate::contact::ball_segment`](mod@crate::contact::ball_segment).

use serde::Serialize;

use super::simulation::Simulation;
use crate::contact::{wall_gap, wall_normal_force, wall_shear_force, wall_shear_increment};
use crate::error::{Error, Result};

/// A ball–wall contact. Initial contacts (`glued`, the model's bilateral wall contacts) are linear
/// springs that never break, exactly as in the static oracle; the others are compression-only.
/// On a wall with friction, a compressive contact also carries an incremental shear spring with
/// Coulomb slip (PFC's linear model, the wall taking the role of ball `i` without rotation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallLink {
    /// Wall index.
    pub wall: u32,
    /// Ball: the solver's index ([`Simulation::model_ball`] gives the model id).
    pub ball: u32,
    /// Initial (bilateral) contact.
    pub glued: bool,
    /// Normal force, N, tension positive.
    pub fn_n: f64,
    /// Shear force, N, along the contact tangent `t = (−n_y, n_x)` of the wall normal `n` (the
    /// ball–ball convention with the wall as `i`; zero on frictionless walls).
    pub fs_n: f64,
}

/// How a wall moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WallDrive {
    /// Its position is prescribed from outside ([`Simulation::set_wall_displacement`]; fixed when
    /// never called). The default.
    Position,
    /// It moves at a constant prescribed velocity, m/s ([`Simulation::set_wall_velocity`]).
    Velocity([f64; 2]),
    /// Its normal velocity is controlled to hold a normal stress ([`Simulation::set_servo`]).
    Servo(Servo),
}

/// A stress servo on a wall (PFC's servo). Every step, after the forces at `x_n`, the wall's
/// inward normal velocity is set to
///
/// `v_n = clamp(G·(σ_target − σ_measured), ±v_max)`, `G = gain_factor · A / (Σk_n · dt)`,
///
/// with `σ = −(F_wall·n)/A` the compressive normal stress on the wall (**compression positive**,
/// `F_wall` the balls' force on the wall, `n` its inward normal), `A` the loaded area and `Σk_n` the
/// summed stiffness of the wall's force-carrying contacts (recomputed every step). Why this gain:
/// with the balls held still, one step changes the wall stress by `Σk_n·v_n·dt/A =
/// gain_factor·(σ_target − σ_measured)`, so the stress error shrinks by the factor
/// `1 − gain_factor` per step: stable for `0 < gain_factor < 2`, without overshoot for `≤ 1`. The
/// compliance of the specimen behind the contacts only lowers the effective factor. The wall is
/// massless, so `v_max` bounds how hard it can hit the specimen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Servo {
    /// Target compressive normal stress σ*, Pa (compression positive, tension negative).
    pub target_stress_pa: f64,
    /// Loaded area `A` (wall length × thickness), m².
    pub area_m2: f64,
    /// Relaxation factor of the gain, `0 < gain_factor ≤ 1`.
    pub gain_factor: f64,
    /// Velocity cap, m/s (> 0).
    pub max_velocity_m_per_s: f64,
}

/// A rigid wall (line or segment) with a prescribed position, a prescribed velocity or a servo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallBody {
    /// Name.
    pub name: String,
    /// Current point of the line, m.
    pub point_m: [f64; 2],
    /// Initial point, m.
    pub initial_point_m: [f64; 2],
    /// Inward unit normal.
    pub normal: [f64; 2],
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m (used when `friction > 0`).
    pub ks_n_per_m: f64,
    /// Coulomb friction coefficient (0: frictionless).
    pub friction: f64,
    /// Force the balls exert on the wall at the current step, N.
    pub force_n: [f64; 2],
    /// End points of the segment at the start (`None`: an infinite line), m. The segment moves
    /// with the wall: its current ends are these plus `point_m − initial_point_m`.
    pub initial_segment_m: Option<[[f64; 2]; 2]>,
    /// How the wall moves.
    pub drive: WallDrive,
    /// Velocity of the wall over the last step, m/s (for a servo: the velocity it takes next).
    pub velocity_m_per_s: [f64; 2],
}

impl WallBody {
    /// The model's wall at its initial position, at rest, held in place ([`WallDrive::Position`]).
    pub fn from_model(w: &crate::model::Wall) -> Self {
        WallBody {
            name: w.name.clone(),
            point_m: w.point_m,
            initial_point_m: w.point_m,
            normal: w.normal,
            kn_n_per_m: w.kn_n_per_m,
            ks_n_per_m: w.ks_n_per_m,
            friction: w.friction,
            force_n: [0.0; 2],
            initial_segment_m: w.segment_m,
            drive: WallDrive::Position,
            velocity_m_per_s: [0.0; 2],
        }
    }

    /// Current end points of the segment (`None` for a line).
    pub fn segment_m(&self) -> Option<[[f64; 2]; 2]> {
        let o = [self.point_m[0] - self.initial_point_m[0], self.point_m[1] - self.initial_point_m[1]];
        self.initial_segment_m.map(|[a, b]| [[a[0] + o[0], a[1] + o[1]], [b[0] + o[0], b[1] + o[1]]])
    }

    /// Gap and unit normal (from the wall towards the ball) of a ball of radius `r` at `x`, see
    /// [`wall_gap`].
    pub fn gap(&self, x: [f64; 2], r: f64) -> (f64, [f64; 2]) {
        wall_gap(x, r, self.point_m, self.normal, self.segment_m())
    }

    /// Compressive normal stress on the wall over `area_m2`, Pa: `−(F·n)/A` (compression positive).
    pub fn normal_stress_pa(&self, area_m2: f64) -> f64 {
        -(self.force_n[0] * self.normal[0] + self.force_n[1] * self.normal[1]) / area_m2
    }
}

impl Simulation {
    /// Move wall `w` to `initial point + displacement_m` (applied at the next step). An error
    /// when the wall is driven by a velocity or a servo (a wall has one drive).
    pub fn set_wall_displacement(&mut self, w: usize, displacement_m: [f64; 2]) -> Result<()> {
        let dt = self.dt_s;
        let wall = self.wall_mut(w)?;
        if wall.drive != WallDrive::Position {
            return Err(Error::Invalid(format!(
                "wall '{}' has a prescribed velocity or a servo: its displacement cannot also be prescribed",
                wall.name
            )));
        }
        let p = [wall.initial_point_m[0] + displacement_m[0], wall.initial_point_m[1] + displacement_m[1]];
        if dt > 0.0 {
            wall.velocity_m_per_s = [(p[0] - wall.point_m[0]) / dt, (p[1] - wall.point_m[1]) / dt];
        }
        self.move_wall(w, p);
        Ok(())
    }

    /// Give wall `w` a constant prescribed velocity, m/s (from the next step on).
    pub fn set_wall_velocity(&mut self, w: usize, velocity_m_per_s: [f64; 2]) -> Result<()> {
        let wall = self.wall_mut(w)?;
        if !velocity_m_per_s.iter().all(|v| v.is_finite()) {
            return Err(Error::Invalid(format!("wall '{}': the prescribed velocity must be finite", wall.name)));
        }
        if matches!(wall.drive, WallDrive::Servo(_)) {
            return Err(Error::Invalid(format!(
                "wall '{}' has a servo: its velocity cannot also be prescribed",
                wall.name
            )));
        }
        wall.drive = WallDrive::Velocity(velocity_m_per_s);
        wall.velocity_m_per_s = velocity_m_per_s;
        self.any_driven = true;
        Ok(())
    }

    /// Put a stress servo on wall `w` (see [`Servo`] for the control law and its gain). An error
    /// naming the bad field when a parameter is out of range or the wall already has a prescribed
    /// velocity or servo.
    pub fn set_servo(&mut self, w: usize, servo: Servo) -> Result<()> {
        let wall = self.wall_mut(w)?;
        if wall.drive != WallDrive::Position {
            return Err(Error::Invalid(format!(
                "wall '{}' already has a prescribed velocity or a servo: a wall has one drive",
                wall.name
            )));
        }
        if !(servo.target_stress_pa.is_finite() && servo.target_stress_pa != 0.0) {
            return Err(Error::OutOfRange {
                field: "dem.servo_stress_pa".into(),
                value: servo.target_stress_pa,
                allowed: "finite and ≠ 0 (compression positive)".into(),
            });
        }
        for (field, v, allowed) in [
            ("servo.area_m2", servo.area_m2, "> 0"),
            ("dem.servo_gain_factor", servo.gain_factor, "0 < gain_factor ≤ 1"),
            ("dem.servo_max_velocity_m_per_s", servo.max_velocity_m_per_s, "> 0"),
        ] {
            if !(v.is_finite() && v > 0.0) || (field == "dem.servo_gain_factor" && v > 1.0) {
                return Err(Error::OutOfRange { field: field.into(), value: v, allowed: allowed.into() });
            }
        }
        wall.drive = WallDrive::Servo(servo);
        self.any_driven = true;
        Ok(())
    }

    fn wall_mut(&mut self, w: usize) -> Result<&mut WallBody> {
        let n = self.walls.len();
        self.walls
            .get_mut(w)
            .ok_or_else(|| Error::Invalid(format!("wall index {w} out of range (the model has {n} walls)")))
    }

    fn move_wall(&mut self, w: usize, p: [f64; 2]) {
        self.walls[w].point_m = p;
        let at = self.ws.wall_at_search_m[w];
        self.ws.wall_travel_m = self.ws.wall_travel_m.max(((p[0] - at[0]).powi(2) + (p[1] - at[1]).powi(2)).sqrt());
    }

    /// Velocity-driven and servo walls take their velocity for the next step (after the forces at
    /// `x_n`) and move by `v·dt`.
    pub(super) fn drive_walls(&mut self) {
        let dt = self.dt_s;
        for w in 0..self.walls.len() {
            let wall = &self.walls[w];
            let v = match wall.drive {
                WallDrive::Position => continue,
                WallDrive::Velocity(v) => v,
                WallDrive::Servo(sv) => {
                    let sigma = wall.normal_stress_pa(sv.area_m2);
                    let err = sv.target_stress_pa - sigma;
                    let k_sum: f64 = self
                        .wall_links
                        .iter()
                        .filter(|l| l.wall as usize == w && (l.glued || l.fn_n != 0.0))
                        .map(|_| wall.kn_n_per_m)
                        .sum();
                    let cap = sv.max_velocity_m_per_s;
                    let vn = if k_sum > 0.0 {
                        (sv.gain_factor * sv.area_m2 / (k_sum * dt) * err).clamp(-cap, cap)
                    } else {
                        cap * err.signum()
                    };
                    [vn * wall.normal[0], vn * wall.normal[1]]
                }
            };
            let p = [wall.point_m[0] + v[0] * dt, wall.point_m[1] + v[1] * dt];
            self.walls[w].velocity_m_per_s = v;
            self.move_wall(w, p);
        }
    }

    /// Ball–wall forces; wall forces and (trapezoidal) wall work.
    pub(super) fn wall_forces(&mut self) {
        let s = &mut self.state;
        let dt = self.dt_s;
        for wall in self.walls.iter_mut() {
            wall.force_n = [0.0; 2];
        }
        let mut slip_j = 0.0;
        for l in self.wall_links.iter_mut() {
            let wall = &mut self.walls[l.wall as usize];
            let k = l.ball as usize;
            let r = self.bodies.radius_m[k];
            let (gap, n) = wall.gap([s.x_m[k], s.y_m[k]], r);
            let f = wall_normal_force(wall.kn_n_per_m, l.glued, gap);
            l.fn_n = f;
            if wall.friction > 0.0 {
                // shear at the contact point: the wall is `i` (no rotation), the ball `j`
                let t = [-n[1], n[0]];
                let v = [s.vx_m_per_s[k], s.vy_m_per_s[k]];
                let ds = wall_shear_increment(v, s.omega_rad_per_s[k], r, wall.velocity_m_per_s, t, dt);
                let shear = wall_shear_force(wall.ks_n_per_m, wall.friction, f, l.fs_n, ds);
                l.fs_n = shear.fs_n;
                if let (true, Some(w)) = (self.track_energy, shear.slip_j) {
                    slip_j += w;
                }
                let fs = l.fs_n;
                s.fx_n[k] -= f * n[0] + fs * t[0];
                s.fy_n[k] -= f * n[1] + fs * t[1];
                s.moment_n_m[k] += r * fs;
                wall.force_n[0] += f * n[0] + fs * t[0];
                wall.force_n[1] += f * n[1] + fs * t[1];
                continue;
            }
            s.fx_n[k] -= f * n[0];
            s.fy_n[k] -= f * n[1];
            wall.force_n[0] += f * n[0];
            wall.force_n[1] += f * n[1];
        }
        self.energy.slip_j += slip_j;
        if self.track_energy {
            for (w, wall) in self.walls.iter().enumerate() {
                let (p0, f0) = (self.ws.prev_wall_point_m[w], self.ws.prev_wall_force_n[w]);
                let dp = [wall.point_m[0] - p0[0], wall.point_m[1] - p0[1]];
                self.energy.wall_work_j -=
                    0.5 * ((f0[0] + wall.force_n[0]) * dp[0] + (f0[1] + wall.force_n[1]) * dp[1]);
            }
        }
        for (w, wall) in self.walls.iter().enumerate() {
            self.ws.prev_wall_point_m[w] = wall.point_m;
            self.ws.prev_wall_force_n[w] = wall.force_n;
        }
    }
}

/// A wall's geometry: unit normal, and a segment of positive length on the wall's line.
pub(super) fn check_wall(k: usize, w: &crate::model::Wall) -> Result<()> {
    let n2 = w.normal[0] * w.normal[0] + w.normal[1] * w.normal[1];
    if (n2 - 1.0).abs() > 1e-12 || n2.is_nan() {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].normal ('{}')", w.name),
            value: n2.sqrt(),
            allowed: "a unit vector (|n| = 1 within 1e-12)".into(),
        });
    }
    if !(w.friction.is_finite() && w.friction >= 0.0 && w.ks_n_per_m.is_finite() && w.ks_n_per_m >= 0.0) {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].friction / ks_n_per_m ('{}')", w.name),
            value: w.friction,
            allowed: "finite values ≥ 0".into(),
        });
    }
    if w.friction > 0.0 && w.ks_n_per_m <= 0.0 {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].ks_n_per_m ('{}')", w.name),
            value: w.ks_n_per_m,
            allowed: "> 0 when the wall has friction (the shear spring carries the friction force)".into(),
        });
    }
    if let Some([a, b]) = w.segment_m {
        let e = [b[0] - a[0], b[1] - a[1]];
        let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
        let along = (e[0] * w.normal[0] + e[1] * w.normal[1]).abs();
        let off = ((a[0] - w.point_m[0]) * w.normal[0] + (a[1] - w.point_m[1]) * w.normal[1]).abs();
        if !(len.is_finite() && len > 0.0 && along <= 1e-9 * len && off <= 1e-9 * len) {
            return Err(Error::Invalid(format!(
                "walls[{k}].segment_m ('{}'): the end points must be distinct and lie on the wall line \
                 through point_m perpendicular to normal",
                w.name
            )));
        }
    }
    Ok(())
}
