//! Rigid bodies in the plane and the pieces of the explicit integrator they share with the balls:
//! Cundall local damping ([`local_damping`]) and the kick/drift updates of a body's velocity and
//! position. The ball integrator of [`super::Simulation`] is a kick of a full step followed by a
//! drift (the staggered central difference); the rigid-clump relaxation of the specimen expansion
//! ([`crate::specimen::ClumpDem`]) is kick–drift–kick (velocity Verlet), from the same functions.

use serde::{Deserialize, Serialize};

/// Cundall local damping of one degree of freedom: `F·(1 − α·sign(F·v))`, i.e. the force is
/// reduced by `α|F|` when it drives the motion and raised by `α|F|` when it opposes it (PFC, YADE's
/// `CundallNonViscousDamping`, LAMMPS `fix damping/cundall`). `v` is the velocity the force acts on.
#[inline(always)]
pub fn local_damping(force: f64, velocity: f64, alpha: f64) -> f64 {
    let p = force * velocity;
    force * (1.0 - alpha * (((p > 0.0) as i32 - (p < 0.0) as i32) as f64))
}

/// Kinematic state of a rigid body: centroid, orientation and their rates.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RigidState {
    /// Centroid position, m.
    pub pos_m: [f64; 2],
    /// Orientation, rad (anticlockwise positive).
    pub angle_rad: f64,
    /// Velocity, m/s.
    pub vel_m_per_s: [f64; 2],
    /// Angular velocity, rad/s.
    pub omega_rad_per_s: f64,
}

impl RigidState {
    /// At rest at `pos_m` with orientation `angle_rad`.
    pub fn at_rest(pos_m: [f64; 2], angle_rad: f64) -> Self {
        RigidState { pos_m, angle_rad, ..Default::default() }
    }

    /// Kick: `v ← v + dt·damped(F)/m`, `ω ← ω + dt·damped(τ)/J` with the force and torque
    /// `[F_x, F_y, τ]` (N, N, N·m) and local damping `alpha`.
    #[inline]
    pub fn kick(&mut self, force: [f64; 3], mass_kg: f64, inertia_kg_m2: f64, dt_s: f64, alpha: f64) {
        self.vel_m_per_s[0] += dt_s * local_damping(force[0], self.vel_m_per_s[0], alpha) / mass_kg;
        self.vel_m_per_s[1] += dt_s * local_damping(force[1], self.vel_m_per_s[1], alpha) / mass_kg;
        self.omega_rad_per_s += dt_s * local_damping(force[2], self.omega_rad_per_s, alpha) / inertia_kg_m2;
    }

    /// Drift: `x ← x + dt·v`, `θ ← θ + dt·ω`.
    #[inline]
    pub fn drift(&mut self, dt_s: f64) {
        self.pos_m[0] += dt_s * self.vel_m_per_s[0];
        self.pos_m[1] += dt_s * self.vel_m_per_s[1];
        self.angle_rad += dt_s * self.omega_rad_per_s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_damping_follows_the_sign_of_the_power() {
        // driving (F·v > 0): reduced by α|F|; opposing: raised; at rest: unchanged
        assert_eq!(local_damping(2.0, 1.0, 0.25), 1.5);
        assert_eq!(local_damping(-2.0, -1.0, 0.25), -1.5);
        assert_eq!(local_damping(2.0, -1.0, 0.25), 2.5);
        assert_eq!(local_damping(2.0, 0.0, 0.25), 2.0);
    }
}
