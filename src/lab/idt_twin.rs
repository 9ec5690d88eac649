//! The twin check of the IDT: the static oracle's rate-free path (the
//! [`SequentiallyLinear`] executor) against the DEM ([`Dem`]) at several loading rates, on the
//! same specimen model and the same protocol.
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

use super::idt::{IdtSetup, IdtTest};
use crate::error::{Error, Result};
use crate::exec::{Dem, Drive, Executor, Measurements, Quiet, Sampling, SequentiallyLinear};
use crate::model::BallFix;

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

/// The static oracle's path on an IDT setup: the setup's protocol (the top strip driven
/// downwards, the bottom strip fixed, the test's displacement limit) read by the
/// [`SequentiallyLinear`] executor ([`crate::exec::path_spec`]: candidate strip contacts within
/// the limit + 2R), stopped at the first break when `first_break`, else past the peak at the
/// test's `stop_fraction_of_peak`. The model must hold its rigid-body modes (see
/// [`with_supports`]).
pub fn idt_static(setup: &IdtSetup, first_break: bool, max_events: u64) -> Result<Measurements> {
    let mut protocol = setup.protocol.clone();
    protocol.termination.first_break = first_break;
    SequentiallyLinear::new(max_events).run(&setup.model, &protocol, &mut Quiet)
}

/// The path's own figures ([`crate::exec::PathRun`]) of a [`SequentiallyLinear`] run.
fn path_figures(m: &Measurements) -> Result<crate::exec::PathRun> {
    m.path.ok_or_else(|| Error::Invalid("the sequentially linear executor returned no path record".into()))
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
    let path = idt_static(setup, true, 100_000)?;
    let figures = path_figures(&path)?;
    let fb = *path.breaks.first().ok_or_else(|| {
        Error::Invalid(format!("the static path reached no bond break within {limit} m ({:?})", figures.end))
    })?;
    let half = 0.5 * fb.displacement_m;
    let static_half = path.load_at(half);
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
        let to_break = 3.0 * fb.displacement_m / (v * setup.dt_s);
        let max_steps = crate::budget::step_count(
            &format!("the DEM at {} mm/s to 3× the static first-break displacement", crate::error::num(rate)),
            to_break + 1000.0,
            super::idt::DEFAULT_MAX_STEPS_CEILING,
            "rates_mm_per_s",
        )?;
        let every = (fb.displacement_m / 4000.0 / (v * setup.dt_s)).floor().clamp(1.0, max_steps as f64) as u64;
        protocol.sampling = Sampling::Every(every);
        protocol.termination.first_break = true;
        protocol.termination.post_peak_fraction = None;
        protocol.termination.displacement_limit_m = Some(3.0 * fb.displacement_m);
        protocol.termination.max_steps = max_steps;
        let m = Dem::new(setup.dem.clone()).run(&setup.model, &protocol, &mut Quiet)?;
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
        static_first_break_displacement_m: fb.displacement_m,
        static_first_break_contact: fb.contact,
        half_displacement_m: half,
        static_secant_stiffness_n_per_m: static_half / half,
        static_tangent_stiffness_n_per_m: figures.tangent_stiffness_n_per_m,
        static_events: figures.events,
        static_factorisations: figures.factorisations,
        static_pin_reaction_over_load: figures.max_pin_reaction_over_load,
        static_pin_reaction_at_first_break: figures.end_pin_reaction_over_load,
        static_seconds: figures.seconds,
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

/// One run of the rate-free against rate-dependent comparison: a label and an executor's
/// [`Measurements`]. Serialized (`idt --sla-rates … --json`) as the row `label`,
/// `rate_mm_per_s`, `peak_load_n`, `displacement_at_peak_m`, `bonds_broken`, `stop`, `work`,
/// `wall_s`, `curve`, read from the measurements by the methods below.
#[derive(Debug, Clone, PartialEq)]
pub struct SlaRun {
    /// `static (sequentially linear)` or the DEM's rate, e.g. `DEM 5 mm/s`.
    pub label: String,
    /// Strip speed, mm/s (0 for the static path).
    pub rate_mm_per_s: f64,
    /// What the executor measured.
    pub measurements: Measurements,
}

impl SlaRun {
    /// Why it stopped: the path's end (`PostPeak`, `DisplacementLimit`, …) or the DEM's stop
    /// (`post_peak`, …).
    pub fn stop(&self) -> String {
        match &self.measurements.path {
            Some(p) => format!("{:?}", p.end),
            None => self.measurements.stop.name().into(),
        }
    }
    /// Linear solves (static) or DEM steps.
    pub fn work(&self) -> u64 {
        self.measurements.path.map_or(self.measurements.steps, |p| p.factorisations)
    }
    /// Wall-clock seconds (machine-dependent).
    pub fn wall_s(&self) -> f64 {
        let m = &self.measurements;
        m.path.map(|p| p.seconds).or(m.dem.map(|d| d.wall_s)).unwrap_or(0.0)
    }
    /// The load–displacement curve `(δ m, P N)` (the static path as its saw-tooth: each event's
    /// load before and after).
    pub fn curve(&self) -> Vec<(f64, f64)> {
        self.measurements.history.iter().map(|s| (s.displacement_m, s.load_n)).collect()
    }
}

impl Serialize for SlaRun {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Row<'a> {
            label: &'a str,
            rate_mm_per_s: f64,
            peak_load_n: f64,
            displacement_at_peak_m: f64,
            bonds_broken: u64,
            stop: String,
            work: u64,
            wall_s: f64,
            curve: Vec<(f64, f64)>,
        }
        let m = &self.measurements;
        Row {
            label: &self.label,
            rate_mm_per_s: self.rate_mm_per_s,
            peak_load_n: m.peak_load_n,
            displacement_at_peak_m: m.peak_displacement_m,
            bonds_broken: m.breaks.len() as u64,
            stop: self.stop(),
            work: self.work(),
            wall_s: self.wall_s(),
            curve: self.curve(),
        }
        .serialize(serializer)
    }
}

/// The rate-free static curve to the peak (the [`SequentiallyLinear`] executor) against DEM
/// curves at `rates_mm_per_s`, run under the static path's assumptions: the same supports, and
/// friction 0 on every contact law (the path's broken bond is a frictionless compression-only
/// spring), to post-peak (the test's `stop_fraction_of_peak`; the path reads it without the
/// hold).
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
    let path = idt_static(&same, false, max_events)?;
    let mut runs =
        vec![SlaRun { label: "static (sequentially linear)".into(), rate_mm_per_s: 0.0, measurements: path }];
    let dem = Dem::new(same.dem.clone());
    for (&rate, plan) in rates_mm_per_s.iter().zip(&plans) {
        let v = plan.velocity_m_per_s;
        let mut protocol = same.protocol.clone();
        for &w in &same.top_walls {
            protocol.drives[w as usize] = Drive::Velocity { velocity_m_per_s: [0.0, -v] };
        }
        protocol.termination.max_steps = plan.max_steps;
        protocol.sampling = Sampling::Every(plan.every);
        let m = dem.run(&same.model, &protocol, &mut Quiet)?;
        if m.dem.is_none() {
            return Err(Error::Invalid("the DEM executor returned no run record".into()));
        }
        runs.push(SlaRun { label: format!("DEM {rate} mm/s"), rate_mm_per_s: rate, measurements: m });
    }
    Ok(runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::exec::path_spec;
    use crate::scene::IdtScene;
    use crate::statics::{PathSpec, PathStop};

    /// The one Protocol → PathSpec conversion ([`path_spec`]) reads the CI IDT's protocol as the
    /// twin check built its path before the conversion existed: the top strip's walls moved by
    /// exactly (0, −1) per unit δ, the rest fixed, the gauge on the top strip along −y, candidates
    /// within the limit + 2R, the stop and the limit of the protocol — bit for bit, so no number
    /// of the twin check moved. A protocol that asks for neither a first break nor a post-peak
    /// stop is refused.
    #[test]
    fn path_spec_reads_the_idt_protocol_as_the_twin_check_did() {
        let scene = IdtScene::from_toml(include_str!("../../spec/scenes/idt/idt_ci_mix1_seed7.toml")).unwrap();
        let test = IdtTest::from_scene(&scene).unwrap();
        let setup = with_supports(&test.setup(|_| {}).unwrap());
        let limit = test.max_displacement_m();
        let built_by_hand = |stop| {
            let mut wall_direction = vec![[0.0, 0.0]; setup.model.walls.len()];
            for &w in &setup.top_walls {
                wall_direction[w as usize] = [0.0, -1.0];
            }
            PathSpec {
                wall_direction,
                gauge_walls: setup.top_walls.clone(),
                gauge_direction: [0.0, -1.0],
                candidate_gap_m: limit + 2.0 * setup.specimen.params.ball_radius_m,
                stop,
                max_displacement_m: limit,
                max_events: 100_000,
            }
        };
        let mut protocol = setup.protocol.clone();
        let post_peak = path_spec(&setup.model, &protocol, 100_000).unwrap();
        assert_eq!(post_peak, built_by_hand(PathStop::PostPeak(test.idt.stop_fraction_of_peak)));
        protocol.termination.first_break = true;
        let first = path_spec(&setup.model, &protocol, 100_000).unwrap();
        assert_eq!(first, built_by_hand(PathStop::FirstBreak));
        for (a, b) in first.wall_direction.iter().zip(&built_by_hand(PathStop::FirstBreak).wall_direction) {
            assert_eq!((a[0].to_bits(), a[1].to_bits()), (b[0].to_bits(), b[1].to_bits()), "-0 and 0 alike");
        }
        protocol.termination.first_break = false;
        protocol.termination.post_peak_fraction = None;
        let err = path_spec(&setup.model, &protocol, 100_000).unwrap_err().to_string();
        assert!(err.contains("first_break or post_peak_fraction"), "{err}");
    }
}
