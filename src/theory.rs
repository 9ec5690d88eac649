//! Closed forms: one function per equation of the paper (each doc names its ID in
//! `spec/equations.md`) and the exact elasticity of the regular lattices they should agree with.
//!
//! All moduli are 3D-equivalent stresses for a 2D model of thickness `t`: a lattice of springs
//! `k_n`, `k_s` (N/m) gives moduli in Pa once divided by `t` (m). The paper sets `t = 1` and drops
//! it; the functions here take `thickness_m` explicitly (pass 1.0 to reproduce the paper).

use serde::{Deserialize, Serialize};

use crate::lattice::LatticeKind;
use crate::portable;

const SQRT3: f64 = 1.732_050_807_568_877_2;

/// Contact stiffness of the paper's validation models (Secs. 2.1.3, 2.2.3), N/m.
pub const PAPER_KN_N_PER_M: f64 = 1.0e5;
/// Ball radius of the paper's validation models (Sec. 2.3.3), m.
pub const PAPER_RADIUS_M: f64 = 0.01;

// ---------------------------------------------------------------- the paper's equations

/// `EQ05` — Paper Eq. (5): $E = \frac{L}{S}k_n$ with `L` the contact length and `S` the
/// contact-plane area (per unit thickness; `S = 2R·t`).
pub fn eq05_modulus_from_unit(kn_n_per_m: f64, length_m: f64, area_m2: f64) -> f64 {
    length_m / area_m2 * kn_n_per_m
}

/// `EQ06` — Paper Eq. (6): SCC modulus $E = k_n$ (here $k_n/t$, Pa).
pub fn eq06_scc_modulus_pa(kn_n_per_m: f64, thickness_m: f64) -> f64 {
    kn_n_per_m / thickness_m
}

/// `EQ10` — Paper Eq. (10): vertical force of the HCP truss unit,
/// $F = 2\cos^2\theta\,k_n\,\delta$ ($= \tfrac32 k_n\delta$ at θ = 30°), N.
pub fn eq10_hcp_truss_force_n(kn_n_per_m: f64, delta_m: f64, theta_rad: f64) -> f64 {
    2.0 * portable::cos(theta_rad).powi(2) * kn_n_per_m * delta_m
}

/// `EQ12` — Paper Eq. (12): HCP "modulus" $E = \frac{3\sqrt3}{4}k_n$ (here divided by `t`), Pa.
/// It is the constrained (uniaxial-strain) modulus of the triangular lattice with `k_s = 0`,
/// not its Young's modulus (see `spec/equations.md#EQ12`).
pub fn eq12_hcp_modulus_pa(kn_n_per_m: f64, thickness_m: f64) -> f64 {
    3.0 * SQRT3 / 4.0 * kn_n_per_m / thickness_m
}

/// `EQ16` — Paper Eq. (16): vertical force of the bonded HCP unit,
/// $F = 2(k_n\cos^2\theta + k_s\sin^2\theta)\delta$, N.
pub fn eq16_hcp_bonded_force_n(kn_n_per_m: f64, ks_n_per_m: f64, delta_m: f64, theta_rad: f64) -> f64 {
    2.0 * (kn_n_per_m * portable::cos(theta_rad).powi(2) + ks_n_per_m * portable::sin(theta_rad).powi(2)) * delta_m
}

/// `EQ17` — Paper Eq. (17) and Table 2's `E` row:
/// $E = \frac{3\sqrt3}{4}k_n + \frac{\sqrt3}{4}k_s$ (here divided by `t`), Pa. The constrained
/// modulus $\lambda + 2\mu$ of the triangular lattice, not its Young's modulus.
pub fn eq17_hcp_bonded_modulus_pa(kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> f64 {
    (3.0 * SQRT3 / 4.0 * kn_n_per_m + SQRT3 / 4.0 * ks_n_per_m) / thickness_m
}

/// `EQ19` — Paper Eqs. (18)–(19): SCC tensile strength $T_\sigma = \frac{T_F}{2Rt}$, Pa.
pub fn eq19_scc_tensile_strength_pa(tensile_force_n: f64, radius_m: f64, thickness_m: f64) -> f64 {
    tensile_force_n / (2.0 * radius_m * thickness_m)
}

/// `EQ20` — Paper Eq. (20) as printed: $T_F = 2T_\sigma\cos\theta = \sqrt3 T_\sigma$ (a force
/// equated to a stress, its two sides swapped: see [`eq20s_hcp_tensile_strength_swapped_pa`]).
pub fn eq20_hcp_bond_force_as_printed(tensile_stress_pa: f64) -> f64 {
    SQRT3 * tensile_stress_pa
}

/// `EQ21` — Paper Eq. (21): HCP tensile strength $T_\sigma = \frac{\sqrt3 T_F}{2Rt}$, Pa.
/// Exact for confined tension of the lattice with `k_s = 0` (see [`confined_first_break_stress_pa`]).
pub fn eq21_hcp_tensile_strength_pa(tensile_force_n: f64, radius_m: f64, thickness_m: f64) -> f64 {
    SQRT3 * tensile_force_n / (2.0 * radius_m * thickness_m)
}

/// `EQ22` — Paper Eq. (22) as printed: the interface stiffness as two springs in series,
/// $\frac1{k_n} = \frac1{k_{n1}} + \frac1{k_{n2}}$, N/m.
pub fn eq22_interface_series(k1_n_per_m: f64, k2_n_per_m: f64) -> f64 {
    k1_n_per_m * k2_n_per_m / (k1_n_per_m + k2_n_per_m)
}

/// `EQ22T` — The interface rule that reproduces Table 2: the harmonic mean
/// $k = \frac{2k_1k_2}{k_1+k_2}$ (two half-contacts of stiffness `2k₁` and `2k₂` in series;
/// a contact between equal phases keeps its own stiffness), N/m.
pub fn eq22_interface_harmonic(k1_n_per_m: f64, k2_n_per_m: f64) -> f64 {
    2.0 * k1_n_per_m * k2_n_per_m / (k1_n_per_m + k2_n_per_m)
}

/// `EQ23` — the anisotropy formula of Paper Sec. 2.4, as printed:
/// $E(\varphi) = \frac{\sin\varphi}{\sin\theta}|i|k_n + \left(\cos\varphi - \frac{\sin\varphi}{\sin\theta}\cos\theta\right)|j|k_s$
/// with θ = 30°, |i| = 2√3/3, |j| = 3√3/4, for φ in 0–30° (here divided by `t`), Pa.
pub fn eq23_paper_anisotropy_pa(phi_rad: f64, kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> f64 {
    let theta = std::f64::consts::FRAC_PI_6;
    let (i_const, j_const) = (2.0 * SQRT3 / 3.0, 3.0 * SQRT3 / 4.0);
    let a = portable::sin(phi_rad) / portable::sin(theta);
    (a * i_const * kn_n_per_m + (portable::cos(phi_rad) - a * portable::cos(theta)) * j_const * ks_n_per_m)
        / thickness_m
}

/// `T2NU` — Table 2's Poisson row: $\nu = \frac{E}{2G} - 1$, the identity of isotropic elasticity
/// (2D or 3D); it holds for the HCP lattice with its 2D Young's modulus and `G = μ`.
pub fn t2_poisson(young_pa: f64, shear_modulus_pa: f64) -> f64 {
    young_pa / (2.0 * shear_modulus_pa) - 1.0
}

/// `T2SIG` — Table 2's tensile-strength row: $\sigma = \frac{\sqrt3}{2}\frac{T_f}{R}$ (no `t`), Pa·m.
pub fn t2_tensile_strength(tf_n: f64, radius_m: f64) -> f64 {
    SQRT3 / 2.0 * tf_n / radius_m
}

/// `T2TAU` — Table 2's shear-strength row: $\tau = \frac{2S_f}{R}$ (no `t`).
pub fn t2_shear_strength(sf_n: f64, radius_m: f64) -> f64 {
    2.0 * sf_n / radius_m
}

/// `T2KSTAR` — Table 2's stiffness ratio: $k^* = \frac{k_n}{k_s} = 2(\nu + 1)$ (wrong for the lattice,
/// whose $\nu = \frac{k_n - k_s}{3k_n + k_s}$; see `spec/equations.md`).
pub fn t2_stiffness_ratio(nu: f64) -> f64 {
    2.0 * (nu + 1.0)
}

/// `T2KN` — Table 2's normal stiffness: $k_n = \frac{4\sqrt3 E}{3(3 + k^*)}t$, N/m.
pub fn t2_kn(young_pa: f64, kstar: f64, thickness_m: f64) -> f64 {
    4.0 * SQRT3 * young_pa / (3.0 * (3.0 + kstar)) * thickness_m
}

/// `T2KS` — Table 2's shear stiffness: $k_s = \frac{k_n}{k^*}$, N/m.
pub fn t2_ks(kn_n_per_m: f64, kstar: f64) -> f64 {
    kn_n_per_m / kstar
}

/// `T2TF` — Table 2's tensile bond force: $T_f = \frac{2\sqrt3 R\sigma}{3}t$, N.
pub fn t2_tf(radius_m: f64, tensile_strength_pa: f64, thickness_m: f64) -> f64 {
    2.0 * SQRT3 * radius_m * tensile_strength_pa / 3.0 * thickness_m
}

/// `T2SF` — Table 2's shear bond force: $S_f = \frac{R\tau}{2}t$, N.
pub fn t2_sf(radius_m: f64, shear_strength_pa: f64, thickness_m: f64) -> f64 {
    radius_m * shear_strength_pa / 2.0 * thickness_m
}

// ---------------------------------------------------------------- exact lattice elasticity

/// In-plane linear elastic stiffness of a 2D medium in Voigt form
/// `[σxx, σyy, σxy] = C·[εxx, εyy, γxy]` (γ = 2εxy), Pa (3D-equivalent: per thickness `t`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stiffness2d {
    /// Voigt matrix, row-major.
    pub c: [[f64; 3]; 3],
}

impl Stiffness2d {
    /// Isotropic stiffness from the 2D Lamé constants λ, μ (Pa).
    pub fn isotropic(lambda_pa: f64, mu_pa: f64) -> Self {
        let m = lambda_pa + 2.0 * mu_pa;
        Stiffness2d { c: [[m, lambda_pa, 0.0], [lambda_pa, m, 0.0], [0.0, 0.0, mu_pa]] }
    }

    /// The stiffness of the same medium seen in axes rotated by `phi_rad` anticlockwise: entry
    /// `c[0][0]` of the result is the constrained modulus along direction φ.
    pub fn rotated(&self, phi_rad: f64) -> Self {
        // ε' = T_ε ε, σ' = T_σ σ, C' = T_σ C T_ε⁻¹ = T_σ C T_σᵀ (Voigt with engineering shear)
        let (c, s) = (portable::cos(phi_rad), portable::sin(phi_rad));
        let ts = [[c * c, s * s, 2.0 * s * c], [s * s, c * c, -2.0 * s * c], [-s * c, s * c, c * c - s * s]];
        let mut out = [[0.0; 3]; 3];
        for (a, row) in out.iter_mut().enumerate() {
            for (b, v) in row.iter_mut().enumerate() {
                let mut acc = 0.0;
                for k in 0..3 {
                    for l in 0..3 {
                        acc += ts[a][k] * self.c[k][l] * ts[b][l];
                    }
                }
                *v = acc;
            }
        }
        Stiffness2d { c: out }
    }

    /// Compliance `S = C⁻¹` (Voigt), 1/Pa; `None` when singular.
    pub fn compliance(&self) -> Option<[[f64; 3]; 3]> {
        let m = nalgebra::Matrix3::from_fn(|a, b| self.c[a][b]);
        m.try_inverse().map(|s| {
            let mut out = [[0.0; 3]; 3];
            for (a, row) in out.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v = s[(a, b)];
                }
            }
            out
        })
    }

    /// Constrained (uniaxial-strain) modulus along direction φ: σ/ε for ε along φ only, Pa.
    pub fn constrained_modulus_pa(&self, phi_rad: f64) -> f64 {
        self.rotated(phi_rad).c[0][0]
    }

    /// Response `(ε_axial, ε_lateral)` to a unit uniaxial stress along φ, or `None` when the
    /// medium cannot carry it (a mechanism). A medium with no shear stiffness still carries a
    /// uniaxial stress along a direction in which shear is decoupled (the SCC lattice with
    /// `k_s = 0` along its axes).
    fn uniaxial_response(&self, phi_rad: f64) -> Option<(f64, f64)> {
        let r = self.rotated(phi_rad);
        if let Some(s) = r.compliance() {
            return Some((s[0][0], s[1][0]));
        }
        let scale = r.c.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let decoupled = r.c[0][2].abs() <= 1e-12 * scale && r.c[1][2].abs() <= 1e-12 * scale;
        let det = r.c[0][0] * r.c[1][1] - r.c[0][1] * r.c[1][0];
        (decoupled && det > 1e-24 * scale * scale).then(|| (r.c[1][1] / det, -r.c[1][0] / det))
    }

    /// In-plane Young's modulus along direction φ: σ/ε for uniaxial stress along φ, Pa
    /// (0 when the medium is a mechanism under that load).
    pub fn young_pa(&self, phi_rad: f64) -> f64 {
        match self.uniaxial_response(phi_rad) {
            Some((axial, _)) if axial > 0.0 => 1.0 / axial,
            _ => 0.0,
        }
    }

    /// In-plane Poisson's ratio for uniaxial stress along φ (lateral contraction / axial strain);
    /// NaN when the medium is a mechanism under that load.
    pub fn poisson(&self, phi_rad: f64) -> f64 {
        match self.uniaxial_response(phi_rad) {
            Some((axial, lateral)) if axial > 0.0 => -lateral / axial,
            _ => f64::NAN,
        }
    }

    /// Largest absolute entry difference, relative to the largest entry of `self`.
    pub fn relative_difference(&self, other: &Stiffness2d) -> f64 {
        let scale = self.c.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = self.c.iter().flatten().zip(other.c.iter().flatten()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        diff / scale
    }
}

/// Exact 2D Lamé constants of the triangular (HCP) lattice with bond length 2R, normal and shear
/// springs and thickness `t`: $\lambda = \frac{\sqrt3}{4}\frac{k_n - k_s}{t}$,
/// $\mu = \frac{\sqrt3}{4}\frac{k_n + k_s}{t}$ (Pa). Independent of R.
pub fn hcp_lame_pa(kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> (f64, f64) {
    (SQRT3 / 4.0 * (kn_n_per_m - ks_n_per_m) / thickness_m, SQRT3 / 4.0 * (kn_n_per_m + ks_n_per_m) / thickness_m)
}

/// Exact in-plane stiffness of an infinite lattice (affine: one ball per primitive cell, no ball
/// rotation under symmetric strain). HCP: isotropic with [`hcp_lame_pa`]. SCC: cubic with
/// `C11 = C22 = k_n/t`, `C12 = 0`, `C66 = k_s/(2t)`.
pub fn exact_stiffness(kind: LatticeKind, kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> Stiffness2d {
    match kind {
        LatticeKind::Hcp => {
            let (l, m) = hcp_lame_pa(kn_n_per_m, ks_n_per_m, thickness_m);
            Stiffness2d::isotropic(l, m)
        }
        LatticeKind::Scc => {
            let c11 = kn_n_per_m / thickness_m;
            let c66 = ks_n_per_m / (2.0 * thickness_m);
            Stiffness2d { c: [[c11, 0.0, 0.0], [0.0, c11, 0.0], [0.0, 0.0, c66]] }
        }
    }
}

/// Exact constrained modulus of the HCP lattice, $\lambda + 2\mu = \frac{\sqrt3}{4}\frac{3k_n + k_s}{t}$, Pa
/// (numerically equal to Paper Eq. (17)).
pub fn hcp_constrained_modulus_pa(kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> f64 {
    SQRT3 / 4.0 * (3.0 * kn_n_per_m + ks_n_per_m) / thickness_m
}

/// Exact 2D Young's modulus of the HCP lattice, $E = \frac{2\sqrt3\,k_n(k_n + k_s)}{t(3k_n + k_s)}$, Pa.
pub fn hcp_young_pa(kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> f64 {
    2.0 * SQRT3 * kn_n_per_m * (kn_n_per_m + ks_n_per_m) / (thickness_m * (3.0 * kn_n_per_m + ks_n_per_m))
}

/// Exact 2D Poisson's ratio of the HCP lattice, $\nu = \frac{k_n - k_s}{3k_n + k_s}$ (≤ 1/3).
pub fn hcp_poisson(kn_n_per_m: f64, ks_n_per_m: f64) -> f64 {
    (kn_n_per_m - ks_n_per_m) / (3.0 * kn_n_per_m + ks_n_per_m)
}

/// Exact confined modulus of a finite SCC box (any `k_s`): each of the `columns` vertical chains
/// is `rows − 1` ball–ball springs and two wall springs in series, and horizontal and shear springs
/// stay unstrained, so $E_{app} = \frac{rows}{t\,((rows-1)/k_n + 2/k_w)}$, Pa (with the
/// [`crate::lattice`] box convention `W = 2·columns·R`, `H = 2·rows·R`).
pub fn scc_box_confined_modulus_pa(rows: u32, kn_n_per_m: f64, wall_kn_n_per_m: f64, thickness_m: f64) -> f64 {
    rows as f64 / (thickness_m * ((rows as f64 - 1.0) / kn_n_per_m + 2.0 / wall_kn_n_per_m))
}

/// Bond forces of the infinite lattice under a homogeneous strain `[εxx, εyy, γxy]`: for each of
/// the lattice's bond directions (HCP 0°, 60°, 120°; SCC 0°, 90°) the tension-positive normal
/// force `k_n·2R·(n·ε·n)` and shear force `k_s·2R·(t·ε·n)` (no ball rotation — exact for both
/// lattices under symmetric strain).
pub fn affine_bond_forces(
    kind: LatticeKind,
    kn_n_per_m: f64,
    ks_n_per_m: f64,
    radius_m: f64,
    strain: [f64; 3],
) -> Vec<(f64, f64)> {
    let angles: &[f64] = match kind {
        LatticeKind::Hcp => &[0.0, 60.0, 120.0],
        LatticeKind::Scc => &[0.0, 90.0],
    };
    let (exx, eyy, exy) = (strain[0], strain[1], strain[2] / 2.0);
    angles
        .iter()
        .map(|deg| {
            let a = deg.to_radians();
            let (nx, ny) = (portable::cos(a), portable::sin(a));
            let (tx, ty) = (-ny, nx);
            let en = [exx * nx + exy * ny, exy * nx + eyy * ny];
            let d = 2.0 * radius_m;
            (kn_n_per_m * d * (nx * en[0] + ny * en[1]), ks_n_per_m * d * (tx * en[0] + ty * en[1]))
        })
        .collect()
}

/// Exact stress at first bond break of the infinite lattice in confined (uniaxial-strain) tension
/// along y: the strain at which the most loaded bond reaches `T_f` in tension or `S_f` in shear,
/// times the constrained modulus, Pa. With `k_s = 0` this equals Paper Eq. (21) (HCP) and Eq. (19)
/// (SCC).
pub fn confined_first_break_stress_pa(
    kind: LatticeKind,
    kn_n_per_m: f64,
    ks_n_per_m: f64,
    radius_m: f64,
    thickness_m: f64,
    tensile_n: f64,
    shear_n: f64,
) -> f64 {
    confined_first_break_pa(kind, kn_n_per_m, ks_n_per_m, radius_m, thickness_m, tensile_n, shear_n, true)
        .unwrap_or(f64::INFINITY)
}

/// Exact stress magnitude at first bond break of the infinite lattice under confined loading along
/// y, for tension (`tension = true`) or compression: in compression only the shear bonds can break
/// (inclined bonds carry `F_s = k_s·(√3/2)·R·ε`), so with `k_s = 0` or an unreachable shear
/// strength nothing ever breaks and the result is `None`. Pa.
#[allow(clippy::too_many_arguments)]
pub fn confined_first_break_pa(
    kind: LatticeKind,
    kn_n_per_m: f64,
    ks_n_per_m: f64,
    radius_m: f64,
    thickness_m: f64,
    tensile_n: f64,
    shear_n: f64,
    tension: bool,
) -> Option<f64> {
    let bond = crate::contact::BondStrength { tensile_n, shear_n };
    let sign = if tension { 1.0 } else { -1.0 };
    let forces = affine_bond_forces(kind, kn_n_per_m, ks_n_per_m, radius_m, [0.0, sign, 0.0]);
    let factor = forces.iter().map(|&(f, s)| crate::contact::break_factor(f, s, &bond).0).fold(f64::INFINITY, f64::min);
    let modulus = exact_stiffness(kind, kn_n_per_m, ks_n_per_m, thickness_m).c[1][1];
    (factor.is_finite() && factor * modulus < f64::MAX).then_some(factor * modulus)
}

// ---------------------------------------------------------------- first bond break of the HCP lattice

/// An infinite HCP lattice with PFC contact bonds: what the first-break closed forms need.
///
/// The rows of the lattice run along x (the bonds at 0°, the other two at ±60°), as in every box
/// and disc of [`crate::lattice`]. A bond breaks when its tension-positive normal force reaches
/// `tensile_n` or its |shear force| reaches `shear_n` ([`crate::contact::break_factor`]); pass
/// `f64::INFINITY` for a strength that is never reached. Under a homogeneous stress the balls do
/// not rotate (§1 of `spec/equations.md`), so every bond of one direction carries the same force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BondedHcp {
    /// Normal contact stiffness `k_n`, N/m.
    pub kn_n_per_m: f64,
    /// Shear contact stiffness `k_s`, N/m (≥ 0).
    pub ks_n_per_m: f64,
    /// Ball radius `R`, m.
    pub radius_m: f64,
    /// Thickness `t`, m.
    pub thickness_m: f64,
    /// Tensile bond strength `T_f`, N.
    pub tensile_n: f64,
    /// Shear bond strength `S_f`, N (`f64::INFINITY`: never reached).
    pub shear_n: f64,
}

impl BondedHcp {
    /// The paper's bond test (Sec. 2.3.3): `k_n = 1e5 N/m`, `T_f = 0.5 N`, `R = 0.01 m`, `t = 1`,
    /// shear strength not given (infinite), with shear stiffness `ks_n_per_m`.
    pub fn paper_bond_test(ks_n_per_m: f64) -> Self {
        BondedHcp {
            kn_n_per_m: PAPER_KN_N_PER_M,
            ks_n_per_m,
            radius_m: PAPER_RADIUS_M,
            thickness_m: 1.0,
            tensile_n: 0.5,
            shear_n: f64::INFINITY,
        }
    }

    /// A material of Table 2 on the lattice: its printed `k_n`, `k_s`, `T_f`, `S_f`, with `R·t` from
    /// the table's strength rows ([`crate::calibrate::table2_radius_times_thickness_m2`]) and the
    /// specimen's thickness `t = 63 mm` (an assumption: the paper states the specimen's thickness,
    /// not its 2D model's).
    pub fn table2(material: &crate::calibrate::Table2Material) -> Self {
        let (rt, _) = crate::calibrate::table2_radius_times_thickness_m2();
        let t = crate::calibrate::PAPER_THICKNESS_M;
        BondedHcp {
            kn_n_per_m: material.kn_n_per_m,
            ks_n_per_m: material.ks_n_per_m,
            radius_m: rt / t,
            thickness_m: t,
            tensile_n: material.tf_n,
            shear_n: material.sf_n,
        }
    }

    /// Paper Eq. (21) for this lattice: $T_\sigma = \frac{\sqrt3 T_f}{2Rt}$, Pa — the reference
    /// every first-break stress below is compared with.
    pub fn eq21_pa(&self) -> f64 {
        eq21_hcp_tensile_strength_pa(self.tensile_n, self.radius_m, self.thickness_m)
    }

    /// The stress at which the first bond breaks when each bond family carries
    /// `(normal, shear)` force per pascal of the applied stress (N/Pa): the smallest of
    /// $T_f/F_n$ (over $F_n > 0$) and $S_f/|F_s|$, Pa; `None` when no bond ever breaks.
    fn first_break_pa(&self, per_pa: &[(f64, f64)]) -> Option<f64> {
        let bond = crate::contact::BondStrength { tensile_n: self.tensile_n, shear_n: self.shear_n };
        let factor = per_pa
            .iter()
            .map(|&(normal, shear)| crate::contact::break_factor(normal, shear, &bond).0)
            .fold(f64::INFINITY, f64::min);
        factor.is_finite().then_some(factor)
    }

    /// `(E, ν)` of the lattice, Pa and 1 ([`hcp_young_pa`], [`hcp_poisson`]).
    fn young_poisson(&self) -> (f64, f64) {
        (
            hcp_young_pa(self.kn_n_per_m, self.ks_n_per_m, self.thickness_m),
            hcp_poisson(self.kn_n_per_m, self.ks_n_per_m),
        )
    }

    /// Forces per unit stress of the 0° bond and of the inclined (±60°) bonds under the strain
    /// `ε_along` (along the rows) and `ε_normal` (normal to them) per pascal, no shear strain:
    /// $F_n^{0°} = 2k_nR\,ε_a$, $F_n^{60°} = \tfrac12 k_nR(ε_a + 3ε_n)$,
    /// $|F_s^{60°}| = \tfrac{\sqrt3}2 k_sR\,|ε_n − ε_a|$ (the 0° bond carries no shear).
    fn principal_bond_loads(&self, along_per_pa: f64, normal_per_pa: f64) -> [(f64, f64); 2] {
        let (kn, ks, r) = (self.kn_n_per_m, self.ks_n_per_m, self.radius_m);
        [
            (2.0 * kn * r * along_per_pa, 0.0),
            (
                0.5 * kn * r * (along_per_pa + 3.0 * normal_per_pa),
                SQRT3 / 2.0 * ks * r * (normal_per_pa - along_per_pa),
            ),
        ]
    }
}

/// `FBCN` — first bond break of the infinite HCP lattice in **confined** (uniaxial-strain)
/// tension **normal to the rows** (the paper's bond test, Sec. 2.3.3), Pa. With $ε_{yy} = σ/M$,
/// $M = \frac{\sqrt3}{4}\frac{3k_n + k_s}{t}$, the inclined bonds carry
/// $F_n = \tfrac32 k_nRε$, $|F_s| = \tfrac{\sqrt3}2 k_sRε$ and the 0° bonds nothing, so when tension
/// governs $σ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{3k_n + k_s}{3k_n}$: Paper Eq. (21) exactly at
/// $k_s = 0$, 4/3 of it at $k_s = k_n$. (Equal to [`confined_first_break_stress_pa`], which
/// computes it numerically from [`affine_bond_forces`].)
pub fn fbcn_confined_normal_to_rows_first_break_pa(lattice: &BondedHcp) -> Option<f64> {
    let m = hcp_constrained_modulus_pa(lattice.kn_n_per_m, lattice.ks_n_per_m, lattice.thickness_m);
    lattice.first_break_pa(&lattice.principal_bond_loads(0.0, 1.0 / m))
}

/// `FBCR` — first bond break of the infinite HCP lattice in **confined** tension **along the
/// rows**, Pa. With $ε_{xx} = σ/M$ the 0° bonds carry $F_n = 2k_nRε$, the inclined ones
/// $F_n = \tfrac12 k_nRε$, $|F_s| = \tfrac{\sqrt3}2 k_sRε$; when tension governs
/// $σ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{3k_n + k_s}{4k_n}$: 3/4 of Paper Eq. (21) at $k_s = 0$,
/// equal to it at $k_s = k_n$.
pub fn fbcr_confined_along_rows_first_break_pa(lattice: &BondedHcp) -> Option<f64> {
    let m = hcp_constrained_modulus_pa(lattice.kn_n_per_m, lattice.ks_n_per_m, lattice.thickness_m);
    lattice.first_break_pa(&lattice.principal_bond_loads(1.0 / m, 0.0))
}

/// `FBUB` — first bond break of the infinite HCP lattice in **uniaxial** tension **along a bond**
/// (along the rows; the weakest direction of uniaxial tension), Pa. With $ε_{xx} = σ/E$,
/// $ε_{yy} = −νσ/E$ the 0° bonds carry $F_n = 2k_nRσ/E$; when tension governs
/// $σ^* = \frac{E\,T_f}{2k_nR} = \frac{\sqrt3T_f}{2Rt}\cdot\frac{2(k_n + k_s)}{3k_n + k_s}$:
/// 2/3 of Paper Eq. (21) at $k_s = 0$, equal to it at $k_s = k_n$.
pub fn fbub_uniaxial_along_bond_first_break_pa(lattice: &BondedHcp) -> Option<f64> {
    let (e, nu) = lattice.young_poisson();
    lattice.first_break_pa(&lattice.principal_bond_loads(1.0 / e, -nu / e))
}

/// `FBUN` — first bond break of the infinite HCP lattice in **uniaxial** tension **normal to the
/// rows** (the strongest direction of uniaxial tension), Pa. With $ε_{yy} = σ/E$,
/// $ε_{xx} = −νσ/E$ the inclined bonds carry $F_n = \tfrac12 k_nR(3 − ν)σ/E$; when tension
/// governs $σ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{2(k_n + k_s)}{2k_n + k_s}$: Paper Eq. (21)
/// exactly at $k_s = 0$, 4/3 of it at $k_s = k_n$.
pub fn fbun_uniaxial_normal_to_rows_first_break_pa(lattice: &BondedHcp) -> Option<f64> {
    let (e, nu) = lattice.young_poisson();
    lattice.first_break_pa(&lattice.principal_bond_loads(-nu / e, 1.0 / e))
}

/// `FBPS` — first bond break of the infinite HCP lattice under **pure shear** τ in its worst
/// orientation, Pa. Pure shear is the strain $\frac{τ}{2μ}$ stretching the tensile principal
/// direction and shortening the other, $μ = \frac{\sqrt3}4\frac{k_n + k_s}t$; a bond at angle α
/// from the tensile direction carries $F_n = k_nR\frac{τ}{μ}\cos2α$ and
/// $|F_s| = k_sR\frac{τ}{μ}|\sin2α|$, and each maximum is reached by some orientation (α = 0 and
/// α = 45°), so $τ^* = \frac{μ}{R}\min\left(\frac{T_f}{k_n}, \frac{S_f}{k_s}\right)$; in tension
/// $τ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{k_n + k_s}{2k_n}$.
pub fn fbps_pure_shear_first_break_pa(lattice: &BondedHcp) -> Option<f64> {
    let (_, mu) = hcp_lame_pa(lattice.kn_n_per_m, lattice.ks_n_per_m, lattice.thickness_m);
    let r = lattice.radius_m;
    lattice.first_break_pa(&[(lattice.kn_n_per_m * r / mu, 0.0), (0.0, lattice.ks_n_per_m * r / mu)])
}

/// `BOXRW` — apparent confined modulus of a finite HCP box (the [`crate::lattice`] convention:
/// `W = (2·columns + 1)·R`, `H = 2R + (rows − 1)·√3·R`) between **rigid** frictionless walls, Pa:
/// $E_{app} = M\cdot\frac{2c − 1}{2c + 1}\cdot\frac{H}{H − 2R}$ with `M` the constrained modulus
/// ([`hcp_constrained_modulus_pa`]); exact for `k_s = 0`. With rigid walls the affine strain
/// $ε^\prime = Δ/(H − 2R)$ of the centre-to-centre height is an exact equilibrium of the box: a ball
/// that lacks a neighbour either lacks only a horizontal bond, which carries no force under a
/// vertical strain, or touches a wall whose normal takes its unbalanced force. So the whole
/// deficit is geometric: the top wall's force is carried by the `2c − 1` inclined bonds of a row
/// gap (`(2c − 1)·R` of lattice width, not `W`), and the strain is `Δ/H`, not `Δ/(H − 2R)`.
/// Independent of R. With `k_s > 0` the two corner balls held by a single inclined bond carry an
/// unbalanced shear torque, rotate, and make the box slightly softer than this (a corner effect
/// that vanishes as the box grows; `hcpdem validate`, rows `rigid_box.*`).
pub fn boxrw_hcp_rigid_wall_box_modulus_pa(
    columns: u32,
    rows: u32,
    kn_n_per_m: f64,
    ks_n_per_m: f64,
    thickness_m: f64,
) -> f64 {
    let c = columns as f64;
    let lattice_height_over_r = (rows as f64 - 1.0) * SQRT3;
    hcp_constrained_modulus_pa(kn_n_per_m, ks_n_per_m, thickness_m) * (2.0 * c - 1.0) / (2.0 * c + 1.0)
        * (2.0 + lattice_height_over_r)
        / lattice_height_over_r
}

/// `IDTC` — stress at the centre of an elastic disc of diameter `D` and thickness `t` under two
/// opposite point loads `P` along its vertical diameter (diametral compression, the IDT):
/// $σ_{xx} = +\frac{2P}{πDt}$ (tension), $σ_{yy} = −\frac{6P}{πDt}$, $σ_{xy} = 0$ — so
/// $σ_{yy} = −3σ_{xx}$; `[σxx, σyy, σxy]`, Pa. (Timoshenko & Goodier, *Theory of Elasticity*,
/// §41; $σ_{xx}$ is the splitting tensile strength formula $S_t = 2P/(πDt)$ of ASTM D6931.)
pub fn idtc_disc_centre_stress_pa(force_n: f64, diameter_m: f64, thickness_m: f64) -> [f64; 3] {
    idtd_disc_diameter_stress_pa(force_n, diameter_m, thickness_m, 0.0)
}

/// `IDTD` — stress on the loaded (vertical) diameter of the same disc at height `y_m` from the
/// centre ($|y| < D/2$): $σ_{xx} = \frac{2P}{πDt}$,
/// $σ_{yy} = −\frac{2P}{πt}\left(\frac{2}{D − 2y} + \frac{2}{D + 2y} − \frac1D\right)$,
/// $σ_{xy} = 0$; `[σxx, σyy, σxy]`, Pa (same source as [`idtc_disc_centre_stress_pa`]).
pub fn idtd_disc_diameter_stress_pa(force_n: f64, diameter_m: f64, thickness_m: f64, y_m: f64) -> [f64; 3] {
    let pi = std::f64::consts::PI;
    let sxx = 2.0 * force_n / (pi * diameter_m * thickness_m);
    let syy = -2.0 * force_n / (pi * thickness_m)
        * (2.0 / (diameter_m - 2.0 * y_m) + 2.0 / (diameter_m + 2.0 * y_m) - 1.0 / diameter_m);
    [sxx, syy, 0.0]
}

/// How the lattice rows lie in a diametral-compression (IDT) test loaded along the vertical.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IdtRows {
    /// Rows horizontal (this crate's disc fill): the centre's tension runs along the rows.
    Horizontal,
    /// Rows vertical: the tension runs normal to the rows.
    Vertical,
}

/// `IDTB` — the splitting stress $σ_{xx} = 2P/(πDt)$ at which the first bond of the infinite
/// HCP lattice breaks under the disc-centre state of [`idtc_disc_centre_stress_pa`]
/// ($σ_{yy} = −3σ_{xx}$), Pa; `None` when no bond ever breaks. With $ε_\parallel$ and $ε_\perp$ the strains
/// along and normal to the tension:
/// $ε_\parallel = (1 + 3ν)σ/E$, $ε_\perp = −(3 + ν)σ/E$.
/// Rows horizontal: the 0° bonds stretch, $F_n = 2k_nR(1 + 3ν)σ/E$, and when tension governs
/// $σ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{k_n + k_s}{3k_n − k_s}$ — **1/3 of Paper Eq. (21)** at
/// $k_s = 0$, equal to it at $k_s = k_n$.
/// Rows vertical: the inclined bonds carry $F_n = 4k_nRνσ/E$, so
/// $σ^* = \frac{\sqrt3T_f}{2Rt}\cdot\frac{k_n + k_s}{k_n − k_s}$ — Eq. (21) exactly at $k_s = 0$,
/// and at $k_s ≥ k_n$ ($ν ≤ 0$) no bond is stretched: only the shear strength can be reached.
/// Both orientations: the inclined bonds carry $|F_s| = 2\sqrt3k_sR(1 + ν)σ/E$.
pub fn idtb_centre_first_break_pa(rows: IdtRows, lattice: &BondedHcp) -> Option<f64> {
    let (e, nu) = lattice.young_poisson();
    let (tension, compression) = ((1.0 + 3.0 * nu) / e, -(3.0 + nu) / e);
    let loads = match rows {
        IdtRows::Horizontal => lattice.principal_bond_loads(tension, compression),
        IdtRows::Vertical => lattice.principal_bond_loads(compression, tension),
    };
    lattice.first_break_pa(&loads)
}

/// `EQ20S` — Paper Eq. (20) with `T_F` and `T_σ·S` swapped, the force balance of a horizontal cut
/// through the row of balls (width `S = 2R·t` per ball, two inclined bonds at θ = 30° from the
/// vertical): $T_σ S = 2T_F\cosθ$, i.e. $T_σ = \frac{2T_F\cos30°}{2Rt} = \frac{\sqrt3T_F}{2Rt}$ —
/// Paper Eq. (21) exactly, Pa.
pub fn eq20s_hcp_tensile_strength_swapped_pa(tensile_force_n: f64, radius_m: f64, thickness_m: f64) -> f64 {
    2.0 * tensile_force_n * std::f64::consts::FRAC_PI_6.cos() / (2.0 * radius_m * thickness_m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq17_equals_constrained_modulus_and_eq12_is_its_ks0_case() {
        for (kn, ks) in [(1e5, 0.0), (1e5, 1e5), (3.0, 7.0)] {
            let exact = exact_stiffness(LatticeKind::Hcp, kn, ks, 1.0);
            assert!((eq17_hcp_bonded_modulus_pa(kn, ks, 1.0) / exact.c[1][1] - 1.0).abs() < 1e-14);
        }
        assert!((eq12_hcp_modulus_pa(1e5, 1.0) - eq17_hcp_bonded_modulus_pa(1e5, 0.0, 1.0)).abs() < 1e-9);
    }

    #[test]
    fn young_and_poisson_from_the_tensor_match_closed_forms() {
        for (kn, ks) in [(1e5, 0.0), (1e5, 1e5), (1.0, 0.3), (1.0, 10.0)] {
            let c = exact_stiffness(LatticeKind::Hcp, kn, ks, 1.0);
            for phi in [0.0, 0.3, 1.0] {
                assert!((c.young_pa(phi) / hcp_young_pa(kn, ks, 1.0) - 1.0).abs() < 1e-12);
                assert!((c.poisson(phi) - hcp_poisson(kn, ks)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn scc_is_anisotropic_unless_ks_equals_kn() {
        let c = exact_stiffness(LatticeKind::Scc, 1.0, 0.5, 1.0);
        let e45 = c.young_pa(std::f64::consts::FRAC_PI_4);
        // 1/E45 = (S11 + S12)/2 + S66/4 with S11 = 1, S12 = 0, S66 = 4 → E45 = 2/3
        assert!((e45 - 2.0 / 3.0).abs() < 1e-12);
        let iso = exact_stiffness(LatticeKind::Scc, 1.0, 1.0, 1.0);
        assert!((iso.young_pa(0.7) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn eq21_is_exact_for_ks_zero() {
        let s = confined_first_break_stress_pa(LatticeKind::Hcp, 1e5, 0.0, 0.01, 1.0, 0.5, 1e30);
        assert!((s / eq21_hcp_tensile_strength_pa(0.5, 0.01, 1.0) - 1.0).abs() < 1e-12);
        let s = confined_first_break_stress_pa(LatticeKind::Scc, 1e5, 1e5, 0.01, 1.0, 0.5, 1e30);
        assert!((s / eq19_scc_tensile_strength_pa(0.5, 0.01, 1.0) - 1.0).abs() < 1e-12);
        // compression: nothing breaks with ks = 0; with ks = kn the inclined bonds fail in shear at
        // ε = S_f/(ks·(√3/2)·R), σ = M·ε
        assert_eq!(confined_first_break_pa(LatticeKind::Hcp, 1e5, 0.0, 0.01, 1.0, 0.5, 1.0, false), None);
        let s = confined_first_break_pa(LatticeKind::Hcp, 1e5, 1e5, 0.01, 1.0, 0.5, 1.0, false).unwrap();
        let expected = hcp_constrained_modulus_pa(1e5, 1e5, 1.0) * 1.0 / (1e5 * 3f64.sqrt() / 2.0 * 0.01);
        assert!((s / expected - 1.0).abs() < 1e-12, "{s} vs {expected}");
    }

    /// The first-break functions against the ratio forms their docs state (tension governs with
    /// an infinite shear strength); round-off only, so 1e-12.
    #[test]
    fn first_break_closed_forms_match_their_ratio_forms() {
        for ks_over_kn in [0.0, 0.3, 1.0, 2.0] {
            let l = BondedHcp::paper_bond_test(ks_over_kn * PAPER_KN_N_PER_M);
            let k = ks_over_kn;
            let eq21 = l.eq21_pa();
            let close = |got: Option<f64>, ratio: f64| {
                let got = got.expect("a bond breaks");
                assert!((got / (eq21 * ratio) - 1.0).abs() < 1e-12, "ks/kn {k}: {got} vs {ratio}·Eq. (21)");
            };
            close(fbcn_confined_normal_to_rows_first_break_pa(&l), (3.0 + k) / 3.0);
            close(fbcr_confined_along_rows_first_break_pa(&l), (3.0 + k) / 4.0);
            close(fbub_uniaxial_along_bond_first_break_pa(&l), 2.0 * (1.0 + k) / (3.0 + k));
            close(fbun_uniaxial_normal_to_rows_first_break_pa(&l), 2.0 * (1.0 + k) / (2.0 + k));
            close(fbps_pure_shear_first_break_pa(&l), (1.0 + k) / 2.0);
            close(idtb_centre_first_break_pa(IdtRows::Horizontal, &l), (1.0 + k) / (3.0 - k));
            let vertical = idtb_centre_first_break_pa(IdtRows::Vertical, &l);
            if k < 1.0 {
                close(vertical, (1.0 + k) / (1.0 - k));
            } else {
                assert_eq!(vertical, None, "ks ≥ kn stretches no bond");
            }
            let numeric =
                confined_first_break_stress_pa(LatticeKind::Hcp, l.kn_n_per_m, l.ks_n_per_m, 0.01, 1.0, 0.5, 1e300);
            close(Some(numeric), (3.0 + k) / 3.0);
        }
    }

    #[test]
    fn idt_centre_is_minus_three_to_one_and_eq20_swapped_is_eq21() {
        let [sxx, syy, sxy] = idtc_disc_centre_stress_pa(1.0e4, 0.1, 0.063);
        assert!((syy / sxx + 3.0).abs() < 1e-14 && sxy == 0.0);
        assert!((sxx / (2.0e4 / (std::f64::consts::PI * 0.1 * 0.063)) - 1.0).abs() < 1e-14);
        let eq20s = eq20s_hcp_tensile_strength_swapped_pa(0.5, 0.01, 1.0);
        assert!((eq20s / eq21_hcp_tensile_strength_pa(0.5, 0.01, 1.0) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn table2_interface_values_follow_the_harmonic_rule() {
        // Table 2 prints kn 7.23e8 (aggregate), 7.11e6 (mastic), 1.41e7 (interface)
        let h = eq22_interface_harmonic(7.23e8, 7.11e6);
        assert!((h / 1.41e7 - 1.0).abs() < 0.002, "{h}");
        let s = eq22_interface_series(7.23e8, 7.11e6);
        assert!((s / 1.41e7 - 0.5).abs() < 0.002, "{s}");
    }
}
