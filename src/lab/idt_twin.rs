//! The twin check of the IDT: the static oracle's rate-free path ([`crate::statics::sequentially_linear`])
//! against the DEM at several loading rates, on the same specimen model.
//!
//! Compared, up to the first bond break (the elastic range, where both oracles model the same
//! physics up to the DEM's inertia and the static oracle's small-displacement geometry):
//! - the **secant stiffness** `P(δ½)/δ½` at half the static first-break displacement, and
//! - the **first-break load** and its displacement.
//!
//! Tolerances: 0.5 % on the stiffness and 1 % on the first break at the slowest rate. Why these:
//! the static path is exact for its model (residual ~1e-12); the DEM differs by (i) its dynamic
//! lag, which falls with the rate as `v/c` (measured by the rate sweep), (ii) geometric
//! nonlinearity of order the strain at the first break (~1e-3), and (iii) the linearised contact
//! geometry of the strips in the static path (the gap of a strip segment is linear in δ exactly
//! for balls under the segment's interior; end caps are linearised). (ii) and (iii) bound the
//! agreement from below at ~1e-3; the first break is sharper than the stiffness because a single
//! bond's force is compared with its strength, so it is allowed twice the stiffness tolerance.

use serde::Serialize;

use super::executor::run_dem;
use super::idt::{IdtSetup, IdtTest};
use super::measure::Quiet;
use super::protocol::{Drive, Sampling};
use crate::error::{Error, Result};
use crate::model::BallFix;
use crate::statics::{PathResult, PathSpec, PathStop, sequentially_linear};

/// Stiffness tolerance of the IDT twin check (relative).
pub const IDT_TWIN_STIFFNESS_TOLERANCE: f64 = 5e-3;
/// First-break tolerance of the IDT twin check (relative).
pub const IDT_TWIN_FIRST_BREAK_TOLERANCE: f64 = 1e-2;

/// Supports that remove the rigid-body modes a specimen between frictionless strips has across
/// the loading axis: the `x` displacement of the ball nearest the centre and of the ball nearest
/// half-way up the vertical diameter (no reaction when the load is symmetric about that diameter).
pub fn idt_supports(setup: &IdtSetup) -> Vec<BallFix> {
    let b = &setup.model.balls;
    let r = 0.5 * setup.specimen.params.diameter_m;
    let nearest = |p: [f64; 2]| {
        (0..b.len())
            .min_by(|&i, &j| {
                let d = |k: usize| (b.x_m[k] - p[0]).powi(2) + (b.y_m[k] - p[1]).powi(2);
                d(i).total_cmp(&d(j))
            })
            .unwrap_or(0) as u32
    };
    let fix = |ball| BallFix { ball, x: true, y: false, rotation: false };
    vec![fix(nearest([r, r])), fix(nearest([r, 1.5 * r]))]
}

/// The setup with [`idt_supports`] added to its model (the model of the twin check: both oracles
/// hold the same supports).
pub fn with_supports(setup: &IdtSetup) -> IdtSetup {
    let mut s = setup.clone();
    s.model.fixed = idt_supports(setup);
    s
}

/// The static oracle's path on an IDT setup: the top strip displaced downwards by δ, the bottom
/// strip fixed, candidate strip contacts within `max_displacement_m + 2R`. The model must hold its
/// rigid-body modes (see [`with_supports`]).
pub fn idt_static(setup: &IdtSetup, stop: PathStop, max_displacement_m: f64, max_events: u64) -> Result<PathResult> {
    let model = &setup.model;
    let mut wall_direction = vec![[0.0, 0.0]; model.walls.len()];
    for &w in &setup.top_walls {
        wall_direction[w as usize] = [0.0, -1.0];
    }
    let spec = PathSpec {
        wall_direction,
        gauge_walls: setup.top_walls.clone(),
        gauge_direction: [0.0, -1.0],
        candidate_gap_m: max_displacement_m + 2.0 * setup.specimen.params.ball_radius_m,
        stop,
        max_displacement_m,
        max_events,
    };
    sequentially_linear(model, &spec)
}

/// The static path's load at `delta_m` (piecewise linear between its events; before any break).
pub fn path_load_at(path: &PathResult, delta_m: f64) -> f64 {
    let p = &path.points;
    for w in p.windows(2) {
        if delta_m >= w[0].delta_m && delta_m <= w[1].delta_m && w[1].delta_m > w[0].delta_m {
            let f = (delta_m - w[0].delta_m) / (w[1].delta_m - w[0].delta_m);
            return w[0].load_n + f * (w[1].load_before_n - w[0].load_n);
        }
    }
    p.last().map_or(0.0, |q| q.load_n)
}

/// One DEM rate of the twin check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtTwinRate {
    /// Strip speed, mm/s.
    pub rate_mm_per_s: f64,
    /// Speed over the mastic's P-wave speed.
    pub rate_over_wave_speed: f64,
    /// DEM load at `δ½`, N (interpolated between samples).
    pub load_at_half_n: f64,
    /// `P(δ½)/δ½`, N/m.
    pub secant_stiffness_n_per_m: f64,
    /// DEM/static − 1 of the secant stiffness.
    pub stiffness_difference: f64,
    /// Load at the DEM's first bond break, N.
    pub first_break_load_n: f64,
    /// Its strip displacement, m.
    pub first_break_displacement_m: f64,
    /// DEM/static − 1 of the first-break load.
    pub first_break_difference: f64,
    /// Whether the first break is the same bond as the static oracle's.
    pub same_bond: bool,
    /// Steps.
    pub steps: u64,
    /// Wall-clock seconds (machine-dependent).
    pub wall_s: f64,
}

/// The IDT twin check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtTwin {
    /// Test name.
    pub name: String,
    /// Balls.
    pub balls: usize,
    /// Factor on every bond strength.
    pub strength_scale: f64,
    /// Static first-break load, N.
    pub static_first_break_load_n: f64,
    /// Static first-break displacement, m.
    pub static_first_break_displacement_m: f64,
    /// Static first-break bond (model contact index).
    pub static_first_break_contact: u32,
    /// `δ½` = half the static first-break displacement, m.
    pub half_displacement_m: f64,
    /// Static secant stiffness `P(δ½)/δ½`, N/m.
    pub static_secant_stiffness_n_per_m: f64,
    /// Static tangent stiffness of the last segment before the first break, N/m.
    pub static_tangent_stiffness_n_per_m: f64,
    /// Static path events and factorisations.
    pub static_events: u64,
    /// Factorisations.
    pub static_factorisations: u64,
    /// Largest rigid-body pin reaction over the load, along the path.
    pub static_pin_reaction_over_load: f64,
    /// Rigid-body pin reaction over the load at the first break.
    pub static_pin_reaction_at_first_break: f64,
    /// Static seconds (machine-dependent).
    pub static_seconds: f64,
    /// One entry per DEM rate, slowest first.
    pub rates: Vec<IdtTwinRate>,
    /// Stiffness tolerance.
    pub stiffness_tolerance: f64,
    /// First-break tolerance.
    pub first_break_tolerance: f64,
    /// The slowest rate is within both tolerances.
    pub pass: bool,
}

/// Run the twin check: the static path to the first break, then the DEM at each of
/// `rates_mm_per_s` (sorted slowest first), each stopped at its first break. Every bond strength
/// of the model is multiplied by `strength_scale` (1: the specimen's own; see the module docs for
/// why a check of the solvers scales them down).
pub fn idt_twin(test: &IdtTest, setup: &IdtSetup, rates_mm_per_s: &[f64], strength_scale: f64) -> Result<IdtTwin> {
    crate::error::check_range("strength_scale", strength_scale, 1e-6, 1e6)?;
    let mut supported = with_supports(setup);
    for law in &mut supported.model.laws {
        if let Some(b) = law.bond.as_mut() {
            b.tensile_n *= strength_scale;
            b.shear_n *= strength_scale;
        }
    }
    let setup = &supported;
    // every rate checked before the static path and the first DEM run
    let skin = sweep_skin_m(setup);
    for (k, &rate) in rates_mm_per_s.iter().enumerate() {
        test.plan_rate(&format!("rates_mm_per_s[{k}]"), rate, setup.dt_s, skin, setup.rate.wave_speed_m_per_s)?;
    }
    let limit = test.max_displacement_m();
    let path = idt_static(setup, PathStop::FirstBreak, limit, 100_000)?;
    let fb = *path.breaks.first().ok_or_else(|| {
        Error::Invalid(format!("the static path reached no bond break within {limit} m ({:?})", path.end))
    })?;
    let half = 0.5 * fb.delta_m;
    let static_half = path_load_at(&path, half);
    let mut rates: Vec<f64> = rates_mm_per_s.to_vec();
    rates.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for &rate in &rates {
        let v = rate * 1e-3;
        let mut protocol = setup.protocol.clone();
        for &w in &setup.top_walls {
            protocol.drives[w as usize] = Drive::Velocity { velocity_m_per_s: [0.0, -v] };
        }
        // ~4000 samples up to the first break
        let to_break = 3.0 * fb.delta_m / (v * setup.dt_s);
        let max_steps = crate::budget::step_count(
            &format!("the DEM at {} mm/s to 3× the static first-break displacement", crate::error::num(rate)),
            to_break + 1000.0,
            super::idt::DEFAULT_MAX_STEPS_CEILING,
            "rates_mm_per_s",
        )?;
        let every = (fb.delta_m / 4000.0 / (v * setup.dt_s)).floor().clamp(1.0, max_steps as f64) as u64;
        protocol.sampling = Sampling::Every(every);
        protocol.termination.first_break = true;
        protocol.termination.post_peak_fraction = None;
        protocol.termination.displacement_limit_m = Some(3.0 * fb.delta_m);
        protocol.termination.max_steps = max_steps;
        let (m, _) = run_dem(&setup.model, &protocol, &setup.dem, &mut Quiet)?;
        let first = m.breaks.first().copied().ok_or_else(|| {
            Error::Invalid(format!(
                "the DEM at {rate} mm/s broke no bond within 3× the static first-break displacement"
            ))
        })?;
        // load at δ½, interpolated between samples
        let h = &m.history;
        let load_half = h
            .windows(2)
            .find(|w| w[0].displacement_m <= half && w[1].displacement_m >= half)
            .map(|w| {
                let f =
                    (half - w[0].displacement_m) / (w[1].displacement_m - w[0].displacement_m).max(f64::MIN_POSITIVE);
                w[0].load_n + f * (w[1].load_n - w[0].load_n)
            })
            .unwrap_or(f64::NAN);
        let d = m.dem.ok_or_else(|| Error::Invalid("the DEM executor returned no run record".into()))?;
        out.push(IdtTwinRate {
            rate_mm_per_s: rate,
            rate_over_wave_speed: v / setup.rate.wave_speed_m_per_s,
            load_at_half_n: load_half,
            secant_stiffness_n_per_m: load_half / half,
            stiffness_difference: load_half / static_half - 1.0,
            first_break_load_n: first.load_n,
            first_break_displacement_m: first.displacement_m,
            first_break_difference: first.load_n / fb.load_n - 1.0,
            same_bond: first.contact == fb.contact,
            steps: m.steps,
            wall_s: d.wall_s,
        });
    }
    let pass = out.first().is_some_and(|r| {
        r.stiffness_difference.abs() <= IDT_TWIN_STIFFNESS_TOLERANCE
            && r.first_break_difference.abs() <= IDT_TWIN_FIRST_BREAK_TOLERANCE
    });
    Ok(IdtTwin {
        name: test.name.clone(),
        balls: setup.model.balls.len(),
        strength_scale,
        static_first_break_load_n: fb.load_n,
        static_first_break_displacement_m: fb.delta_m,
        static_first_break_contact: fb.contact,
        half_displacement_m: half,
        static_secant_stiffness_n_per_m: static_half / half,
        static_tangent_stiffness_n_per_m: path.tangent_stiffness_n_per_m,
        static_events: path.points.len() as u64 - 1,
        static_factorisations: path.factorisations,
        static_pin_reaction_over_load: path.max_pin_reaction_over_load,
        static_pin_reaction_at_first_break: path.end_pin_reaction_over_load,
        static_seconds: path.seconds,
        rates: out,
        stiffness_tolerance: IDT_TWIN_STIFFNESS_TOLERANCE,
        first_break_tolerance: IDT_TWIN_FIRST_BREAK_TOLERANCE,
        pass,
    })
}

/// The contact search's skin of a set-up test, m (`dem.skin_fraction` × the smallest radius).
fn sweep_skin_m(setup: &IdtSetup) -> f64 {
    setup.dem.skin_fraction * setup.model.balls.radius_m.iter().copied().fold(f64::INFINITY, f64::min)
}

/// One run of the rate-free against rate-dependent comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SlaRun {
    /// `static` (sequentially linear) or the DEM's rate, e.g. `dem 5 mm/s`.
    pub label: String,
    /// Strip speed, mm/s (0 for the static path).
    pub rate_mm_per_s: f64,
    /// Peak load, N.
    pub peak_load_n: f64,
    /// Displacement at the peak, m.
    pub displacement_at_peak_m: f64,
    /// Bonds broken by the end.
    pub bonds_broken: u64,
    /// Why it stopped.
    pub stop: String,
    /// Steps (DEM) or linear solves (static).
    pub work: u64,
    /// Wall-clock seconds (machine-dependent).
    pub wall_s: f64,
    /// The load–displacement curve `(δ m, P N)` (the static path as its saw-tooth: each event's
    /// load before and after).
    pub curve: Vec<(f64, f64)>,
}

/// The rate-free static curve to the peak (sequentially linear analysis) against DEM curves at
/// `rates_mm_per_s`, run under the static path's assumptions: the same supports, and friction 0
/// on every contact law (the path's broken bond is a frictionless compression-only spring), to
/// post-peak (the test's `stop_fraction_of_peak`).
pub fn idt_sla_comparison(
    test: &IdtTest,
    setup: &IdtSetup,
    rates_mm_per_s: &[f64],
    max_events: u64,
) -> Result<Vec<SlaRun>> {
    let mut same = with_supports(setup);
    for law in &mut same.model.laws {
        law.friction = 0.0;
    }
    // every rate checked before the static path and the first DEM run
    let skin = sweep_skin_m(&same);
    let plans = rates_mm_per_s
        .iter()
        .enumerate()
        .map(|(k, &rate)| {
            test.plan_rate(&format!("rates_mm_per_s[{k}]"), rate, same.dt_s, skin, same.rate.wave_speed_m_per_s)
        })
        .collect::<Result<Vec<_>>>()?;
    let limit = test.max_displacement_m();
    let path = idt_static(&same, PathStop::PostPeak(test.idt.stop_fraction_of_peak), limit, max_events)?;
    let mut curve = Vec::with_capacity(2 * path.points.len());
    for p in &path.points {
        curve.push((p.delta_m, p.load_before_n));
        curve.push((p.delta_m, p.load_n));
    }
    let mut runs = vec![SlaRun {
        label: "static (sequentially linear)".into(),
        rate_mm_per_s: 0.0,
        peak_load_n: path.peak_load_n,
        displacement_at_peak_m: path.peak_delta_m,
        bonds_broken: path.breaks.len() as u64,
        stop: format!("{:?}", path.end),
        work: path.factorisations,
        wall_s: path.seconds,
        curve,
    }];
    for (&rate, plan) in rates_mm_per_s.iter().zip(&plans) {
        let v = plan.velocity_m_per_s;
        let mut protocol = same.protocol.clone();
        for &w in &same.top_walls {
            protocol.drives[w as usize] = Drive::Velocity { velocity_m_per_s: [0.0, -v] };
        }
        protocol.termination.max_steps = plan.max_steps;
        protocol.sampling = Sampling::Every(plan.every);
        let (m, _) = run_dem(&same.model, &protocol, &same.dem, &mut Quiet)?;
        let d = m.dem.ok_or_else(|| Error::Invalid("the DEM executor returned no run record".into()))?;
        runs.push(SlaRun {
            label: format!("DEM {rate} mm/s"),
            rate_mm_per_s: rate,
            peak_load_n: m.peak_load_n,
            displacement_at_peak_m: m.peak_displacement_m,
            bonds_broken: m.breaks.len() as u64,
            stop: m.stop.name().into(),
            work: m.steps,
            wall_s: d.wall_s,
            curve: m.history.iter().map(|s| (s.displacement_m, s.load_n)).collect(),
        });
    }
    Ok(runs)
}
