//! `[dem]`: every knob of the explicit solver and of its quasi-static protocol, with its default.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_range};

/// Parameters of the explicit DEM solver (the `[dem]` table of a scene; every key is optional).
///
/// ```toml
/// [dem]
/// density_kg_per_m3 = 2650.0  # ball mass m = ρ·π·R²·t, rotational inertia ½·m·R²
/// local_damping = 0.7         # Cundall local damping α, 0 ≤ α < 1
/// dt_factor = 0.8             # dt = dt_factor · dt_crit (0 < dt_factor ≤ 1)
/// # dt_s = 1e-4               # fix the step instead (must be ≤ dt_crit)
/// ramp_transits = 10.0        # top wall ramp duration, in P-wave transit times H/c
/// # ramp_steps = 20000        # or fix the ramp length in steps
/// unbalanced_ratio = 1e-7     # stop holding when mean unbalanced / mean contact force < this
/// max_steps = 5000000         # give up (report "not converged") after this many steps
/// skin_fraction = 0.1         # Verlet skin of the contact search, × smallest radius
/// history_every = 0           # history sample interval in steps (0: about 400 samples per run)
/// # servo_wall = "top"        # hold a stress with this wall instead of the [load] ramp
/// # servo_stress_pa = 1.0e3   # its target normal stress, compression positive
/// servo_gain_factor = 0.5     # G = factor·A/(Σk_n·dt), 0 < factor ≤ 1
/// # servo_max_velocity_m_per_s = 1e-3  # velocity cap (default: as fast as the ramp would go)
/// servo_tolerance = 1e-4      # hold until |σ − σ*| ≤ tol·|σ*| and the force ratio is met
/// # [dem.wall_velocity_m_per_s]  # walls moving at a constant prescribed velocity
/// # left = [1e-4, 0.0]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemParams {
    /// Ball material density ρ, kg/m³ (default 2650, quartz-like; it sets only the time scale of a
    /// quasi-static run, never its equilibrium).
    pub density_kg_per_m3: f64,
    /// Local (Cundall) damping coefficient α, 0 ≤ α < 1 (default 0.7, the paper's value).
    pub local_damping: f64,
    /// Fixed time step, s; `None` (default): `dt_factor · dt_crit`.
    pub dt_s: Option<f64>,
    /// Fraction of the critical step used when `dt_s` is not given, 0 < f ≤ 1 (default 0.8).
    pub dt_factor: f64,
    /// Duration of the top-wall ramp in P-wave transit times `H/c`, `c = √(M/ρ_eff)` (default 10).
    pub ramp_transits: f64,
    /// Fixed ramp length in steps (overrides `ramp_transits`).
    pub ramp_steps: Option<u64>,
    /// Equilibrium criterion (PFC's "mean force ratio"): mean |unbalanced force| over balls /
    /// mean |contact force| over active contacts (default 1e-7).
    pub unbalanced_ratio: f64,
    /// Maximum number of steps of a run (default 5,000,000).
    pub max_steps: u64,
    /// Verlet skin of the contact search as a fraction of the smallest radius (default 0.1).
    pub skin_fraction: f64,
    /// History sample interval in steps (0, the default: about 400 samples over the run).
    pub history_every: u64,
    /// Name of the wall driven by the stress servo (`None`, the default: no servo, the `[load]`
    /// ramp drives the top wall). With a servo, `[load] strain` is not used: the strain is the
    /// result, and the other walls stay fixed unless they have a prescribed velocity.
    pub servo_wall: Option<String>,
    /// Target normal stress of the servo σ*, Pa, **compression positive** (tension negative; finite,
    /// ≠ 0; required with `servo_wall`).
    pub servo_stress_pa: Option<f64>,
    /// Relaxation factor of the servo gain `G = servo_gain_factor · A / (Σk_n · dt)` (m/s per Pa),
    /// `0 < f ≤ 1` (default 0.5); see [`crate::dynamics::Servo`] for why this is stable.
    pub servo_gain_factor: f64,
    /// Cap on the servo wall's speed, m/s (default: the estimate of the target displacement,
    /// `|σ*|/M · L`, covered in `ramp_transits` P-wave transit times `L/c`; `L` the specimen
    /// length along the wall normal, `M` the exact constrained modulus).
    pub servo_max_velocity_m_per_s: Option<f64>,
    /// The servo hold ends when `|σ − σ*| ≤ servo_tolerance·|σ*|` and the mean force ratio is below
    /// `unbalanced_ratio` (default 1e-4; `0 < tol < 1`).
    pub servo_tolerance: f64,
    /// Walls moving at a constant prescribed velocity, m/s, by name (default: none).
    pub wall_velocity_m_per_s: std::collections::BTreeMap<String, [f64; 2]>,
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            density_kg_per_m3: 2650.0,
            local_damping: 0.7,
            dt_s: None,
            dt_factor: 0.8,
            ramp_transits: 10.0,
            ramp_steps: None,
            unbalanced_ratio: 1e-7,
            max_steps: 5_000_000,
            skin_fraction: 0.1,
            history_every: 0,
            servo_wall: None,
            servo_stress_pa: None,
            servo_gain_factor: 0.5,
            servo_max_velocity_m_per_s: None,
            servo_tolerance: 1e-4,
            wall_velocity_m_per_s: std::collections::BTreeMap::new(),
        }
    }
}

impl DemParams {
    /// Check every value; the error names the `dem.*` key and its allowed range.
    pub fn validate(&self) -> Result<()> {
        check_range("dem.density_kg_per_m3", self.density_kg_per_m3, 1e-6, 1e8)?;
        if !(self.local_damping.is_finite() && (0.0..1.0).contains(&self.local_damping)) {
            return Err(Error::OutOfRange {
                field: "dem.local_damping".into(),
                value: self.local_damping,
                allowed: "0 ≤ α < 1".into(),
            });
        }
        if let Some(dt) = self.dt_s {
            check_range("dem.dt_s", dt, 1e-300, 1e6)?;
        }
        check_range("dem.dt_factor", self.dt_factor, 1e-6, 1.0)?;
        check_range("dem.ramp_transits", self.ramp_transits, 1e-3, 1e6)?;
        if self.ramp_steps == Some(0) {
            return Err(Error::OutOfRange { field: "dem.ramp_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        check_range("dem.unbalanced_ratio", self.unbalanced_ratio, 1e-15, 1.0)?;
        if self.max_steps == 0 {
            return Err(Error::OutOfRange { field: "dem.max_steps".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        check_range("dem.skin_fraction", self.skin_fraction, 1e-6, 10.0)?;
        if !(self.servo_gain_factor.is_finite() && self.servo_gain_factor > 0.0 && self.servo_gain_factor <= 1.0) {
            return Err(Error::OutOfRange {
                field: "dem.servo_gain_factor".into(),
                value: self.servo_gain_factor,
                allowed: "0 < servo_gain_factor ≤ 1 (the gain must be positive; above 1 it overshoots)".into(),
            });
        }
        if let Some(v) = self.servo_max_velocity_m_per_s {
            check_range("dem.servo_max_velocity_m_per_s", v, 1e-300, 1e12)?;
        }
        check_range("dem.servo_tolerance", self.servo_tolerance, 1e-15, 0.999)?;
        match (&self.servo_wall, self.servo_stress_pa) {
            (Some(_), None) => {
                return Err(Error::Scene("dem.servo_stress_pa is required when dem.servo_wall is given".into()));
            }
            (None, Some(_)) => {
                return Err(Error::Scene("dem.servo_stress_pa is given without dem.servo_wall".into()));
            }
            (Some(name), Some(sigma)) => {
                if !(sigma.is_finite() && sigma != 0.0 && sigma.abs() <= 1e15) {
                    return Err(Error::OutOfRange {
                        field: "dem.servo_stress_pa".into(),
                        value: sigma,
                        allowed: "finite, ≠ 0, |σ| ≤ 1e15 Pa (compression positive)".into(),
                    });
                }
                if self.wall_velocity_m_per_s.contains_key(name) {
                    return Err(Error::Scene(format!(
                        "dem.servo_wall = \"{name}\": that wall also has a prescribed velocity in \
                         dem.wall_velocity_m_per_s (a wall has one drive)"
                    )));
                }
            }
            (None, None) => {}
        }
        for (name, v) in &self.wall_velocity_m_per_s {
            for c in v {
                check_range(&format!("dem.wall_velocity_m_per_s.{name}"), *c, -1e12, 1e12)?;
            }
        }
        Ok(())
    }
}
