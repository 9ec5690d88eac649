//! The twin check: both oracles on the same box test, their relative difference against a stated
//! tolerance.

use serde::Serialize;

use super::confined::{DemCost, run_dem, run_static};
use crate::error::Result;
use crate::scene::Scene;

/// Relative tolerance of the twin check on the apparent modulus at small strain (≤ 1e-4).
pub const TWIN_TOLERANCE: f64 = 1e-3;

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
