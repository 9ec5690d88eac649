//! The confined box tests (documented in the [`lab`](crate::lab) module docs, "The confined box tests").

use serde::Serialize;

use crate::contact::{BondCheck, ContactLaw, break_factor};
use crate::dynamics::{Energy, Servo, Simulation};
use crate::error::{Error, Result};
use crate::exec::{
    Dem, Drive, LinearStatic, LoadGauge, Measurements, Observer, Protocol, RampDuration, Sample, Sampling, StaticCost,
    Termination,
};
use crate::lattice::{BoxLattice, LatticeKind};
use crate::model::Model;
use crate::scene::{DemTable, LoadKind, Scene};
use crate::statics::{RotationDofs, StaticSolution};
use crate::theory;

/// A confined box test: what the experiment is, independent of how it was written down.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxTest {
    /// Name used in reports.
    pub name: String,
    /// Packing.
    pub kind: LatticeKind,
    /// Balls per row.
    pub columns: u32,
    /// Rows.
    pub rows: u32,
    /// Ball radius, m.
    pub radius_m: f64,
    /// Thickness, m.
    pub thickness_m: f64,
    /// The ball–ball law (with the bond strengths, if any).
    pub law: ContactLaw,
    /// Wall–ball normal stiffness, N/m.
    pub wall_kn_n_per_m: f64,
    /// Compression or tension.
    pub load: LoadKind,
    /// Nominal strain `|Δ|/H` of the top-wall displacement.
    pub strain: f64,
    /// Model rotations even when `ks = 0` (static oracle).
    pub always_rotate: bool,
    /// The DEM's settings and quasi-static protocol.
    pub dem: DemTable,
}

impl BoxTest {
    /// The test a scene describes.
    pub fn from_scene(scene: &Scene) -> Self {
        BoxTest {
            name: scene.display_name(),
            kind: scene.lattice.kind,
            columns: scene.lattice.columns,
            rows: scene.lattice.rows,
            radius_m: scene.lattice.radius_m,
            thickness_m: scene.lattice.thickness_m,
            law: scene.contact_law(),
            wall_kn_n_per_m: scene.wall_kn_n_per_m(),
            load: scene.load.kind,
            strain: scene.load.strain,
            always_rotate: scene.statics.always_rotate,
            dem: scene.dem.clone(),
        }
    }

    /// The lattice and the model (walls bottom, top, left, right).
    pub fn build(&self) -> Result<(BoxLattice, Model)> {
        let lattice = BoxLattice::new(self.kind, self.columns, self.rows, self.radius_m)?;
        let model = Model::from_box_lattice(&lattice, self.law, self.wall_kn_n_per_m, self.thickness_m)?;
        Ok((lattice, model))
    }

    /// Top-wall displacement of the load, m (walls: bottom, top, left, right).
    pub fn top_displacement_m(&self, lattice: &BoxLattice) -> f64 {
        self.load.sign() * self.strain * lattice.height_m
    }

    fn gauge_top(&self, model: &Model) -> LoadGauge {
        let top = model.wall_index("top").unwrap_or(1) as u32;
        LoadGauge { name: "top wall".into(), walls: vec![top], direction: [0.0, self.load.sign()] }
    }

    /// The static oracle's protocol: the top wall displaced by `±strain·H`, the others fixed.
    pub fn static_protocol(&self, lattice: &BoxLattice, model: &Model) -> Protocol {
        let top = model.wall_index("top").unwrap_or(1);
        let mut drives = vec![Drive::Fixed; model.walls.len()];
        drives[top] =
            Drive::Ramp { displacement_m: [0.0, self.top_displacement_m(lattice)], duration: RampDuration::Steps(1) };
        Protocol {
            drives,
            gauge: self.gauge_top(model),
            termination: Termination::equilibrium(self.dem.unbalanced_ratio, 1),
            sampling: Sampling::Every(1),
        }
    }

    /// The P-wave speed `c = √(M/ρ_eff)`, m/s, with `ρ_eff = m/(A_ball·t)`.
    pub fn wave_speed_m_per_s(&self) -> f64 {
        let modulus = self.theory().exact_constrained_modulus_pa;
        let r = self.radius_m;
        let rho_eff = self.dem.density_kg_per_m3 * std::f64::consts::PI * r * r / self.kind.area_per_ball_m2(r);
        (modulus / rho_eff).sqrt()
    }

    /// The DEM's quasi-static protocol (see the [`lab`](crate::lab) module docs): the ramp, or the servo.
    pub fn dem_protocol(&self, lattice: &BoxLattice, model: &Model) -> Result<Protocol> {
        let p = &self.dem;
        let mut drives = vec![Drive::Fixed; model.walls.len()];
        for (name, v) in &p.wall_velocity_m_per_s {
            let w = model
                .wall_index(name)
                .ok_or_else(|| Error::Scene(format!("dem.wall_velocity_m_per_s.{name}: the model has no such wall")))?;
            drives[w] = Drive::Velocity { velocity_m_per_s: *v };
        }
        let wave_speed = self.wave_speed_m_per_s();
        let termination = Termination::equilibrium(p.unbalanced_ratio, p.max_steps);
        let sampling = |duration: RampDuration| {
            if p.history_every > 0 {
                Sampling::Every(p.history_every)
            } else {
                Sampling::Over { duration, samples: 200 }
            }
        };
        if let Some(name) = &p.servo_wall {
            let w = model
                .wall_index(name)
                .ok_or_else(|| Error::Scene(format!("dem.servo_wall = \"{name}\": the model has no such wall")))?;
            let target = p.servo_stress_pa.ok_or_else(|| Error::Scene("dem.servo_stress_pa is required".into()))?;
            let (wall_len, depth) = servo_lengths(lattice, model.walls[w].normal);
            let area = wall_len * self.thickness_m;
            let modulus = self.theory().exact_constrained_modulus_pa;
            let transit = depth / wave_speed;
            // as fast as the ramp would go: the estimated displacement |σ*|/M·L in ramp_transits transits
            let cap =
                p.servo_max_velocity_m_per_s.unwrap_or(target.abs() / modulus * depth / (p.ramp_transits * transit));
            drives[w] = Drive::Servo(Servo {
                target_stress_pa: target,
                area_m2: area,
                gain_factor: p.servo_gain_factor,
                max_velocity_m_per_s: cap,
            });
            return Ok(Protocol {
                drives,
                gauge: LoadGauge {
                    name: format!("{name} wall"),
                    walls: vec![w as u32],
                    direction: model.walls[w].normal,
                },
                termination: Termination { servo_tolerance: Some(p.servo_tolerance), ..termination },
                sampling: sampling(RampDuration::Seconds(p.ramp_transits * transit)),
            });
        }
        let top = model.wall_index("top").unwrap_or(1);
        let transit = lattice.height_m / wave_speed;
        let duration = match p.ramp_steps {
            Some(n) => RampDuration::Steps(n),
            None => RampDuration::Seconds(p.ramp_transits * transit),
        };
        drives[top] = Drive::Ramp { displacement_m: [0.0, self.top_displacement_m(lattice)], duration };
        Ok(Protocol { drives, gauge: self.gauge_top(model), termination, sampling: sampling(duration) })
    }

    /// Closed-form values for this test.
    pub fn theory(&self) -> ConfinedTheory {
        confined_theory(self.kind, &self.law, self.radius_m, self.thickness_m, self.load)
    }
}

/// The wall's length and the specimen's length along the wall's normal, m.
fn servo_lengths(lattice: &BoxLattice, normal: [f64; 2]) -> (f64, f64) {
    if normal[1].abs() > normal[0].abs() {
        (lattice.width_m, lattice.height_m)
    } else {
        (lattice.height_m, lattice.width_m)
    }
}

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

/// The theory values a confined test is compared with.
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
    /// Exact first-break stress of the infinite lattice under the test's confined load, Pa, when
    /// bonds are given and something can break (in compression only a finite shear strength can).
    pub exact_first_break_stress_pa: Option<f64>,
}

/// Closed-form values for a confined test of lattice `kind` with contact `law`, balls of
/// `radius_m`, thickness `thickness_m`, under `load`.
pub fn confined_theory(
    kind: LatticeKind,
    law: &ContactLaw,
    radius_m: f64,
    thickness_m: f64,
    load: LoadKind,
) -> ConfinedTheory {
    let (kn, ks, t, r) = (law.kn_n_per_m, law.ks_n_per_m, thickness_m, radius_m);
    let exact = theory::exact_stiffness(kind, kn, ks, t);
    let half_pi = std::f64::consts::FRAC_PI_2;
    let paper_modulus_pa = match kind {
        LatticeKind::Scc => theory::eq06_scc_modulus_pa(kn, t),
        LatticeKind::Hcp => theory::eq17_hcp_bonded_modulus_pa(kn, ks, t),
    };
    let tension = load == LoadKind::ConfinedTension;
    let (paper_fb, exact_fb) = match &law.bond {
        Some(b) => (
            // Eqs. (19) and (21) are tensile strengths: they say nothing about a compression test
            tension.then(|| match kind {
                LatticeKind::Scc => theory::eq19_scc_tensile_strength_pa(b.tensile_n, r, t),
                LatticeKind::Hcp => theory::eq21_hcp_tensile_strength_pa(b.tensile_n, r, t),
            }),
            theory::confined_first_break_pa(kind, kn, ks, r, t, b.tensile_n, b.shear_n, tension),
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
    /// `stress_pa / strain`, Pa. After bond breaks (DEM) this is the secant modulus of the damaged
    /// box, not the lattice's modulus: see `bonds_broken`.
    pub apparent_modulus_pa: f64,
    /// Stress at which the first contact reaches a bond strength, Pa: by linear scaling of the
    /// forces when no bond broke during the run, the measured wall stress at the first break when
    /// one did (`first_break_source` says which).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break_stress_pa: Option<f64>,
    /// Nominal strain at the first break.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break_strain: Option<f64>,
    /// The first contact to break.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break: Option<FirstBreak>,
    /// `proportional_scaling` (the elastic forces scaled to the first strength reached) or
    /// `measured` (a bond broke during the DEM run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_break_source: Option<String>,
    /// Closed-form comparisons.
    pub theory: ConfinedTheory,
    /// Cost of the static solve.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_cost: Option<StaticCost>,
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
        if !c.bonded {
            continue;
        }
        let Some(bond) = model.laws[c.law as usize].bond else { continue };
        let (factor, mode) = break_factor(significant(fn_n[k]), significant(fs_n[k]), &bond);
        if factor.is_finite() && best.as_ref().is_none_or(|(f, _)| factor < *f) {
            best = Some((factor, FirstBreak { i: c.i, j: c.j, mode, fn_n: fn_n[k] * factor, fs_n: fs_n[k] * factor }));
        }
    }
    best
}

/// Assemble a [`ConfinedReport`] from the test, its lattice and model, the solver's name, the load
/// on the gauge (`top_wall_force_n`, N) at `strain`, and the measurements.
fn confined_report(
    test: &BoxTest,
    lattice: &BoxLattice,
    model: &Model,
    m: &Measurements,
    top_wall_force_n: f64,
    strain: f64,
    load: LoadKind,
) -> ConfinedReport {
    let t = test.thickness_m;
    let stress_pa = top_wall_force_n / (lattice.width_m * t);
    let bonds = test.law.bond.is_some();
    let (fb_stress, fb_strain, fb, source) = match m.breaks.first() {
        // a bond broke during the run: the proportional estimate from the final (damaged) state
        // would be meaningless; report what was measured
        Some(b) => {
            let s = b.load_n / (lattice.width_m * t);
            let e = b.displacement_m / lattice.height_m;
            let first = FirstBreak { i: b.i, j: b.j, mode: b.mode, fn_n: b.fn_n, fs_n: b.fs_n };
            (Some(s), Some(e.abs()), Some(first), Some("measured"))
        }
        None if bonds => {
            let (fnn, fs) = m.contacts.initial(model.contacts.len());
            match first_break(model, &fnn, &fs) {
                Some((f, b)) => (Some(f * stress_pa), Some(f * strain), Some(b), Some("proportional_scaling")),
                None => (None, None, None, None),
            }
        }
        None => (None, None, None, None),
    };
    ConfinedReport {
        scene: test.name.clone(),
        solver: m.solver.to_string(),
        lattice: test.kind,
        columns: test.columns,
        rows: test.rows,
        balls: model.balls.len(),
        contacts: model.contacts.len(),
        wall_contacts: model.wall_contacts.len(),
        load,
        width_m: lattice.width_m,
        height_m: lattice.height_m,
        thickness_m: t,
        strain,
        top_wall_force_n,
        stress_pa,
        apparent_modulus_pa: stress_pa / strain,
        first_break_stress_pa: fb_stress,
        first_break_strain: fb_strain,
        first_break: fb,
        first_break_source: source.map(String::from),
        theory: confined_theory(test.kind, &test.law, test.radius_m, test.thickness_m, load),
        static_cost: None,
    }
}

/// A box run: the report, the model and what the executor measured (every contact force, the
/// walls, the breaks).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxRun<R> {
    /// The report ([`ConfinedReport`] for the static oracle, [`DemReport`] for the DEM).
    pub report: R,
    /// The model that was solved.
    pub model: Model,
    /// The executor's measurements.
    pub measurements: Measurements,
}

fn static_run(scene: &Scene) -> Result<(ConfinedReport, Model, Measurements, StaticSolution)> {
    let test = BoxTest::from_scene(scene);
    let (lattice, model) = test.build()?;
    let rotation = if test.always_rotate { RotationDofs::Always } else { RotationDofs::Auto };
    let protocol = test.static_protocol(&lattice, &model);
    let (m, sol) = LinearStatic::new(rotation).run_with_solution(&model, &protocol, &mut super::Quiet)?;
    let mut report = confined_report(&test, &lattice, &model, &m, m.load_n, test.strain, test.load);
    report.static_cost = m.statics.clone();
    Ok((report, model, m, sol))
}

/// Run a confined scene with the static oracle ([`LinearStatic`]). Returns the report, the model
/// and the full solution (displacements, every contact force).
pub fn run_static(scene: &Scene) -> Result<(ConfinedReport, Model, StaticSolution)> {
    let (report, model, _, sol) = static_run(scene)?;
    Ok((report, model, sol))
}

/// [`run_static`], returning the measurements instead of the solver's solution.
pub fn static_box_run(scene: &Scene) -> Result<BoxRun<ConfinedReport>> {
    let (report, model, measurements, _) = static_run(scene)?;
    Ok(BoxRun { report, model, measurements })
}

/// The loading schedule of a DEM run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadSchedule {
    /// `half_cosine_ramp_then_hold` or `servo_<wall>_then_hold`.
    pub profile: String,
    /// Target top-wall displacement along y, m (negative: down, compression); for a servo, the
    /// servo wall's final inward displacement.
    pub target_displacement_m: f64,
    /// Steps of the ramp (servo: until the stress first came within tolerance).
    pub ramp_steps: u64,
    /// Ramp duration, s.
    pub ramp_duration_s: f64,
    /// P-wave speed `√(M/ρ_eff)`, m/s.
    pub wave_speed_m_per_s: f64,
    /// Transit time `L/c`, s.
    pub transit_time_s: f64,
    /// Mean nominal strain rate of the ramp, 1/s.
    pub mean_strain_rate_per_s: f64,
}

/// What the DEM run cost and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemCost {
    /// Time step, s.
    pub dt_s: f64,
    /// Guaranteed-stable critical step, s.
    pub dt_crit_s: f64,
    /// `dt / dt_crit`.
    pub dt_factor: f64,
    /// Local damping α.
    pub local_damping: f64,
    /// Ball density, kg/m³.
    pub density_kg_per_m3: f64,
    /// Steps taken in total.
    pub steps: u64,
    /// Steps of the hold after the ramp.
    pub hold_steps: u64,
    /// `mean_unbalanced_over_mean_contact_force`.
    pub criterion: String,
    /// Target of the criterion.
    pub target_ratio: f64,
    /// Its final value.
    pub final_ratio: f64,
    /// Whether the criterion was met before `max_steps`.
    pub converged: bool,
    /// Cell-grid contact searches.
    pub contact_searches: u64,
    /// Wall-clock seconds of the stepping (machine-dependent).
    pub wall_s: f64,
    /// Ball-steps per second of this run (machine-dependent).
    pub ball_steps_per_s: f64,
    /// Times the step was reduced because contacts that formed stiffened the assembly
    /// ([`crate::dynamics::Simulation::dt_s`]; `dt_s` is then the final step); absent when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub dt_reductions: u64,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// A DEM confined run: the same fields as the static report (flattened) plus the DEM's own.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DemReport {
    /// The fields shared with the static oracle (`solver = "dem"`).
    #[serde(flatten)]
    pub confined: ConfinedReport,
    /// The loading schedule.
    pub schedule: LoadSchedule,
    /// Cost and convergence.
    pub dem: DemCost,
    /// Energies at the end, J.
    pub energy: Energy,
    /// Bonds broken during the run (tension, shear).
    pub bonds_broken: [u64; 2],
    /// Wall stress at the step of the first bond break, Pa (when one broke).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_first_break_stress_pa: Option<f64>,
    /// Largest top-wall stress seen during the run, Pa (positive = resisting).
    pub peak_stress_pa: f64,
}

/// One history row of a box run (`run --history`): the gauge wall's force and stress, the
/// energies and counters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistorySample {
    /// Step.
    pub step: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Displacement along y of the gauge wall (the top wall, or the servo wall), m.
    pub top_displacement_m: f64,
    /// Force of the balls on the gauge wall against its motion, N.
    pub top_wall_force_n: f64,
    /// `top_wall_force_n/(W·t)` (servo: the wall's compressive stress), Pa.
    pub stress_pa: f64,
    /// Kinetic energy, J.
    pub kinetic_j: f64,
    /// Elastic energy, J.
    pub strain_j: f64,
    /// Damping dissipation so far, J.
    pub damping_j: f64,
    /// Wall work so far, J.
    pub wall_work_j: f64,
    /// Mean force ratio at this step.
    pub unbalanced_ratio: f64,
    /// Bonds broken so far.
    pub bonds_broken: u64,
    /// Inward normal displacement of the driven wall (the servo wall, else the top wall), m.
    pub driven_wall_displacement_m: f64,
    /// Inward normal velocity of the driven wall over the last step, m/s.
    pub driven_wall_velocity_m_per_s: f64,
}

impl HistorySample {
    /// CSV header matching [`HistorySample::csv_row`].
    pub const CSV_HEADER: &'static str = "step,time_s,top_displacement_m,top_wall_force_n,stress_pa,kinetic_j,strain_j,damping_j,wall_work_j,unbalanced_ratio,bonds_broken,driven_wall_displacement_m,driven_wall_velocity_m_per_s";
    /// One CSV row.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{:.9e},{:.9e},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e},{:.6e},{:.4e},{},{:.9e},{:.9e}",
            self.step,
            self.time_s,
            self.top_displacement_m,
            self.top_wall_force_n,
            self.stress_pa,
            self.kinetic_j,
            self.strain_j,
            self.damping_j,
            self.wall_work_j,
            self.unbalanced_ratio,
            self.bonds_broken,
            self.driven_wall_displacement_m,
            self.driven_wall_velocity_m_per_s
        )
    }

    /// The box row of a general sample: `wall` is the gauge wall with inward `normal`; `area_m2`
    /// turns its load into a stress; `servo` reads the stress first (the servo's own quantity).
    fn from_sample(s: &Sample, wall: usize, normal: [f64; 2], area_m2: f64, servo: bool) -> Self {
        let e = s.energy.unwrap_or_default();
        let w = &s.walls[wall];
        let (force, stress) = if servo {
            let sigma = s.load_n / area_m2;
            (sigma * area_m2, sigma)
        } else {
            (s.load_n, s.load_n / area_m2)
        };
        HistorySample {
            step: s.step,
            time_s: s.time_s,
            top_displacement_m: w.displacement_m[1],
            top_wall_force_n: force,
            stress_pa: stress,
            kinetic_j: e.kinetic_j,
            strain_j: e.strain_j,
            damping_j: e.damping_j,
            wall_work_j: e.wall_work_j,
            unbalanced_ratio: s.unbalanced_ratio,
            bonds_broken: s.bonds_broken[0] + s.bonds_broken[1],
            driven_wall_displacement_m: w.displacement_m[0] * normal[0] + w.displacement_m[1] * normal[1],
            driven_wall_velocity_m_per_s: w.velocity_m_per_s[0] * normal[0] + w.velocity_m_per_s[1] * normal[1],
        }
    }
}

/// Adapts a closure over box history rows to an [`Observer`].
struct BoxHistory<'a> {
    wall: usize,
    normal: [f64; 2],
    area_m2: f64,
    servo: bool,
    observe: &'a mut dyn FnMut(&HistorySample, f64),
}

impl Observer for BoxHistory<'_> {
    fn sample(&mut self, s: &Sample, fraction_done: f64) {
        (self.observe)(&HistorySample::from_sample(s, self.wall, self.normal, self.area_m2, self.servo), fraction_done)
    }
}

/// Run a confined scene with the DEM quasi-statically (see the [`lab`](crate::lab) module docs): the `[load]`
/// ramp on the top wall, or the stress servo when `[dem] servo_wall` is given. `observe(sample,
/// fraction_done)` is called at every history sample (progress bars, CSV writers observe from
/// outside).
pub fn run_dem(scene: &Scene, observe: &mut dyn FnMut(&HistorySample, f64)) -> Result<(DemReport, Simulation)> {
    let (report, _, _, sim) = dem_run(scene, observe)?;
    Ok((report, sim))
}

/// [`run_dem`], returning the model and the measurements instead of the solver's final state.
pub fn dem_box_run(scene: &Scene, observe: &mut dyn FnMut(&HistorySample, f64)) -> Result<BoxRun<DemReport>> {
    let (report, model, measurements, _) = dem_run(scene, observe)?;
    Ok(BoxRun { report, model, measurements })
}

fn dem_run(
    scene: &Scene,
    observe: &mut dyn FnMut(&HistorySample, f64),
) -> Result<(DemReport, Model, Measurements, Simulation)> {
    let test = BoxTest::from_scene(scene);
    let (lattice, model) = test.build()?;
    let protocol = test.dem_protocol(&lattice, &model)?;
    let servo = protocol.servo();
    let gauge = protocol.gauge.walls[0] as usize;
    let normal = model.walls[gauge].normal;
    let area = match servo {
        Some((_, s)) => s.area_m2,
        None => lattice.width_m * test.thickness_m,
    };
    let mut obs = BoxHistory { wall: gauge, normal, area_m2: area, servo: servo.is_some(), observe };
    let (m, sim) = Dem::new(test.dem.solver()).run_with_state(&model, &protocol, &mut obs)?;
    let d = m.dem.expect("the DEM executor reports its run");
    let wave_speed = test.wave_speed_m_per_s();
    let (confined, schedule) = match servo {
        None => {
            let target = test.top_displacement_m(&lattice);
            let ramp_steps = match protocol.drives[gauge] {
                Drive::Ramp { duration, .. } => duration.steps(d.dt_s),
                _ => 0,
            };
            let schedule = LoadSchedule {
                profile: "half_cosine_ramp_then_hold".into(),
                target_displacement_m: target,
                ramp_steps,
                ramp_duration_s: ramp_steps as f64 * d.dt_s,
                wave_speed_m_per_s: wave_speed,
                transit_time_s: lattice.height_m / wave_speed,
                mean_strain_rate_per_s: test.strain / (ramp_steps as f64 * d.dt_s),
            };
            (confined_report(&test, &lattice, &model, &m, m.load_n, test.strain, test.load), schedule)
        }
        Some((_, s)) => {
            let name = test.dem.servo_wall.clone().unwrap_or_default();
            let (_, depth) = servo_lengths(&lattice, normal);
            let inward = m.walls[gauge].displacement_m[0] * normal[0] + m.walls[gauge].displacement_m[1] * normal[1];
            let strain = inward / depth;
            let stress = m.load_n / s.area_m2;
            let load = if stress >= 0.0 { LoadKind::ConfinedCompression } else { LoadKind::ConfinedTension };
            let force = stress.abs() * lattice.width_m * test.thickness_m;
            let reached = d.servo_reached_step.unwrap_or(m.steps);
            let schedule = LoadSchedule {
                profile: format!("servo_{name}_then_hold"),
                target_displacement_m: inward,
                ramp_steps: reached,
                ramp_duration_s: reached as f64 * d.dt_s,
                wave_speed_m_per_s: wave_speed,
                transit_time_s: depth / wave_speed,
                mean_strain_rate_per_s: strain.abs() / (reached as f64 * d.dt_s),
            };
            (confined_report(&test, &lattice, &model, &m, force, strain.abs(), load), schedule)
        }
    };
    let criterion = if servo.is_some() {
        "servo_stress_within_tolerance_and_mean_unbalanced_over_mean_contact_force"
    } else {
        "mean_unbalanced_over_mean_contact_force"
    };
    let area = match servo {
        Some((_, s)) => s.area_m2,
        None => lattice.width_m * test.thickness_m,
    };
    let report = DemReport {
        confined,
        schedule,
        dem: DemCost {
            dt_s: d.dt_s,
            dt_crit_s: d.dt_crit_s,
            dt_factor: d.dt_s / d.dt_crit_s,
            local_damping: test.dem.local_damping,
            density_kg_per_m3: test.dem.density_kg_per_m3,
            steps: m.steps,
            hold_steps: d.hold_steps,
            criterion: criterion.into(),
            target_ratio: test.dem.unbalanced_ratio,
            final_ratio: m.final_ratio,
            converged: m.converged(),
            contact_searches: d.contact_searches,
            wall_s: d.wall_s,
            ball_steps_per_s: d.ball_steps_per_s,
            dt_reductions: d.dt_reductions,
        },
        energy: m.energy.unwrap_or_default(),
        bonds_broken: m.bonds_broken(),
        measured_first_break_stress_pa: m.breaks.first().map(|b| b.load_n / area),
        peak_stress_pa: m.peak_load_n / area,
    };
    Ok((report, model, m, sim))
}
