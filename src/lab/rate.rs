//! The paper's loading rate with the explicit DEM: Secs. 2.1.3 and 2.2.3 move the top plane at
//! "vertical displacements of 1% model height per second". [`constant_rate_run`] drives the top
//! wall of a confined scene at a constant velocity `rate·H` from rest (the other walls fixed),
//! samples the top-wall force against its displacement, and reads the modulus off the curve
//! ([`RateRun::secant_modulus_pa`], [`RateRun::tangent_modulus_pa`]); `spec/equations.md` (EQ17)
//! gives what it finds for the paper's 60 × 120 boxes.

use serde::Serialize;

use super::{BoxTest, Drive, LoadGauge, Protocol, Sampling, Termination, run_static};
use crate::dynamics::critical_step;
use crate::error::{Error, Result};
use crate::exec::{Dem, Executor};
use crate::scene::Scene;

/// One sample of a constant-rate run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RateSample {
    /// Simulated time, s.
    pub time_s: f64,
    /// Nominal strain: the top wall's travel over `H`.
    pub strain: f64,
    /// Force of the balls on the top wall against its motion over `W·t`, Pa.
    pub stress_pa: f64,
}

/// A constant-rate run and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RateRun {
    /// Scene name.
    pub scene: String,
    /// Nominal strain rate `v/H`, 1/s.
    pub strain_rate_per_s: f64,
    /// Top-wall speed `rate·H`, m/s.
    pub wall_speed_m_per_s: f64,
    /// Ball density, kg/m³ (the scene's `[dem]`).
    pub density_kg_per_m3: f64,
    /// Local damping α (the scene's `[dem]`).
    pub local_damping: f64,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// P-wave transit time `H/c`, `c = √(M/ρ_eff)` (`M` the exact constrained modulus,
    /// `ρ_eff = m/(A_ball·t)`), s: the run's strain rate is quasi-static when
    /// `strain_rate·transit ≪ strain`.
    pub transit_time_s: f64,
    /// The static oracle's apparent modulus of the same scene (linear, rate-free), Pa.
    pub static_modulus_pa: f64,
    /// The samples, in time order (the first at rest).
    pub samples: Vec<RateSample>,
}

impl RateRun {
    /// Stress at `strain` by linear interpolation between the bracketing samples, Pa; `None`
    /// outside the run.
    pub fn stress_at_pa(&self, strain: f64) -> Option<f64> {
        let k = self.samples.iter().position(|s| s.strain >= strain)?;
        let b = self.samples[k];
        if k == 0 {
            return (b.strain == strain).then_some(b.stress_pa);
        }
        let a = self.samples[k - 1];
        Some(a.stress_pa + (b.stress_pa - a.stress_pa) * (strain - a.strain) / (b.strain - a.strain))
    }

    /// Secant modulus `σ(ε)/ε` at `strain`, Pa.
    pub fn secant_modulus_pa(&self, strain: f64) -> Option<f64> {
        self.stress_at_pa(strain).map(|s| s / strain)
    }

    /// Tangent modulus over `[from, to]`: the least-squares slope of stress against strain over
    /// the samples in that window, Pa; `None` with fewer than two samples in it.
    pub fn tangent_modulus_pa(&self, from: f64, to: f64) -> Option<f64> {
        let window: Vec<&RateSample> = self.samples.iter().filter(|s| s.strain >= from && s.strain <= to).collect();
        if window.len() < 2 {
            return None;
        }
        let n = window.len() as f64;
        let (mx, my) =
            (window.iter().map(|s| s.strain).sum::<f64>() / n, window.iter().map(|s| s.stress_pa).sum::<f64>() / n);
        let sxy: f64 = window.iter().map(|s| (s.strain - mx) * (s.stress_pa - my)).sum();
        let sxx: f64 = window.iter().map(|s| (s.strain - mx).powi(2)).sum();
        (sxx > 0.0).then(|| sxy / sxx)
    }
}

/// Run the confined `scene` with its top wall moving at the constant nominal strain rate
/// `strain_rate_per_s` (velocity `rate·H`, down in compression, up in tension; the other walls
/// fixed) from rest until the strain reaches `final_strain`, with the scene's `[dem]` density,
/// damping and time step. About `samples` samples are kept (every step when the run is shorter).
/// The scene's `[load] strain` is not used; a scene with a servo or prescribed wall velocities is
/// refused (this protocol drives the top wall itself).
pub fn constant_rate_run(scene: &Scene, strain_rate_per_s: f64, final_strain: f64, samples: usize) -> Result<RateRun> {
    crate::error::check_range("strain_rate_per_s", strain_rate_per_s, 1e-12, 1e6)?;
    crate::error::check_range("final_strain", final_strain, 1e-12, 0.5)?;
    let p = &scene.dem;
    if p.servo_wall.is_some() || !p.wall_velocity_m_per_s.is_empty() {
        return Err(Error::Scene(
            "constant_rate_run drives the top wall itself: remove dem.servo_wall and dem.wall_velocity_m_per_s".into(),
        ));
    }
    let test = BoxTest::from_scene(scene);
    let (lattice, model) = test.build()?;
    let top =
        model.wall_index("top").ok_or_else(|| Error::Scene("the scene's model has no wall called \"top\"".into()))?;
    let (height, sign) = (lattice.height_m, scene.load.kind.sign());
    let speed = strain_rate_per_s * height;
    let solver = p.solver();
    let dt = solver.time_step_s(critical_step(&model, &solver)?)?;
    let total_steps = (final_strain / strain_rate_per_s / dt).ceil() as u64;
    if total_steps > p.max_steps {
        return Err(Error::OutOfRange {
            field: "dem.max_steps".into(),
            value: p.max_steps as f64,
            allowed: format!("≥ {total_steps} (the steps this rate and final strain need at dt = {dt:.4e} s)"),
        });
    }
    let mut drives = vec![Drive::Fixed; model.walls.len()];
    drives[top] = Drive::Velocity { velocity_m_per_s: [0.0, sign * speed] };
    let protocol = Protocol {
        drives,
        gauge: LoadGauge { name: "top wall".into(), walls: vec![top as u32], direction: [0.0, sign] },
        termination: Termination {
            equilibrium_ratio: None,
            servo_tolerance: None,
            displacement_limit_m: Some(final_strain * height),
            post_peak_fraction: None,
            post_peak_hold_m: 0.0,
            first_break: false,
            max_steps: p.max_steps,
        },
        sampling: Sampling::Every((total_steps / samples.max(1) as u64).max(1)),
    };
    let m = Dem::new(solver).run(&model, &protocol, &mut super::Quiet)?;
    let area = lattice.width_m * scene.lattice.thickness_m;
    let mut out = vec![RateSample { time_s: 0.0, strain: 0.0, stress_pa: 0.0 }];
    out.extend(m.history.iter().map(|s| RateSample {
        time_s: s.time_s,
        strain: s.displacement_m / height,
        stress_pa: s.load_n / area,
    }));
    let transit = height / test.wave_speed_m_per_s();
    Ok(RateRun {
        scene: scene.display_name(),
        strain_rate_per_s,
        wall_speed_m_per_s: speed,
        density_kg_per_m3: p.density_kg_per_m3,
        local_damping: p.local_damping,
        dt_s: dt,
        steps: m.steps,
        transit_time_s: transit,
        static_modulus_pa: run_static(scene)?.0.apparent_modulus_pa,
        samples: out,
    })
}
