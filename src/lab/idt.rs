//! The indirect tensile (IDT) test of the paper's Section 4 on a virtual specimen of Section 3.
//!
//! - **Geometry.** The specimen (Mix 1–3 or a mix file, a seed; D = 100 mm, t = 63 mm by default)
//!   between two rigid loading strips. Default strips as in ASTM D6931: 12.7 mm wide, concave with
//!   the specimen's radius, built as a polyline of `strip_segments` segment walls whose vertices
//!   lie on the specimen's circle; `flat` gives one flat platen of the same width. Each strip is
//!   *seated* before the test: moved towards the specimen until it touches the outermost ball
//!   (gap 0 within 1e-9 R), so the test starts at zero load without an impact.
//! - **Contacts.** The specimen's contact laws per phase pair (Table 2, interface rule as built by
//!   [`crate::specimen`]); every lattice contact bonded, PFC break semantics; broken and newly
//!   formed ball–ball contacts are frictional (Table 2: aggregate 1.07, mastic and interface 0.58)
//!   and carry no tension. Strip contacts are compression-only, frictionless by default
//!   (`strip_friction` adds a shear spring `k_s = k_n·(k_s/k_n)_aggregate` with Coulomb slip),
//!   with the stiffest law's `k_n` unless given.
//! - **Densities per phase** (they set the time scale only): aggregate `G_sb·ρ_w` (2650 kg/m³),
//!   rubber `G_r·ρ_w` (1150 kg/m³), mastic the mass-weighted mixture of the fine aggregate (passing
//!   the cut-off sieve) and the binder of the mix's volumetrics (≈ 2300 kg/m³ for Table 1's mixes).
//! - **Loading.** Bottom strip fixed, top strip moved down at a constant velocity (default 50 mm/s,
//!   the paper's figure; its lab standard's rate is 50 mm/min — see spec/equations.md, Sec. 4).
//!   A rate is refused when it is not quasi-static: above `v/c = 1e-3` of the mastic's P-wave speed
//!   `c` the strip travels 1e-3·D per wave transit, about the IDT's strain at peak, so the peak
//!   would be reached within about one transit (an impact, not a strength test) — unless
//!   `allow_dynamic` is set.
//! - **Stop.** Post-peak, once a bond has broken and the load averaged over the last `stop_hold_m`
//!   (0.1 mm) of strip travel has fallen below `stop_fraction_of_peak` (0.4) of its peak, or when
//!   the strip has moved `max_displacement_m` (10% of D); the report says which. (The average: a
//!   local failure under a strip can drop the load below 0.4 of its peak for a few µm before it
//!   rises to the real peak — at the paper's size, with the exact calibration, such dips ended
//!   runs at 2.6 and 3.8 kN whose peaks are 9.4 and 7.6 kN.)
//!
//! Indirect tensile strength `S_t = 2P/(πDt)` (ASTM D6931), `P` the peak load of the top strip.

use serde::Serialize;

use crate::contact::{BondCheck, wall_gap};
use crate::dynamics::{DemParams, critical_step};
use crate::error::{Error, Result, check_range};
use crate::exec::{Dem, Drive, Executor, LoadGauge, Measurements, Observer, Protocol, Sampling, Termination};
use crate::model::{Model, Wall};
use crate::portable;
use crate::scene::{IdtDemSpec, IdtScene, IdtSpec, SpecimenSpec, StripShape};
use crate::specimen::{self, Mix, Specimen, SpecimenParams};
use crate::theory;

/// The quasi-static limit on the strip speed, as a fraction of the mastic's P-wave speed.
pub const QUASI_STATIC_RATE_LIMIT: f64 = 1e-3;

/// The specimen's own names ([`SpecimenParams`]) of the keys an IDT scene sets, and their scene
/// keys: errors of the specimen are reported in the scene's words ([`Error::renamed`]).
pub const IDT_SCENE_WORDS: [(&str, &str); 5] = [
    ("ball_radius_m", "specimen.ball_radius_m"),
    ("diameter_m", "specimen.diameter_m"),
    ("thickness_m", "specimen.thickness_m"),
    // the IDT's specimens have 40 pebbles per clump and the 2.36 mm cut-off
    (
        "lower pebbles.max_pebbles, raise cutoff_mm or lower diameter_m",
        "lower specimen.diameter_m or use a mix with less coarse aggregate (specimen.mix_file)",
    ),
    (
        "volumetrics.air_voids_pct or volumetrics.rubber_pct, or the coarse aggregate content",
        "the coarse aggregate content of the mix (specimen.mix_file)",
    ),
];

/// The default curve resolution: a sample every this much strip travel, m.
pub const CURVE_RESOLUTION_M: f64 = 1e-6;

/// The default step budget's ceiling: without `idt.max_steps`, a test whose strip needs more steps
/// than this (1e9) to reach its displacement limit is refused before it starts, with the estimate.
/// At the paper's size (88,489 balls) and about 1e7 ball-steps per second that is some 100 days of
/// CPU. The budget of a test to the default displacement limit (10 mm) is `1.1·0.01 m/(v·dt) + 100`:
/// at the paper's size and 50 mm/s 1.9e6 steps (`dt` = 1.149e-7 s), on the CI-size specimen at
/// 0.5 mm/s 6.1e7 (`dt` = 3.618e-7 s, `hcpdem idt --ball-radius-m 0.0015`), far below the ceiling;
/// `--rate-mm-per-s 1e-6` at the paper's size needs 9.6e13. Setting `idt.max_steps`
/// (`--max-steps`) accepts a larger cost.
pub const DEFAULT_MAX_STEPS_CEILING: u64 = 1_000_000_000;

/// How far below the line-load value the centre's tensile stress may fall under a curved strip
/// before the test is refused (0.1): `S_t = 2P/(πDt)` is the line-load solution; a uniform radial
/// pressure over the arc `2α` of a curved strip (`w = D·sin α`) gives at the centre
/// `σ = 2P/(πDt) · (sin 2α − α)/sin α` (Hondros 1959, with `P = 2pRt·sin α` the strip's
/// resultant): 0.98 of it for ASTM D6931's 12.7 mm strip on a 100 mm specimen, 0.92 for 25.4 mm,
/// 0.9 at `w = 0.2893·D`; beyond `w = 0.812·D` the centre is in compression and nothing splits
/// the specimen. See [`curved_strip_centre_factor`].
pub const MAX_STRIP_CENTRE_LOSS: f64 = 0.1;

/// The centre's tensile stress under a curved strip of width `width_m` on a disc of diameter
/// `diameter_m`, as a fraction of the line-load value `2P/(πDt)`: `(sin 2α − α)/sin α`,
/// `sin α = w/D` (see [`MAX_STRIP_CENTRE_LOSS`]).
pub fn curved_strip_centre_factor(width_m: f64, diameter_m: f64) -> f64 {
    let alpha = portable::asin((width_m / diameter_m).clamp(0.0, 1.0));
    if alpha == 0.0 { 1.0 } else { (portable::sin(2.0 * alpha) - alpha) / portable::sin(alpha) }
}

/// The widest curved strip [`MAX_STRIP_CENTRE_LOSS`] allows on a disc of `diameter_m`, m
/// (bisection of [`curved_strip_centre_factor`] `= 1 − MAX_STRIP_CENTRE_LOSS` to 1e-12 of `D`).
pub fn max_curved_strip_width_m(diameter_m: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 0.8);
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if curved_strip_centre_factor(mid, 1.0) >= 1.0 - MAX_STRIP_CENTRE_LOSS {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo * diameter_m
}

/// The step budget and curve sampling of a strip moving at a constant rate, planned before a run
/// ([`IdtTest::plan_rate`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RatePlan {
    /// Strip speed, m/s.
    pub velocity_m_per_s: f64,
    /// Steps to the displacement limit (a float: it may exceed `u64`).
    pub steps_to_limit: f64,
    /// The step budget: `idt.max_steps`, else the steps to the limit plus 10% and 100.
    pub max_steps: u64,
    /// Curve sample interval, steps.
    pub every: u64,
}

/// An IDT test: the specimen and how it is loaded.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtTest {
    /// Name in reports.
    pub name: String,
    /// The specimen.
    pub specimen: SpecimenParams,
    /// The test (strips, rate, stop).
    pub idt: IdtSpec,
    /// The solver (densities of the groups named there override the derived ones).
    pub dem: IdtDemSpec,
}

/// How fast the test loads, against the specimen's wave speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RateCheck {
    /// Strip speed, m/s.
    pub rate_m_per_s: f64,
    /// P-wave speed of the mastic lattice `√(M/ρ_eff)`, m/s (`M` the exact constrained modulus of
    /// the mastic law, `ρ_eff` its density times the balls' area fraction π/(2√3)).
    pub wave_speed_m_per_s: f64,
    /// `rate / wave speed`.
    pub rate_over_wave_speed: f64,
    /// The limit above which the rate is refused unless `allow_dynamic`.
    pub limit: f64,
    /// Diametral wave transit time `D/c`, s.
    pub transit_time_s: f64,
}

/// Everything the test built before it runs.
#[derive(Debug, Clone)]
pub struct IdtSetup {
    /// The specimen (clumps, phases, its own model without strips).
    pub specimen: Specimen,
    /// The model with the two strips.
    pub model: Model,
    /// Walls of the top (moving) strip.
    pub top_walls: Vec<u32>,
    /// Walls of the bottom (fixed) strip.
    pub bottom_walls: Vec<u32>,
    /// The solver settings, with every group's density.
    pub dem: DemParams,
    /// The protocol.
    pub protocol: Protocol,
    /// The rate against the wave speed.
    pub rate: RateCheck,
    /// Time step the DEM will take, s.
    pub dt_s: f64,
    /// How far each strip was moved to seat it, m.
    pub seating_m: [f64; 2],
}

impl IdtTest {
    /// The test with every default for Table 1's `mix` and `seed`.
    pub fn table1(mix: u32, seed: u64) -> Result<Self> {
        let scene = IdtScene {
            name: None,
            specimen: SpecimenSpec { mix, seed, ..Default::default() },
            idt: IdtSpec::default(),
            dem: IdtDemSpec::default(),
            check: Default::default(),
        };
        Self::from_scene(&scene)
    }

    /// The test an IDT scene describes. Errors name the scene's keys (`specimen.ball_radius_m`,
    /// `idt.strip_width_m`, …): the specimen's own names are replaced ([`IDT_SCENE_WORDS`]).
    pub fn from_scene(scene: &IdtScene) -> Result<Self> {
        scene.validate()?;
        let s = &scene.specimen;
        let mix = match &s.mix_file {
            Some(path) => Mix::from_file(path)?,
            None => specimen::table1(s.mix)?,
        };
        let mut params = SpecimenParams::with_mix(mix, s.seed);
        params.diameter_m = s.diameter_m;
        params.thickness_m = s.thickness_m;
        if let Some(r) = s.ball_radius_m {
            params.ball_radius_m = r;
        }
        params.interface_rule = s.interface_rule.rule();
        params.naive_full = false;
        // the IDT fixes the mastic cut-off sieve: a radius above it is the scene's key to change
        if params.cutoff_mm * 1e-3 < params.ball_radius_m {
            return Err(Error::OutOfRange {
                field: "specimen.ball_radius_m".into(),
                value: params.ball_radius_m,
                allowed: format!(
                    "at most the mastic cut-off sieve of the IDT's specimens, {} mm: a clump narrower than a ball \
                     radius holds no aggregate ball",
                    crate::error::num(params.cutoff_mm)
                ),
            });
        }
        params.check().map_err(|e| e.renamed(&IDT_SCENE_WORDS))?;
        Self::check_strip_width(&scene.idt, &params)?;
        let name = scene.name.clone().unwrap_or_else(|| {
            format!(
                "IDT {} seed {} {} strips {} mm/s",
                params.mix.name,
                s.seed,
                scene.idt.strip.name(),
                crate::error::num(scene.idt.rate_mm_per_s)
            )
        });
        Ok(IdtTest { name, specimen: params, idt: scene.idt.clone(), dem: scene.dem.clone() })
    }

    /// A strip at least one ball across, and a curved strip no wider than
    /// [`max_curved_strip_width_m`].
    fn check_strip_width(idt: &IdtSpec, p: &SpecimenParams) -> Result<()> {
        let num = crate::error::num;
        let w = idt.strip_width_m;
        let ball = 2.0 * p.ball_radius_m;
        if w < ball {
            return Err(Error::OutOfRange {
                field: "idt.strip_width_m".into(),
                value: w,
                allowed: format!(
                    "at least one ball diameter, 2 × specimen.ball_radius_m = {} m: a narrower strip loads a \
                     single ball (a point load, not a strip)",
                    crate::error::approx(ball)
                ),
            });
        }
        let widest = max_curved_strip_width_m(p.diameter_m);
        if idt.strip == StripShape::Curved && w > widest {
            let factor = curved_strip_centre_factor(w, p.diameter_m);
            return Err(Error::OutOfRange {
                field: "idt.strip_width_m".into(),
                value: w,
                allowed: format!(
                    "a curved strip at most {} m wide ({:.4} of the specimen diameter {} m): under this strip the \
                     centre's tensile stress is {:.3} of the line-load value S_t = 2P/(πDt) that the test reports \
                     (Hondros's solution; {} at the limit){}; narrow the strip, or use flat strips",
                    crate::error::approx(widest),
                    widest / p.diameter_m,
                    num(p.diameter_m),
                    factor,
                    1.0 - MAX_STRIP_CENTRE_LOSS,
                    if factor <= 0.0 { " — the centre is in compression: nothing splits the specimen" } else { "" }
                ),
            });
        }
        Ok(())
    }

    /// The budget and sampling of the top strip moving at `rate_mm_per_s` with the step `dt_s`
    /// (`key`: the user's name of the rate, for the errors): the rate finite and > 0;
    /// quasi-static (`v/c ≤` [`QUASI_STATIC_RATE_LIMIT`], `c` = `wave_speed_m_per_s`) unless
    /// `idt.allow_dynamic`; at most the contact search's skin `skin_m` of travel per step (a
    /// faster strip passes through balls between two searches); and, without `idt.max_steps`, at
    /// most [`DEFAULT_MAX_STEPS_CEILING`] steps to the displacement limit. Step counts in checked
    /// arithmetic.
    pub fn plan_rate(
        &self,
        key: &str,
        rate_mm_per_s: f64,
        dt_s: f64,
        skin_m: f64,
        wave_speed_m_per_s: f64,
    ) -> Result<RatePlan> {
        let (num, approx) = (crate::error::num, crate::error::approx);
        if !(rate_mm_per_s.is_finite() && rate_mm_per_s > 0.0) {
            return Err(Error::OutOfRange {
                field: key.into(),
                value: rate_mm_per_s,
                allowed: "a finite rate > 0 mm/s (the top strip moves down, towards the specimen)".into(),
            });
        }
        let v = rate_mm_per_s * 1e-3;
        let ratio = v / wave_speed_m_per_s;
        if ratio > QUASI_STATIC_RATE_LIMIT && !self.idt.allow_dynamic {
            return Err(Error::OutOfRange {
                field: key.into(),
                value: rate_mm_per_s,
                allowed: format!(
                    "a quasi-static rate: {} of the mastic's P-wave speed {} m/s is above the limit {} (the strip \
                     would reach the IDT's strain at peak within about one wave transit); lower the rate, or set \
                     idt.allow_dynamic = true",
                    approx(ratio),
                    approx(wave_speed_m_per_s),
                    num(QUASI_STATIC_RATE_LIMIT)
                ),
            });
        }
        let limit = self.max_displacement_m();
        let per_step = v * dt_s;
        if per_step.is_nan() || per_step > skin_m {
            return Err(Error::OutOfRange {
                field: key.into(),
                value: rate_mm_per_s,
                allowed: format!(
                    "a rate at which the strip moves at most the contact search's skin per time step: it would move \
                     {} m in one step of {} s, more than the skin {} m (dem.skin_fraction × the ball radius), and \
                     pass through balls between two searches{}",
                    approx(per_step),
                    approx(dt_s),
                    approx(skin_m),
                    if per_step >= limit { ", and beyond the displacement limit in one step" } else { "" }
                ),
            });
        }
        let steps_to_limit = crate::budget::steps_for(limit, per_step);
        let max_steps = match self.idt.max_steps {
            Some(n) => n,
            None => {
                let wanted = (steps_to_limit * 1.1 + 100.0).ceil();
                crate::budget::check_steps(
                    &format!(
                        "the strip's travel to the displacement limit {} m at {} mm/s (dt = {} s)",
                        approx(limit),
                        num(rate_mm_per_s),
                        approx(dt_s)
                    ),
                    wanted,
                    DEFAULT_MAX_STEPS_CEILING,
                    "the default budget's ceiling (when idt.max_steps is not set)",
                    "raise idt.rate_mm_per_s, lower idt.max_displacement_m, use larger balls \
                     (specimen.ball_radius_m), or set idt.max_steps to accept the cost",
                )?;
                wanted as u64
            }
        };
        let every = if self.idt.history_every > 0 {
            self.idt.history_every
        } else {
            // within 1 ..= max_steps (a float beyond u64 saturates in the cast)
            (CURVE_RESOLUTION_M / per_step).round().clamp(1.0, max_steps.max(1) as f64) as u64
        };
        Ok(RatePlan { velocity_m_per_s: v, steps_to_limit, max_steps, every })
    }

    /// Strip speed, m/s.
    pub fn rate_m_per_s(&self) -> f64 {
        self.idt.rate_mm_per_s * 1e-3
    }

    /// The displacement limit, m.
    pub fn max_displacement_m(&self) -> f64 {
        self.idt.max_displacement_m.unwrap_or(0.1 * self.specimen.diameter_m)
    }

    /// Build the specimen, the strips and the protocol. `observe` sees the specimen's expansion.
    pub fn setup(&self, observe: impl FnMut(&specimen::ExpansionRecord)) -> Result<IdtSetup> {
        let sp = specimen::build(&self.specimen, observe).map_err(|e| e.renamed(&IDT_SCENE_WORDS))?;
        self.setup_with(sp)
    }

    /// [`IdtTest::setup`] on an already built specimen (of this test's parameters).
    pub fn setup_with(&self, sp: Specimen) -> Result<IdtSetup> {
        let p = &self.specimen;
        let mut model = sp.model.clone();
        if model.balls.is_empty() {
            return Err(Error::Invalid("the specimen has no balls".into()));
        }
        let stiffest = model.laws.iter().map(|l| l.kn_n_per_m).fold(0.0, f64::max);
        let kn = self.idt.strip_kn_n_per_m.unwrap_or(stiffest);
        let agg = sp.laws.aggregate;
        let ks = if self.idt.strip_friction > 0.0 { kn * agg.ks_n_per_m / agg.kn_n_per_m } else { 0.0 };
        let r = 0.5 * p.diameter_m;
        let centre = [r, r];
        let mut seating = [0.0; 2];
        let mut walls_of = [Vec::new(), Vec::new()];
        for (side, top) in [(0usize, true), (1, false)] {
            let mut walls = strip_walls(&self.idt, centre, r, top, kn, ks)?;
            seating[side] = seat(&mut walls, &model, if top { -1.0 } else { 1.0 })?;
            for w in walls {
                walls_of[side].push(model.walls.len() as u32);
                model.walls.push(w);
            }
        }
        let [top_walls, bottom_walls] = walls_of;
        // densities: the scene's, else derived from the mix
        let derived = phase_densities(&self.specimen);
        let mut dem = self.dem.solver();
        for (g, rho) in derived {
            dem.density_by_group_kg_per_m3.entry(g.to_string()).or_insert(rho);
        }
        let rate = self.rate_check(&sp, &dem)?;
        let limit = self.max_displacement_m();
        if self.idt.strip_kn_n_per_m.is_some() {
            crate::budget::check_scale(
                "idt.strip_kn_n_per_m",
                kn,
                &[("the displacement limit (m)", limit)],
                "force scale k·Δ (N)",
            )?;
        }
        let dt_s = dem.time_step_s(critical_step(&model, &dem)?)?;
        let rmin = model.balls.radius_m.iter().copied().fold(f64::INFINITY, f64::min);
        let plan = self.plan_rate(
            "idt.rate_mm_per_s",
            self.idt.rate_mm_per_s,
            dt_s,
            dem.skin_fraction * rmin,
            rate.wave_speed_m_per_s,
        )?;
        let (v, max_steps, every) = (plan.velocity_m_per_s, plan.max_steps, plan.every);
        check_history_memory(&model, max_steps, every)?;
        let mut drives = vec![Drive::Fixed; model.walls.len()];
        for &w in &top_walls {
            drives[w as usize] = Drive::Velocity { velocity_m_per_s: [0.0, -v] };
        }
        let protocol = Protocol {
            drives,
            gauge: LoadGauge { name: "top strip".into(), walls: top_walls.clone(), direction: [0.0, -1.0] },
            termination: Termination {
                equilibrium_ratio: None,
                servo_tolerance: None,
                displacement_limit_m: Some(limit),
                post_peak_fraction: Some(self.idt.stop_fraction_of_peak),
                post_peak_hold_m: self.idt.stop_hold_m,
                first_break: false,
                max_steps,
            },
            sampling: Sampling::Every(every),
        };
        Ok(IdtSetup { specimen: sp, model, top_walls, bottom_walls, dem, protocol, rate, dt_s, seating_m: seating })
    }

    fn rate_check(&self, sp: &Specimen, dem: &DemParams) -> Result<RateCheck> {
        let m = &sp.laws.mastic;
        let modulus = theory::hcp_constrained_modulus_pa(m.kn_n_per_m, m.ks_n_per_m, self.specimen.thickness_m);
        let rho = dem.density_by_group_kg_per_m3.get("mastic").copied().unwrap_or(dem.density_kg_per_m3);
        let rho_eff = rho * std::f64::consts::PI / (2.0 * 3f64.sqrt());
        let c = (modulus / rho_eff).sqrt();
        let v = self.rate_m_per_s();
        let check = RateCheck {
            rate_m_per_s: v,
            wave_speed_m_per_s: c,
            rate_over_wave_speed: v / c,
            limit: QUASI_STATIC_RATE_LIMIT,
            transit_time_s: self.specimen.diameter_m / c,
        };
        Ok(check)
    }
}

/// Refuse a run whose curve would not fit in memory: `max_steps / every` samples, each with every
/// wall's displacement, velocity and force.
pub(crate) fn check_history_memory(model: &Model, max_steps: u64, every: u64) -> Result<()> {
    let samples = (max_steps / every.max(1)).saturating_add(2);
    let per_sample = (std::mem::size_of::<crate::exec::Sample>()
        + model.walls.len() * std::mem::size_of::<crate::exec::WallSample>()) as u64;
    crate::budget::check_memory(
        &format!("the curve of {samples} samples (one every {every} steps over a budget of {max_steps} steps)"),
        samples.saturating_mul(per_sample),
        "the number of samples: raise idt.history_every or lower idt.max_steps",
    )
}

/// The walls of one strip, seated at `r` from `centre` (top: above, bottom: below), with normal
/// stiffness `kn`, shear `ks` and the test's friction.
fn strip_walls(idt: &IdtSpec, centre: [f64; 2], r: f64, top: bool, kn: f64, ks: f64) -> Result<Vec<Wall>> {
    let half = 0.5 * idt.strip_width_m;
    check_range("idt.strip_width_m", idt.strip_width_m, 0.0, 2.0 * r)?;
    let side = if top { 1.0 } else { -1.0 };
    let name = if top { "top_strip" } else { "bottom_strip" };
    let wall = |k: usize, a: [f64; 2], b: [f64; 2]| {
        // inward normal: perpendicular to the segment, pointing towards the specimen's centre
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt();
        let mut n = [-ey / len, ex / len];
        let mid = [0.5 * (a[0] + b[0]) - centre[0], 0.5 * (a[1] + b[1]) - centre[1]];
        if n[0] * mid[0] + n[1] * mid[1] > 0.0 {
            n = [-n[0], -n[1]];
        }
        Wall {
            name: format!("{name}_{k}"),
            point_m: a,
            normal: n,
            kn_n_per_m: kn,
            segment_m: Some([a, b]),
            ks_n_per_m: ks,
            friction: idt.strip_friction,
        }
    };
    Ok(match idt.strip {
        StripShape::Flat => {
            let y = centre[1] + side * r;
            vec![wall(0, [centre[0] - half, y], [centre[0] + half, y])]
        }
        StripShape::Curved => {
            let n = idt.strip_segments as usize;
            let beta = portable::asin(half / r);
            let vertex = |k: usize| {
                let theta = side * std::f64::consts::FRAC_PI_2 - beta + 2.0 * beta * k as f64 / n as f64;
                [centre[0] + r * portable::cos(theta), centre[1] + r * portable::sin(theta)]
            };
            (0..n).map(|k| wall(k, vertex(k), vertex(k + 1))).collect()
        }
    })
}

/// Move a strip along `y` (`dir` = −1 down, +1 up) until it touches the nearest ball: the smallest
/// gap over every ball and segment is driven to zero (iterated, since a tilted segment's gap shrinks
/// by less than the move). A strip that starts overlapping balls (a polyline of few segments,
/// whose chords cut into the specimen) is moved away until none overlaps; one that cannot be
/// freed is an error. Returns the distance moved towards the specimen, m (negative: away).
fn seat(walls: &mut [Wall], model: &Model, dir: f64) -> Result<f64> {
    let b = &model.balls;
    let rmin = b.radius_m.iter().copied().fold(f64::INFINITY, f64::min);
    let tolerance = 1e-9 * rmin;
    let mut moved = 0.0;
    let min_gap = |walls: &[Wall]| {
        let mut g = f64::INFINITY;
        for w in walls {
            for k in 0..b.len() {
                let (gap, _) = wall_gap([b.x_m[k], b.y_m[k]], b.radius_m[k], w.point_m, w.normal, w.segment_m);
                g = g.min(gap);
            }
        }
        g
    };
    for _ in 0..100 {
        let g = min_gap(walls);
        // a positive gap stops as before (`g ≤ tolerance`); an overlap is resolved too
        if g.abs() <= tolerance {
            break;
        }
        for w in walls.iter_mut() {
            w.point_m[1] += dir * g;
            if let Some(seg) = w.segment_m.as_mut() {
                seg[0][1] += dir * g;
                seg[1][1] += dir * g;
            }
        }
        moved += g;
    }
    let g = min_gap(walls);
    if g < -tolerance {
        return Err(Error::Invalid(format!(
            "a loading strip overlaps the specimen by {} m and cannot be seated: its segments cut into the \
             specimen; raise idt.strip_segments or narrow idt.strip_width_m",
            crate::error::approx(-g)
        )));
    }
    Ok(moved)
}

/// Percent passing `size_mm` by mass (log-linear between the mix's sieves).
fn passing_at(mix: &Mix, size_mm: f64) -> f64 {
    let (s, p) = (&mix.sieves_mm, &mix.passing_pct);
    if size_mm >= s[0] {
        return p[0];
    }
    for k in 1..s.len() {
        if size_mm >= s[k] {
            let f = (portable::ln(size_mm) - portable::ln(s[k])) / (portable::ln(s[k - 1]) - portable::ln(s[k]));
            return p[k] + f * (p[k - 1] - p[k]);
        }
    }
    *p.last().unwrap_or(&0.0)
}

/// Densities of the phases, kg/m³: aggregate `G_sb·ρ_w`, rubber `G_r·ρ_w`, mastic the mixture of
/// the fine aggregate (passing the cut-off) and the binder, by volume from the volumetrics.
pub fn phase_densities(params: &SpecimenParams) -> [(&'static str, f64); 3] {
    let v = &params.volumetrics;
    let rho_w = 1000.0;
    let fines = passing_at(&params.mix, params.cutoff_mm) / 100.0;
    let vf = v.aggregate_volume_fraction(params.mix.asphalt_pct, fines);
    let vb = v.bulk_sg(params.mix.asphalt_pct) * params.mix.asphalt_pct / 100.0 / v.binder_sg;
    let mastic =
        if vf + vb > 0.0 { (v.aggregate_sg * vf + v.binder_sg * vb) / (vf + vb) * rho_w } else { v.binder_sg * rho_w };
    [("aggregate", v.aggregate_sg * rho_w), ("mastic", mastic), ("rubber", v.rubber_sg * rho_w)]
}

/// Where and how the first bond broke.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtFirstBreak {
    /// Load of the top strip at that step, N.
    pub load_n: f64,
    /// Strip displacement, m.
    pub displacement_m: f64,
    /// Step.
    pub step: u64,
    /// Position (midpoint of the two balls), m, and relative to the specimen's centre.
    pub x_m: f64,
    /// See `x_m`.
    pub y_m: f64,
    /// Distance from the specimen's centre over its radius.
    pub radius_fraction: f64,
    /// `aggregate-mastic` etc.
    pub phases: String,
    /// Tensile or shear.
    pub mode: BondCheck,
}

/// Bonds broken by one phase pair.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BrokenByPair {
    /// `aggregate-mastic` etc.
    pub phases: String,
    /// Tensile breaks.
    pub tensile: u64,
    /// Shear breaks.
    pub shear: u64,
    /// Bonded contacts of this pair at the start.
    pub bonded_at_start: u64,
}

/// Top against bottom strip load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ForceBalance {
    /// Top strip load at the peak, N.
    pub top_at_peak_n: f64,
    /// Bottom strip load at the same sample, N.
    pub bottom_at_peak_n: f64,
    /// `|top − bottom| / top` at the peak sample.
    pub relative_at_peak: f64,
    /// Largest `|top − bottom| / peak` over the curve.
    pub max_relative: f64,
}

/// Timings (machine-dependent; kept apart from the data).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IdtTiming {
    /// Wall-clock seconds of the stepping.
    pub wall_s: f64,
    /// Ball-steps per second.
    pub ball_steps_per_s: f64,
    /// Where the step's time went (with `[dem] profile = true` / `--profile`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<crate::dynamics::StepProfile>,
}

/// The summary of an IDT run (`summary.json`). Field names are a stable interface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtSummary {
    /// Test name.
    pub name: String,
    /// Mix name.
    pub mix: String,
    /// Seed.
    pub seed: u64,
    /// Ball radius, m.
    pub ball_radius_m: f64,
    /// Specimen diameter, m.
    pub diameter_m: f64,
    /// Thickness, m.
    pub thickness_m: f64,
    /// Balls, contacts and strip walls of the model.
    pub balls: usize,
    /// Ball–ball contacts (all bonded at the start).
    pub contacts: usize,
    /// Strip shape.
    pub strip: String,
    /// Strip width, m.
    pub strip_width_m: f64,
    /// Strip friction.
    pub strip_friction: f64,
    /// Strip normal stiffness, N/m.
    pub strip_kn_n_per_m: f64,
    /// Interface stiffness rule.
    pub interface_rule: String,
    /// Densities of the phases, kg/m³ (`[name, value]`).
    pub densities_kg_per_m3: Vec<(String, f64)>,
    /// Local damping.
    pub local_damping: f64,
    /// The post-peak stop: the load averaged over this much strip travel, m, below
    /// `stop_fraction_of_peak` of the peak.
    pub stop_hold_m: f64,
    /// The post-peak stop's fraction of the peak.
    pub stop_fraction_of_peak: f64,
    /// The rate against the wave speed.
    pub rate: RateCheck,
    /// Peak load of the top strip over the curve's samples, N (what `curve.csv` shows).
    pub peak_force_n: f64,
    /// Strip displacement at that sample, m.
    pub displacement_at_peak_m: f64,
    /// Largest load at any step, N: above `peak_force_n` by the load's fluctuation between samples
    /// (the rattle of balls against the stiff strips at a dynamic rate).
    pub peak_force_any_step_n: f64,
    /// Indirect tensile strength `S_t = 2P/(πDt)`, Pa.
    pub indirect_tensile_strength_pa: f64,
    /// The first bond break.
    pub first_break: Option<IdtFirstBreak>,
    /// Bonds broken, by phase pair.
    pub bonds_broken_by_pair: Vec<BrokenByPair>,
    /// Bonds broken `[tensile, shear]`.
    pub bonds_broken: [u64; 2],
    /// Top against bottom strip.
    pub force_balance: ForceBalance,
    /// Why the run stopped: `post_peak`, `displacement_limit` or `max_steps`.
    pub stop: String,
    /// Final load over the peak.
    pub final_load_over_peak: f64,
    /// Steps.
    pub steps: u64,
    /// Time step, s (at the end, when it was reduced).
    pub dt_s: f64,
    /// Critical time step, s (at the end).
    pub dt_crit_s: f64,
    /// Times the DEM reduced its step because contacts that formed during the run stiffened the
    /// assembly ([`Simulation::dt_s`](crate::dynamics::Simulation::dt_s)); absent when 0.
    #[serde(skip_serializing_if = "is_zero")]
    pub dt_reductions: u64,
    /// The step at the start, s, when it was reduced (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_dt_s: Option<f64>,
    /// Simulated time, s.
    pub time_s: f64,
    /// Contact searches.
    pub contact_searches: u64,
    /// Balls that broke loose and left the domain (fragments thrown off the specimen), taken out
    /// of the run ([`crate::dynamics::Simulation::take_ejections`]).
    pub balls_ejected: usize,
    /// How far the strips were moved to seat them `[top, bottom]`, m.
    pub seating_m: [f64; 2],
    /// FNV-1a digest of the DEM's final state ([`Simulation::digest`](crate::dynamics::Simulation::digest)),
    /// 16 hex digits: equal digests mean bit-identical runs.
    pub final_state_digest: String,
    /// Timings (machine-dependent).
    pub timing: IdtTiming,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// One point of the IDT curve (`curve.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Simulated time, s.
    pub time_s: f64,
    /// Top strip displacement (downwards), m.
    pub displacement_m: f64,
    /// Top strip load, N.
    pub top_force_n: f64,
    /// Bottom strip load, N.
    pub bottom_force_n: f64,
    /// Bonds broken so far in tension.
    pub tensile_broken: u64,
    /// Bonds broken so far in shear.
    pub shear_broken: u64,
}

impl CurvePoint {
    /// CSV header of [`CurvePoint::csv_row`].
    pub const CSV_HEADER: &'static str =
        "time_s,strip_displacement_m,top_force_n,bottom_force_n,tensile_broken,shear_broken";
    /// One CSV row (9 significant digits).
    pub fn csv_row(&self) -> String {
        format!(
            "{:.8e},{:.8e},{:.8e},{:.8e},{},{}",
            self.time_s,
            self.displacement_m,
            self.top_force_n,
            self.bottom_force_n,
            self.tensile_broken,
            self.shear_broken
        )
    }
}

/// A finished IDT run.
#[derive(Debug, Clone)]
pub struct IdtRun {
    /// The test.
    pub test: IdtTest,
    /// What it built.
    pub setup: IdtSetup,
    /// What the DEM measured.
    pub measurements: Measurements,
    /// The curve.
    pub curve: Vec<CurvePoint>,
    /// The summary.
    pub summary: IdtSummary,
}

/// The load on a set of walls along `direction`, N (`−Σ F_w·d`).
fn load_on(walls: &[u32], f: impl Fn(usize) -> [f64; 2], d: [f64; 2]) -> f64 {
    -walls.iter().map(|&w| f(w as usize)).map(|f| f[0] * d[0] + f[1] * d[1]).sum::<f64>()
}

/// Run the IDT with the DEM. `observer` sees the run (progress bars, writers).
pub fn run_idt(test: &IdtTest, setup: IdtSetup, observer: &mut dyn Observer) -> Result<IdtRun> {
    let m = Dem::new(setup.dem.clone()).run(&setup.model, &setup.protocol, observer)?;
    let curve: Vec<CurvePoint> = m
        .history
        .iter()
        .map(|s| CurvePoint {
            time_s: s.time_s,
            displacement_m: s.displacement_m,
            top_force_n: s.load_n,
            bottom_force_n: load_on(&setup.bottom_walls, |w| s.walls[w].force_n, [0.0, 1.0]),
            tensile_broken: s.bonds_broken[0],
            shear_broken: s.bonds_broken[1],
        })
        .collect();
    let d = m.dem.ok_or_else(|| Error::Invalid("the DEM executor returned no run record".into()))?;
    if m.peak_load_n.is_nan() || m.peak_load_n <= 0.0 {
        return Err(Error::Invalid(format!(
            "the top strip never loaded the specimen (largest load {} N after {} steps): nothing was tested",
            crate::error::num(m.peak_load_n),
            m.steps
        )));
    }
    let mut summary = summarise(test, &setup, &m, &d, &curve);
    summary.final_state_digest = format!("{:016x}", d.final_state_digest);
    Ok(IdtRun { test: test.clone(), setup, measurements: m, curve, summary })
}

fn pair_name(model: &Model, g: [u32; 2]) -> String {
    let (a, b) = (g[0].min(g[1]) as usize, g[0].max(g[1]) as usize);
    format!("{}-{}", model.group_names[a], model.group_names[b])
}

/// `x` with a negative zero made positive (a load of `-0` N is printed as `0`).
fn unsigned_zero(x: f64) -> f64 {
    x + 0.0
}

fn summarise(
    test: &IdtTest,
    setup: &IdtSetup,
    m: &Measurements,
    d: &crate::exec::DemRun,
    curve: &[CurvePoint],
) -> IdtSummary {
    let p = &test.specimen;
    let model = &setup.model;
    let b = &model.balls;
    let r = 0.5 * p.diameter_m;
    let first_break = m.breaks.first().map(|e| {
        let (i, j) = (e.i as usize, e.j as usize);
        let (x, y) = (0.5 * (b.x_m[i] + b.x_m[j]), 0.5 * (b.y_m[i] + b.y_m[j]));
        IdtFirstBreak {
            load_n: e.load_n,
            displacement_m: e.displacement_m,
            step: e.step,
            x_m: x,
            y_m: y,
            radius_fraction: ((x - r) * (x - r) + (y - r) * (y - r)).sqrt() / r,
            phases: pair_name(model, e.groups),
            mode: e.mode,
        }
    });
    // broken bonds by phase pair, in the order of the pairs' first appearance among the contacts
    let mut pairs: Vec<BrokenByPair> = Vec::new();
    let index = |pairs: &mut Vec<BrokenByPair>, name: String| match pairs.iter().position(|q| q.phases == name) {
        Some(k) => k,
        None => {
            pairs.push(BrokenByPair { phases: name, tensile: 0, shear: 0, bonded_at_start: 0 });
            pairs.len() - 1
        }
    };
    for c in &model.contacts {
        let k = index(&mut pairs, pair_name(model, [b.group[c.i as usize], b.group[c.j as usize]]));
        pairs[k].bonded_at_start += c.bonded as u64;
    }
    for e in &m.breaks {
        let k = index(&mut pairs, pair_name(model, e.groups));
        match e.mode {
            BondCheck::TensileBreak => pairs[k].tensile += 1,
            _ => pairs[k].shear += 1,
        }
    }
    let at_peak = curve.iter().max_by(|a, b| a.top_force_n.total_cmp(&b.top_force_n)).copied().unwrap_or(CurvePoint {
        time_s: 0.0,
        displacement_m: 0.0,
        top_force_n: 0.0,
        bottom_force_n: 0.0,
        tensile_broken: 0,
        shear_broken: 0,
    });
    let peak = at_peak.top_force_n;
    let max_relative = curve
        .iter()
        .map(|c| (c.top_force_n - c.bottom_force_n).abs() / peak.abs().max(f64::MIN_POSITIVE))
        .fold(0.0, f64::max);
    let w0 = setup.top_walls[0] as usize;
    IdtSummary {
        name: test.name.clone(),
        mix: p.mix.name.clone(),
        seed: p.seed,
        ball_radius_m: p.ball_radius_m,
        diameter_m: p.diameter_m,
        thickness_m: p.thickness_m,
        balls: b.len(),
        contacts: model.contacts.len(),
        strip: test.idt.strip.name().into(),
        strip_width_m: test.idt.strip_width_m,
        strip_friction: test.idt.strip_friction,
        strip_kn_n_per_m: model.walls[w0].kn_n_per_m,
        interface_rule: match p.interface_rule {
            crate::calibrate::InterfaceRule::Table2Harmonic => "table2".into(),
            crate::calibrate::InterfaceRule::Eq22Series => "eq22".into(),
        },
        densities_kg_per_m3: model
            .group_names
            .iter()
            .map(|g| {
                (g.clone(), setup.dem.density_by_group_kg_per_m3.get(g).copied().unwrap_or(setup.dem.density_kg_per_m3))
            })
            .collect(),
        local_damping: setup.dem.local_damping,
        stop_hold_m: test.idt.stop_hold_m,
        stop_fraction_of_peak: test.idt.stop_fraction_of_peak,
        rate: setup.rate,
        peak_force_n: unsigned_zero(peak),
        displacement_at_peak_m: unsigned_zero(at_peak.displacement_m),
        peak_force_any_step_n: unsigned_zero(m.peak_load_n),
        indirect_tensile_strength_pa: unsigned_zero(2.0 * peak / (std::f64::consts::PI * p.diameter_m * p.thickness_m)),
        first_break,
        bonds_broken_by_pair: pairs,
        bonds_broken: m.bonds_broken(),
        force_balance: ForceBalance {
            top_at_peak_n: unsigned_zero(at_peak.top_force_n),
            bottom_at_peak_n: unsigned_zero(at_peak.bottom_force_n),
            relative_at_peak: (at_peak.top_force_n - at_peak.bottom_force_n).abs()
                / at_peak.top_force_n.abs().max(f64::MIN_POSITIVE),
            max_relative,
        },
        stop: m.stop.name().into(),
        final_load_over_peak: unsigned_zero(m.load_n / m.peak_load_n),
        steps: m.steps,
        dt_s: d.dt_s,
        dt_crit_s: d.dt_crit_s,
        dt_reductions: d.dt_reductions,
        initial_dt_s: d.initial_dt_s,
        time_s: m.time_s,
        contact_searches: d.contact_searches,
        balls_ejected: m.ejections.len(),
        final_state_digest: String::new(),
        seating_m: setup.seating_m,
        timing: IdtTiming { wall_s: d.wall_s, ball_steps_per_s: d.ball_steps_per_s, profile: d.profile },
    }
}
