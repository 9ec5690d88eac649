//! Calibration: material macro-properties (E, ν, tensile and shear strength, friction, R, t) →
//! contact micro-parameters (k_n, k_s, T_f, S_f) for the SCC and HCP lattices, in two flavours:
//! [`Flavour::Paper`] (Table 2's formulas as printed) and [`Flavour::Exact`] (inverting the exact
//! lattice theory of [`crate::theory`]). Also Table 2 itself, recomputed, and the interface rule.

use serde::{Deserialize, Serialize};

use crate::contact::{BondStrength, break_factor};
use crate::error::{Error, Result, check_range};
use crate::lattice::LatticeKind;
use crate::portable;
use crate::theory;

/// How a 3D material's (E, ν) map to the 2D lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Plane {
    /// Plane stress (thin disc): the lattice's in-plane E and ν equal the material's.
    Stress,
    /// Plane strain: in-plane `E/(1 − ν²)` and `ν/(1 − ν)`.
    Strain,
}

/// Which formulas to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "flavour")]
pub enum Flavour {
    /// Table 2 of the paper as printed (HCP); Eqs. (6), (19) for SCC.
    Paper,
    /// Inverting the exact lattice elasticity; strengths from the first bond to break under
    /// uniaxial tension (T_f) and pure shear (S_f) in the worst loading direction.
    Exact {
        /// Plane stress or plane strain.
        plane: Plane,
    },
}

/// Interface stiffness rule between two phases.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InterfaceRule {
    /// Paper Eq. (22) as printed: springs in series, `k₁k₂/(k₁ + k₂)`.
    Eq22Series,
    /// The rule that reproduces Table 2: harmonic mean `2k₁k₂/(k₁ + k₂)`.
    Table2Harmonic,
}

impl InterfaceRule {
    /// Apply the rule, N/m.
    pub fn combine(self, k1_n_per_m: f64, k2_n_per_m: f64) -> f64 {
        match self {
            InterfaceRule::Eq22Series => theory::eq22_interface_series(k1_n_per_m, k2_n_per_m),
            InterfaceRule::Table2Harmonic => theory::eq22_interface_harmonic(k1_n_per_m, k2_n_per_m),
        }
    }
}

/// Material macro-properties.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Macro {
    /// Young's modulus E, Pa.
    pub young_pa: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Tensile strength σ_t, Pa.
    pub tensile_strength_pa: f64,
    /// Shear strength τ, Pa.
    pub shear_strength_pa: f64,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Ball radius R, m.
    pub radius_m: f64,
    /// Thickness t, m.
    pub thickness_m: f64,
}

/// Contact micro-parameters, and what the lattice actually does with them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Micro {
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m.
    pub ks_n_per_m: f64,
    /// Tensile bond strength, N.
    pub tensile_n: f64,
    /// Shear bond strength, N (`f64::MAX` when the springs never load a bond in shear, ks = 0).
    pub shear_n: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// The lattice's exact in-plane Young's modulus with these springs, Pa.
    pub achieved_young_pa: f64,
    /// The lattice's exact in-plane Poisson's ratio (worst direction for SCC: along an axis).
    pub achieved_poisson: f64,
    /// The lattice's exact constrained modulus (along y), Pa.
    pub achieved_constrained_pa: f64,
    /// Stress at the first bond break under uniaxial tension, worst direction, Pa.
    pub achieved_tensile_strength_pa: f64,
    /// Stress at the first bond break under pure shear, worst direction, Pa.
    pub achieved_shear_strength_pa: f64,
}

/// The range of a modulus or strength [`calibrate`] accepts, Pa: 1e-3 … 1e15 (from a gel to a
/// thousand times diamond's 1.2e12). The lattice's exact theory multiplies three moduli in its
/// determinants, so far outside this range the products overflow (a modulus of 1e120 Pa gave
/// `E = 0`, `ν = NaN`) or underflow.
pub const MODULUS_RANGE_PA: [f64; 2] = [1e-3, 1e15];

/// The range of a length (ball radius, thickness) [`calibrate`] accepts, m: 1e-9 … 1e3, as in
/// scene files.
pub const LENGTH_RANGE_M: [f64; 2] = [1e-9, 1e3];

fn check_macro(m: &Macro) -> Result<()> {
    let [lo, hi] = MODULUS_RANGE_PA;
    check_range("young_pa", m.young_pa, lo, hi)?;
    check_range("poisson", m.poisson, -0.999_999, 0.5)?;
    check_range("tensile_strength_pa", m.tensile_strength_pa, lo, hi)?;
    check_range("shear_strength_pa", m.shear_strength_pa, lo, hi)?;
    check_range("friction", m.friction, 0.0, 1e3)?;
    let [lo, hi] = LENGTH_RANGE_M;
    check_range("radius_m", m.radius_m, lo, hi)?;
    check_range("thickness_m", m.thickness_m, lo, hi)?;
    Ok(())
}

/// Every number of a calibration finite and every modulus and strength positive: an error names
/// the first that is not (a guard behind [`check_macro`]'s ranges).
fn check_micro(m: &Micro) -> Result<()> {
    let values = [
        ("kn_n_per_m", m.kn_n_per_m, true),
        ("tensile_n", m.tensile_n, true),
        ("achieved_young_pa", m.achieved_young_pa, true),
        ("achieved_constrained_pa", m.achieved_constrained_pa, true),
        ("achieved_tensile_strength_pa", m.achieved_tensile_strength_pa, true),
        ("ks_n_per_m", m.ks_n_per_m, false),
        ("achieved_poisson", m.achieved_poisson, false),
        ("achieved_shear_strength_pa", m.achieved_shear_strength_pa, false),
    ];
    for (name, v, positive) in values {
        if !v.is_finite() || (positive && v <= 0.0) {
            return Err(Error::Invalid(format!(
                "the calibration gives {name} = {}: the inputs' scale is beyond what the lattice theory computes in \
                 f64; choose units that bring the moduli into {} … {} Pa",
                crate::error::num(v),
                crate::error::num(MODULUS_RANGE_PA[0]),
                crate::error::num(MODULUS_RANGE_PA[1])
            )));
        }
    }
    Ok(())
}

/// Largest tension-positive normal bond force and largest |shear| bond force per unit of a stress
/// state `[σxx, σyy, σxy]` (Pa) rotated through every direction φ ∈ [0°, 180°) in 0.25° steps,
/// for the infinite lattice (exact compliance, affine bond forces), N/Pa. Also the smallest
/// first-break stress factor given `bond`, over all directions.
pub fn worst_bond_response(
    kind: LatticeKind,
    kn_n_per_m: f64,
    ks_n_per_m: f64,
    radius_m: f64,
    thickness_m: f64,
    stress_pa: [f64; 3],
    bond: Option<BondStrength>,
) -> Result<(f64, f64, f64)> {
    let c = theory::exact_stiffness(kind, kn_n_per_m, ks_n_per_m, thickness_m);
    let s = c.compliance().ok_or_else(|| {
        Error::Invalid(format!(
            "the {} lattice with ks = {ks_n_per_m} N/m is a mechanism (no shear stiffness)",
            kind.name()
        ))
    })?;
    let (mut fn_max, mut fs_max, mut factor_min) = (0.0f64, 0.0f64, f64::INFINITY);
    for step in 0..720 {
        let phi = (step as f64 * 0.25).to_radians();
        let (co, si) = (portable::cos(phi), portable::sin(phi));
        // rotate the stress state by φ (tensor rotation)
        let (sx, sy, sxy) = (stress_pa[0], stress_pa[1], stress_pa[2]);
        let rx = co * co * sx + si * si * sy - 2.0 * si * co * sxy;
        let ry = si * si * sx + co * co * sy + 2.0 * si * co * sxy;
        let rxy = si * co * (sx - sy) + (co * co - si * si) * sxy;
        let strain = [0, 1, 2].map(|a| s[a][0] * rx + s[a][1] * ry + s[a][2] * rxy);
        for (f, fs) in theory::affine_bond_forces(kind, kn_n_per_m, ks_n_per_m, radius_m, strain) {
            fn_max = fn_max.max(f);
            fs_max = fs_max.max(fs.abs());
            if let Some(b) = bond {
                factor_min = factor_min.min(break_factor(f, fs, &b).0);
            }
        }
    }
    Ok((fn_max, fs_max, factor_min))
}

/// Calibrate the micro-parameters of `lattice` from `material` with `flavour`.
pub fn calibrate(lattice: LatticeKind, material: &Macro, flavour: Flavour) -> Result<Micro> {
    check_macro(material)?;
    let (e, nu, t, r) = (material.young_pa, material.poisson, material.thickness_m, material.radius_m);
    let (kn, ks, tf, sf) = match (flavour, lattice) {
        (Flavour::Paper, LatticeKind::Hcp) => {
            let kstar = theory::t2_stiffness_ratio(nu);
            let kn = theory::t2_kn(e, kstar, t);
            (
                kn,
                theory::t2_ks(kn, kstar),
                theory::t2_tf(r, material.tensile_strength_pa, t),
                theory::t2_sf(r, material.shear_strength_pa, t),
            )
        }
        (Flavour::Paper, LatticeKind::Scc) => {
            // Eq. (6) for kn, Table 2's k* for ks, Eq. (19) for T_f; the paper gives no SCC shear
            // formula: S_f = τ·2Rt by analogy with Eq. (18).
            let kn = e * t;
            (
                kn,
                kn / theory::t2_stiffness_ratio(nu),
                material.tensile_strength_pa * 2.0 * r * t,
                material.shear_strength_pa * 2.0 * r * t,
            )
        }
        (Flavour::Exact { plane }, kind) => {
            let (e2, nu2) = match plane {
                Plane::Stress => (e, nu),
                Plane::Strain => (e / (1.0 - nu * nu), nu / (1.0 - nu)),
            };
            let (kn, ks) = match kind {
                LatticeKind::Hcp => {
                    if !(nu2 > -1.0 && nu2 <= 1.0 / 3.0) {
                        return Err(unreachable_hcp(nu, nu2, plane));
                    }
                    let ratio = (1.0 - 3.0 * nu2) / (1.0 + nu2);
                    let kn = e2 * t * (3.0 + ratio) / (2.0 * 3f64.sqrt() * (1.0 + ratio));
                    (kn, ratio * kn)
                }
                LatticeKind::Scc => {
                    if nu2.abs() > 1e-12 {
                        return Err(Error::PoissonUnreachable {
                            nu,
                            lattice: "scc",
                            min: 0.0,
                            max: 0.0,
                            note: " (the square lattice has ν = 0 along its axes for any kn, ks; ks = kn makes it isotropic)".into(),
                        });
                    }
                    (e2 * t, e2 * t)
                }
            };
            let (fn_per_pa, _, _) = worst_bond_response(kind, kn, ks, r, t, [1.0, 0.0, 0.0], None)?;
            let (_, fs_per_pa, _) = worst_bond_response(kind, kn, ks, r, t, [0.0, 0.0, 1.0], None)?;
            // with ks = 0 (ν = 1/3) no bond ever carries shear: the shear strength is never reached
            let shear_n = if fs_per_pa > 0.0 { material.shear_strength_pa * fs_per_pa } else { f64::MAX };
            (kn, ks, material.tensile_strength_pa * fn_per_pa, shear_n)
        }
    };
    let micro = achieved(lattice, kn, ks, tf, sf, material.friction, r, t)?;
    check_micro(&micro)?;
    Ok(micro)
}

fn unreachable_hcp(nu: f64, nu2: f64, plane: Plane) -> Error {
    let note = match plane {
        Plane::Stress => String::new(),
        Plane::Strain => format!(" (plane strain maps ν = {nu} to an in-plane ν = {nu2:.4})"),
    };
    Error::PoissonUnreachable {
        nu,
        lattice: "hcp",
        min: -1.0,
        max: 1.0 / 3.0,
        note: format!(
            "{note}; ks ≥ 0 gives ν = (kn − ks)/(3kn + ks) ≤ 1/3. The paper's Table 2 formula k* = 2(1 + ν) \
             gives for ν = 0.5 kn/ks = 3, which the lattice turns into ν = 0.2 — see `hcpdem calibrate` and spec/equations.md#T2KSTAR"
        ),
    }
}

/// What the lattice actually does with the given micro-parameters.
#[allow(clippy::too_many_arguments)]
pub fn achieved(
    lattice: LatticeKind,
    kn: f64,
    ks: f64,
    tf: f64,
    sf: f64,
    friction: f64,
    r: f64,
    t: f64,
) -> Result<Micro> {
    let c = theory::exact_stiffness(lattice, kn, ks, t);
    let bond = Some(BondStrength { tensile_n: tf, shear_n: sf });
    let half_pi = std::f64::consts::FRAC_PI_2;
    let (_, _, tension_factor) = worst_bond_response(lattice, kn, ks, r, t, [1.0, 0.0, 0.0], bond)?;
    let (_, _, shear_factor) = worst_bond_response(lattice, kn, ks, r, t, [0.0, 0.0, 1.0], bond)?;
    Ok(Micro {
        kn_n_per_m: kn,
        ks_n_per_m: ks,
        tensile_n: tf,
        shear_n: sf,
        friction,
        achieved_young_pa: c.young_pa(half_pi),
        achieved_poisson: c.poisson(half_pi),
        achieved_constrained_pa: c.constrained_modulus_pa(half_pi),
        achieved_tensile_strength_pa: tension_factor,
        achieved_shear_strength_pa: shear_factor,
    })
}

// ---------------------------------------------------------------- Table 2

/// One printed value of Table 2 against its recomputation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table2Row {
    /// `aggregate`, `mastic` or `interface`.
    pub material: String,
    /// Table row (e.g. `kn_n_per_m`).
    pub quantity: String,
    /// The printed value.
    pub printed: f64,
    /// Recomputed from the printed formula and the printed inputs.
    pub recomputed: f64,
    /// `recomputed / printed`.
    pub ratio: f64,
    /// How it was recomputed.
    pub how: String,
}

/// The materials of Table 2 (printed macro-properties; interface E and ν are not printed).
pub struct Table2Material {
    /// Name.
    pub name: &'static str,
    /// E, Pa (`NaN` when not printed).
    pub young_pa: f64,
    /// ν (`NaN` when not printed).
    pub poisson: f64,
    /// σ_t, Pa.
    pub tensile_strength_pa: f64,
    /// τ, Pa.
    pub shear_strength_pa: f64,
    /// k* as printed.
    pub kstar: f64,
    /// k_n as printed, N/m.
    pub kn_n_per_m: f64,
    /// k_s as printed, N/m.
    pub ks_n_per_m: f64,
    /// T_f as printed, N.
    pub tf_n: f64,
    /// S_f as printed, N.
    pub sf_n: f64,
    /// μ as printed.
    pub friction: f64,
}

/// Table 2 of the paper, transcribed.
pub const TABLE2: [Table2Material; 3] = [
    Table2Material {
        name: "aggregate",
        young_pa: 20e9,
        poisson: 0.2,
        tensile_strength_pa: 15.27e6,
        shear_strength_pa: 30.54e6,
        kstar: 2.4,
        kn_n_per_m: 7.23e8,
        ks_n_per_m: 3.01e8,
        tf_n: 529.04,
        sf_n: 458.16,
        friction: 1.07,
    },
    Table2Material {
        name: "mastic",
        young_pa: 300e6,
        poisson: 0.5,
        tensile_strength_pa: 7.04e6,
        shear_strength_pa: 13.45e6,
        kstar: 3.0,
        kn_n_per_m: 7.11e6,
        ks_n_per_m: 3.05e6,
        tf_n: 243.82,
        sf_n: 201.69,
        friction: 0.58,
    },
    Table2Material {
        name: "interface",
        young_pa: f64::NAN,
        poisson: f64::NAN,
        tensile_strength_pa: 6.33e6,
        shear_strength_pa: 12.10e6,
        kstar: 2.33,
        kn_n_per_m: 1.41e7,
        ks_n_per_m: 6.04e6,
        tf_n: 219.44,
        sf_n: 181.52,
        friction: 0.58,
    },
];

/// The specimen thickness stated by the paper (100 × 63 mm cylinder), m.
pub const PAPER_THICKNESS_M: f64 = 0.063;

/// `R·t` implied by Table 2's six strength entries (`T_f = 2√3Rσt/3`, `S_f = Rτt/2`): their mean, m².
pub fn table2_radius_times_thickness_m2() -> (f64, Vec<f64>) {
    let mut v = Vec::new();
    for m in &TABLE2 {
        v.push(m.tf_n / theory::t2_tf(1.0, m.tensile_strength_pa, 1.0));
        v.push(m.sf_n / theory::t2_sf(1.0, m.shear_strength_pa, 1.0));
    }
    (v.iter().sum::<f64>() / v.len() as f64, v)
}

/// Recompute every printed value of Table 2 that its formulas determine.
pub fn table2_recomputed() -> Vec<Table2Row> {
    let (rt, _) = table2_radius_times_thickness_m2();
    let t = PAPER_THICKNESS_M;
    let r = rt / t;
    let mut rows = Vec::new();
    let mut push = |material: &str, quantity: &str, printed: f64, recomputed: f64, how: String| {
        rows.push(Table2Row {
            material: material.into(),
            quantity: quantity.into(),
            printed,
            recomputed,
            ratio: recomputed / printed,
            how,
        });
    };
    let (agg, mas, int) = (&TABLE2[0], &TABLE2[1], &TABLE2[2]);
    for m in [agg, mas] {
        push(m.name, "kstar", m.kstar, theory::t2_stiffness_ratio(m.poisson), "k* = 2(ν + 1)".into());
        let kn = theory::t2_kn(m.young_pa, m.kstar, t);
        push(m.name, "kn_n_per_m", m.kn_n_per_m, kn, format!("kn = 4√3·E·t/(3(3 + k*)), t = {t} m"));
        let kn_inv = 4.0 * 3f64.sqrt() * m.young_pa * t / (3.0 * (3.0 + 1.0 / m.kstar));
        push(
            m.name,
            "kn_n_per_m",
            m.kn_n_per_m,
            kn_inv,
            format!("kn from Eq. (17) with ks = kn/k*: 4√3·E·t/(3(3 + 1/k*)), t = {t} m"),
        );
        let e17 = theory::eq17_hcp_bonded_modulus_pa(m.kn_n_per_m, m.ks_n_per_m, t);
        push(m.name, "young_pa", m.young_pa, e17, format!("E = (3√3/4)kn + (√3/4)ks over t = {t} m, printed kn, ks"));
        // the thickness each printed kn would need under each reading of the kn row
        let per_t = theory::t2_kn(m.young_pa, m.kstar, 1.0);
        push(
            m.name,
            "t_implied_m",
            t,
            m.kn_n_per_m / per_t,
            "t that makes 4√3·E·t/(3(3 + k*)) equal the printed kn".into(),
        );
        let per_t_inv = kn_inv / t;
        push(
            m.name,
            "t_implied_m",
            t,
            m.kn_n_per_m / per_t_inv,
            "t that makes 4√3·E·t/(3(3 + 1/k*)) equal the printed kn".into(),
        );
        // what the printed springs really give on the HCP lattice
        let young = theory::hcp_young_pa(m.kn_n_per_m, m.ks_n_per_m, t);
        push(
            m.name,
            "lattice_young_pa",
            m.young_pa,
            young,
            format!("exact 2D Young's modulus of HCP with printed kn, ks, t = {t} m"),
        );
        let nu = theory::hcp_poisson(m.kn_n_per_m, m.ks_n_per_m);
        push(m.name, "lattice_poisson", m.poisson, nu, "exact HCP ν = (kn − ks)/(3kn + ks), printed kn, ks".into());
    }
    for m in [agg, mas, int] {
        push(
            m.name,
            "ks_n_per_m",
            m.ks_n_per_m,
            theory::t2_ks(m.kn_n_per_m, m.kstar),
            "ks = kn/k* (printed kn, k*)".into(),
        );
        push(
            m.name,
            "tf_n",
            m.tf_n,
            theory::t2_tf(r, m.tensile_strength_pa, t),
            format!("Tf = 2√3Rσt/3, R·t = {rt:.5e} m²"),
        );
        push(
            m.name,
            "sf_n",
            m.sf_n,
            theory::t2_sf(r, m.shear_strength_pa, t),
            format!("Sf = Rτt/2, R·t = {rt:.5e} m²"),
        );
        push(
            m.name,
            "tensile_strength_pa",
            m.tensile_strength_pa,
            theory::t2_tensile_strength(m.tf_n, r) / t,
            "σ = (√3/2)·Tf/R, divided by t".into(),
        );
        push(
            m.name,
            "shear_strength_pa",
            m.shear_strength_pa,
            theory::t2_shear_strength(m.sf_n, r) / t,
            "τ = 2Sf/R, divided by t".into(),
        );
    }
    push(
        "interface",
        "kn_n_per_m",
        int.kn_n_per_m,
        theory::eq22_interface_series(agg.kn_n_per_m, mas.kn_n_per_m),
        "Eq. (22) as printed: series".into(),
    );
    push(
        "interface",
        "kn_n_per_m",
        int.kn_n_per_m,
        theory::eq22_interface_harmonic(agg.kn_n_per_m, mas.kn_n_per_m),
        "harmonic mean 2k₁k₂/(k₁+k₂)".into(),
    );
    push(
        "interface",
        "ks_n_per_m",
        int.ks_n_per_m,
        theory::eq22_interface_series(agg.ks_n_per_m, mas.ks_n_per_m),
        "Eq. (22) as printed: series".into(),
    );
    push(
        "interface",
        "ks_n_per_m",
        int.ks_n_per_m,
        theory::eq22_interface_harmonic(agg.ks_n_per_m, mas.ks_n_per_m),
        "harmonic mean 2k₁k₂/(k₁+k₂)".into(),
    );
    push("interface", "kstar", int.kstar, int.kn_n_per_m / int.ks_n_per_m, "printed kn/ks".into());
    push("mastic", "kstar", mas.kstar, mas.kn_n_per_m / mas.ks_n_per_m, "printed kn/ks".into());
    push("aggregate", "kstar", agg.kstar, agg.kn_n_per_m / agg.ks_n_per_m, "printed kn/ks".into());
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn material(nu: f64) -> Macro {
        Macro {
            young_pa: 20e9,
            poisson: nu,
            tensile_strength_pa: 15.27e6,
            shear_strength_pa: 30.54e6,
            friction: 1.07,
            radius_m: 4.76e-4,
            thickness_m: 0.063,
        }
    }

    #[test]
    fn exact_hcp_roundtrips_e_and_nu() {
        for nu in [-0.5, 0.0, 0.2, 1.0 / 3.0] {
            let m = calibrate(LatticeKind::Hcp, &material(nu), Flavour::Exact { plane: Plane::Stress }).unwrap();
            assert!((m.achieved_young_pa / 20e9 - 1.0).abs() < 1e-12, "nu {nu}: E {}", m.achieved_young_pa);
            assert!((m.achieved_poisson - nu).abs() < 1e-12);
            // strengths: the worst direction of uniaxial tension breaks a bond exactly at σ_t
            assert!(m.achieved_tensile_strength_pa <= 15.27e6 * (1.0 + 1e-9));
        }
    }

    #[test]
    fn mastic_poisson_is_unreachable_with_a_clear_error() {
        let e = calibrate(LatticeKind::Hcp, &material(0.5), Flavour::Exact { plane: Plane::Stress }).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("ν = 0.5") && msg.contains("1/3") || msg.contains("0.333"), "{msg}");
        assert!(matches!(e, Error::PoissonUnreachable { .. }));
    }

    #[test]
    fn paper_flavour_reproduces_table2_strength_forces() {
        let (rt, all) = table2_radius_times_thickness_m2();
        for v in all {
            assert!((v / rt - 1.0).abs() < 1e-3, "R·t spread: {v} vs {rt}");
        }
        let mut m = material(0.2);
        m.thickness_m = PAPER_THICKNESS_M;
        m.radius_m = rt / PAPER_THICKNESS_M;
        let micro = calibrate(LatticeKind::Hcp, &m, Flavour::Paper).unwrap();
        assert!((micro.tensile_n / 529.04 - 1.0).abs() < 1e-3);
        assert!((micro.shear_n / 458.16 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn bad_macro_names_the_field() {
        let mut m = material(0.2);
        m.young_pa = f64::NAN;
        assert!(calibrate(LatticeKind::Hcp, &m, Flavour::Paper).unwrap_err().to_string().contains("young_pa"));
    }
}
