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
        Ok(())
    }
}
