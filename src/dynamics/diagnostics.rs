//! Diagnostics and energy: what a run reports besides its state — energy terms and their balance,
//! counters, bond-break and ejection records, the step's time profile, PFC's mean force ratio, the
//! blow-up checks and the state digest.

use serde::Serialize;

use super::simulation::Simulation;
use crate::error::{Error, Result};

/// Energy bookkeeping, J. Balance: `wall_work = strain + kinetic + damping + slip + break`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Energy {
    /// Elastic energy in contact and wall springs `Σ F_n²/2k_n + F_s²/2k_s`.
    pub strain_j: f64,
    /// Kinetic energy (translation + rotation) `½ v_{n−½}·M v_{n+½}` (the leapfrog-consistent form).
    pub kinetic_j: f64,
    /// Dissipated by local damping.
    pub damping_j: f64,
    /// Dissipated by Coulomb slip.
    pub slip_j: f64,
    /// Elastic energy released by bond breaks.
    pub break_j: f64,
    /// Work done by the walls on the balls.
    pub wall_work_j: f64,
    /// Kinetic energy carried off by ejected balls ([`Simulation::take_ejections`]).
    pub ejected_j: f64,
}

impl Energy {
    /// `wall_work − (strain + kinetic + damping + slip + break + ejected)`.
    pub fn imbalance_j(&self) -> f64 {
        self.wall_work_j
            - (self.strain_j + self.kinetic_j + self.damping_j + self.slip_j + self.break_j + self.ejected_j)
    }
}

/// Counters of what happened during the run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Counters {
    /// Steps taken.
    pub steps: u64,
    /// Cell-grid contact searches run.
    pub contact_searches: u64,
    /// Bonds broken in tension.
    pub tensile_breaks: u64,
    /// Bonds broken in shear.
    pub shear_breaks: u64,
    /// Step of the first bond break.
    pub first_break_step: Option<u64>,
    /// Balls ejected (see [`Simulation::take_ejections`]).
    pub ejected: u64,
    /// Times the step was reduced because contacts that formed during the run raised the
    /// critical step's stiffness bound above it (see [`Simulation::dt_s`]).
    pub dt_reductions: u64,
}

/// A ball that broke loose and left the domain: taken out of the simulation (see
/// [`Simulation::take_ejections`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EjectionRecord {
    /// Step at which it was found outside the domain.
    pub step: u64,
    /// Simulated time then, s.
    pub time_s: f64,
    /// Ball id (the model's).
    pub ball: u32,
    /// Where it was, m.
    pub x_m: f64,
    /// Where it was, m.
    pub y_m: f64,
    /// Its speed, m/s.
    pub speed_m_per_s: f64,
    /// Its kinetic energy (translation and rotation), J.
    pub kinetic_j: f64,
}

/// A bond that broke during a step (drained by the caller with [`Simulation::take_breaks`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BreakRecord {
    /// Step at which it broke (the step's index before it was counted).
    pub step: u64,
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Index into [`crate::model::Model::contacts`].
    pub origin: u32,
    /// Tensile or shear.
    pub mode: crate::contact::BondCheck,
    /// Trial normal force that broke it, N (tension positive).
    pub fn_n: f64,
    /// Trial shear force, N.
    pub fs_n: f64,
}

/// Wall-clock seconds spent in each phase of [`Simulation::step`] (machine-dependent).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StepProfile {
    /// Cell-grid contact searches (only when the Verlet skin is used up).
    pub search_s: f64,
    /// The kernel's fused pass: the ball–ball contacts (kinematics, the contact-bond law,
    /// breakage, slip) and, chunk by chunk as their balls complete, damping and integration.
    pub ball_contacts_s: f64,
    /// Ball–wall contacts and wall drives.
    pub walls_s: f64,
    /// After the fused pass: supports, break records and the step's bookkeeping (the
    /// integration itself is in [`StepProfile::ball_contacts_s`]).
    pub integrate_s: f64,
    /// Steps measured.
    pub steps: u64,
}

/// What the solver reports for a step (or a sample of the run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Balance {
    /// Mean |net force| over balls, N.
    pub mean_unbalanced_n: f64,
    /// Mean |contact force| over active (force-carrying) contacts, ball–ball and ball–wall, N.
    pub mean_contact_n: f64,
    /// Their ratio (PFC's mean force ratio).
    pub ratio: f64,
}

impl Simulation {
    /// Recompute the elastic energy of contacts and walls (O(contacts); call when sampling).
    pub fn update_strain_energy(&mut self) {
        let mut e = 0.0;
        let laws = &self.laws;
        self.for_each_contact(|c| {
            let law = &laws[c.law as usize];
            e += c.state.fn_n * c.state.fn_n / (2.0 * law.kn_n_per_m);
            if law.ks_n_per_m > 0.0 {
                e += c.state.fs_n * c.state.fs_n / (2.0 * law.ks_n_per_m);
            }
        });
        for l in &self.wall_links {
            let w = &self.walls[l.wall as usize];
            e += l.fn_n * l.fn_n / (2.0 * w.kn_n_per_m);
            if w.friction > 0.0 {
                e += l.fs_n * l.fs_n / (2.0 * w.ks_n_per_m);
            }
        }
        self.energy.strain_j = e;
    }

    /// PFC's mean force ratio at the current step (forces of the last [`Simulation::step`]).
    pub fn balance(&self) -> Balance {
        let n = self.bodies.len();
        let unb = self.kernel.unbalanced_sum_n;
        let (mut sum, mut count) = (0.0, 0usize);
        self.for_each_contact(|c| {
            let f = (c.state.fn_n * c.state.fn_n + c.state.fs_n * c.state.fs_n).sqrt();
            if f > 0.0 {
                sum += f;
                count += 1;
            }
        });
        for l in &self.wall_links {
            if l.fn_n != 0.0 {
                sum += l.fn_n.abs();
                count += 1;
            }
        }
        let mean_unbalanced_n = if n > 0 { unb / n as f64 } else { 0.0 };
        let mean_contact_n = if count > 0 { sum / count as f64 } else { 0.0 };
        let ratio = if mean_contact_n > 0.0 { mean_unbalanced_n / mean_contact_n } else { f64::INFINITY };
        Balance { mean_unbalanced_n, mean_contact_n, ratio }
    }

    /// Check the energy against blow-up: kinetic energy far above the work put in.
    pub fn check_energy(&self) -> Result<()> {
        let e = &self.energy;
        let budget = e.wall_work_j.abs() + e.strain_j + 1e-300;
        if !e.kinetic_j.is_finite() || e.kinetic_j > 10.0 * budget {
            return Err(Error::Unstable {
                step: self.counters.steps,
                quantity: format!("kinetic energy {:.4e} J against {:.4e} J of wall work", e.kinetic_j, e.wall_work_j),
                cause: format!(
                    "energy is growing: dt = {:.4e} s, dt_crit = {:.4e} s — lower [dem] dt_factor",
                    self.dt_s, self.dt_crit_s
                ),
            });
        }
        Ok(())
    }

    /// FNV-1a hash of the bits of the whole state (positions, velocities, rotations, contact
    /// forces and bond flags, in the model's order): equal digests mean bit-identical states.
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: u64| {
            for byte in v.to_le_bytes() {
                h ^= byte as u64;
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        let s = &self.state;
        for arr in [&s.x_m, &s.y_m, &s.vx_m_per_s, &s.vy_m_per_s, &s.omega_rad_per_s, &s.rotation_rad] {
            for &k in &self.rank {
                eat(arr[k as usize].to_bits());
            }
        }
        for c in self.contacts() {
            eat(((c.i as u64) << 32) | c.j as u64);
            eat(c.state.fn_n.to_bits());
            eat(c.state.fs_n.to_bits());
            eat(c.state.bonded as u64);
        }
        for w in &self.walls {
            eat(w.force_n[0].to_bits());
            eat(w.force_n[1].to_bits());
        }
        h
    }

    pub(super) fn unstable_nan(&self) -> Error {
        let s = &self.state;
        let bad = (0..self.bodies.len())
            .find(|&k| !(s.x_m[k].is_finite() && s.vx_m_per_s[k].is_finite() && s.vy_m_per_s[k].is_finite()))
            .map_or(0, |k| self.order[k]);
        Error::Unstable {
            step: self.counters.steps,
            quantity: format!("non-finite velocity or position of ball {bad}"),
            cause: format!(
                "numerical blow-up: dt = {:.4e} s against dt_crit = {:.4e} s, or non-finite input",
                self.dt_s, self.dt_crit_s
            ),
        }
    }
}
