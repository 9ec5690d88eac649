//! The speed/accuracy trade-off of the DEM on the paper's confined HCP boxes: loading rate,
//! damping, time-step factor, equilibrium criterion and strain, one knob at a time.

use serde::Serialize;

use super::confined::{run_dem, run_static};
use crate::error::Result;
use crate::scene::{DemTable, Scene};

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
    let d = DemTable::default();
    let ramps: &[f64] = if quick { &[2.0, 10.0] } else { &[1.0, 2.0, 5.0, 10.0, 20.0, 40.0] };
    let damps: &[f64] = if quick { &[0.3, 0.7] } else { &[0.1, 0.3, 0.5, 0.7, 0.8, 0.9] };
    let dts: &[f64] = if quick { &[0.5, 0.95] } else { &[0.3, 0.5, 0.8, 0.9, 1.0] };
    let ratios: &[f64] = if quick { &[1e-5, 1e-8] } else { &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8] };
    let strains: &[f64] = if quick { &[1e-3] } else { &[1e-5, 1e-3, 1e-2] };
    let mut rows = Vec::new();
    for &(c, r) in sizes {
        let base = super::validate::paper_scene(LatticeKind::Hcp, c, r, 0.0, LoadKind::ConfinedCompression, false);
        let (st, _, _) = run_static(&base)?;
        let mut grid: Vec<(&str, DemTable)> = Vec::new();
        for &v in ramps {
            grid.push(("ramp_transits", DemTable { ramp_transits: v, ..d.clone() }));
        }
        for &v in damps {
            grid.push(("local_damping", DemTable { local_damping: v, ..d.clone() }));
        }
        for &v in dts {
            grid.push(("dt_factor", DemTable { dt_factor: v, ..d.clone() }));
        }
        for &v in ratios {
            grid.push(("unbalanced_ratio", DemTable { unbalanced_ratio: v, ..d.clone() }));
        }
        let mut grid: Vec<(&str, DemTable, f64)> = grid.into_iter().map(|(v, p)| (v, p, base.load.strain)).collect();
        for &e in strains {
            grid.push(("strain", d.clone(), e));
        }
        let mut references: Vec<(f64, f64)> = Vec::new();
        for (varied, p, strain) in grid {
            let mut scene = Scene { dem: DemTable { max_steps: 2_000_000, ..p.clone() }, ..base.clone() };
            scene.load.strain = strain;
            let reference = match references.iter().find(|(e, _)| *e == strain) {
                Some(&(_, m)) => m,
                None => {
                    let tight = DemTable { unbalanced_ratio: 1e-9, max_steps: 100_000, ..d.clone() };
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
