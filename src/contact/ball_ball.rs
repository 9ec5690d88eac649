//! Ball–ball: the PFC linear contact-bond law (normal and shear springs, bond strengths, Coulomb
//! slip) and the kinematics of a ball pair. Signs: [module docs](super).
//!
//! The scalar law [`update_linear_bond`] is the reference: the explicit DEM's kernel
//! (`dynamics::kernel`) runs the same IEEE operations lane by lane, the static solvers use
//! [`ball_ball`] for the contact frame and [`break_factor`] / [`check_bond`] for the strengths.

use serde::{Deserialize, Serialize};

/// Strengths of a PFC contact bond (as forces, N).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BondStrength {
    /// Tensile strength `T_f`, N (> 0).
    pub tensile_n: f64,
    /// Shear strength `S_f`, N (> 0).
    pub shear_n: f64,
}

/// The parameters of one contact law (linear springs, optional bond, friction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Normal stiffness `k_n`, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness `k_s`, N/m.
    pub ks_n_per_m: f64,
    /// Coulomb friction coefficient μ of the unbonded contact (dimensionless, ≥ 0).
    pub friction: f64,
    /// Contact bond installed at the start, if any.
    pub bond: Option<BondStrength>,
}

/// Geometry of a ball–ball contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallBall {
    /// Unit normal from `i` to `j`.
    pub normal: [f64; 2],
    /// Unit tangent `(−n_y, n_x)`.
    pub tangent: [f64; 2],
    /// Gap `|x_j − x_i| − R_i − R_j`, m (negative = overlap).
    pub gap_m: f64,
    /// Centre distance, m.
    pub distance_m: f64,
}

/// Kinematics of the contact between ball `i` at `(xi, yi)` with radius `ri` and ball `j`.
/// Returns `None` when the centres coincide (no normal can be defined).
#[inline]
pub fn ball_ball(xi: f64, yi: f64, ri: f64, xj: f64, yj: f64, rj: f64) -> Option<BallBall> {
    let (dx, dy) = (xj - xi, yj - yi);
    let distance_m = (dx * dx + dy * dy).sqrt();
    if distance_m.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let normal = [dx / distance_m, dy / distance_m];
    Some(BallBall { normal, tangent: [-normal[1], normal[0]], gap_m: distance_m - ri - rj, distance_m })
}

/// How a bond responds to a pair of forces (tension-positive normal force, shear force).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BondCheck {
    /// Within both strengths.
    Intact,
    /// `F_n > T_f`.
    TensileBreak,
    /// `|F_s| > S_f` (checked after the tensile criterion).
    ShearBreak,
}

/// PFC contact-bond strength test: tension first, then shear.
#[inline]
pub fn check_bond(fn_tension_n: f64, fs_n: f64, bond: &BondStrength) -> BondCheck {
    if fn_tension_n > bond.tensile_n {
        BondCheck::TensileBreak
    } else if fs_n.abs() > bond.shear_n {
        BondCheck::ShearBreak
    } else {
        BondCheck::Intact
    }
}

/// Under proportional (linear) loading, the factor λ ≥ 0 by which the forces `(F_n, F_s)` can be
/// scaled before the bond reaches its strength, and which criterion is met first. Compression never
/// breaks a bond in tension; `f64::INFINITY` when neither force grows towards a strength.
pub fn break_factor(fn_tension_n: f64, fs_n: f64, bond: &BondStrength) -> (f64, BondCheck) {
    let tensile = if fn_tension_n > 0.0 { bond.tensile_n / fn_tension_n } else { f64::INFINITY };
    let shear = if fs_n != 0.0 { bond.shear_n / fs_n.abs() } else { f64::INFINITY };
    if tensile <= shear {
        (tensile, if tensile.is_finite() { BondCheck::TensileBreak } else { BondCheck::Intact })
    } else {
        (shear, BondCheck::ShearBreak)
    }
}

/// State of one ball–ball contact carried between time steps.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactState {
    /// Normal force, N, tension positive.
    pub fn_n: f64,
    /// Shear force, N, along the current tangent.
    pub fs_n: f64,
    /// Bond intact.
    pub bonded: bool,
}

/// What happened to a contact during one force update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactEvent {
    /// Ordinary update (bonded or touching).
    None,
    /// Unbonded and not touching: both forces zero.
    Separated,
    /// Unbonded, sliding at `|F_s| = μ·|F_n|`.
    Slip,
    /// The bond broke in tension this step (forces now zero).
    TensileBreak,
    /// The bond broke in shear this step.
    ShearBreak,
}

/// One force update of the PFC linear contact-bond law (see the module docs for signs).
///
/// `gap_m` is the current gap (total-form normal force `F_n = k_n·gap`), `shear_increment_m` the
/// increment of the relative tangential displacement at the contact point in this step
/// (incremental shear force `F_s ← F_s + k_s·Δδ_s`, held in the current contact frame). Returns the
/// event; the dissipated slip work is left to the caller (it knows `Δδ_s`).
///
/// - bonded: tension allowed; no slip; `F_n > T_f` breaks the bond and zeroes both forces;
///   `|F_s| > S_f` breaks it and keeps the forces only in compression, with `|F_s|` capped at
///   `μ·|F_n|`;
/// - unbonded: active only when `gap ≤ 0`; no tension; slip at `μ·|F_n|`.
#[inline]
pub fn update_linear_bond(
    law: &ContactLaw,
    state: &mut ContactState,
    gap_m: f64,
    shear_increment_m: f64,
) -> ContactEvent {
    if !state.bonded && gap_m > 0.0 {
        state.fn_n = 0.0;
        state.fs_n = 0.0;
        return ContactEvent::Separated;
    }
    state.fn_n = law.kn_n_per_m * gap_m;
    state.fs_n += law.ks_n_per_m * shear_increment_m;
    if state.bonded {
        let bond = law.bond.unwrap_or(BondStrength { tensile_n: f64::INFINITY, shear_n: f64::INFINITY });
        match check_bond(state.fn_n, state.fs_n, &bond) {
            BondCheck::Intact => ContactEvent::None,
            BondCheck::TensileBreak => {
                state.bonded = false;
                state.fn_n = 0.0;
                state.fs_n = 0.0;
                ContactEvent::TensileBreak
            }
            BondCheck::ShearBreak => {
                state.bonded = false;
                if state.fn_n < 0.0 {
                    let cap = law.friction * -state.fn_n;
                    if state.fs_n.abs() > cap {
                        state.fs_n = cap.copysign(state.fs_n);
                    }
                } else {
                    state.fn_n = 0.0;
                    state.fs_n = 0.0;
                }
                ContactEvent::ShearBreak
            }
        }
    } else {
        let cap = law.friction * -state.fn_n;
        if state.fs_n.abs() > cap {
            state.fs_n = cap.copysign(state.fs_n);
            ContactEvent::Slip
        } else {
            ContactEvent::None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAW: ContactLaw = ContactLaw {
        kn_n_per_m: 100.0,
        ks_n_per_m: 50.0,
        friction: 0.5,
        bond: Some(BondStrength { tensile_n: 1.0, shear_n: 2.0 }),
    };

    #[test]
    fn bonded_contact_carries_tension_until_strength() {
        let mut s = ContactState { bonded: true, ..Default::default() };
        assert_eq!(update_linear_bond(&LAW, &mut s, 0.009, 0.0), ContactEvent::None);
        assert!((s.fn_n - 0.9).abs() < 1e-12);
        assert_eq!(update_linear_bond(&LAW, &mut s, 0.011, 0.0), ContactEvent::TensileBreak);
        assert_eq!((s.fn_n, s.fs_n, s.bonded), (0.0, 0.0, false));
        // now unbonded and separated: no force at all
        assert_eq!(update_linear_bond(&LAW, &mut s, 0.001, 0.0), ContactEvent::Separated);
    }

    #[test]
    fn shear_break_in_compression_keeps_capped_friction() {
        let mut s = ContactState { bonded: true, ..Default::default() };
        // compression 3 N (gap −0.03 m), shear increment → 2.5 N > S_f = 2
        assert_eq!(update_linear_bond(&LAW, &mut s, -0.03, 0.05), ContactEvent::ShearBreak);
        assert!(!s.bonded);
        assert!((s.fn_n + 3.0).abs() < 1e-12);
        assert!((s.fs_n - 1.5).abs() < 1e-12, "capped at μ·|Fn| = 1.5, got {}", s.fs_n);
    }

    #[test]
    fn shear_break_in_tension_drops_forces() {
        let mut s = ContactState { bonded: true, ..Default::default() };
        assert_eq!(update_linear_bond(&LAW, &mut s, 0.005, 0.05), ContactEvent::ShearBreak);
        assert_eq!((s.fn_n, s.fs_n), (0.0, 0.0));
    }

    #[test]
    fn unbonded_slips_at_mu_fn() {
        let mut s = ContactState::default();
        assert_eq!(update_linear_bond(&LAW, &mut s, -0.01, 0.01), ContactEvent::None);
        assert!((s.fs_n - 0.5).abs() < 1e-12);
        assert_eq!(update_linear_bond(&LAW, &mut s, -0.01, 0.01), ContactEvent::Slip);
        assert!((s.fs_n - 0.5).abs() < 1e-12);
    }

    #[test]
    fn break_factor_picks_the_first_criterion() {
        let b = BondStrength { tensile_n: 1.0, shear_n: 2.0 };
        assert_eq!(break_factor(0.5, 0.1, &b), (2.0, BondCheck::TensileBreak));
        assert_eq!(break_factor(-0.5, 1.0, &b), (2.0, BondCheck::ShearBreak));
        assert_eq!(break_factor(0.1, 1.0, &b), (2.0, BondCheck::ShearBreak));
        assert_eq!(break_factor(0.4, 0.1, &b), (2.5, BondCheck::TensileBreak));
        assert!(break_factor(-1.0, 0.0, &b).0.is_infinite());
    }

    #[test]
    fn kinematics_sign_convention() {
        let c = ball_ball(0.0, 0.0, 1.0, 2.0, 0.0, 1.0).unwrap();
        assert_eq!(c.normal, [1.0, 0.0]);
        assert_eq!(c.tangent, [0.0, 1.0]);
        assert_eq!(c.gap_m, 0.0);
        assert!(ball_ball(1.0, 1.0, 1.0, 1.0, 1.0, 1.0).is_none());
    }
}
