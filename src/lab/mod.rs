//! Experiments: a scene becomes a model, a solver runs it, the measurements become a report.
//! Each experiment states what it needs so the solver models only that.

mod dem;
mod rate;
pub(crate) mod validate;

pub use self::dem::{
    CHECK_EVERY, DemCost, DemReport, HistorySample, LoadSchedule, QuasiStatic, ServoOutcome, TWIN_TOLERANCE,
    TradeoffRow, TwinCheck, inward_displacement_m, inward_velocity_m_per_s, quasi_static, ramp_fraction, run_dem,
    servo_hold, tradeoff, tradeoff_plot, twin_check,
};

pub use self::rate::{RateRun, RateSample, constant_rate_run};
pub use self::validate::{FiniteSizeLaw, Validation, ValidationRow, validate, validate_with_dem};

use serde::Serialize;

use crate::contact::{BondCheck, break_factor};
use crate::error::Result;
use crate::lattice::LatticeKind;
use crate::model::Model;
use crate::scene::{LoadKind, Scene};
use crate::statics::{self, RotationDofs, StaticSolution};
use crate::theory;

/// The first contact to reach its bond strength under proportional loading.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FirstBreak {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// `tensile_break` or `shear_break`.
    pub mode: BondCheck,
    /// Its normal force at the break, N (tension positive).
    pub fn_n: f64,
    /// Its shear force at the break, N.
    pub fs_n: f64,
}

/// The theory values a confined scene is compared with.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfinedTheory {
    /// The paper's modulus for this lattice: Eq. (6) for SCC, Eq. (17) (Eq. (12) when `ks = 0`) for HCP, Pa.
    pub paper_modulus_pa: f64,
    /// The exact constrained modulus of the infinite lattice (what a confined test measures), Pa.
    pub exact_constrained_modulus_pa: f64,
    /// The exact 2D Young's modulus along y of the infinite lattice, Pa.
    pub exact_young_pa: f64,
    /// The exact 2D Poisson's ratio along y.
    pub exact_poisson: f64,
    /// The paper's tensile strength (Eq. (19) SCC, Eq. (21) HCP), Pa, when bonds are given and the
    /// load is confined tension.
    pub paper_first_break_stress_pa: Option<f64>,
    /// Exact first-break stress of the infinite lattice under the scene's confined load, Pa, when
    /// bonds are given and something can break (in compression only a finite shear strength can).
    pub exact_first_break_stress_pa: Option<f64>,
}

/// What a confined run cost and what was modelled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticCost {
    /// Unknowns solved for.
    pub dofs: usize,
    /// Whether rotation DOFs were modelled (dropped when `ks = 0`: they are then decoupled).
    pub rotation_modelled: bool,
    /// Stored lower-triangle matrix entries.
    pub matrix_nonzeros: usize,
    /// Assembly seconds.
    pub assembly_s: f64,
    /// Factorisation seconds.
    pub factor_s: f64,
    /// Solve + post-processing seconds.
    pub solve_s: f64,
    /// Equilibrium residual (see [`StaticSolution::relative_residual`]).
    pub relative_residual: f64,
    /// Balls whose rotation was pinned to remove a force-free counter-rotating (gear) mechanism:
    /// one per bipartite component of the contact graph (the square lattice; never HCP with ≥ 2
    /// columns). Forces are unaffected.
    pub rotations_pinned: Vec<u32>,
}

/// Result of a confined compression/tension run. Field names are a stable interface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConfinedReport {
    /// Scene name.
    pub scene: String,
    /// `static` or `dem`.
    pub solver: String,
    /// `hcp` / `scc`.
    pub lattice: LatticeKind,
    /// Balls per row.
    pub columns: u32,
    /// Rows.
    pub rows: u32,
    /// Number of balls.
    pub balls: usize,
    /// Ball–ball contacts.
    pub contacts: usize,
    /// Ball–wall contacts.
    pub wall_contacts: usize,
    /// `confined_compression` / `confined_tension`.
    pub load: LoadKind,
    /// Box width `W`, m.
    pub width_m: f64,
    /// Box height `H`, m.
    pub height_m: f64,
    /// Thickness `t`, m.
    pub thickness_m: f64,
    /// Nominal strain `|Δ|/H`.
    pub strain: f64,
    /// Force the balls exert on the top wall against its motion, N (positive when the specimen
    /// resists, in compression and in tension alike).
    pub top_wall_force_n: f64,
    /// `top_wall_force_n / (W·t)`, Pa.
    pub stress_pa: f64,
    /// `stress_pa / strain`, Pa.
    pub apparent_modulus_pa: f64,
    /// Stress at which the first contact reaches a bond strength (linear scaling), Pa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break_stress_pa: Option<f64>,
    /// Nominal strain at the first break.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break_strain: Option<f64>,
    /// The first contact to break.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break: Option<FirstBreak>,
    /// Closed-form comparisons.
    pub theory: ConfinedTheory,
    /// Cost of the static solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_cost: Option<StaticCost>,
}

/// Top-wall displacement of the scene's load, m (walls: bottom, top, left, right).
pub fn wall_displacements(scene: &Scene, height_m: f64) -> Vec<[f64; 2]> {
    vec![[0.0, 0.0], [0.0, scene.load.kind.sign() * scene.load.strain * height_m], [0.0, 0.0], [0.0, 0.0]]
}

/// Closed-form values for a scene.
pub fn confined_theory(scene: &Scene) -> ConfinedTheory {
    let (kn, ks, t, r) =
        (scene.contacts.kn_n_per_m, scene.contacts.ks_n_per_m, scene.lattice.thickness_m, scene.lattice.radius_m);
    let kind = scene.lattice.kind;
    let exact = theory::exact_stiffness(kind, kn, ks, t);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let paper_modulus_pa = match kind {
        LatticeKind::Scc => theory::eq06_scc_modulus_pa(kn, t),
        LatticeKind::Hcp => theory::eq17_hcp_bonded_modulus_pa(kn, ks, t),
    };
    let tension = scene.load.kind == LoadKind::ConfinedTension;
    let (paper_fb, exact_fb) = match &scene.bonds {
        Some(b) => (
            // Eqs. (19) and (21) are tensile strengths: they say nothing about a compression test
            tension.then(|| match kind {
                LatticeKind::Scc => theory::eq19_scc_tensile_strength_pa(b.tensile_strength_n, r, t),
                LatticeKind::Hcp => theory::eq21_hcp_tensile_strength_pa(b.tensile_strength_n, r, t),
            }),
            theory::confined_first_break_pa(kind, kn, ks, r, t, b.tensile_strength_n, b.shear_strength_n, tension),
        ),
        None => (None, None),
    };
    ConfinedTheory {
        paper_modulus_pa,
        exact_constrained_modulus_pa: exact.constrained_modulus_pa(half_pi),
        exact_young_pa: exact.young_pa(half_pi),
        exact_poisson: exact.poisson(half_pi),
        paper_first_break_stress_pa: paper_fb,
        exact_first_break_stress_pa: exact_fb,
    }
}

/// The first bond to break when the solved forces are scaled proportionally.
///
/// Forces below `1e-12` of the largest contact force are round-off of a force that is exactly zero
/// (e.g. the unstrained horizontal bonds of a confined box) and are not scaled up into a break.
pub fn first_break(model: &Model, fn_n: &[f64], fs_n: &[f64]) -> Option<(f64, FirstBreak)> {
    let largest = fn_n.iter().chain(fs_n).fold(0.0f64, |m, f| m.max(f.abs()));
    let floor = 1e-12 * largest;
    let significant = |f: f64| if f.abs() > floor { f } else { 0.0 };
    let mut best: Option<(f64, FirstBreak)> = None;
    for (k, c) in model.contacts.iter().enumerate() {
        let Some(bond) = model.laws[c.law as usize].bond else { continue };
        let (factor, mode) = break_factor(significant(fn_n[k]), significant(fs_n[k]), &bond);
        if factor.is_finite() && best.as_ref().is_none_or(|(f, _)| factor < *f) {
            best = Some((factor, FirstBreak { i: c.i, j: c.j, mode, fn_n: fn_n[k] * factor, fs_n: fs_n[k] * factor }));
        }
    }
    best
}

/// Run a confined scene with the static oracle. Returns the report and the full solution
/// (displacements, every contact force).
pub fn run_static(scene: &Scene) -> Result<(ConfinedReport, Model, StaticSolution)> {
    let (lattice, model) = scene.build()?;
    let rotation = if scene.statics.always_rotate { RotationDofs::Always } else { RotationDofs::Auto };
    let disp = wall_displacements(scene, lattice.height_m);
    // force-free counter-rotating (gear) modes are found and pinned by the solver itself
    let sol = statics::solve(&model, &disp, rotation, &[])?;
    let top = model.wall_index("top").unwrap_or(1);
    // the wall moves along ±y; the balls' force on it opposes that motion
    let top_wall_force_n = -scene.load.kind.sign() * sol.wall_force_n[top][1];
    let report =
        confined_report(scene, &lattice, &model, "static", top_wall_force_n, &sol.contact_fn_n, &sol.contact_fs_n);
    let report = ConfinedReport {
        static_cost: Some(StaticCost {
            dofs: sol.dofs,
            rotation_modelled: sol.rotation_modelled,
            matrix_nonzeros: sol.matrix_nonzeros,
            assembly_s: sol.assembly_s,
            factor_s: sol.factor_s,
            solve_s: sol.solve_s,
            relative_residual: sol.relative_residual,
            rotations_pinned: sol.gear_pins.clone(),
        }),
        ..report
    };
    Ok((report, model, sol))
}

/// Assemble a [`ConfinedReport`] from a top-wall force and the contact forces at the scene's
/// strain (shared by both solvers).
pub fn confined_report(
    scene: &Scene,
    lattice: &crate::lattice::BoxLattice,
    model: &Model,
    solver: &str,
    top_wall_force_n: f64,
    fn_n: &[f64],
    fs_n: &[f64],
) -> ConfinedReport {
    let t = scene.lattice.thickness_m;
    let stress_pa = top_wall_force_n / (lattice.width_m * t);
    let fb = if scene.bonds.is_some() { first_break(model, fn_n, fs_n) } else { None };
    ConfinedReport {
        scene: scene.display_name(),
        solver: solver.to_string(),
        lattice: scene.lattice.kind,
        columns: scene.lattice.columns,
        rows: scene.lattice.rows,
        balls: model.balls.len(),
        contacts: model.contacts.len(),
        wall_contacts: model.wall_contacts.len(),
        load: scene.load.kind,
        width_m: lattice.width_m,
        height_m: lattice.height_m,
        thickness_m: t,
        strain: scene.load.strain,
        top_wall_force_n,
        stress_pa,
        apparent_modulus_pa: stress_pa / scene.load.strain,
        first_break_stress_pa: fb.as_ref().map(|(f, _)| f * stress_pa),
        first_break_strain: fb.as_ref().map(|(f, _)| f * scene.load.strain),
        first_break: fb.map(|(_, b)| b),
        theory: confined_theory(scene),
        static_cost: None,
    }
}
