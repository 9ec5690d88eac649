//! The confined experiments run with the explicit DEM solver: the quasi-static protocol, the twin
//! check against the static oracle, and the speed/accuracy trade-off sweep.
//!
//! # Quasi-static protocol
//! The top wall is moved from rest to its target displacement `Δ = ±strain·H` along a half-cosine
//! ramp `Δ(τ) = Δ·(1 − cos πτ)/2`, `τ = step/ramp_steps` (zero velocity at both ends, so it excites
//! little), over `ramp_transits` P-wave transit times `H/c`, `c = √(M/ρ_eff)` (`M` the exact
//! constrained modulus, `ρ_eff = m/(A_ball·t)`). It is then held while local damping removes the
//! kinetic energy, until PFC's mean force ratio (mean |unbalanced force| / mean |contact force|)
//! falls below `[dem] unbalanced_ratio`, checked every [`CHECK_EVERY`] steps.
//!
//! # Stress servo
//! With `[dem] servo_wall` and `servo_stress_pa` the named wall is driven by the stress servo of
//! [`crate::dynamics::Servo`] instead of the ramp (the other walls stay fixed unless they have a
//! prescribed velocity): it closes in on the target stress σ* (compression positive) no faster
//! than `servo_max_velocity_m_per_s`, then holds until `|σ − σ*| ≤ servo_tolerance·|σ*|` and the
//! mean force ratio is below `unbalanced_ratio` (both checked every [`CHECK_EVERY`] steps). The
//! report's strain is then the result, the wall's inward displacement over the specimen length
//! along its normal, and the apparent modulus is `σ/strain`.
//!
//! Initial ball–ball contacts are bonded (glued: tension allowed) with the scene's strengths, or
//! with infinite strengths when the scene has no `[bonds]` — the static oracle's linear springs.

use std::time::Instant;

use serde::Serialize;

use super::{ConfinedReport, confined_report, confined_theory, run_static};
use crate::dynamics::{Energy, Simulation};
use crate::error::Result;
use crate::scene::Scene;

/// Steps between two equilibrium checks during the hold.
pub const CHECK_EVERY: u64 = 20;

/// Relative tolerance of the twin check on the apparent modulus at small strain (≤ 1e-4).
pub const TWIN_TOLERANCE: f64 = 1e-3;

/// The loading schedule of a DEM run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadSchedule {
    /// `half_cosine_ramp_then_hold`.
    pub profile: String,
    /// Target top-wall displacement along y, m (negative: down, compression).
    pub target_displacement_m: f64,
    /// Steps of the ramp.
    pub ramp_steps: u64,
    /// Ramp duration, s.
    pub ramp_duration_s: f64,
    /// P-wave speed `√(M/ρ_eff)`, m/s.
    pub wave_speed_m_per_s: f64,
    /// Transit time `H/c`, s.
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
}

impl DemCost {
    /// The cost of a finished run of `sim` with `params`: `hold_steps` after the loading phase,
    /// ended by `criterion`; `(final_ratio, converged, wall_s)` as the protocol measured them.
    fn of(
        sim: &Simulation,
        params: &crate::dynamics::DemParams,
        hold_steps: u64,
        criterion: &str,
        (final_ratio, converged, wall_s): (f64, bool, f64),
        balls: usize,
    ) -> Self {
        let steps = sim.counters.steps;
        DemCost {
            dt_s: sim.dt_s,
            dt_crit_s: sim.dt_crit_s,
            dt_factor: sim.dt_s / sim.dt_crit_s,
            local_damping: params.local_damping,
            density_kg_per_m3: params.density_kg_per_m3,
            steps,
            hold_steps,
            criterion: criterion.into(),
            target_ratio: params.unbalanced_ratio,
            final_ratio,
            converged,
            contact_searches: sim.counters.contact_searches,
            wall_s,
            ball_steps_per_s: (steps as f64 * balls as f64) / wall_s.max(1e-12),
        }
    }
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

/// One history sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistorySample {
    /// Step.
    pub step: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Top-wall displacement along y, m.
    pub top_displacement_m: f64,
    /// Force of the balls on the top wall against its motion, N.
    pub top_wall_force_n: f64,
    /// `top_wall_force_n/(W·t)`, Pa.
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
}

/// The ramp profile: fraction of the target displacement at `step` of `ramp_steps`.
pub fn ramp_fraction(step: u64, ramp_steps: u64) -> f64 {
    if step >= ramp_steps { 1.0 } else { 0.5 * (1.0 - (std::f64::consts::PI * step as f64 / ramp_steps as f64).cos()) }
}

/// How a quasi-static load ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuasiStatic {
    /// Final mean force ratio.
    pub final_ratio: f64,
    /// The criterion was met.
    pub converged: bool,
    /// Largest wall force against the motion seen, N.
    pub peak_force_n: f64,
    /// Wall force at the step of the first bond break, N.
    pub first_break_force_n: Option<f64>,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// The quasi-static protocol on any model: move wall `wall` along y to `target_m` on the
/// half-cosine ramp of `ramp_steps` steps, then hold until the mean force ratio is below
/// `params.unbalanced_ratio` (or `params.max_steps`). `observe(sample, fraction_done)` sees a
/// history sample every `every` steps; `area_m2` turns the wall force into a stress.
#[allow(clippy::too_many_arguments)]
pub fn quasi_static(
    sim: &mut Simulation,
    params: &crate::dynamics::DemParams,
    wall: usize,
    target_m: f64,
    ramp_steps: u64,
    every: u64,
    area_m2: f64,
    observe: &mut dyn FnMut(&HistorySample, f64),
) -> Result<QuasiStatic> {
    // the balls' force on the wall against its motion (positive when the specimen resists)
    let sign = if target_m < 0.0 { -1.0 } else { 1.0 };
    let wall_force = |sim: &Simulation| -sign * sim.walls[wall].force_n[1];
    let mut peak = f64::NEG_INFINITY;
    let mut first_break = None;
    let mut ratio = f64::INFINITY;
    let mut converged = false;
    let started = Instant::now();
    let sample = |sim: &mut Simulation, ratio: f64, observe: &mut dyn FnMut(&HistorySample, f64), frac: f64| {
        sim.update_strain_energy();
        let f = wall_force(sim);
        observe(&history_sample(sim, wall, f, f / area_m2, ratio), frac);
    };
    while sim.counters.steps < params.max_steps {
        let n = sim.counters.steps;
        sim.set_wall_displacement(wall, [0.0, target_m * ramp_fraction(n + 1, ramp_steps)])?;
        let broken_before = sim.counters.tensile_breaks + sim.counters.shear_breaks;
        sim.step()?;
        let f = wall_force(sim);
        peak = peak.max(f);
        if first_break.is_none() && sim.counters.tensile_breaks + sim.counters.shear_breaks > broken_before {
            first_break = Some(f);
        }
        let done = sim.counters.steps;
        if done >= ramp_steps && (done - ramp_steps) % CHECK_EVERY == 0 {
            ratio = sim.balance().ratio;
            converged = ratio < params.unbalanced_ratio;
        }
        if done % every == 0 || converged {
            if sim.track_energy {
                sim.update_strain_energy();
                sim.check_energy()?;
            }
            let frac = if done < ramp_steps {
                0.5 * done as f64 / ramp_steps as f64
            } else {
                0.5 + 0.5 * (ratio.ln() / params.unbalanced_ratio.ln()).clamp(0.0, 1.0)
            };
            sample(sim, ratio, observe, frac);
        }
        if converged {
            break;
        }
    }
    sim.update_strain_energy();
    Ok(QuasiStatic {
        final_ratio: ratio,
        converged,
        peak_force_n: peak,
        first_break_force_n: first_break,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// One history row of the run: the wall `wall`'s force and stress as measured by the caller, the
/// energies and counters of `sim` (its strain energy must be up to date).
fn history_sample(sim: &Simulation, wall: usize, force_n: f64, stress_pa: f64, ratio: f64) -> HistorySample {
    let e = sim.energy;
    HistorySample {
        step: sim.counters.steps,
        time_s: sim.time_s(),
        top_displacement_m: sim.walls[wall].point_m[1] - sim.walls[wall].initial_point_m[1],
        top_wall_force_n: force_n,
        stress_pa,
        kinetic_j: e.kinetic_j,
        strain_j: e.strain_j,
        damping_j: e.damping_j,
        wall_work_j: e.wall_work_j,
        unbalanced_ratio: ratio,
        bonds_broken: sim.counters.tensile_breaks + sim.counters.shear_breaks,
        driven_wall_displacement_m: inward_displacement_m(sim, wall),
        driven_wall_velocity_m_per_s: inward_velocity_m_per_s(sim, wall),
    }
}

/// Inward normal displacement of wall `w` from its start, m.
pub fn inward_displacement_m(sim: &Simulation, w: usize) -> f64 {
    let wall = &sim.walls[w];
    (wall.point_m[0] - wall.initial_point_m[0]) * wall.normal[0]
        + (wall.point_m[1] - wall.initial_point_m[1]) * wall.normal[1]
}

/// Inward normal velocity of wall `w` over the last step, m/s.
pub fn inward_velocity_m_per_s(sim: &Simulation, w: usize) -> f64 {
    let wall = &sim.walls[w];
    wall.velocity_m_per_s[0] * wall.normal[0] + wall.velocity_m_per_s[1] * wall.normal[1]
}

/// How a servo run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ServoOutcome {
    /// Final mean force ratio.
    pub final_ratio: f64,
    /// Final compressive wall stress, Pa.
    pub stress_pa: f64,
    /// Both criteria met.
    pub converged: bool,
    /// First step at which the stress was within the tolerance of the target.
    pub reached_step: Option<u64>,
    /// Largest compressive wall stress seen, Pa (the servo's overshoot shows here).
    pub peak_stress_pa: f64,
    /// Wall stress at the step of the first bond break, Pa.
    pub first_break_stress_pa: Option<f64>,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// Step a simulation whose wall `wall` carries a servo (see [`Simulation::set_servo`]) until
/// `|σ − σ*| ≤ params.servo_tolerance·|σ*|` and the mean force ratio is below
/// `params.unbalanced_ratio` (checked every [`CHECK_EVERY`] steps), or `params.max_steps`.
/// `observe` sees a history sample every `every` steps (`fraction_done` is a rough estimate).
pub fn servo_hold(
    sim: &mut Simulation,
    params: &crate::dynamics::DemParams,
    wall: usize,
    every: u64,
    observe: &mut dyn FnMut(&HistorySample, f64),
) -> Result<ServoOutcome> {
    let crate::dynamics::WallDrive::Servo(servo) = sim.walls[wall].drive else {
        return Err(crate::error::Error::Invalid(format!("wall '{}' has no servo", sim.walls[wall].name)));
    };
    let (target, area) = (servo.target_stress_pa, servo.area_m2);
    let tol = params.servo_tolerance * target.abs();
    let started = Instant::now();
    let (mut ratio, mut converged, mut reached, mut peak, mut first_break) =
        (f64::INFINITY, false, None, f64::NEG_INFINITY, None);
    while sim.counters.steps < params.max_steps {
        let broken_before = sim.counters.tensile_breaks + sim.counters.shear_breaks;
        sim.step()?;
        let sigma = sim.walls[wall].normal_stress_pa(area);
        peak = peak.max(sigma);
        if first_break.is_none() && sim.counters.tensile_breaks + sim.counters.shear_breaks > broken_before {
            first_break = Some(sigma);
        }
        let done = sim.counters.steps;
        let within = (sigma - target).abs() <= tol;
        if within && reached.is_none() {
            reached = Some(done);
        }
        if done % CHECK_EVERY == 0 {
            ratio = sim.balance().ratio;
            converged = within && ratio < params.unbalanced_ratio;
        }
        if done % every == 0 || converged {
            sim.update_strain_energy();
            if sim.track_energy {
                sim.check_energy()?;
            }
            let frac = if reached.is_none() {
                0.5 * (sigma / target).clamp(0.0, 1.0)
            } else {
                0.5 + 0.5 * (ratio.ln() / params.unbalanced_ratio.ln()).clamp(0.0, 1.0)
            };
            observe(&history_sample(sim, wall, sigma * area, sigma, ratio), frac);
        }
        if converged {
            break;
        }
    }
    sim.update_strain_energy();
    Ok(ServoOutcome {
        final_ratio: ratio,
        stress_pa: sim.walls[wall].normal_stress_pa(area),
        converged,
        reached_step: reached,
        peak_stress_pa: peak,
        first_break_stress_pa: first_break,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Give the walls of `[dem] wall_velocity_m_per_s` their prescribed velocities.
fn prescribe_velocities(scene: &Scene, model: &crate::model::Model, sim: &mut Simulation) -> Result<()> {
    for (name, v) in &scene.dem.wall_velocity_m_per_s {
        let w = model.wall_index(name).ok_or_else(|| {
            crate::error::Error::Scene(format!("dem.wall_velocity_m_per_s.{name}: the model has no such wall"))
        })?;
        sim.set_wall_velocity(w, *v)?;
    }
    Ok(())
}

/// Run a confined scene with the DEM quasi-statically (see the module docs): the `[load]` ramp
/// on the top wall, or the stress servo when `[dem] servo_wall` is given. `observe(sample,
/// fraction_done)` is called at every history sample (progress bars, CSV writers observe from
/// outside).
pub fn run_dem(scene: &Scene, observe: &mut dyn FnMut(&HistorySample, f64)) -> Result<(DemReport, Simulation)> {
    let p = &scene.dem;
    let (lattice, model) = scene.build()?;
    let mut sim = Simulation::new(&model, p)?;
    prescribe_velocities(scene, &model, &mut sim)?;
    if let Some(name) = &p.servo_wall {
        return run_servo(scene, name, &lattice, &model, sim, observe);
    }
    let top = model.wall_index("top").unwrap_or(1);
    let sign = scene.load.kind.sign();
    let target = sign * scene.load.strain * lattice.height_m;
    // P-wave transit time of the specimen: c = √(M/ρ_eff), ρ_eff = m/(A_ball·t)
    let modulus = confined_theory(scene).exact_constrained_modulus_pa;
    let r = scene.lattice.radius_m;
    let rho_eff = p.density_kg_per_m3 * std::f64::consts::PI * r * r / scene.lattice.kind.area_per_ball_m2(r);
    let wave_speed = (modulus / rho_eff).sqrt();
    let transit = lattice.height_m / wave_speed;
    let ramp_steps = p.ramp_steps.unwrap_or_else(|| ((p.ramp_transits * transit / sim.dt_s).ceil() as u64).max(1));
    let every = if p.history_every > 0 { p.history_every } else { (ramp_steps * 2 / 400).max(1) };
    let area = lattice.width_m * scene.lattice.thickness_m;
    let qs = quasi_static(&mut sim, p, top, target, ramp_steps, every, area, observe)?;
    let top_wall_force_n = -sign * sim.walls[top].force_n[1];
    let (fnn, fs) = sim.initial_contact_forces(model.contacts.len());
    let confined = confined_report(scene, &lattice, &model, "dem", top_wall_force_n, &fnn, &fs);
    let steps = sim.counters.steps;
    let report = DemReport {
        confined,
        schedule: LoadSchedule {
            profile: "half_cosine_ramp_then_hold".into(),
            target_displacement_m: target,
            ramp_steps,
            ramp_duration_s: ramp_steps as f64 * sim.dt_s,
            wave_speed_m_per_s: wave_speed,
            transit_time_s: transit,
            mean_strain_rate_per_s: scene.load.strain / (ramp_steps as f64 * sim.dt_s),
        },
        dem: DemCost::of(
            &sim,
            p,
            steps.saturating_sub(ramp_steps),
            "mean_unbalanced_over_mean_contact_force",
            (qs.final_ratio, qs.converged, qs.wall_s),
            model.balls.len(),
        ),
        energy: sim.energy,
        bonds_broken: [sim.counters.tensile_breaks, sim.counters.shear_breaks],
        measured_first_break_stress_pa: qs.first_break_force_n.map(|f| f / area),
        peak_stress_pa: qs.peak_force_n / area,
    };
    Ok((report, sim))
}

/// The twin check of one scene: both oracles and their relative difference.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TwinCheck {
    /// Scene name.
    pub scene: String,
    /// Static apparent modulus, Pa.
    pub static_modulus_pa: f64,
    /// DEM apparent modulus, Pa.
    pub dem_modulus_pa: f64,
    /// `dem/static − 1`.
    pub relative_difference: f64,
    /// The tolerance that applies (`TWIN_TOLERANCE` at strain ≤ 1e-4).
    pub tolerance: f64,
    /// `|relative_difference| ≤ tolerance` and the DEM converged.
    pub pass: bool,
    /// Static first-break stress, Pa (bonded scenes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_first_break_stress_pa: Option<f64>,
    /// DEM first-break stress (linear scaling of its equilibrium forces, as the static), Pa.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dem_first_break_stress_pa: Option<f64>,
    /// The DEM run.
    pub dem: DemCost,
}

/// Run both oracles on a scene and compare.
pub fn twin_check(scene: &Scene) -> Result<TwinCheck> {
    let (st, _, _) = run_static(scene)?;
    let (dm, _) = run_dem(scene, &mut |_, _| {})?;
    let rel = dm.confined.apparent_modulus_pa / st.apparent_modulus_pa - 1.0;
    // beyond 1e-4 the geometric nonlinearity (relative size ~ strain) is physics, not error
    let tolerance = TWIN_TOLERANCE.max(10.0 * scene.load.strain);
    Ok(TwinCheck {
        scene: st.scene.clone(),
        static_modulus_pa: st.apparent_modulus_pa,
        dem_modulus_pa: dm.confined.apparent_modulus_pa,
        relative_difference: rel,
        tolerance,
        pass: rel.abs() <= tolerance && dm.dem.converged,
        static_first_break_stress_pa: st.first_break_stress_pa,
        dem_first_break_stress_pa: dm.confined.first_break_stress_pa,
        dem: dm.dem,
    })
}

/// One run of the trade-off sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TradeoffRow {
    /// `40x80` or `60x120`.
    pub size: String,
    /// Which knob this row varies (`ramp_transits`, `local_damping`, `dt_factor`, `unbalanced_ratio`).
    pub varied: String,
    /// Ramp duration in transit times.
    pub ramp_transits: f64,
    /// Local damping α.
    pub local_damping: f64,
    /// dt / dt_crit.
    pub dt_factor: f64,
    /// Equilibrium criterion.
    pub unbalanced_ratio: f64,
    /// Nominal strain.
    pub strain: f64,
    /// `|E_dem/E_static − 1|` (includes the geometric nonlinearity, ~0.4·strain for HCP ks = 0).
    pub error: f64,
    /// `|E_dem/E_ref − 1|` against a tightly converged DEM run at the same strain: the error of the
    /// protocol alone. The reference asks for a mean force ratio of 1e-9 within 100,000 steps (local
    /// damping stalls near 1.4e-10 on 40×80 at strain 1e-4 and near 2e-9 on 60×120 at 1e-5; the
    /// modulus there is stationary to ~1e-8).
    pub error_vs_converged: f64,
    /// Steps.
    pub steps: u64,
    /// Wall-clock seconds (machine-dependent).
    pub wall_s: f64,
    /// Converged within `max_steps`.
    pub converged: bool,
}

impl TradeoffRow {
    /// CSV header.
    pub const CSV_HEADER: &'static str = "size,varied,ramp_transits,local_damping,dt_factor,unbalanced_ratio,strain,error,error_vs_converged,steps,wall_s,converged";
    /// CSV row.
    pub fn csv_row(&self) -> String {
        format!(
            "{},{},{},{},{},{:e},{:e},{:.4e},{:.4e},{},{:.4},{}",
            self.size,
            self.varied,
            self.ramp_transits,
            self.local_damping,
            self.dt_factor,
            self.unbalanced_ratio,
            self.strain,
            self.error,
            self.error_vs_converged,
            self.steps,
            self.wall_s,
            self.converged
        )
    }
}

/// Sweep loading rate, damping, time-step factor, equilibrium criterion and strain one at a time
/// around the defaults, on the paper's HCP confined-compression cases (ks = 0) 40×80 and 60×120 (`quick`:
/// 40×80 only, fewer points). `each` sees every row as it is produced.
pub fn tradeoff(quick: bool, each: &mut dyn FnMut(&TradeoffRow)) -> Result<Vec<TradeoffRow>> {
    use crate::lattice::LatticeKind;
    use crate::scene::LoadKind;
    let sizes: &[(u32, u32)] = if quick { &[(40, 80)] } else { &[(40, 80), (60, 120)] };
    let d = crate::dynamics::DemParams::default();
    let ramps: &[f64] = if quick { &[2.0, 10.0] } else { &[1.0, 2.0, 5.0, 10.0, 20.0, 40.0] };
    let damps: &[f64] = if quick { &[0.3, 0.7] } else { &[0.1, 0.3, 0.5, 0.7, 0.8, 0.9] };
    let dts: &[f64] = if quick { &[0.5, 0.95] } else { &[0.3, 0.5, 0.8, 0.9, 1.0] };
    let ratios: &[f64] = if quick { &[1e-5, 1e-8] } else { &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8] };
    let strains: &[f64] = if quick { &[1e-3] } else { &[1e-5, 1e-3, 1e-2] };
    let mut rows = Vec::new();
    for &(c, r) in sizes {
        let base = super::validate::paper_scene(LatticeKind::Hcp, c, r, 0.0, LoadKind::ConfinedCompression, false);
        let (st, _, _) = run_static(&base)?;
        let mut grid: Vec<(&str, crate::dynamics::DemParams)> = Vec::new();
        for &v in ramps {
            grid.push(("ramp_transits", crate::dynamics::DemParams { ramp_transits: v, ..d.clone() }));
        }
        for &v in damps {
            grid.push(("local_damping", crate::dynamics::DemParams { local_damping: v, ..d.clone() }));
        }
        for &v in dts {
            grid.push(("dt_factor", crate::dynamics::DemParams { dt_factor: v, ..d.clone() }));
        }
        for &v in ratios {
            grid.push(("unbalanced_ratio", crate::dynamics::DemParams { unbalanced_ratio: v, ..d.clone() }));
        }
        let mut grid: Vec<(&str, crate::dynamics::DemParams, f64)> =
            grid.into_iter().map(|(v, p)| (v, p, base.load.strain)).collect();
        for &e in strains {
            grid.push(("strain", d.clone(), e));
        }
        let mut references: Vec<(f64, f64)> = Vec::new();
        for (varied, p, strain) in grid {
            let mut scene =
                Scene { dem: crate::dynamics::DemParams { max_steps: 2_000_000, ..p.clone() }, ..base.clone() };
            scene.load.strain = strain;
            let reference = match references.iter().find(|(e, _)| *e == strain) {
                Some(&(_, m)) => m,
                None => {
                    let tight = crate::dynamics::DemParams { unbalanced_ratio: 1e-9, max_steps: 100_000, ..d.clone() };
                    let (r, _) = run_dem(&Scene { dem: tight, ..scene.clone() }, &mut |_, _| {})?;
                    references.push((strain, r.confined.apparent_modulus_pa));
                    r.confined.apparent_modulus_pa
                }
            };
            let static_modulus_pa = if strain == base.load.strain {
                st.apparent_modulus_pa
            } else {
                run_static(&scene)?.0.apparent_modulus_pa
            };
            let (rep, _) = run_dem(&scene, &mut |_, _| {})?;
            let row = TradeoffRow {
                size: format!("{c}x{r}"),
                varied: varied.into(),
                ramp_transits: p.ramp_transits,
                local_damping: p.local_damping,
                dt_factor: p.dt_factor,
                unbalanced_ratio: p.unbalanced_ratio,
                strain,
                error: (rep.confined.apparent_modulus_pa / static_modulus_pa - 1.0).abs(),
                error_vs_converged: (rep.confined.apparent_modulus_pa / reference - 1.0).abs(),
                steps: rep.dem.steps,
                wall_s: rep.dem.wall_s,
                converged: rep.dem.converged,
            };
            each(&row);
            rows.push(row);
        }
    }
    Ok(rows)
}

/// The trade-off plot: error against steps, one series per (size, knob).
pub fn tradeoff_plot(rows: &[TradeoffRow], path: &std::path::Path) -> Result<()> {
    use plotters::style::RGBColor;
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.size.clone(), r.varied.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let labels: Vec<String> = keys.iter().map(|(s, v)| format!("{s} {v}")).collect();
    let series: Vec<crate::report::Series<'_>> = keys
        .iter()
        .enumerate()
        .filter(|(_, (_, v))| v != "strain")
        .map(|(n, (s, v))| {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.size == s && &r.varied == v)
                .map(|r| ((r.steps as f64).log10(), r.error_vs_converged.max(1e-12).log10()))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (labels[n].as_str(), colours[n % colours.len()], pts, s != "40x80")
        })
        .collect();
    crate::report::line_plot(
        path,
        "DEM vs static oracle: error against cost (one knob varied at a time)",
        "log10(steps)",
        "log10 |E_dem/E_converged - 1|",
        &series,
    )
}

/// The servo branch of [`run_dem`].
fn run_servo(
    scene: &Scene,
    name: &str,
    lattice: &crate::lattice::BoxLattice,
    model: &crate::model::Model,
    mut sim: Simulation,
    observe: &mut dyn FnMut(&HistorySample, f64),
) -> Result<(DemReport, Simulation)> {
    use crate::error::Error;
    let p = &scene.dem;
    let w = model
        .wall_index(name)
        .ok_or_else(|| Error::Scene(format!("dem.servo_wall = \"{name}\": the model has no such wall")))?;
    let target = p.servo_stress_pa.ok_or_else(|| Error::Scene("dem.servo_stress_pa is required".into()))?;
    let t = scene.lattice.thickness_m;
    let normal = sim.walls[w].normal;
    // the wall's length and the specimen's length along its normal
    let (wall_len, depth) = if normal[1].abs() > normal[0].abs() {
        (lattice.width_m, lattice.height_m)
    } else {
        (lattice.height_m, lattice.width_m)
    };
    let area = wall_len * t;
    let modulus = confined_theory(scene).exact_constrained_modulus_pa;
    let r = scene.lattice.radius_m;
    let rho_eff = p.density_kg_per_m3 * std::f64::consts::PI * r * r / scene.lattice.kind.area_per_ball_m2(r);
    let wave_speed = (modulus / rho_eff).sqrt();
    let transit = depth / wave_speed;
    // as fast as the ramp would go: the estimated displacement |σ*|/M·L in ramp_transits transits
    let cap = p.servo_max_velocity_m_per_s.unwrap_or(target.abs() / modulus * depth / (p.ramp_transits * transit));
    sim.set_servo(
        w,
        crate::dynamics::Servo {
            target_stress_pa: target,
            area_m2: area,
            gain_factor: p.servo_gain_factor,
            max_velocity_m_per_s: cap,
        },
    )?;
    let est_steps = ((p.ramp_transits * transit / sim.dt_s).ceil() as u64).max(1);
    let every = if p.history_every > 0 { p.history_every } else { (est_steps * 2 / 400).max(1) };
    let out = servo_hold(&mut sim, p, w, every, observe)?;
    let strain = inward_displacement_m(&sim, w) / depth;
    // the report's scene: the load the servo produced
    let mut produced = scene.clone();
    produced.load.kind = if out.stress_pa >= 0.0 {
        crate::scene::LoadKind::ConfinedCompression
    } else {
        crate::scene::LoadKind::ConfinedTension
    };
    produced.load.strain = strain.abs();
    let force = out.stress_pa.abs() * lattice.width_m * t;
    let (fnn, fs) = sim.initial_contact_forces(model.contacts.len());
    let confined = confined_report(&produced, lattice, model, "dem", force, &fnn, &fs);
    let steps = sim.counters.steps;
    let reached = out.reached_step.unwrap_or(steps);
    let report = DemReport {
        confined,
        schedule: LoadSchedule {
            profile: format!("servo_{name}_then_hold"),
            target_displacement_m: inward_displacement_m(&sim, w),
            ramp_steps: reached,
            ramp_duration_s: reached as f64 * sim.dt_s,
            wave_speed_m_per_s: wave_speed,
            transit_time_s: transit,
            mean_strain_rate_per_s: strain.abs() / (reached as f64 * sim.dt_s),
        },
        dem: DemCost::of(
            &sim,
            p,
            steps.saturating_sub(reached),
            "servo_stress_within_tolerance_and_mean_unbalanced_over_mean_contact_force",
            (out.final_ratio, out.converged, out.wall_s),
            model.balls.len(),
        ),
        energy: sim.energy,
        bonds_broken: [sim.counters.tensile_breaks, sim.counters.shear_breaks],
        measured_first_break_stress_pa: out.first_break_stress_pa,
        peak_stress_pa: out.peak_stress_pa,
    };
    Ok((report, sim))
}
