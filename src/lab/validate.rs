//! The paper's Section 2 as a table: every validation case of Secs. 2.1.3, 2.2.3, 2.3.3 and 2.4
//! with the paper's theory, the exact theory, the static oracle's finite-size value and the
//! paper's reported DEM value; and the finite-size law with what each size costs.

use serde::Serialize;

use crate::error::Result;
use crate::lattice::{LatticeKind, PeriodicLattice};
use crate::scene::{BondsSpec, ContactsSpec, LatticeSpec, LoadKind, LoadSpec, Scene, StaticSpec, WallsSpec};
use crate::statics::homogenise;
use crate::theory;

/// The paper's stiffness and bond tests use kn = 1e5 N/m, R = 0.01 m, t = 1 (Secs. 2.1.3, 2.3.3).
pub const PAPER_KN_N_PER_M: f64 = 1.0e5;
/// Ball radius of the paper's validation models, m.
pub const PAPER_RADIUS_M: f64 = 0.01;
/// Tensile bond strength of the paper's bond test, N.
pub const PAPER_TF_N: f64 = 0.5;
/// The model sizes (columns × rows) of Figs. 6 and 8.
pub const PAPER_SIZES: [(u32, u32); 5] = [(5, 10), (10, 20), (20, 40), (40, 80), (60, 120)];
/// Extra sizes for the finite-size law (beyond the paper).
pub const LAW_SIZES: [(u32, u32); 2] = [(100, 200), (200, 400)];

/// One row of the validation table. `case` is a stable id.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationRow {
    /// Stable id, e.g. `stiffness.hcp.ks0.60x120`.
    pub case: String,
    /// Paper section.
    pub section: String,
    /// What is compared (`modulus_pa`, `first_break_stress_pa`, …).
    pub quantity: String,
    /// The paper's closed-form value, Pa (absent where the paper has none).
    pub paper_theory: Option<f64>,
    /// The exact infinite-lattice value, Pa.
    pub exact_theory: f64,
    /// The static oracle's value for this finite model (or the homogenised value for the
    /// anisotropy rows), Pa.
    pub static_oracle: f64,
    /// The paper's reported DEM value, Pa, where the text gives one.
    pub paper_dem: Option<f64>,
    /// `static_oracle / exact_theory`.
    pub static_over_exact: f64,
    /// `paper_theory / exact_theory`.
    pub paper_theory_over_exact: Option<f64>,
    /// `paper_dem / paper_theory` (the paper's own percentage).
    pub paper_dem_over_paper_theory: Option<f64>,
    /// `paper_dem / static_oracle`.
    pub paper_dem_over_static: Option<f64>,
    /// This crate's explicit DEM (quasi-static protocol of [`super::run_dem`]) on the same scene,
    /// when `validate_with_dem` was asked for it (modulus rows: apparent modulus; bond rows: the
    /// first-break stress from the DEM's equilibrium forces scaled like the static oracle's), Pa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dem: Option<f64>,
    /// Balls in the model (0 for homogenised rows: the periodic cell is reported in `dofs`).
    pub balls: usize,
    /// Unknowns solved for.
    pub dofs: usize,
    /// Wall-clock seconds of the solve (machine-dependent; not snapshotted).
    pub seconds: f64,
}

/// How the confined modulus approaches the infinite-lattice value with model size:
/// `1 − E_app/E_∞ ≈ a·rows^(−p)`, fitted on the two largest sizes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FiniteSizeLaw {
    /// Series id (e.g. `stiffness.hcp.ks0`).
    pub series: String,
    /// `(rows, 1 − E_app/E_∞, seconds)` for each size.
    pub points: Vec<(u32, f64, f64)>,
    /// Fitted prefactor a.
    pub prefactor: f64,
    /// Fitted exponent p.
    pub exponent: f64,
}

/// The whole validation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Validation {
    /// Table rows.
    pub rows: Vec<ValidationRow>,
    /// Finite-size laws.
    pub finite_size: Vec<FiniteSizeLaw>,
}

/// A confined scene on the paper's parameters.
pub fn paper_scene(kind: LatticeKind, columns: u32, rows: u32, ks_over_kn: f64, load: LoadKind, bonds: bool) -> Scene {
    Scene {
        name: None,
        lattice: LatticeSpec { kind, columns, rows, radius_m: PAPER_RADIUS_M, thickness_m: 1.0 },
        contacts: ContactsSpec {
            kn_n_per_m: PAPER_KN_N_PER_M,
            ks_n_per_m: ks_over_kn * PAPER_KN_N_PER_M,
            friction: 0.5,
        },
        walls: WallsSpec::default(),
        load: LoadSpec { kind: load, strain: 1e-4 },
        bonds: bonds.then_some(BondsSpec { tensile_strength_n: PAPER_TF_N, shear_strength_n: 1e30 }),
        statics: StaticSpec::default(),
        dem: crate::scene::DemTable::default(),
    }
}

fn ks_label(ks_over_kn: f64) -> &'static str {
    if ks_over_kn == 0.0 { "ks0" } else { "ks_eq_kn" }
}

#[allow(clippy::too_many_arguments)]
fn row(
    case: String,
    section: &str,
    quantity: &str,
    paper_theory: Option<f64>,
    exact: f64,
    stat: f64,
    paper_dem: Option<f64>,
    balls: usize,
    dofs: usize,
    seconds: f64,
) -> ValidationRow {
    ValidationRow {
        case,
        section: section.into(),
        quantity: quantity.into(),
        paper_theory,
        exact_theory: exact,
        static_oracle: stat,
        paper_dem,
        static_over_exact: stat / exact,
        paper_theory_over_exact: paper_theory.map(|p| p / exact),
        paper_dem_over_paper_theory: paper_dem.zip(paper_theory).map(|(d, p)| d / p),
        paper_dem_over_static: paper_dem.map(|d| d / stat),
        dem: None,
        balls,
        dofs,
        seconds,
    }
}

/// Values the paper's text reports for its DEM runs (Pa). Figures 6 and 8 are not in the text, so
/// only the 60 × 120 values and the bond test are known.
fn paper_dem_value(kind: LatticeKind, ks_over_kn: f64, columns: u32) -> Option<f64> {
    match (kind, ks_over_kn == 0.0, columns) {
        (LatticeKind::Hcp, true, 60) => Some(124.9e3),
        (LatticeKind::Hcp, false, 60) => Some(168.5e3),
        _ => None,
    }
}

/// Run the validation. `law` adds the larger sizes of the finite-size law.
pub fn validate(law: bool) -> Result<Validation> {
    validate_with_dem(law, false)
}

/// [`validate`], and with `dem` also run the explicit DEM on every modulus and bond row of the
/// paper's sizes (about 30 s in release on a 2-core box), filling [`ValidationRow::dem`].
pub fn validate_with_dem(law: bool, dem: bool) -> Result<Validation> {
    let dem_value = |scene: &Scene, bond: bool| -> Result<Option<f64>> {
        if !dem {
            return Ok(None);
        }
        let (rep, _) = super::run_dem(scene, &mut |_, _| {})?;
        Ok(if bond { rep.confined.first_break_stress_pa } else { Some(rep.confined.apparent_modulus_pa) })
    };
    let mut rows = Vec::new();
    let mut finite_size = Vec::new();
    let series: [(LatticeKind, f64, &str); 3] =
        [(LatticeKind::Scc, 0.0, "2.1.3"), (LatticeKind::Hcp, 0.0, "2.1.3"), (LatticeKind::Hcp, 1.0, "2.2.3")];
    for (kind, ks_ratio, section) in series {
        let id = format!("stiffness.{}.{}", kind.name(), ks_label(ks_ratio));
        let mut points = Vec::new();
        let sizes: Vec<(u32, u32)> =
            PAPER_SIZES.iter().chain(if law { LAW_SIZES.iter() } else { [].iter() }).copied().collect();
        for (c, r) in sizes {
            let scene = paper_scene(kind, c, r, ks_ratio, LoadKind::ConfinedCompression, false);
            let (rep, _, sol) = super::run_static(&scene)?;
            let exact = rep.theory.exact_constrained_modulus_pa;
            let secs = sol.assembly_s + sol.factor_s + sol.solve_s;
            points.push((r, 1.0 - rep.apparent_modulus_pa / exact, secs));
            if PAPER_SIZES.contains(&(c, r)) {
                let dem = dem_value(&scene, false)?;
                rows.push(ValidationRow {
                    dem,
                    ..row(
                        format!("{id}.{c}x{r}"),
                        section,
                        "modulus_pa",
                        Some(rep.theory.paper_modulus_pa),
                        exact,
                        rep.apparent_modulus_pa,
                        paper_dem_value(kind, ks_ratio, c),
                        rep.balls,
                        sol.dofs,
                        secs,
                    )
                });
            }
        }
        let n = points.len();
        let (r1, d1, _) = points[n - 2];
        let (r2, d2, _) = points[n - 1];
        let exponent = -(d2.abs() / d1.abs()).ln() / (r2 as f64 / r1 as f64).ln();
        let prefactor = d2 * (r2 as f64).powf(exponent);
        finite_size.push(FiniteSizeLaw { series: id, points, prefactor, exponent });
    }
    // The paper's boundary: how much of the 60 × 120 deficit is the wall springs in series with
    // the lattice (spec/equations.md, EQ12). Static only: stiff walls shrink the DEM's time step.
    for (ks_ratio, section) in [(0.0, "2.1.3"), (1.0, "2.2.3")] {
        for wall_kn in [1.0e7, 1.0e10] {
            let mut scene = paper_scene(LatticeKind::Hcp, 60, 120, ks_ratio, LoadKind::ConfinedCompression, false);
            scene.walls.kn_n_per_m = Some(wall_kn);
            let (rep, _, sol) = super::run_static(&scene)?;
            rows.push(row(
                format!("walls.hcp.{}.60x120.kw{wall_kn:e}", ks_label(ks_ratio)),
                section,
                "modulus_pa",
                Some(rep.theory.paper_modulus_pa),
                rep.theory.exact_constrained_modulus_pa,
                rep.apparent_modulus_pa,
                None,
                rep.balls,
                sol.dofs,
                sol.assembly_s + sol.factor_s + sol.solve_s,
            ));
        }
    }
    // Sec. 2.3.3: bond strength, confined tension, 40 × 80 and 60 × 120
    for (kind, ks_ratio, paper_dem) in
        [(LatticeKind::Scc, 0.0, Some(24.7)), (LatticeKind::Hcp, 0.0, Some(38.37)), (LatticeKind::Hcp, 1.0, None)]
    {
        for (c, r) in [(40, 80), (60, 120)] {
            let scene = paper_scene(kind, c, r, ks_ratio, LoadKind::ConfinedTension, true);
            let (rep, _, sol) = super::run_static(&scene)?;
            let secs = sol.assembly_s + sol.factor_s + sol.solve_s;
            let dem = dem_value(&scene, true)?;
            rows.push(ValidationRow {
                dem,
                ..row(
                    format!("bond.{}.{}.{c}x{r}", kind.name(), ks_label(ks_ratio)),
                    "2.3.3",
                    "first_break_stress_pa",
                    rep.theory.paper_first_break_stress_pa,
                    rep.theory.exact_first_break_stress_pa.unwrap_or(f64::NAN),
                    rep.first_break_stress_pa.unwrap_or(f64::NAN),
                    if c == 40 { paper_dem } else { None },
                    rep.balls,
                    sol.dofs,
                    secs,
                )
            });
        }
    }
    // Sec. 2.4: modulus against loading direction, homogenised periodic lattice
    for (kind, ks_ratio) in
        [(LatticeKind::Hcp, 0.0), (LatticeKind::Hcp, 1.0), (LatticeKind::Scc, 0.5), (LatticeKind::Scc, 1.0)]
    {
        let (kn, ks) = (PAPER_KN_N_PER_M, ks_ratio * PAPER_KN_N_PER_M);
        let cell = PeriodicLattice::new(kind, 4, 4, PAPER_RADIUS_M)?;
        let h = homogenise(&cell, kn, ks, 1.0)?;
        let exact = theory::exact_stiffness(kind, kn, ks, 1.0);
        let label = if ks_ratio == 0.0 {
            "ks0".to_string()
        } else if ks_ratio == 1.0 {
            "ks_eq_kn".into()
        } else {
            format!("ks{ks_ratio}kn")
        };
        for deg in (0..=90).step_by(15) {
            let phi = (deg as f64).to_radians();
            let paper =
                (kind == LatticeKind::Hcp && deg <= 30).then(|| theory::eq23_paper_anisotropy_pa(phi, kn, ks, 1.0));
            for (quantity, ex, st) in [
                ("constrained_modulus_pa", exact.constrained_modulus_pa(phi), h.stiffness.constrained_modulus_pa(phi)),
                ("young_pa", exact.young_pa(phi), h.stiffness.young_pa(phi)),
            ] {
                rows.push(row(
                    format!("anisotropy.{}.{label}.{quantity}.phi{deg:02}", kind.name()),
                    "2.4",
                    quantity,
                    paper,
                    ex,
                    st,
                    None,
                    0,
                    h.dofs,
                    h.seconds,
                ));
            }
        }
    }
    Ok(Validation { rows, finite_size })
}
