//! The explicit solver's own settings (density, damping, time step, contact-search skin, energy
//! bookkeeping). How walls move and when a run ends is the protocol's business
//! ([`crate::lab::Protocol`]); a scene's `[dem]` table carries both and is split by
//! [`crate::scene::DemTable`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::kernel::SimdPath;
use crate::error::{Error, Result, check_range};
use crate::model::Model;

/// Settings of the explicit DEM solver. Every field has a documented default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemParams {
    /// Ball material density ρ, kg/m³ (default 2650, quartz-like; it sets only the time scale of a
    /// quasi-static run, never its equilibrium). Mass `m = ρ·π·R²·t`, rotational inertia `½·m·R²`.
    pub density_kg_per_m3: f64,
    /// Densities of named groups (phases), kg/m³, overriding `density_kg_per_m3` for the balls of
    /// those groups (default: none).
    pub density_by_group_kg_per_m3: BTreeMap<String, f64>,
    /// Local (Cundall) damping coefficient α, 0 ≤ α < 1 (default 0.7, the paper's value).
    pub local_damping: f64,
    /// Fixed time step, s; `None` (default): `dt_factor · dt_crit`.
    pub dt_s: Option<f64>,
    /// Fraction of the critical step used when `dt_s` is not given, 0 < f ≤ 1 (default 0.8).
    pub dt_factor: f64,
    /// Verlet skin of the contact search as a fraction of the smallest radius (default 0.1).
    pub skin_fraction: f64,
    /// Track the energy terms (default true; costs ~20 % per step).
    pub track_energy: bool,
    /// SIMD path of the force pass (`scalar`, `avx2`, `avx512`; default: the widest this CPU
    /// supports). Every path gives the same bits; a path the CPU lacks is an error.
    pub simd_path: Option<SimdPath>,
    /// Measure where the step's time goes ([`crate::dynamics::StepProfile`]; default false).
    pub profile: bool,
}

impl Default for DemParams {
    fn default() -> Self {
        DemParams {
            density_kg_per_m3: 2650.0,
            density_by_group_kg_per_m3: BTreeMap::new(),
            local_damping: 0.7,
            dt_s: None,
            dt_factor: 0.8,
            skin_fraction: 0.1,
            track_energy: true,
            simd_path: None,
            profile: false,
        }
    }
}

impl DemParams {
    /// Check every value; the error names the `dem.*` key and its allowed range.
    pub fn validate(&self) -> Result<()> {
        check_range("dem.density_kg_per_m3", self.density_kg_per_m3, 1e-6, 1e8)?;
        for (name, rho) in &self.density_by_group_kg_per_m3 {
            check_range(&format!("dem.density_by_group_kg_per_m3.{name}"), *rho, 1e-6, 1e8)?;
        }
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
        check_range("dem.skin_fraction", self.skin_fraction, 1e-6, 10.0)?;
        if let Some(p) = self.simd_path.filter(|p| !p.is_supported()) {
            return Err(Error::Invalid(format!(
                "dem.simd_path = {}: this CPU does not support it (supported: {})",
                p.name(),
                SimdPath::supported().iter().map(|p| p.name()).collect::<Vec<_>>().join(", ")
            )));
        }
        Ok(())
    }

    /// The step a run takes, s, given the model's guaranteed-stable critical step `dt_crit_s`
    /// ([`super::critical_step`]): the fixed `dt_s` (an error above `dt_crit_s`) or
    /// `dt_factor · dt_crit_s`; an error when nothing holds any ball (`dt_crit_s` infinite).
    pub fn time_step_s(&self, dt_crit_s: f64) -> Result<f64> {
        let dt_s = match self.dt_s {
            Some(dt) if dt > dt_crit_s => {
                return Err(Error::OutOfRange {
                    field: "dem.dt_s".into(),
                    value: dt,
                    allowed: format!("0 < dt_s ≤ dt_crit = {dt_crit_s:.6e} s (the guaranteed-stable step)"),
                });
            }
            Some(dt) => dt,
            None => self.dt_factor * dt_crit_s,
        };
        if !dt_s.is_finite() {
            return Err(Error::Invalid(
                "no contact or wall holds any ball: the critical time step is undefined".into(),
            ));
        }
        Ok(dt_s)
    }

    /// The density of each of the model's groups, kg/m³; an error names a group given in
    /// `density_by_group_kg_per_m3` that the model does not have.
    pub fn group_densities(&self, model: &Model) -> Result<Vec<f64>> {
        if let Some(name) = self.density_by_group_kg_per_m3.keys().find(|n| !model.group_names.contains(n)) {
            return Err(Error::Scene(format!(
                "dem.density_by_group_kg_per_m3.{name}: the model has no such group (it has {})",
                model.group_names.join(", ")
            )));
        }
        Ok(model
            .group_names
            .iter()
            .map(|g| self.density_by_group_kg_per_m3.get(g).copied().unwrap_or(self.density_kg_per_m3))
            .collect())
    }
}
