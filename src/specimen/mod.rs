//! Virtual asphalt specimens (the paper's Section 3): aggregate templates, gradation to clumps,
//! non-overlapping placement, grain-size expansion with a rigid-clump DEM, HCP fill, grouping
//! searches, phases and contact laws, and the [`Model`] for the experiments.
//!
//! [`build`] runs the whole pipeline from [`SpecimenParams`]; same parameters → same bits.
//! [`search_bench`] runs the three grouping searches at the paper's scale.

mod clump_dem;
mod geometry;
mod gradation;
mod output;
mod phases;
mod placement;
mod search;
mod templates;

use std::time::Instant;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

pub use self::clump_dem::{
    CellGrid, ClumpDem, ClumpDemParams, ContactStats, ExpansionParams, ExpansionRecord, Relaxation, RigidClump, expand,
};
pub use self::gradation::{
    ClumpPlan, ClumpPlanItem, GradationRow, Mix, SizeClass, Volumetrics, achieved_gradation, plan_clumps, table1,
};
pub use self::output::{
    SpecimenJson, SpecimenTimings, search_table, specimen_json, split_timings, summary_text, svg_picture,
};
pub use self::phases::{
    Calibration, ContactType, ExactPhase, HCP_MAX_POISSON, Phase, PhaseLaws, RubberProps, assign_phases, build_model,
    contact_type, exact_phase_micro, phase_laws, phase_laws_calibrated, table2_ball_radius_m,
};
pub use self::placement::place;
pub use self::search::{Grouping, MASTIC, group_lattice, group_naive, group_narrowed, inside};
pub use self::templates::{
    DatabaseSpec, Decomposition, FourierSpec, Pebble, PebbleSpec, ShapeMeasures, Template, TemplateDb,
    coverage_on_grid, decompose, generate_database,
};

use crate::budget;
use crate::calibrate::InterfaceRule;
use crate::error::{Error, Result, check_positive, check_range};
use crate::lattice::{DiscLattice, LatticeKind};
use crate::model::Model;

/// Every knob of a specimen, with its default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpecimenParams {
    /// The gradation (default Table 1 mix 1).
    pub mix: Mix,
    /// RNG seed (clump plan, placement and phases each draw from their own stream of it).
    pub seed: u64,
    /// Volumetric assumptions.
    pub volumetrics: Volumetrics,
    /// Sieve below which material is mastic, mm (default 2.36).
    pub cutoff_mm: f64,
    /// Container (specimen) diameter, m (default 0.1).
    pub diameter_m: f64,
    /// Thickness, m (default 0.063).
    pub thickness_m: f64,
    /// HCP ball radius, m (default: Table 2's `R·t / t` = 4.76e-4 m).
    pub ball_radius_m: f64,
    /// Pebble decomposition of the templates.
    pub pebbles: PebbleSpec,
    /// Placement: initial size scale and tries per clump.
    pub placement_tries: u32,
    /// Expansion schedule.
    pub expansion: ExpansionParams,
    /// Clump DEM (container is set from `diameter_m`).
    pub clump_dem: ClumpDemParams,
    /// Interface stiffness rule (default: the rule that reproduces Table 2).
    pub interface_rule: InterfaceRule,
    /// Rubber properties.
    pub rubber: RubberProps,
    /// How the phases' contact laws come from Table 2 (default: as printed).
    #[serde(default, skip_serializing_if = "Calibration::is_table2")]
    pub calibration: Calibration,
    /// Run the naive search on every ball (else on a subsample of about 2,000 balls,
    /// extrapolated).
    pub naive_full: bool,
}

impl SpecimenParams {
    /// Defaults for Table 1's mix `mix` with `seed`.
    pub fn table1(mix: u32, seed: u64) -> Result<Self> {
        Ok(Self::with_mix(table1(mix)?, seed))
    }

    /// Defaults for a given mix.
    pub fn with_mix(mix: Mix, seed: u64) -> Self {
        SpecimenParams {
            mix,
            seed,
            volumetrics: Volumetrics::default(),
            cutoff_mm: 2.36,
            diameter_m: 0.1,
            thickness_m: 0.063,
            ball_radius_m: table2_ball_radius_m(),
            pebbles: PebbleSpec::default(),
            placement_tries: 20_000,
            expansion: ExpansionParams::default(),
            clump_dem: ClumpDemParams::default(),
            interface_rule: InterfaceRule::Table2Harmonic,
            rubber: RubberProps::default(),
            calibration: Calibration::Table2,
            naive_full: true,
        }
    }

    /// Validate; errors name the field.
    pub fn check(&self) -> Result<()> {
        self.mix.check()?;
        self.volumetrics.check()?;
        self.pebbles.check()?;
        check_range("diameter_m", self.diameter_m, 1e-3, 10.0)?;
        check_positive("thickness_m", self.thickness_m)?;
        check_range("ball_radius_m", self.ball_radius_m, self.diameter_m / 20_000.0, self.diameter_m / 10.0)?;
        check_positive("cutoff_mm", self.cutoff_mm)?;
        // a clump narrower than the ball radius may hold no ball centre at all (between R and 2R
        // some of the smallest clumps do: a coarse model, allowed — the CI-size IDT uses R = 1.5 mm)
        if self.cutoff_mm * 1e-3 < self.ball_radius_m {
            return Err(Error::OutOfRange {
                field: "cutoff_mm".into(),
                value: self.cutoff_mm,
                allowed: format!(
                    "at least the ball radius, ball_radius_m = {} mm: a clump narrower than a ball radius holds \
                     no aggregate ball; raise cutoff_mm or lower ball_radius_m",
                    crate::error::num(1e3 * self.ball_radius_m)
                ),
            });
        }
        if self.placement_tries == 0 {
            return Err(Error::OutOfRange { field: "placement_tries".into(), value: 0.0, allowed: "≥ 1".into() });
        }
        let sites = budget::specimen_sites(self.diameter_m, self.ball_radius_m);
        // the HCP fill's own limit, checked before the expensive skeleton is built
        if sites > 20_000_000 {
            return Err(Error::OutOfRange {
                field: "ball_radius_m".into(),
                value: self.ball_radius_m,
                allowed: format!(
                    "a radius whose HCP fill of the {} m specimen has at most 2e7 grid sites (about {} here)",
                    crate::error::num(self.diameter_m),
                    sites
                ),
            });
        }
        budget::check_memory(
            &format!("a specimen of {sites} lattice sites"),
            budget::specimen_bytes(sites),
            "the number of balls: raise ball_radius_m or lower diameter_m",
        )
    }
}

/// One grouping method's cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchReport {
    /// `naive`, `narrowed` or `lattice`.
    pub method: String,
    /// Balls.
    pub balls: u64,
    /// Pebbles.
    pub pebbles: u64,
    /// Steps (naive: balls × pebbles by construction).
    pub steps: u64,
    /// Wall-clock seconds (measured; for a subsampled naive run, extrapolated linearly in balls).
    /// `None` in the data files of an output set: timings depend on the machine, so they are
    /// written apart ([`split_timings`]) and the data files of a seed are byte-identical.
    pub seconds: Option<f64>,
    /// Balls the method actually ran on (naive may run on a subsample).
    pub balls_run: u64,
    /// Whether its grouping equals the lattice method's (on the balls it ran on).
    pub agrees: bool,
}

/// A built specimen.
#[derive(Debug, Clone)]
pub struct Specimen {
    /// The parameters.
    pub params: SpecimenParams,
    /// The template database used.
    pub db: TemplateDb,
    /// Pebble decomposition per template.
    pub decompositions: Vec<Decomposition>,
    /// Clumps drawn from the gradation.
    pub plan: ClumpPlan,
    /// Achieved against asked gradation.
    pub gradation: Vec<GradationRow>,
    /// Clumps at full size after the expansion.
    pub clumps: Vec<RigidClump>,
    /// Expansion history.
    pub expansion: Vec<ExpansionRecord>,
    /// The HCP fill.
    pub lattice: DiscLattice,
    /// Clump of each lattice ball ([`MASTIC`] for none).
    pub clump_of_ball: Vec<u32>,
    /// Phase of each lattice ball.
    pub phase: Vec<Phase>,
    /// Contact laws.
    pub laws: PhaseLaws,
    /// The model (voids removed).
    pub model: Model,
    /// Model id of each lattice ball (`u32::MAX` for voids).
    pub model_id: Vec<u32>,
    /// The three searches.
    pub searches: Vec<SearchReport>,
}

/// Pebbles of every template for `spec` (in template order).
pub fn decompose_all(db: &TemplateDb, spec: &PebbleSpec) -> Result<Vec<Decomposition>> {
    db.templates.iter().map(|t| decompose(&t.outline, spec)).collect()
}

/// The RNG stream `k` of `seed` (0 plan, 1 placement, 2 phases, 3 subsample).
pub fn stream(seed: u64, k: u64) -> Pcg64 {
    Pcg64::seed_from_u64(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(k))
}

/// Most pebbles the clump skeleton may hold (clumps × pebbles per clump): 2.2× the 22,360 of the
/// paper-scale skeleton (559 clumps × 40). A 1,180-clump skeleton of 47,200 pebbles took 42 s of
/// CPU to expand (`hcpdem specimen --mix-file fine.toml --cutoff-mm 1.18`, sieves 2.36/1.18/0.075 mm
/// passing 100/40/5%, on this shared 2-core machine); the cost grows faster than linearly.
pub const MAX_SKELETON_PEBBLES: usize = 50_000;

/// Largest coarse-aggregate area fraction accepted (see [`build_skeleton`]).
pub const MAX_COARSE_AREA_FRACTION: f64 = 0.7;

fn coarse_fraction(plan: &ClumpPlan, area_m2: f64) -> f64 {
    plan.classes.iter().map(|c| c.achieved_area_m2).sum::<f64>() / area_m2
}

/// Draw, place and expand the clumps: the coarse-aggregate skeleton of a specimen. Fails early
/// when the coarse area fraction exceeds [`MAX_COARSE_AREA_FRACTION`] or the voids and rubber
/// exceed the mastic.
pub fn build_skeleton(
    params: &SpecimenParams,
    db: &TemplateDb,
    decompositions: &[Decomposition],
    observe: impl FnMut(&ExpansionRecord),
) -> Result<(ClumpPlan, Vec<RigidClump>, Vec<ExpansionRecord>)> {
    params.check()?;
    let radius = 0.5 * params.diameter_m;
    let centre = [radius, radius];
    let areas: Vec<f64> = db.templates.iter().map(|t| t.area).collect();
    let area = std::f64::consts::PI * radius * radius;
    let plan =
        plan_clumps(&params.mix, &params.volumetrics, params.cutoff_mm, area, &areas, &mut stream(params.seed, 0))?;
    // clumps of irregular shapes jam near 75–80% area coverage in 2D; beyond 70% there is no room
    // left to separate them
    if coarse_fraction(&plan, area) > MAX_COARSE_AREA_FRACTION {
        return Err(Error::Invalid(format!(
            "the gradation cannot fit: its coarse aggregate (above the {} mm cut-off) covers {:.1}% of the section, more \
             than the {:.0}% that irregular clumps can pack to without jamming; lower the coarse fractions (percent \
             retained above the cut-off) or raise the cut-off sieve",
            params.cutoff_mm,
            100.0 * coarse_fraction(&plan, area),
            100.0 * MAX_COARSE_AREA_FRACTION
        )));
    }
    // the mastic must hold the voids and the rubber: check before the expensive steps (the exact
    // ball counts are checked again after the grouping)
    let coarse = coarse_fraction(&plan, area);
    let v = &params.volumetrics;
    let (voids, rubber) = (v.air_voids_pct / 100.0, v.rubber_volume_fraction(params.mix.asphalt_pct));
    if voids + rubber > 1.0 - coarse {
        return Err(Error::Invalid(format!(
            "air voids ({:.1}% of the area) and rubber ({:.1}%) exceed the mastic ({:.1}%): lower \
             volumetrics.air_voids_pct or volumetrics.rubber_pct, or the coarse aggregate content",
            100.0 * voids,
            100.0 * rubber,
            100.0 * (1.0 - coarse)
        )));
    }
    let pebbles: Vec<Vec<Pebble>> = decompositions.iter().map(|d| d.pebbles.clone()).collect();
    // the expansion's cost grows with the pebbles it moves: bound it before it starts
    let total: usize = plan.items.iter().map(|it| pebbles.get(it.template as usize).map_or(0, Vec::len)).sum();
    if total > MAX_SKELETON_PEBBLES {
        return Err(Error::Invalid(format!(
            "the clump skeleton would hold {total} pebbles ({} clumps × up to {} pebbles each), more than the \
             {MAX_SKELETON_PEBBLES} the expansion is budgeted for: lower pebbles.max_pebbles, raise cutoff_mm \
             or lower diameter_m",
            plan.items.len(),
            params.pebbles.max_pebbles
        )));
    }
    let clumps = place(
        &plan,
        db,
        &pebbles,
        params.expansion.initial_scale,
        centre,
        radius,
        params.placement_tries,
        &mut stream(params.seed, 1),
    )?;
    let mut dem_params = params.clump_dem;
    dem_params.container_centre_m = centre;
    dem_params.container_radius_m = radius;
    dem_params.thickness_m = params.thickness_m;
    let mut dem = ClumpDem::new(clumps, dem_params, params.expansion.initial_scale)?;
    let history = expand(&mut dem, &params.expansion, observe)?;
    for c in &mut dem.clumps {
        c.body.vel_m_per_s = [0.0; 2];
        c.body.omega_rad_per_s = 0.0;
    }
    Ok((plan, dem.clumps, history))
}

/// World pebbles (scale 1) of `clumps` and their owner clump ids, clump by clump.
pub fn world_pebbles(clumps: &[RigidClump]) -> (Vec<Pebble>, Vec<u32>) {
    let mut peb = Vec::new();
    let mut own = Vec::new();
    for (ci, c) in clumps.iter().enumerate() {
        for k in 0..c.pebbles.len() {
            peb.push(c.world_pebble(k, 1.0));
            own.push(ci as u32);
        }
    }
    (peb, own)
}

/// Run the three groupings, timing each; the naive one on every ball or on an evenly spread
/// subsample of about `naive_balls` balls (its time then extrapolated linearly: its cost is
/// exactly balls × pebbles tests). Errors if the groupings disagree (a bug, not bad input).
pub fn run_searches(
    lat: &DiscLattice,
    pebbles: &[Pebble],
    owner: &[u32],
    naive_balls: Option<usize>,
) -> Result<(Vec<u32>, Vec<SearchReport>)> {
    let n = lat.x_m.len();
    let t0 = Instant::now();
    let best = group_lattice(lat, pebbles, owner);
    let t_best = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let narrowed = group_narrowed(lat, pebbles, owner);
    let t_narrowed = t0.elapsed().as_secs_f64();
    let subset: Option<Vec<u32>> = naive_balls.filter(|&m| m < n).map(|m| {
        let stride = n.div_ceil(m.max(1));
        (0..n as u32).step_by(stride).collect()
    });
    let t0 = Instant::now();
    let naive = group_naive(lat, pebbles, owner, subset.as_deref());
    let t_naive_run = t0.elapsed().as_secs_f64();
    let balls_run = naive.clump_of_ball.len();
    let naive_agrees = match &subset {
        Some(s) => s.iter().zip(&naive.clump_of_ball).all(|(&b, &g)| best.clump_of_ball[b as usize] == g),
        None => naive.clump_of_ball == best.clump_of_ball,
    };
    let narrowed_agrees = narrowed.clump_of_ball == best.clump_of_ball;
    let np = pebbles.len() as u64;
    let reports = vec![
        SearchReport {
            method: "naive".into(),
            balls: n as u64,
            pebbles: np,
            steps: n as u64 * np,
            seconds: Some(t_naive_run * n as f64 / balls_run.max(1) as f64),
            balls_run: balls_run as u64,
            agrees: naive_agrees,
        },
        SearchReport {
            method: "narrowed".into(),
            balls: n as u64,
            pebbles: np,
            steps: narrowed.steps,
            seconds: Some(t_narrowed),
            balls_run: n as u64,
            agrees: narrowed_agrees,
        },
        SearchReport {
            method: "lattice".into(),
            balls: n as u64,
            pebbles: np,
            steps: best.steps,
            seconds: Some(t_best),
            balls_run: n as u64,
            agrees: true,
        },
    ];
    if !(naive_agrees && narrowed_agrees) {
        return Err(Error::Invalid(format!(
            "internal error: the grouping searches disagree (naive {naive_agrees}, narrowed {narrowed_agrees}); please report"
        )));
    }
    Ok((best.clump_of_ball, reports))
}

/// Build a specimen end to end. `observe` sees each expansion step (progress bars live outside).
pub fn build(params: &SpecimenParams, observe: impl FnMut(&ExpansionRecord)) -> Result<Specimen> {
    params.check()?;
    let db = TemplateDb::shipped()?;
    let decompositions = decompose_all(&db, &params.pebbles)?;
    let (plan, clumps, expansion) = build_skeleton(params, &db, &decompositions, observe)?;
    let gradation = achieved_gradation(&params.mix, &params.volumetrics, &plan);
    let radius = 0.5 * params.diameter_m;
    let lattice = DiscLattice::new(LatticeKind::Hcp, params.ball_radius_m, [radius, radius], radius)?;
    let (pebbles, owner) = world_pebbles(&clumps);
    let (clump_of_ball, searches) =
        run_searches(&lattice, &pebbles, &owner, if params.naive_full { None } else { Some(2000) })?;
    let n = lattice.x_m.len() as f64;
    let v = &params.volumetrics;
    let n_void = (n * v.air_voids_pct / 100.0).round() as usize;
    let n_rubber = (n * v.rubber_volume_fraction(params.mix.asphalt_pct)).round() as usize;
    let phase = assign_phases(&clump_of_ball, n_rubber, n_void, &mut stream(params.seed, 2))?;
    let laws = phase_laws_calibrated(
        params.ball_radius_m,
        params.thickness_m,
        params.interface_rule,
        &params.rubber,
        params.calibration,
    )?;
    let (model, model_id) = build_model(&lattice, &phase, &laws, params.thickness_m);
    Ok(Specimen {
        params: params.clone(),
        db,
        decompositions,
        plan,
        gradation,
        clumps,
        expansion,
        lattice,
        clump_of_ball,
        phase,
        laws,
        model,
        model_id,
        searches,
    })
}

/// The paper's scale for the search: 88,489 balls and 142,266 pebbles (Section 3).
pub const PAPER_BALLS: usize = 88_489;
/// See [`PAPER_BALLS`].
pub const PAPER_PEBBLES: usize = 142_266;

/// The ball radius whose HCP disc fill of `diameter_m` holds the count closest to `balls`
/// (bisection on the radius; the count is monotone in it up to lattice-rounding steps).
pub fn radius_for_ball_count(diameter_m: f64, balls: usize) -> Result<(f64, usize)> {
    let c = 0.5 * diameter_m;
    let count = |r: f64| DiscLattice::new(LatticeKind::Hcp, r, [c, c], c).map(|l| l.x_m.len());
    let (mut lo, mut hi) = (diameter_m / 4000.0, diameter_m / 20.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if count(mid)? > balls { lo = mid } else { hi = mid }
    }
    let (nl, nh) = (count(lo)?, count(hi)?);
    Ok(if nl.abs_diff(balls) <= nh.abs_diff(balls) { (lo, nl) } else { (hi, nh) })
}

/// The search benchmark at the paper's scale, and what it was run on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchBench {
    /// Mix and seed of the clump skeleton.
    pub mix: String,
    /// Seed.
    pub seed: u64,
    /// Ball radius giving the paper's ball count, m.
    pub ball_radius_m: f64,
    /// Clumps.
    pub clumps: u64,
    /// The three methods.
    pub reports: Vec<SearchReport>,
    /// Naive timing at two subsample sizes `(balls, seconds)` — linear in balls, so the
    /// extrapolation to all balls holds when seconds/ball agree.
    pub naive_linearity: Vec<(u64, f64)>,
    /// The paper's narrowed-search estimate (21.4 million steps).
    pub paper_narrowed_steps: u64,
}

/// The input of the paper-scale search (see [`search_bench`]): lattice, world pebbles, owners and
/// the number of clumps.
pub fn paper_scale_input(mix: u32, seed: u64) -> Result<(DiscLattice, Vec<Pebble>, Vec<u32>, usize)> {
    let mut params = SpecimenParams::table1(mix, seed)?;
    let (r, _) = radius_for_ball_count(params.diameter_m, PAPER_BALLS)?;
    params.ball_radius_m = r;
    // at R ≈ 0.16 mm a 1.18 mm particle spans ~3.7 ball diameters: the finer cut-off the paper's
    // ball count allows (and it gives the clump count that makes 142,266 pebbles ≈ 250 per clump)
    params.cutoff_mm = 1.18;
    let db = TemplateDb::shipped()?;
    let dec = decompose_all(&db, &params.pebbles)?;
    let (_, mut clumps, _) = build_skeleton(&params, &db, &dec, |_| {})?;
    if clumps.is_empty() {
        return Err(Error::Invalid(format!(
            "mix {mix} has no aggregate above the 1.18 mm cut-off: the paper-scale search needs clumps"
        )));
    }
    let per = PAPER_PEBBLES / clumps.len();
    let extra = PAPER_PEBBLES % clumps.len();
    let fine_spec = PebbleSpec { max_pebbles: per as u32 + 1, target_coverage: 1.0, grid_per_breadth: 32 };
    let fine = decompose_all(&db, &fine_spec)?;
    for (k, c) in clumps.iter_mut().enumerate() {
        let want = per + usize::from(k < extra);
        let d = &fine[c.template as usize];
        if d.pebbles.len() < want {
            return Err(Error::Invalid(format!(
                "template {} yields only {} pebbles at grid_per_breadth {}; raise it",
                c.template,
                d.pebbles.len(),
                fine_spec.grid_per_breadth
            )));
        }
        c.pebbles = d.pebbles[..want].to_vec();
    }
    let c = 0.5 * params.diameter_m;
    let lat = DiscLattice::new(LatticeKind::Hcp, r, [c, c], c)?;
    let (pebbles, owner) = world_pebbles(&clumps);
    Ok((lat, pebbles, owner, clumps.len()))
}

/// The grouping searches at the paper's scale: the ball radius giving the ball count closest to
/// [`PAPER_BALLS`] (≈ 0.16 mm), the clump skeleton of `mix`/`seed` with the mastic cut-off at
/// 1.18 mm (built at the default fidelity), each clump then re-decomposed so that the specimen
/// holds exactly [`PAPER_PEBBLES`] pebbles. The naive method runs on subsamples of `naive_balls` and `2·naive_balls`
/// balls and is extrapolated.
pub fn search_bench(mix: u32, seed: u64, naive_balls: usize) -> Result<SearchBench> {
    if !(1..=PAPER_BALLS).contains(&naive_balls) {
        return Err(Error::OutOfRange {
            field: "--naive-balls".into(),
            value: naive_balls as f64,
            allowed: format!("1 ≤ naive_balls ≤ {PAPER_BALLS} (the subsample of the naive search)"),
        });
    }
    let (lat, pebbles, owner, n_clumps) = paper_scale_input(mix, seed)?;
    let mix_name = table1(mix)?.name;
    let (_, reports) = run_searches(&lat, &pebbles, &owner, Some(naive_balls))?;
    let mut naive_linearity = Vec::new();
    for m in [naive_balls, 2 * naive_balls] {
        let stride = lat.x_m.len().div_ceil(m).max(1);
        let subset: Vec<u32> = (0..lat.x_m.len() as u32).step_by(stride).collect();
        let t0 = Instant::now();
        let g = group_naive(&lat, &pebbles, &owner, Some(&subset));
        let secs = t0.elapsed().as_secs_f64();
        std::hint::black_box(&g);
        naive_linearity.push((subset.len() as u64, secs));
    }
    Ok(SearchBench {
        mix: mix_name,
        seed,
        ball_radius_m: lat.radius_m,
        clumps: n_clumps as u64,
        reports,
        naive_linearity,
        paper_narrowed_steps: 21_400_000,
    })
}
