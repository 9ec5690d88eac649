//! Mixture design: the gradations of the paper's Table 1, user mixes from a file, and the
//! conversion of percent passing by mass into numbers and sizes of 2D clumps in the section.
//!
//! # Assumptions (stated once, used everywhere)
//! - **Volumetrics.** Aggregate bulk specific gravity `G_sb` (default 2.65), binder `G_b` (1.03),
//!   no binder absorption (`G_se = G_sb`), air voids `V_a` of the compacted specimen (default 4%).
//!   Then `G_mm = 100/(P_s/G_se + P_b/G_b)`, `G_mb = G_mm·(1 − V_a)` and the volume fraction of a
//!   size class holding a fraction `m` of the aggregate mass is `V = G_mb·(1 − P_b)·m / G_sb`.
//! - **Stereology.** Delesse's principle: in a random plane section the area fraction of a phase
//!   equals its volume fraction, so each class gets the area `V·A_section`. A clump's 2D size is its
//!   **breadth** (smallest caliper width) and equals the particle's sieve size, drawn uniformly
//!   between the class's sieves — the paper places clumps at their full sieve size too. (A random
//!   section of a particle is on average smaller than the particle — by π/4 for a sphere — so
//!   this overstates section sizes and understates their number; the area fraction is right.)
//! - **Mastic cut-off.** Material passing the cut-off sieve (default 2.36 mm) is mastic: with the
//!   specimen's ball radius 0.476 mm a 2.36 mm particle spans only ~2.5 ball diameters and cannot
//!   carry a shape; 2.36 mm is also the paper's smallest generated class (G2 = 2.36–4.75 mm) and
//!   the usual coarse/fine split (Superpave primary control sieve of 9.5–12.5 mm mixes).

use rand::RngExt;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, WithPath, check_positive, check_range, num};

/// A gradation: sieve sizes (mm, descending) and percent passing by mass, and binder content.
/// In a mix file every key is required and an unknown key is an error (as in scene files).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mix {
    /// Name.
    pub name: String,
    /// Sieve sizes, mm, strictly descending.
    pub sieves_mm: Vec<f64>,
    /// Percent passing each sieve, by mass of aggregate (0–100, non-increasing with the sieve).
    pub passing_pct: Vec<f64>,
    /// Asphalt (binder) content, percent by mass of total mix.
    pub asphalt_pct: f64,
}

/// Most sieves a mix may list.
pub const MAX_SIEVES: usize = 100;
/// Most coarse clumps a specimen's plan may hold: 9× the 559 of the paper-scale search; placement
/// and the expansion DEM grow faster than linearly beyond it.
pub const MAX_CLUMPS: usize = 5000;

const TABLE1_SIEVES: [f64; 10] = [19.0, 12.5, 9.5, 4.75, 2.36, 1.18, 0.6, 0.3, 0.15, 0.075];

/// Table 1 of the paper, mix 1–3. Mix 3's 19 mm cell is blank in the paper; we read it as 100%
/// (a blank top sieve means everything passes).
pub fn table1(mix: u32) -> Result<Mix> {
    let (passing, asphalt): ([f64; 10], f64) = match mix {
        1 => ([100.0, 100.0, 100.0, 94.0, 69.0, 46.0, 32.0, 20.0, 13.0, 8.5], 7.0),
        2 => ([100.0, 100.0, 97.0, 75.0, 54.0, 36.0, 25.0, 15.0, 7.0, 4.8], 5.8),
        3 => ([100.0, 94.0, 86.0, 71.0, 54.0, 38.0, 26.0, 16.0, 8.0, 4.4], 5.4),
        _ => {
            return Err(Error::OutOfRange {
                field: "--mix".into(),
                value: mix as f64,
                allowed: "1, 2 or 3 (Table 1), or give a mix file with --mix-file".into(),
            });
        }
    };
    Ok(Mix {
        name: format!("Mix#{mix}"),
        sieves_mm: TABLE1_SIEVES.to_vec(),
        passing_pct: passing.to_vec(),
        asphalt_pct: asphalt,
    })
}

impl Mix {
    /// Validate; errors name the field.
    pub fn check(&self) -> Result<()> {
        let (ns, np) = (self.sieves_mm.len(), self.passing_pct.len());
        if !(2..=MAX_SIEVES).contains(&ns) || ns != np {
            return Err(Error::Invalid(format!(
                "mix `{}`: sieves_mm ({ns} entries) and passing_pct ({np} entries) need the same length, \
                 2 to {MAX_SIEVES}",
                self.name,
            )));
        }
        for (k, (&s, &p)) in self.sieves_mm.iter().zip(&self.passing_pct).enumerate() {
            check_range(&format!("sieves_mm[{k}]"), s, 1e-3, 1000.0)?;
            check_range(&format!("passing_pct[{k}]"), p, 0.0, 100.0)?;
            if k > 0 && s >= self.sieves_mm[k - 1] {
                return Err(Error::Invalid(format!(
                    "mix `{}`: sieves_mm must be strictly descending (entry {k})",
                    self.name
                )));
            }
            if k > 0 && p > self.passing_pct[k - 1] {
                return Err(Error::Invalid(format!(
                    "mix `{}`: passing_pct[{k}] = {} exceeds passing_pct[{}] = {}; % passing cannot grow as the sieve shrinks",
                    self.name,
                    num(p),
                    k - 1,
                    num(self.passing_pct[k - 1])
                )));
            }
        }
        if self.passing_pct[0] != 100.0 {
            return Err(Error::Invalid(format!(
                "mix `{}`: the largest sieve must pass 100% (got {}); add a larger sieve",
                self.name,
                num(self.passing_pct[0])
            )));
        }
        check_range("asphalt_pct", self.asphalt_pct, 0.0, 30.0)?;
        Ok(())
    }

    /// Parse and check a mix from TOML text (`name`, `sieves_mm`, `passing_pct`, `asphalt_pct`;
    /// unknown keys are errors).
    pub fn from_toml(text: &str) -> Result<Self> {
        let mix: Mix = toml::from_str(text).map_err(|e| Error::Invalid(format!("invalid mix file: {e}")))?;
        mix.check()?;
        Ok(mix)
    }

    /// Parse and check a mix from JSON text (the keys of [`Mix::from_toml`]).
    pub fn from_json(text: &str) -> Result<Self> {
        let mix: Mix = serde_json::from_str(text).map_err(|e| Error::Invalid(format!("invalid mix file: {e}")))?;
        mix.check()?;
        Ok(mix)
    }

    /// Read a mix file (TOML, or JSON when the name ends in `.json`); every error starts with
    /// the path.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = crate::fsio::read_text(path, "the mix file")?;
        let mix =
            if path.extension().is_some_and(|e| e == "json") { Self::from_json(&text) } else { Self::from_toml(&text) };
        mix.with_path(path)
    }
}

/// Volumetric assumptions (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Volumetrics {
    /// Aggregate bulk specific gravity.
    pub aggregate_sg: f64,
    /// Binder specific gravity.
    pub binder_sg: f64,
    /// Air voids of the compacted specimen, percent of total volume.
    pub air_voids_pct: f64,
    /// Rubber content, percent by mass of total mix (dry-process crumb rubber, in the mastic).
    pub rubber_pct: f64,
    /// Rubber specific gravity.
    pub rubber_sg: f64,
}

impl Default for Volumetrics {
    /// `G_sb = 2.65`, `G_b = 1.03`, `V_a = 4%`, rubber 1% by mass with `G = 1.15` (the paper's
    /// specimens are rubber-modified; it gives no content — these are typical dry-process values).
    fn default() -> Self {
        Volumetrics { aggregate_sg: 2.65, binder_sg: 1.03, air_voids_pct: 4.0, rubber_pct: 1.0, rubber_sg: 1.15 }
    }
}

impl Volumetrics {
    /// Validate; errors name the field.
    pub fn check(&self) -> Result<()> {
        check_range("aggregate_sg", self.aggregate_sg, 1.0, 5.0)?;
        check_range("binder_sg", self.binder_sg, 0.5, 2.0)?;
        check_range("air_voids_pct", self.air_voids_pct, 0.0, 30.0)?;
        check_range("rubber_pct", self.rubber_pct, 0.0, 20.0)?;
        check_range("rubber_sg", self.rubber_sg, 0.5, 3.0)?;
        Ok(())
    }

    /// Bulk specific gravity of the compacted mix `G_mb` for binder content `asphalt_pct`.
    pub fn bulk_sg(&self, asphalt_pct: f64) -> f64 {
        let gmm = 100.0 / ((100.0 - asphalt_pct) / self.aggregate_sg + asphalt_pct / self.binder_sg);
        gmm * (1.0 - self.air_voids_pct / 100.0)
    }

    /// Volume fraction of aggregate holding `mass_fraction` of the aggregate mass.
    pub fn aggregate_volume_fraction(&self, asphalt_pct: f64, mass_fraction: f64) -> f64 {
        self.bulk_sg(asphalt_pct) * (1.0 - asphalt_pct / 100.0) * mass_fraction / self.aggregate_sg
    }

    /// Volume fraction of rubber.
    pub fn rubber_volume_fraction(&self, asphalt_pct: f64) -> f64 {
        self.bulk_sg(asphalt_pct) * self.rubber_pct / 100.0 / self.rubber_sg
    }
}

/// One coarse size class `[lower, upper)` mm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SizeClass {
    /// Lower sieve, mm (retained on).
    pub lower_mm: f64,
    /// Upper sieve, mm (passing).
    pub upper_mm: f64,
    /// Mass fraction of the aggregate in this class, asked.
    pub mass_fraction: f64,
    /// Area of the section this class should cover, m².
    pub target_area_m2: f64,
    /// Area it covers with the clumps drawn, m².
    pub achieved_area_m2: f64,
    /// Number of clumps.
    pub clumps: u32,
}

/// A clump to be placed: class, template, breadth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClumpPlanItem {
    /// Index into [`ClumpPlan::classes`].
    pub class: u32,
    /// Template id.
    pub template: u32,
    /// Breadth (sieve size) at full size, m.
    pub breadth_m: f64,
}

/// The clumps of a specimen section, coarsest first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClumpPlan {
    /// Coarse classes, coarsest first (the paper's G4, G3, G2 order).
    pub classes: Vec<SizeClass>,
    /// Clumps, coarsest class first, larger first within a class.
    pub items: Vec<ClumpPlanItem>,
    /// Section area, m².
    pub section_area_m2: f64,
}

/// One row of the achieved-vs-asked gradation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GradationRow {
    /// Sieve, mm.
    pub sieve_mm: f64,
    /// Percent passing asked.
    pub asked_pct: f64,
    /// Percent passing achieved by the clumps (material below the cut-off counted as asked: it is
    /// in the mastic).
    pub achieved_pct: f64,
}

/// Draw the clumps of `mix` for a section of area `section_area_m2`: for each class above
/// `cutoff_mm`, breadths uniform in the class and templates uniform over `template_areas`
/// (unit-breadth areas), added while the class's area is short by more than half the next clump.
pub fn plan_clumps(
    mix: &Mix,
    vol: &Volumetrics,
    cutoff_mm: f64,
    section_area_m2: f64,
    template_areas: &[f64],
    rng: &mut Pcg64,
) -> Result<ClumpPlan> {
    mix.check()?;
    vol.check()?;
    check_positive("cutoff_mm", cutoff_mm)?;
    if !mix.sieves_mm.contains(&cutoff_mm) {
        return Err(Error::Invalid(format!(
            "cutoff_mm = {cutoff_mm} is not one of the mix's sieves {:?}: pick one of them",
            mix.sieves_mm
        )));
    }
    if template_areas.is_empty() {
        return Err(Error::Invalid("the template database is empty".into()));
    }
    let mut classes = Vec::new();
    let mut items = Vec::new();
    for k in 0..mix.sieves_mm.len() - 1 {
        let (upper, lower) = (mix.sieves_mm[k], mix.sieves_mm[k + 1]);
        if lower < cutoff_mm {
            break;
        }
        let m = (mix.passing_pct[k] - mix.passing_pct[k + 1]) / 100.0;
        let target = vol.aggregate_volume_fraction(mix.asphalt_pct, m) * section_area_m2;
        let class = classes.len() as u32;
        let mut area = 0.0;
        let mut class_items = Vec::new();
        loop {
            if items.len() + class_items.len() >= MAX_CLUMPS {
                return Err(Error::Invalid(format!(
                    "the gradation asks for more than {MAX_CLUMPS} coarse clumps in a section of {} m² (class \
                     {}–{} mm): raise cutoff_mm or lower diameter_m",
                    num(section_area_m2),
                    num(lower),
                    num(upper)
                )));
            }
            let template = rng.random_range(0..template_areas.len());
            let breadth_mm: f64 = rng.random_range(lower..upper);
            let a = template_areas[template] * (breadth_mm * 1e-3).powi(2);
            if target - area <= 0.5 * a {
                break;
            }
            area += a;
            class_items.push(ClumpPlanItem { class, template: template as u32, breadth_m: breadth_mm * 1e-3 });
        }
        class_items.sort_by(|a, b| b.breadth_m.total_cmp(&a.breadth_m));
        classes.push(SizeClass {
            lower_mm: lower,
            upper_mm: upper,
            mass_fraction: m,
            target_area_m2: target,
            achieved_area_m2: area,
            clumps: class_items.len() as u32,
        });
        items.extend(class_items);
    }
    Ok(ClumpPlan { classes, items, section_area_m2 })
}

/// Achieved against asked percent passing, converting each class's achieved area back to mass
/// with the same volumetrics.
pub fn achieved_gradation(mix: &Mix, vol: &Volumetrics, plan: &ClumpPlan) -> Vec<GradationRow> {
    let unit = vol.aggregate_volume_fraction(mix.asphalt_pct, 1.0) * plan.section_area_m2;
    let mut rows = Vec::new();
    for (k, (&s, &p)) in mix.sieves_mm.iter().zip(&mix.passing_pct).enumerate() {
        // retained above sieve k, achieved: classes whose lower sieve ≥ s
        let mut retained_asked = 0.0;
        let mut retained_achieved = 0.0;
        for c in &plan.classes {
            if c.lower_mm >= s {
                retained_asked += c.mass_fraction;
                retained_achieved += c.achieved_area_m2 / unit;
            }
        }
        let _ = k;
        rows.push(GradationRow {
            sieve_mm: s,
            asked_pct: p,
            achieved_pct: p + 100.0 * (retained_asked - retained_achieved),
        });
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn volumetrics_of_mix1_by_hand() {
        // G_mm = 100/(93/2.65 + 7/1.03) = 2.38717…, G_mb = 0.96·G_mm
        let v = Volumetrics::default();
        let gmm = 100.0 / (93.0 / 2.65 + 7.0 / 1.03);
        assert!((v.bulk_sg(7.0) - 0.96 * gmm).abs() < 1e-12);
        // whole aggregate volume + binder + voids = 1 when no absorption: check the aggregate part
        let va = v.aggregate_volume_fraction(7.0, 1.0);
        let vb = v.bulk_sg(7.0) * 0.07 / 1.03;
        assert!((va + vb + 0.04 - 1.0).abs() < 1e-12, "{va} + {vb} + 0.04");
    }

    #[test]
    fn achieved_gradation_is_within_half_a_clump_per_class() {
        let mix = table1(3).unwrap();
        let v = Volumetrics::default();
        let area = std::f64::consts::PI * 0.05f64.powi(2);
        let plan = plan_clumps(&mix, &v, 2.36, area, &[0.8, 0.7, 0.9], &mut Pcg64::seed_from_u64(1)).unwrap();
        assert_eq!(plan.classes.len(), 4); // 19–12.5, 12.5–9.5, 9.5–4.75, 4.75–2.36
        for c in &plan.classes {
            let biggest = 0.9 * (c.upper_mm * 1e-3).powi(2);
            assert!((c.achieved_area_m2 - c.target_area_m2).abs() <= 0.5 * biggest + 1e-15, "{c:?}");
        }
        let rows = achieved_gradation(&mix, &v, &plan);
        assert_eq!(rows[0].achieved_pct, 100.0);
        // below the cut-off everything is mastic: the finer sieves move with the cut-off sieve
        // (mass balance), by the coarse classes' area shortfall or excess
        let shift = rows[4].achieved_pct - rows[4].asked_pct;
        let unit = v.aggregate_volume_fraction(mix.asphalt_pct, 1.0) * area;
        let excess: f64 = plan.classes.iter().map(|c| c.target_area_m2 - c.achieved_area_m2).sum::<f64>() / unit;
        assert!((shift - 100.0 * excess).abs() < 1e-9, "{shift} vs {excess}");
        for r in &rows[5..] {
            assert!((r.achieved_pct - r.asked_pct - shift).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_mixes_are_named() {
        assert!(table1(4).unwrap_err().to_string().contains("--mix"));
        let mut m = table1(1).unwrap();
        m.passing_pct[3] = 101.0;
        assert!(m.check().unwrap_err().to_string().contains("passing_pct[3]"));
        let m = table1(1).unwrap();
        let e = plan_clumps(&m, &Volumetrics::default(), 3.0, 1.0, &[1.0], &mut Pcg64::seed_from_u64(0)).unwrap_err();
        assert!(e.to_string().contains("cutoff_mm"));
    }
}
