//! Ball–line: a ball against a rigid wall line, and the spring law of every ball–wall contact
//! (lines and segments alike; a segment only changes the gap and the normal, see
//! [`super::ball_segment`](mod@super::ball_segment)). Signs: [module docs](super).
//!
//! The wall takes the role of ball `i` of the ball–ball convention (it does not rotate), the ball
//! the role of `j`: `n` points from the wall towards the ball, `t = (−n_y, n_x)`, and the force the
//! balls exert **on the wall** is `F_n·n + F_s·t` (on the ball it is the opposite; the moment on
//! the ball is `R·F_s`).
//!
//! - normal: `F_n = k_n·g` for an initial (*glued*, bilateral) contact, which carries tension and
//!   never breaks; `F_n = k_n·min(g, 0)` for a contact that formed later (compression only);
//! - shear (walls with `friction > 0` only): incremental `F_s ← F_s + k_s·Δδ_s`,
//!   `Δδ_s = ((v − v_wall)·t − R·ω)·dt`, capped at `μ·|F_n|` while `F_n < 0` (Coulomb slip), zero
//!   otherwise.

/// Gap between a ball (centre `x`, radius `r`) and a wall line through `point` with inward unit
/// normal `normal`: `g = (x − p)·m − r`, m (positive when the ball is clear of the wall).
#[inline]
pub fn ball_wall(x: [f64; 2], r: f64, point: [f64; 2], normal: [f64; 2]) -> f64 {
    (x[0] - point[0]) * normal[0] + (x[1] - point[1]) * normal[1] - r
}

/// Normal force of a ball–wall contact of gap `gap_m`, N, tension positive: `k_n·g` when the
/// contact is glued (bilateral) or pressed (`g < 0`), else zero.
#[inline]
pub fn wall_normal_force(kn_n_per_m: f64, glued: bool, gap_m: f64) -> f64 {
    if glued || gap_m < 0.0 { kn_n_per_m * gap_m } else { 0.0 }
}

/// Increment of the tangential relative displacement at the contact point over one step, m:
/// `Δδ_s = ((v − v_wall)·t − R·ω)·dt` (ball velocity `v`, angular velocity `ω`, radius `R`; the
/// wall does not rotate).
#[inline]
pub fn wall_shear_increment(
    velocity_m_per_s: [f64; 2],
    omega_rad_per_s: f64,
    radius_m: f64,
    wall_velocity_m_per_s: [f64; 2],
    tangent: [f64; 2],
    dt_s: f64,
) -> f64 {
    let (v, wv, t) = (velocity_m_per_s, wall_velocity_m_per_s, tangent);
    ((v[0] - wv[0]) * t[0] + (v[1] - wv[1]) * t[1] - radius_m * omega_rad_per_s) * dt_s
}

/// The shear force of a frictional ball–wall contact after one step, and the work dissipated by
/// slip in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallShear {
    /// New shear force `F_s`, N.
    pub fs_n: f64,
    /// Work of the capped force over the slip, `μ|F_n|·(|F_s^trial| − μ|F_n|)/k_s`, J, when the
    /// contact slipped (as the kernel books the ball–ball slip work).
    pub slip_j: Option<f64>,
}

/// One shear update of a frictional ball–wall contact: trial `F_s + k_s·Δδ_s`, capped at
/// `μ·|F_n|` (Coulomb) while the contact is in compression (`F_n < 0`); zero otherwise.
#[inline]
pub fn wall_shear_force(ks_n_per_m: f64, friction: f64, fn_n: f64, fs_n: f64, shear_increment_m: f64) -> WallShear {
    if fn_n < 0.0 {
        let trial = fs_n + ks_n_per_m * shear_increment_m;
        let cap = friction * -fn_n;
        if trial.abs() > cap {
            WallShear { fs_n: cap.copysign(trial), slip_j: Some(cap * (trial.abs() - cap) / ks_n_per_m) }
        } else {
            WallShear { fs_n: trial, slip_j: None }
        }
    } else {
        WallShear { fs_n: 0.0, slip_j: None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gap_is_signed_distance_minus_radius() {
        assert_eq!(ball_wall([0.0, 3.0], 1.0, [0.0, 0.0], [0.0, 1.0]), 2.0);
        assert_eq!(ball_wall([0.0, 0.5], 1.0, [0.0, 0.0], [0.0, 1.0]), -0.5);
    }

    #[test]
    fn normal_force_is_bilateral_only_when_glued() {
        assert_eq!(wall_normal_force(100.0, true, 0.01), 1.0);
        assert_eq!(wall_normal_force(100.0, false, 0.01), 0.0);
        assert_eq!(wall_normal_force(100.0, false, -0.01), -1.0);
    }

    #[test]
    fn shear_slips_at_mu_fn_in_compression_only() {
        // |F_n| = 2 N, μ = 0.5: cap 1 N; trial 0.3 + 10·0.2 = 2.3 N slips to 1 N
        let s = wall_shear_force(10.0, 0.5, -2.0, 0.3, 0.2);
        assert_eq!(s.fs_n, 1.0);
        // work of the cap over the slip: 1 N · (2.3 − 1) N / 10 N/m
        assert!((s.slip_j.unwrap() - 0.13).abs() < 1e-15);
        let s = wall_shear_force(10.0, 0.5, -2.0, 0.3, -0.01);
        assert_eq!((s.fs_n, s.slip_j), (0.3 - 0.1, None));
        assert_eq!(wall_shear_force(10.0, 0.5, 0.0, 0.3, 0.2), WallShear { fs_n: 0.0, slip_j: None });
    }

    #[test]
    fn shear_increment_of_a_rolling_ball_is_zero() {
        // the ball rolls along a floor (normal +y, tangent −x): v = −R·ω along t cancels
        let t = [-1.0, 0.0];
        assert_eq!(wall_shear_increment([-2.0, 0.0], 2.0, 1.0, [0.0, 0.0], t, 0.1), 0.0);
        assert_eq!(wall_shear_increment([-2.0, 0.0], 0.0, 1.0, [0.0, 0.0], t, 0.1), 0.2);
    }
}
