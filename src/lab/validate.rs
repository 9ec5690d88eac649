//! The paper's Section 2 as a table: every validation case of Secs. 2.1.3, 2.2.3, 2.3.3 and 2.4
//! with the paper's theory, the exact theory, the static oracle's finite-size value and the
//! paper's reported DEM value; and the finite-size law with what each size costs.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::exec::{Drive, Executor, LinearStatic, LoadGauge, Protocol, Quiet, RampDuration, Sampling, Termination};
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
    rows.extend(strength_and_boundary_rows()?);
    Ok(Validation { rows, finite_size })
}

// ------------------------------------------------------------------ strength by loading direction
//
// spec/equations.md: the rigid-wall box (BOXRW), the first bond break of the HCP lattice by
// loading (FBCN, FBCR, FBUB, FBUN, FBPS) and at the centre of an IDT disc (IDTB), each closed form
// of `theory` against a computation that does not use it.

/// Rows `rigid_box.*`, `strength.*`, `idt_centre.*` and `bond.hcp.*.along_rows.*`.
fn strength_and_boundary_rows() -> Result<Vec<ValidationRow>> {
    let mut rows = rigid_box_rows()?;
    for ks_ratio in [0.0, 1.0] {
        for (c, r) in [(40, 80), (60, 120)] {
            rows.push(along_rows_box_row(ks_ratio, c, r)?);
        }
    }
    let (strength, idt) = first_break_rows()?;
    rows.extend(strength);
    rows.extend(idt);
    Ok(rows)
}

/// Wall stiffness standing in for a rigid wall in the static oracle, N/m (1e6 × the paper's kn:
/// the wall springs' compliance then costs 4.2e-7 of the 5 × 10 modulus and 2.6e-8 of the
/// 60 × 120 one, and the round-off of the solve, ~rows·(kw/kn)·ε, less than 3e-8).
pub const RIGID_WALL_KN_N_PER_M: f64 = 1.0e11;

/// `rigid_box.hcp.<ks>.<size>`: the confined modulus of each paper size with rigid walls, static
/// oracle against the exact finite-box value `BOXRW` (here in the `exact_theory` column).
fn rigid_box_rows() -> Result<Vec<ValidationRow>> {
    let mut rows = Vec::new();
    for (ks_ratio, section) in [(0.0, "2.1.3"), (1.0, "2.2.3")] {
        for (c, r) in PAPER_SIZES {
            let mut scene = paper_scene(LatticeKind::Hcp, c, r, ks_ratio, LoadKind::ConfinedCompression, false);
            scene.walls.kn_n_per_m = Some(RIGID_WALL_KN_N_PER_M);
            let (rep, _, sol) = super::run_static(&scene)?;
            let (kn, ks) = (scene.contacts.kn_n_per_m, scene.contacts.ks_n_per_m);
            rows.push(row(
                format!("rigid_box.hcp.{}.{c}x{r}", ks_label(ks_ratio)),
                section,
                "modulus_pa",
                Some(rep.theory.paper_modulus_pa),
                theory::boxrw_hcp_rigid_wall_box_modulus_pa(c, r, kn, ks, scene.lattice.thickness_m),
                rep.apparent_modulus_pa,
                None,
                rep.balls,
                sol.dofs,
                sol.assembly_s + sol.factor_s + sol.solve_s,
            ));
        }
    }
    Ok(rows)
}

/// The first-break stress of the infinite HCP lattice computed without the closed forms of
/// [`theory`]: the numerically homogenised stiffness of a periodic 4 × 4 cell, its compliance for
/// the strain of a stress state, and a scan over every bond of the cell (its own bond vectors)
/// with [`crate::contact::break_factor`]. The homogenised fluctuations vanish (the HCP lattice is
/// affine: checked), so the affine bond forces are the cell's bond forces.
struct HomogenisedBonds {
    cell: PeriodicLattice,
    stiffness: crate::theory::Stiffness2d,
    compliance: [[f64; 3]; 3],
    lattice: theory::BondedHcp,
    seconds: f64,
    dofs: usize,
}

/// How a first-break row loads the infinite lattice (lattice axes: rows along x).
#[derive(Clone, Copy)]
enum Load {
    /// The stress state `[σxx, σyy, σxy]` (Pa per unit of the result).
    Stress([f64; 3]),
    /// Uniaxial strain along axis 0 (x) or 1 (y); the result is the stress along that axis.
    Confined(usize),
}

impl HomogenisedBonds {
    fn new(lattice: theory::BondedHcp) -> Result<Self> {
        let cell = PeriodicLattice::new(LatticeKind::Hcp, 4, 4, lattice.radius_m)?;
        let h = homogenise(&cell, lattice.kn_n_per_m, lattice.ks_n_per_m, lattice.thickness_m)?;
        if h.max_fluctuation_over_r > 1e-9 {
            return Err(Error::Solve(format!(
                "the homogenised HCP cell is not affine (fluctuation {:.3e}·R): the bond scan would miss it",
                h.max_fluctuation_over_r
            )));
        }
        let compliance = h.stiffness.compliance().ok_or_else(|| {
            Error::Invalid(format!("the HCP lattice with ks = {} N/m has a singular stiffness", lattice.ks_n_per_m))
        })?;
        Ok(HomogenisedBonds { cell, stiffness: h.stiffness, compliance, lattice, seconds: h.seconds, dofs: h.dofs })
    }

    /// The multiple of the strain `[εxx, εyy, γxy]` at which the first bond breaks, or `None`
    /// when none ever does.
    fn first_break_of_strain(&self, strain: [f64; 3]) -> Option<f64> {
        let (exx, eyy, exy) = (strain[0], strain[1], strain[2] / 2.0);
        let l = &self.lattice;
        let bond = crate::contact::BondStrength { tensile_n: l.tensile_n, shear_n: l.shear_n };
        let factor = self.cell.bonds.iter().fold(f64::INFINITY, |best, &(_, _, v)| {
            let len = (v[0] * v[0] + v[1] * v[1]).sqrt();
            let (n, t) = ([v[0] / len, v[1] / len], [-v[1] / len, v[0] / len]);
            let stretch = [exx * v[0] + exy * v[1], exy * v[0] + eyy * v[1]];
            let normal_n = l.kn_n_per_m * (n[0] * stretch[0] + n[1] * stretch[1]);
            let shear_n = l.ks_n_per_m * (t[0] * stretch[0] + t[1] * stretch[1]);
            best.min(crate::contact::break_factor(normal_n, shear_n, &bond).0)
        });
        factor.is_finite().then_some(factor)
    }

    /// The first-break stress of `load`, Pa: the multiple of the stress state, or the stress along
    /// the confined axis (homogenised stiffness × the first-break strain).
    fn first_break_pa(&self, load: Load) -> Option<f64> {
        match load {
            Load::Stress(stress) => {
                let s = &self.compliance;
                self.first_break_of_strain([0, 1, 2].map(|a| (0..3).map(|b| s[a][b] * stress[b]).sum()))
            }
            Load::Confined(axis) => {
                let mut strain = [0.0; 3];
                strain[axis] = 1.0;
                self.first_break_of_strain(strain).map(|f| f * self.stiffness.c[axis][axis])
            }
        }
    }

    /// Pure shear of unit magnitude in every orientation (0.25° steps: the tensile principal axis at
    /// φ), the smallest first-break multiple.
    fn pure_shear_worst_pa(&self) -> Option<f64> {
        (0..720)
            .filter_map(|step| {
                let two_phi = 2.0 * (step as f64 * 0.25).to_radians();
                self.first_break_pa(Load::Stress([two_phi.cos(), -two_phi.cos(), two_phi.sin()]))
            })
            .reduce(f64::min)
    }
}

/// One infinite-lattice loading of the first-break rows: id, closed form, load.
type Loading = (&'static str, fn(&theory::BondedHcp) -> Option<f64>, Load);

/// `strength.hcp.<material>.<loading>` and `idt_centre.hcp.<material>.rows_<orientation>`: the
/// closed forms `FBCN`…`FBPS` and `IDTB` against [`HomogenisedBonds`], for the paper's bond test
/// (ks = 0, ks = kn) and Table 2's materials ([`theory::BondedHcp::table2`]). Rows where no bond ever breaks are left out. Returns the `strength.*` and
/// the `idt_centre.*` rows.
fn first_break_rows() -> Result<(Vec<ValidationRow>, Vec<ValidationRow>)> {
    use theory::IdtRows;
    let loadings: [Loading; 4] = [
        ("confined_normal", theory::fbcn_confined_normal_to_rows_first_break_pa, Load::Confined(1)),
        ("confined_along", theory::fbcr_confined_along_rows_first_break_pa, Load::Confined(0)),
        ("uniaxial_along", theory::fbub_uniaxial_along_bond_first_break_pa, Load::Stress([1.0, 0.0, 0.0])),
        ("uniaxial_normal", theory::fbun_uniaxial_normal_to_rows_first_break_pa, Load::Stress([0.0, 1.0, 0.0])),
    ];
    // materials: (label, lattice, the paper's tensile strength, its shear strength if it gives one)
    let mut materials: Vec<(String, theory::BondedHcp, f64, Option<f64>)> = [0.0, 1.0]
        .iter()
        .map(|&k| {
            let l = theory::BondedHcp::paper_bond_test(k * PAPER_KN_N_PER_M);
            (ks_label(k).to_string(), l, l.eq21_pa(), None)
        })
        .collect();
    for m in &crate::calibrate::TABLE2 {
        let l = theory::BondedHcp::table2(m);
        materials.push((format!("table2_{}", m.name), l, m.tensile_strength_pa, Some(m.shear_strength_pa)));
    }
    let (mut strength, mut idt) = (Vec::new(), Vec::new());
    for (label, lattice, paper_tensile, paper_shear) in &materials {
        let h = HomogenisedBonds::new(*lattice)?;
        let push = |rows: &mut Vec<ValidationRow>,
                    case: String,
                    section: &str,
                    quantity: &str,
                    paper: Option<f64>,
                    exact: Option<f64>,
                    num: Option<f64>| {
            if let (Some(exact), Some(num)) = (exact, num) {
                rows.push(row(case, section, quantity, paper, exact, num, None, 0, h.dofs, h.seconds));
            }
        };
        // the bond test's loadings for both ks; for Table 2 only the aggregate (Sec. 4.2)
        if label.starts_with("ks") || label == "table2_aggregate" {
            let section = if label.starts_with("ks") { "2.3.3" } else { "4.2" };
            for (name, closed_form, load) in loadings {
                let case = format!("strength.hcp.{label}.{name}");
                let (exact, num) = (closed_form(lattice), h.first_break_pa(load));
                push(&mut strength, case, section, "first_break_stress_pa", Some(*paper_tensile), exact, num);
            }
            let case = format!("strength.hcp.{label}.pure_shear");
            let exact = theory::fbps_pure_shear_first_break_pa(lattice);
            push(
                &mut strength,
                case,
                section,
                "first_break_shear_stress_pa",
                *paper_shear,
                exact,
                h.pure_shear_worst_pa(),
            );
        }
        for (name, rows_lie, stress) in
            [("horizontal", IdtRows::Horizontal, [1.0, -3.0, 0.0]), ("vertical", IdtRows::Vertical, [-3.0, 1.0, 0.0])]
        {
            let case = format!("idt_centre.hcp.{label}.rows_{name}");
            let exact = theory::idtb_centre_first_break_pa(rows_lie, lattice);
            let num = h.first_break_pa(Load::Stress(stress));
            push(&mut idt, case, "4.3", "first_break_splitting_stress_pa", Some(*paper_tensile), exact, num);
        }
    }
    Ok((strength, idt))
}

/// The right wall moved out (+x) by `displacement_m`, the others fixed; the gauge reads the right
/// wall along +x, so its load is the pull the balls resist with (positive in tension,
/// spec/conventions.md "Signs of forces").
fn along_rows_protocol(model: &crate::model::Model, right: usize, displacement_m: f64, ratio: f64) -> Protocol {
    let mut drives = vec![Drive::Fixed; model.walls.len()];
    drives[right] = Drive::Ramp { displacement_m: [displacement_m, 0.0], duration: RampDuration::Steps(1) };
    Protocol {
        drives,
        gauge: LoadGauge { name: "right wall".into(), walls: vec![right as u32], direction: [1.0, 0.0] },
        termination: Termination::equilibrium(ratio, 1),
        sampling: Sampling::Every(1),
    }
}

/// `bond.hcp.<ks>.along_rows.<size>`: the paper's bond test turned through 90° — the same confined
/// box pulled along the rows (right wall moved out by `strain·W`, the others fixed), the static
/// oracle's first-break stress (right-wall force / (H·t), scaled to the first break) against
/// `FBCR`.
fn along_rows_box_row(ks_ratio: f64, columns: u32, rows: u32) -> Result<ValidationRow> {
    let scene = paper_scene(LatticeKind::Hcp, columns, rows, ks_ratio, LoadKind::ConfinedTension, true);
    let (lattice, model) = scene.build()?;
    let right =
        model.wall_index("right").ok_or_else(|| Error::Invalid("the box model has no wall called \"right\"".into()))?;
    let protocol = along_rows_protocol(&model, right, scene.load.strain * lattice.width_m, scene.dem.unbalanced_ratio);
    let m = LinearStatic::default().run(&model, &protocol, &mut Quiet)?;
    let stress_pa = m.load_n / (lattice.height_m * scene.lattice.thickness_m);
    let first = super::first_break(&model, &m.contacts.fn_n, &m.contacts.fs_n).map(|(f, _)| f * stress_pa);
    let cost = m.statics.ok_or_else(|| Error::Invalid("the linear static executor returned no cost record".into()))?;
    let bonds =
        scene.bonds.as_ref().map_or((f64::INFINITY, f64::INFINITY), |b| (b.tensile_strength_n, b.shear_strength_n));
    let lattice_bonds = theory::BondedHcp {
        kn_n_per_m: scene.contacts.kn_n_per_m,
        ks_n_per_m: scene.contacts.ks_n_per_m,
        radius_m: scene.lattice.radius_m,
        thickness_m: scene.lattice.thickness_m,
        tensile_n: bonds.0,
        shear_n: bonds.1,
    };
    Ok(row(
        format!("bond.hcp.{}.along_rows.{columns}x{rows}", ks_label(ks_ratio)),
        "2.3.3",
        "first_break_stress_pa",
        Some(lattice_bonds.eq21_pa()),
        theory::fbcr_confined_along_rows_first_break_pa(&lattice_bonds).unwrap_or(f64::NAN),
        first.unwrap_or(f64::NAN),
        None,
        model.balls.len(),
        cost.dofs,
        cost.seconds(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::{RotationDofs, solve};

    /// The along-rows row reads its stress from the executor's gauge: bit for bit `−F_x` of the
    /// right wall in the solve with that wall moved out (the sign the row chose at its call site
    /// before it went through the executor), positive in tension, and the contact forces are the
    /// solve's.
    #[test]
    fn along_rows_gauge_is_the_right_walls_pull() {
        let scene = paper_scene(LatticeKind::Hcp, 5, 10, 1.0, LoadKind::ConfinedTension, true);
        let (lattice, model) = scene.build().unwrap();
        let right = model.wall_index("right").unwrap();
        let d = scene.load.strain * lattice.width_m;
        let m = LinearStatic::default().run(&model, &along_rows_protocol(&model, right, d, 1e-4), &mut Quiet).unwrap();
        let mut disp = vec![[0.0; 2]; model.walls.len()];
        disp[right] = [d, 0.0];
        let sol = solve(&model, &disp, RotationDofs::Auto, &[]).unwrap();
        assert!(m.load_n > 0.0, "a wall pulled out is resisted: {}", m.load_n);
        assert_eq!(m.load_n.to_bits(), (-sol.wall_force_n[right][0]).to_bits());
        assert_eq!(m.contacts.fn_n, sol.contact_fn_n);
        assert_eq!(m.contacts.fs_n, sol.contact_fs_n);
    }
}
