//! The paper's Section 4 across mixes and seeds, and the IDT's speed/accuracy trade.
//!
//! - **Section 4** ([`paper_tests`], [`paper_table`], [`curve_bands`]): the IDT of Mix 1–3 at
//!   several seeds at the paper's conditions (the defaults of [`IdtTest`]: R = 0.476 mm, 12.7 mm
//!   curved strips, 50 mm/s), with the laws of Table 2 as printed and with the exact calibration
//!   of the same macro-properties ([`Calibration`]); mean ± sd of the peak, of `S_t` and of the
//!   displacement at the peak against the paper's lab and DEM peaks (Sec. 4.3).
//! - **Speed/accuracy** ([`idt_tradeoff`]): peak, first break, displacement at the peak and cost
//!   against the loading rate, the ball radius (strengths re-derived for each `R` by Table 2's
//!   formulas), the local damping and the seed, one knob at a time around a base point.
//!
//! Both run full IDTs: the commands (`hcpdem idt --paper`, `hcpdem tradeoff --idt`) are the real
//! runs; the tests check the code paths on tiny runs.

use std::collections::BTreeMap;

use serde::Serialize;

use super::Observer;
use super::idt::{IdtRun, IdtTest, QUASI_STATIC_RATE_LIMIT, run_idt};
use crate::error::{Error, Result};
use crate::scene::IdtScene;
use crate::specimen::Calibration;

/// The paper's lab peak forces of Mix 1, 2, 3 (Sec. 4.3, mean of 3 specimens each), N.
pub const PAPER_LAB_PEAK_N: [f64; 3] = [6250.0, 10120.0, 10810.0];

/// The paper's DEM peak forces of Mix 1, 2, 3 (Sec. 4.3), N.
pub const PAPER_DEM_PEAK_N: [f64; 3] = [6210.0, 9960.0, 10560.0];

/// The paper's specimen: diameter, m, and thickness, m (Sec. 3: a 100 × 63 mm cylinder).
pub const PAPER_SPECIMEN_M: [f64; 2] = [0.1, 0.063];

/// The first seed of a seed series (the project's default seed).
pub const FIRST_SEED: u64 = 7;

/// ASTM D6931 indirect tensile strength `S_t = 2P/(πDt)`, Pa, of a peak load `P` (N) on the
/// paper's specimen ([`PAPER_SPECIMEN_M`]).
pub fn paper_st_pa(peak_n: f64) -> f64 {
    2.0 * peak_n / (std::f64::consts::PI * PAPER_SPECIMEN_M[0] * PAPER_SPECIMEN_M[1])
}

/// On-CPU seconds of the calling thread (Linux; `None` elsewhere). Reporting only.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(text.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

// ---------------------------------------------------------------- Section 4

/// What the Section 4 table keeps of one IDT run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperRun {
    /// How the laws were derived.
    pub calibration: Calibration,
    /// Table 1 mix (1–3).
    pub mix: u32,
    /// Seed.
    pub seed: u64,
    /// Ball radius, m.
    pub ball_radius_m: f64,
    /// Balls.
    pub balls: usize,
    /// Strip speed, mm/s.
    pub rate_mm_per_s: f64,
    /// Peak load, N.
    pub peak_force_n: f64,
    /// Strip displacement at the peak, m.
    pub displacement_at_peak_m: f64,
    /// `S_t = 2P/(πDt)`, Pa.
    pub indirect_tensile_strength_pa: f64,
    /// Load at the first bond break, N (`None`: no bond broke).
    pub first_break_load_n: Option<f64>,
    /// Strip displacement at the first break, m.
    pub first_break_displacement_m: Option<f64>,
    /// Bonds broken `[tensile, shear]`.
    pub bonds_broken: [u64; 2],
    /// Why the run stopped.
    pub stop: String,
    /// Steps.
    pub steps: u64,
    /// Wall-clock seconds of the stepping (machine-dependent).
    pub wall_s: f64,
    /// On-CPU seconds of setup and stepping (`None` when not measured, e.g. a run read back).
    pub cpu_s: Option<f64>,
    /// The curve `[strip displacement m, top strip load N]`.
    #[serde(skip)]
    pub curve: Vec<[f64; 2]>,
}

impl PaperRun {
    /// From a finished run.
    pub fn from_run(calibration: Calibration, mix: u32, run: &IdtRun, cpu_s: Option<f64>) -> Self {
        let s = &run.summary;
        PaperRun {
            calibration,
            mix,
            seed: s.seed,
            ball_radius_m: s.ball_radius_m,
            balls: s.balls,
            rate_mm_per_s: s.rate.rate_m_per_s * 1e3,
            peak_force_n: s.peak_force_n,
            displacement_at_peak_m: s.displacement_at_peak_m,
            indirect_tensile_strength_pa: s.indirect_tensile_strength_pa,
            first_break_load_n: s.first_break.as_ref().map(|f| f.load_n),
            first_break_displacement_m: s.first_break.as_ref().map(|f| f.displacement_m),
            bonds_broken: s.bonds_broken,
            stop: s.stop.clone(),
            steps: s.steps,
            wall_s: s.timing.wall_s,
            cpu_s,
            curve: run.curve.iter().map(|p| [p.displacement_m, p.top_force_n]).collect(),
        }
    }

    /// Read a run back from an IDT output set (`summary.json` and `curve.csv` of `hcpdem idt
    /// --out`), checking that it is the run `test` describes (same seed, radius, rate, strips,
    /// damping, interface rule, specimen size, displacement limit); the error says what differs.
    pub fn from_output_set(
        calibration: Calibration,
        mix: u32,
        test: &IdtTest,
        summary_json: &str,
        curve_csv: &str,
    ) -> Result<Self> {
        let v: serde_json::Value =
            serde_json::from_str(summary_json).map_err(|e| Error::Invalid(format!("summary.json: {e}")))?;
        let num = |path: &[&str]| -> Result<f64> {
            let mut x = &v;
            for k in path {
                x = &x[*k];
            }
            x.as_f64().ok_or_else(|| Error::Invalid(format!("summary.json: no number at {}", path.join("."))))
        };
        let text = |key: &str| v[key].as_str().map(str::to_string);
        let p = &test.specimen;
        let expected: [(&[&str], f64); 8] = [
            (&["seed"], p.seed as f64),
            (&["ball_radius_m"], p.ball_radius_m),
            (&["diameter_m"], p.diameter_m),
            (&["thickness_m"], p.thickness_m),
            (&["rate", "rate_m_per_s"], test.rate_m_per_s()),
            (&["strip_width_m"], test.idt.strip_width_m),
            (&["strip_friction"], test.idt.strip_friction),
            (&["local_damping"], test.dem.local_damping),
        ];
        for (path, want) in expected {
            let got = num(path)?;
            // 1e-12: JSON text read back may differ from the written f64 in the last bit
            if (got - want).abs() > 1e-12 * want.abs() {
                return Err(Error::Invalid(format!(
                    "summary.json is another run: {} = {got}, this test has {want}",
                    path.join(".")
                )));
            }
        }
        let rule = match p.interface_rule {
            crate::calibrate::InterfaceRule::Table2Harmonic => "table2",
            crate::calibrate::InterfaceRule::Eq22Series => "eq22",
        };
        for (key, want) in [("strip", test.idt.strip.name()), ("interface_rule", rule)] {
            if text(key).as_deref() != Some(want) {
                return Err(Error::Invalid(format!("summary.json is another run: {key} is not {want}")));
            }
        }
        let mut curve = Vec::new();
        for (k, line) in curve_csv.lines().enumerate().skip(1) {
            let f: Vec<f64> = line
                .split(',')
                .map(|x| x.parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| Error::Invalid(format!("curve.csv line {}: {e}", k + 1)))?;
            if f.len() < 3 {
                return Err(Error::Invalid(format!("curve.csv line {}: expected at least 3 columns", k + 1)));
            }
            curve.push([f[1], f[2]]);
        }
        // the displacement limit is not in the summary: the curve's end tells (a run stopped by
        // the limit ends within a sample of it; any run ends before it)
        let stop = text("stop").unwrap_or_default();
        let (limit, end) = (test.max_displacement_m(), curve.last().map_or(0.0, |p: &[f64; 2]| p[0]));
        let tolerance = 1e-3 * limit;
        if end > limit + tolerance || (stop == "displacement_limit" && end < limit - tolerance) {
            return Err(Error::Invalid(format!(
                "the run is another test's: its curve ends at {end:.6e} m ({stop}), this test's limit is {limit:.6e} m"
            )));
        }
        let fb = &v["first_break"];
        Ok(PaperRun {
            calibration,
            mix,
            seed: p.seed,
            ball_radius_m: p.ball_radius_m,
            balls: num(&["balls"])? as usize,
            rate_mm_per_s: test.idt.rate_mm_per_s,
            peak_force_n: num(&["peak_force_n"])?,
            displacement_at_peak_m: num(&["displacement_at_peak_m"])?,
            indirect_tensile_strength_pa: num(&["indirect_tensile_strength_pa"])?,
            first_break_load_n: fb["load_n"].as_f64(),
            first_break_displacement_m: fb["displacement_m"].as_f64(),
            bonds_broken: [0, 1].map(|k| v["bonds_broken"][k].as_u64().unwrap_or(0)),
            stop,
            steps: num(&["steps"])? as u64,
            wall_s: num(&["timing", "wall_s"])?,
            cpu_s: None,
            curve,
        })
    }
}

/// The tests of the Section 4 table: every calibration × mix × seed on `base` (its mix and seed
/// replaced), in that order.
pub fn paper_tests(
    base: &IdtScene,
    calibrations: &[Calibration],
    mixes: &[u32],
    seeds: &[u64],
) -> Result<Vec<(Calibration, u32, IdtTest)>> {
    let mut out = Vec::new();
    for &c in calibrations {
        for &mix in mixes {
            for &seed in seeds {
                let mut scene = base.clone();
                scene.specimen.mix = mix;
                scene.specimen.mix_file = None;
                scene.specimen.seed = seed;
                scene.name = None;
                let mut test = IdtTest::from_scene(&scene)?;
                test.specimen.calibration = c;
                test.name = format!("{} ({} laws)", test.name, c.name());
                out.push((c, mix, test));
            }
        }
    }
    Ok(out)
}

/// Run one test of [`paper_tests`] (setup and DEM), measuring its CPU time.
pub fn run_paper_test(
    calibration: Calibration,
    mix: u32,
    test: &IdtTest,
    observer: &mut dyn Observer,
) -> Result<(IdtRun, PaperRun)> {
    let cpu0 = thread_cpu_s();
    let setup = test.setup(|_| {})?;
    let run = run_idt(test, setup, observer)?;
    let cpu = cpu0.zip(thread_cpu_s()).map(|(a, b)| b - a);
    let row = PaperRun::from_run(calibration, mix, &run, cpu);
    Ok((run, row))
}

/// Mean and sample standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeanSd {
    /// Values.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (`n − 1` in the denominator; `NaN` for fewer than 2 values).
    pub sd: f64,
}

impl MeanSd {
    /// Of `values`.
    pub fn of(values: &[f64]) -> Self {
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        let sd = if n < 2 {
            f64::NAN
        } else {
            (values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        };
        MeanSd { n, mean, sd }
    }
}

/// One row of the Section 4 table: one calibration and mix over its seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperStat {
    /// How the laws were derived.
    pub calibration: Calibration,
    /// Mix (1–3).
    pub mix: u32,
    /// The seeds.
    pub seeds: Vec<u64>,
    /// Peak load, N.
    pub peak_force_n: MeanSd,
    /// `S_t`, Pa.
    pub indirect_tensile_strength_pa: MeanSd,
    /// Displacement at the peak, m.
    pub displacement_at_peak_m: MeanSd,
    /// Load at the first bond break, N (runs with a break).
    pub first_break_load_n: MeanSd,
    /// The paper's lab peak, N.
    pub paper_lab_peak_n: f64,
    /// The paper's DEM peak, N.
    pub paper_dem_peak_n: f64,
    /// `mean / lab − 1`.
    pub error_vs_lab: f64,
    /// `mean / paper DEM − 1`.
    pub error_vs_paper_dem: f64,
    /// Whether the lab peak lies within our mean ± 2 sd (the seed scatter).
    pub lab_within_2sd: bool,
    /// Our mean peak over Mix 1's of the same calibration (`None` without Mix 1).
    pub peak_over_mix1: Option<f64>,
    /// The lab's peak over its Mix 1.
    pub lab_over_mix1: f64,
    /// The paper's DEM peak over its Mix 1.
    pub paper_dem_over_mix1: f64,
}

/// The Section 4 table of `runs`: one row per calibration and mix, in order of first appearance.
/// Errors on a mix outside 1–3 (the paper has no value for it).
pub fn paper_table(runs: &[PaperRun]) -> Result<Vec<PaperStat>> {
    let mut keys: Vec<(Calibration, u32)> = Vec::new();
    for r in runs {
        if !(1..=3).contains(&r.mix) {
            return Err(Error::OutOfRange {
                field: "mix".into(),
                value: r.mix as f64,
                allowed: "1, 2 or 3 (the paper's Table 1)".into(),
            });
        }
        if !keys.contains(&(r.calibration, r.mix)) {
            keys.push((r.calibration, r.mix));
        }
    }
    let of = |c: Calibration, mix: u32| runs.iter().filter(move |r| r.calibration == c && r.mix == mix);
    let mean_peak = |c, mix| {
        let v: Vec<f64> = of(c, mix).map(|r| r.peak_force_n).collect();
        (!v.is_empty()).then(|| MeanSd::of(&v).mean)
    };
    Ok(keys
        .iter()
        .map(|&(c, mix)| {
            let pick = |f: fn(&PaperRun) -> Option<f64>| MeanSd::of(&of(c, mix).filter_map(f).collect::<Vec<_>>());
            let peak = pick(|r| Some(r.peak_force_n));
            let (lab, dem) = (PAPER_LAB_PEAK_N[mix as usize - 1], PAPER_DEM_PEAK_N[mix as usize - 1]);
            PaperStat {
                calibration: c,
                mix,
                seeds: of(c, mix).map(|r| r.seed).collect(),
                peak_force_n: peak,
                indirect_tensile_strength_pa: pick(|r| Some(r.indirect_tensile_strength_pa)),
                displacement_at_peak_m: pick(|r| Some(r.displacement_at_peak_m)),
                first_break_load_n: pick(|r| r.first_break_load_n),
                paper_lab_peak_n: lab,
                paper_dem_peak_n: dem,
                error_vs_lab: peak.mean / lab - 1.0,
                error_vs_paper_dem: peak.mean / dem - 1.0,
                lab_within_2sd: (peak.mean - lab).abs() <= 2.0 * peak.sd,
                peak_over_mix1: mean_peak(c, 1).map(|m1| peak.mean / m1),
                lab_over_mix1: lab / PAPER_LAB_PEAK_N[0],
                paper_dem_over_mix1: dem / PAPER_DEM_PEAK_N[0],
            }
        })
        .collect())
}

/// The curves of one calibration and mix on a common displacement grid (the Fig. 15c plot).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveBand {
    /// How the laws were derived.
    pub calibration: Calibration,
    /// Mix.
    pub mix: u32,
    /// Grid of strip displacements, m.
    pub displacement_m: Vec<f64>,
    /// Mean load over the runs that reached the grid point, N.
    pub mean_n: Vec<f64>,
    /// Sample standard deviation over them, N (`NaN` where fewer than 2).
    pub sd_n: Vec<f64>,
    /// How many runs reached the grid point.
    pub count: Vec<usize>,
    /// Runs of this calibration and mix.
    pub runs: usize,
}

/// Linear interpolation of a curve (displacement increasing) at `x`; `None` outside it.
fn interpolate(curve: &[[f64; 2]], x: f64) -> Option<f64> {
    let k = curve.partition_point(|p| p[0] < x);
    if k == curve.len() || (k == 0 && curve[0][0] > x) {
        return None;
    }
    if k == 0 || curve[k][0] == x {
        return Some(curve[k][1]);
    }
    let (a, b) = (curve[k - 1], curve[k]);
    Some(a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]))
}

/// The curves of `runs` per calibration and mix, resampled every `step_m` of strip travel.
pub fn curve_bands(runs: &[PaperRun], step_m: f64) -> Result<Vec<CurveBand>> {
    crate::error::check_positive("step_m", step_m)?;
    let mut keys: Vec<(Calibration, u32)> = Vec::new();
    for r in runs {
        if !keys.contains(&(r.calibration, r.mix)) {
            keys.push((r.calibration, r.mix));
        }
    }
    Ok(keys
        .into_iter()
        .map(|(c, mix)| {
            let group: Vec<&PaperRun> = runs.iter().filter(|r| r.calibration == c && r.mix == mix).collect();
            let end = group.iter().filter_map(|r| r.curve.last().map(|p| p[0])).fold(0.0, f64::max);
            let points = (end / step_m).floor() as usize + 1;
            let mut band = CurveBand {
                calibration: c,
                mix,
                displacement_m: Vec::with_capacity(points),
                mean_n: Vec::with_capacity(points),
                sd_n: Vec::with_capacity(points),
                count: Vec::with_capacity(points),
                runs: group.len(),
            };
            for k in 0..points {
                let x = k as f64 * step_m;
                let v: Vec<f64> = group.iter().filter_map(|r| interpolate(&r.curve, x)).collect();
                if v.is_empty() {
                    continue;
                }
                let s = MeanSd::of(&v);
                band.displacement_m.push(x);
                band.mean_n.push(s.mean);
                band.sd_n.push(s.sd);
                band.count.push(s.n);
            }
            band
        })
        .collect())
}

/// CSV header of [`PaperRun::csv_row`].
pub const PAPER_RUN_CSV_HEADER: &str = "calibration,mix,seed,ball_radius_m,balls,rate_mm_per_s,peak_force_n,\
displacement_at_peak_m,indirect_tensile_strength_pa,first_break_load_n,first_break_displacement_m,tensile_broken,\
shear_broken,stop,steps,wall_s,cpu_s";

impl PaperRun {
    /// One CSV row (9 significant digits; empty where there is no value).
    pub fn csv_row(&self) -> String {
        let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.8e}"));
        format!(
            "{},{},{},{:.8e},{},{},{:.8e},{:.8e},{:.8e},{},{},{},{},{},{},{:.3},{}",
            self.calibration.name(),
            self.mix,
            self.seed,
            self.ball_radius_m,
            self.balls,
            self.rate_mm_per_s,
            self.peak_force_n,
            self.displacement_at_peak_m,
            self.indirect_tensile_strength_pa,
            opt(self.first_break_load_n),
            opt(self.first_break_displacement_m),
            self.bonds_broken[0],
            self.bonds_broken[1],
            self.stop,
            self.steps,
            self.wall_s,
            self.cpu_s.map_or(String::new(), |c| format!("{c:.3}"))
        )
    }
}

// ---------------------------------------------------------------- speed/accuracy

/// One point of the IDT trade-off sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtTradeoffPoint {
    /// The knob this point varies: `rate`, `radius`, `damping` or `seed`.
    pub varied: String,
    /// Table 1 mix.
    pub mix: u32,
    /// Seed.
    pub seed: u64,
    /// Ball radius, m.
    pub ball_radius_m: f64,
    /// Strip speed, mm/s.
    pub rate_mm_per_s: f64,
    /// Local damping α.
    pub local_damping: f64,
}

/// The sweep `hcpdem tradeoff --idt` runs (Mix 1, seed 7 unless said). Cost grows as
/// `1/(rate·R³)` (balls `∝ 1/R²`, steps `∝ 1/(rate·dt)`, `dt ∝ R`; measured here: 3 CPU-s at
/// R = 2 mm and 50 mm/s, 216 CPU-s at R = 0.476 mm), so the slow rates run at the coarse radii
/// and the whole sweep is about 16 CPU-minutes:
/// - `rate`: 0.5, 1.5, 5, 15, 50, 150, 500 mm/s at R = 2 mm; 5, 50, 500 mm/s at R = 1.5 mm;
/// - `radius`: R = 2, 1.5, 1, 0.75, 0.476 mm (the paper's) at 50 mm/s; 2 and 1.5 mm at 5 mm/s;
/// - `damping`: α = 0.05, 0.1, 0.3, 0.5, 0.7, 0.9 at R = 2 mm and 50 mm/s; 0.1, 0.3, 0.7 at 5 mm/s;
/// - `seed`: seeds 7–11 at R = 2 and 1.5 mm, 7–9 at 1 mm, 50 mm/s (the noise floor).
///
/// `quick`: R = 2 mm — rates 5, 50, 500 mm/s, α = 0.3, 0.7, seeds 7–9 — and R = 1.5 mm at
/// 50 mm/s (about 1 CPU-minute).
pub fn idt_tradeoff_grid(quick: bool) -> Vec<IdtTradeoffPoint> {
    let p = |varied: &str, seed: u64, r_mm: f64, rate: f64, alpha: f64| IdtTradeoffPoint {
        varied: varied.into(),
        mix: 1,
        seed,
        ball_radius_m: r_mm * 1e-3,
        rate_mm_per_s: rate,
        local_damping: alpha,
    };
    let s0 = FIRST_SEED;
    let mut g = Vec::new();
    if quick {
        g.extend([5.0, 50.0, 500.0].map(|v| p("rate", s0, 2.0, v, 0.7)));
        g.extend([2.0, 1.5].map(|r| p("radius", s0, r, 50.0, 0.7)));
        g.extend([0.3, 0.7].map(|a| p("damping", s0, 2.0, 50.0, a)));
        g.extend((s0..s0 + 3).map(|s| p("seed", s, 2.0, 50.0, 0.7)));
        return g;
    }
    g.extend([0.5, 1.5, 5.0, 15.0, 50.0, 150.0, 500.0].map(|v| p("rate", s0, 2.0, v, 0.7)));
    g.extend([5.0, 50.0, 500.0].map(|v| p("rate", s0, 1.5, v, 0.7)));
    g.extend([2.0, 1.5, 1.0, 0.75, 0.476].map(|r| p("radius", s0, r, 50.0, 0.7)));
    g.extend([2.0, 1.5].map(|r| p("radius", s0, r, 5.0, 0.7)));
    g.extend([0.05, 0.1, 0.3, 0.5, 0.7, 0.9].map(|a| p("damping", s0, 2.0, 50.0, a)));
    g.extend([0.1, 0.3, 0.7].map(|a| p("damping", s0, 2.0, 5.0, a)));
    for (r, n) in [(2.0, 5), (1.5, 5), (1.0, 3)] {
        g.extend((s0..s0 + n).map(|s| p("seed", s, r, 50.0, 0.7)));
    }
    g
}

/// One run of the IDT trade-off sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdtTradeoffRow {
    /// The point.
    #[serde(flatten)]
    pub point: IdtTradeoffPoint,
    /// Balls.
    pub balls: usize,
    /// Strip speed over the mastic's P-wave speed.
    pub rate_over_wave_speed: f64,
    /// `rate_over_wave_speed ≤` [`QUASI_STATIC_RATE_LIMIT`].
    pub quasi_static: bool,
    /// Peak load, N.
    pub peak_force_n: f64,
    /// Load at the first break, N (`NaN`: none).
    pub first_break_load_n: f64,
    /// Strip displacement at the first break, m (`NaN`: none).
    pub first_break_displacement_m: f64,
    /// Displacement at the peak, m.
    pub displacement_at_peak_m: f64,
    /// Bonds broken (tensile + shear).
    pub bonds_broken: u64,
    /// Why the run stopped.
    pub stop: String,
    /// Steps.
    pub steps: u64,
    /// Time step, s.
    pub dt_s: f64,
    /// Wall-clock seconds of the stepping (machine-dependent).
    pub wall_s: f64,
    /// On-CPU seconds of setup and stepping (`NaN` when not measured).
    pub cpu_s: f64,
    /// What `peak_vs_reference` compares with: for `rate` the slowest rate of the same radius,
    /// seed and damping; for `radius` the finest radius at the same rate; for `damping` α = 0.7 at
    /// the same rate; for `seed` the mean over the seeds of the same radius.
    pub reference: String,
    /// `peak / reference peak − 1`.
    pub peak_vs_reference: f64,
}

impl IdtTradeoffRow {
    /// CSV header of [`IdtTradeoffRow::csv_row`].
    pub const CSV_HEADER: &'static str = "varied,mix,seed,ball_radius_m,balls,rate_mm_per_s,rate_over_wave_speed,\
quasi_static,local_damping,peak_force_n,first_break_load_n,first_break_displacement_m,displacement_at_peak_m,\
bonds_broken,stop,steps,dt_s,wall_s,cpu_s,reference,peak_vs_reference";

    /// One CSV row.
    pub fn csv_row(&self) -> String {
        let p = &self.point;
        format!(
            "{},{},{},{:e},{},{},{:.4e},{},{},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{},{:.6e},{:.3},{:.3},{},{:.4e}",
            p.varied,
            p.mix,
            p.seed,
            p.ball_radius_m,
            self.balls,
            p.rate_mm_per_s,
            self.rate_over_wave_speed,
            self.quasi_static,
            p.local_damping,
            self.peak_force_n,
            self.first_break_load_n,
            self.first_break_displacement_m,
            self.displacement_at_peak_m,
            self.bonds_broken,
            self.stop,
            self.steps,
            self.dt_s,
            self.wall_s,
            self.cpu_s,
            self.reference,
            self.peak_vs_reference
        )
    }
}

/// A point's identity: the same run serves every group it appears in.
type PointKey = (u32, u64, u64, u64, u64);

fn key(p: &IdtTradeoffPoint) -> PointKey {
    (p.mix, p.seed, p.ball_radius_m.to_bits(), p.rate_mm_per_s.to_bits(), p.local_damping.to_bits())
}

/// Run the IDT trade-off sweep: every distinct point of `points` once on `base` (its mix, seed,
/// radius, rate and damping replaced; dynamic rates allowed), then the references. `on_run` sees
/// each run as it finishes (its `reference` not yet filled).
pub fn idt_tradeoff(
    base: &IdtScene,
    points: &[IdtTradeoffPoint],
    on_run: &mut dyn FnMut(&IdtTradeoffRow),
) -> Result<Vec<IdtTradeoffRow>> {
    let mut done: BTreeMap<PointKey, IdtTradeoffRow> = BTreeMap::new();
    let mut rows = Vec::with_capacity(points.len());
    for p in points {
        let row = match done.get(&key(p)) {
            Some(r) => IdtTradeoffRow { point: p.clone(), ..r.clone() },
            None => {
                let mut scene = base.clone();
                scene.name = None;
                scene.specimen.mix = p.mix;
                scene.specimen.mix_file = None;
                scene.specimen.seed = p.seed;
                scene.specimen.ball_radius_m = Some(p.ball_radius_m);
                scene.idt.rate_mm_per_s = p.rate_mm_per_s;
                scene.idt.allow_dynamic = true;
                scene.dem.local_damping = p.local_damping;
                let test = IdtTest::from_scene(&scene)?;
                let cpu0 = thread_cpu_s();
                let setup = test.setup(|_| {})?;
                let run = run_idt(&test, setup, &mut super::Quiet)?;
                let cpu = cpu0.zip(thread_cpu_s()).map_or(f64::NAN, |(a, b)| b - a);
                let s = &run.summary;
                let row = IdtTradeoffRow {
                    point: p.clone(),
                    balls: s.balls,
                    rate_over_wave_speed: s.rate.rate_over_wave_speed,
                    quasi_static: s.rate.rate_over_wave_speed <= QUASI_STATIC_RATE_LIMIT,
                    peak_force_n: s.peak_force_n,
                    first_break_load_n: s.first_break.as_ref().map_or(f64::NAN, |f| f.load_n),
                    first_break_displacement_m: s.first_break.as_ref().map_or(f64::NAN, |f| f.displacement_m),
                    displacement_at_peak_m: s.displacement_at_peak_m,
                    bonds_broken: s.bonds_broken[0] + s.bonds_broken[1],
                    stop: s.stop.clone(),
                    steps: s.steps,
                    dt_s: s.dt_s,
                    wall_s: s.timing.wall_s,
                    cpu_s: cpu,
                    reference: String::new(),
                    peak_vs_reference: f64::NAN,
                };
                on_run(&row);
                done.insert(key(p), row.clone());
                row
            }
        };
        rows.push(row);
    }
    fill_references(&mut rows);
    Ok(rows)
}

/// Fill `reference` and `peak_vs_reference` (rules on [`IdtTradeoffRow::reference`]).
fn fill_references(rows: &mut [IdtTradeoffRow]) {
    let snapshot: Vec<IdtTradeoffRow> = rows.to_vec();
    for row in rows.iter_mut() {
        let p = &row.point;
        let same = |q: &IdtTradeoffPoint| q.varied == p.varied && q.mix == p.mix;
        let group = snapshot.iter().filter(|r| same(&r.point));
        let (reference, value) = match p.varied.as_str() {
            "rate" => {
                let slowest = group
                    .filter(|r| {
                        r.point.ball_radius_m == p.ball_radius_m
                            && r.point.seed == p.seed
                            && r.point.local_damping == p.local_damping
                    })
                    .min_by(|a, b| a.point.rate_mm_per_s.total_cmp(&b.point.rate_mm_per_s));
                let r = slowest.map(|r| (r.point.rate_mm_per_s, r.peak_force_n));
                (r.map(|(v, _)| format!("rate {v} mm/s")), r.map(|(_, f)| f))
            }
            "radius" => {
                let finest = group
                    .filter(|r| r.point.rate_mm_per_s == p.rate_mm_per_s && r.point.seed == p.seed)
                    .min_by(|a, b| a.point.ball_radius_m.total_cmp(&b.point.ball_radius_m));
                let r = finest.map(|r| (r.point.ball_radius_m, r.peak_force_n));
                (r.map(|(x, _)| format!("R {} mm", x * 1e3)), r.map(|(_, f)| f))
            }
            "damping" => {
                let default = group.filter(|r| {
                    r.point.rate_mm_per_s == p.rate_mm_per_s
                        && r.point.ball_radius_m == p.ball_radius_m
                        && r.point.local_damping == 0.7
                });
                let f = default.map(|r| r.peak_force_n).next();
                (f.map(|_| "alpha 0.7".to_string()), f)
            }
            "seed" => {
                let v: Vec<f64> = group
                    .filter(|r| r.point.ball_radius_m == p.ball_radius_m && r.point.rate_mm_per_s == p.rate_mm_per_s)
                    .map(|r| r.peak_force_n)
                    .collect();
                (Some(format!("mean of {} seeds", v.len())), Some(MeanSd::of(&v).mean))
            }
            _ => (None, None),
        };
        row.reference = reference.unwrap_or_default();
        row.peak_vs_reference = value.map_or(f64::NAN, |f| row.peak_force_n / f - 1.0);
    }
}

/// The seed scatter of the sweep per radius: `(R m, sd/mean of the peak, seeds)`.
pub fn seed_noise_floor(rows: &[IdtTradeoffRow]) -> Vec<(f64, f64, usize)> {
    let mut radii: Vec<f64> = Vec::new();
    for r in rows.iter().filter(|r| r.point.varied == "seed") {
        if !radii.contains(&r.point.ball_radius_m) {
            radii.push(r.point.ball_radius_m);
        }
    }
    radii
        .into_iter()
        .map(|radius| {
            let v: Vec<f64> = rows
                .iter()
                .filter(|r| r.point.varied == "seed" && r.point.ball_radius_m == radius)
                .map(|r| r.peak_force_n)
                .collect();
            let s = MeanSd::of(&v);
            (radius, s.sd / s.mean, s.n)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_linear_inside_and_none_outside() {
        let c = [[0.0, 0.0], [1.0, 10.0], [3.0, 30.0]];
        assert_eq!(interpolate(&c, 0.5), Some(5.0));
        assert_eq!(interpolate(&c, 2.0), Some(20.0));
        assert_eq!(interpolate(&c, 3.0), Some(30.0));
        assert_eq!(interpolate(&c, 3.5), None);
        assert_eq!(interpolate(&c, -1.0), None);
    }

    #[test]
    fn mean_sd_uses_the_sample_deviation() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, population sd 2, sample sd √(32/7)
        let s = MeanSd::of(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert_eq!(s.mean, 5.0);
        assert!((s.sd - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        assert!(MeanSd::of(&[3.0]).sd.is_nan());
    }
}
