//! Random non-overlapping placement of the clumps at a reduced size inside the container
//! (the paper's Fig. 10(1)): coarsest class first, uniform position, uniform orientation.

use rand::RngExt;
use rand_pcg::Pcg64;

use super::clump_dem::{CellGrid, RigidClump};
use super::gradation::ClumpPlan;
use super::templates::{Pebble, TemplateDb};
use crate::error::{Error, Result};
use crate::portable;

/// Place the clumps of `plan` at `scale` of their size inside the disc `(centre, radius)`, each with
/// the pebbles `pebbles_of[template]`. A clump is tried at up to `max_tries` random poses; a pose
/// is accepted when every pebble lies inside the disc and overlaps no pebble already placed.
#[allow(clippy::too_many_arguments)]
pub fn place(
    plan: &ClumpPlan,
    db: &TemplateDb,
    pebbles_of: &[Vec<Pebble>],
    scale: f64,
    centre_m: [f64; 2],
    radius_m: f64,
    max_tries: u32,
    rng: &mut Pcg64,
) -> Result<Vec<RigidClump>> {
    // cell size: the median pebble at the placement scale, ×2
    let mut radii: Vec<f64> = plan
        .items
        .iter()
        .flat_map(|it| pebbles_of[it.template as usize].iter().map(move |p| p.r * it.breadth_m * scale))
        .collect();
    radii.sort_by(f64::total_cmp);
    let cell = (2.0 * radii.get(radii.len() / 2).copied().unwrap_or(radius_m)).max(2.0 * radius_m / 512.0);
    let n = ((2.02 * radius_m / cell).ceil() as usize).max(1);
    let origin = [centre_m[0] - 1.01 * radius_m, centre_m[1] - 1.01 * radius_m];
    let mut placed: Vec<Pebble> = Vec::new();
    let mut grid = CellGrid::new(origin, cell, n);
    grid.build(&placed, |p| [p.x, p.y, p.r]);
    let mut clumps = Vec::with_capacity(plan.items.len());
    let mut near = Vec::new();
    let mut world = Vec::new();
    for (idx, it) in plan.items.iter().enumerate() {
        let t = &db.templates[it.template as usize];
        let peb = &pebbles_of[it.template as usize];
        let mut clump = RigidClump::new(t, peb.clone(), it.class, it.breadth_m, [0.0; 2], 0.0);
        let reach = clump.unit_bounding_radius * it.breadth_m * scale;
        if reach >= radius_m {
            return Err(Error::Invalid(format!(
                "a {:.2} mm clump does not fit in the {:.1} mm container: remove the sieves above the container size",
                it.breadth_m * 1e3,
                2e3 * radius_m
            )));
        }
        let mut ok = false;
        for _ in 0..max_tries {
            // uniform in the disc of radius (R − reach)
            let rr = (radius_m - reach) * rng.random_range(0.0f64..1.0).sqrt();
            let phi = rng.random_range(0.0..std::f64::consts::TAU);
            clump.body.pos_m = [centre_m[0] + rr * portable::cos(phi), centre_m[1] + rr * portable::sin(phi)];
            clump.body.angle_rad = rng.random_range(0.0..std::f64::consts::TAU);
            world.clear();
            world.extend((0..peb.len()).map(|k| clump.world_pebble(k, scale)));
            let clear = world.iter().all(|p| {
                grid.query(p.x - p.r, p.x + p.r, p.y - p.r, p.y + p.r, &mut near);
                near.iter().all(|&q| {
                    let q = placed[q as usize];
                    (p.x - q.x).powi(2) + (p.y - q.y).powi(2) >= (p.r + q.r).powi(2)
                })
            });
            if clear {
                ok = true;
                break;
            }
        }
        if !ok {
            return Err(Error::Invalid(format!(
                "the gradation cannot fit: clump {idx} ({:.2} mm, class {:.2}–{:.2} mm) found no free place in {max_tries} tries \
                 with {} clumps placed; lower the coarse fractions (percent retained above the cut-off), raise the \
                 cut-off sieve, or lower the initial scale",
                it.breadth_m * 1e3,
                plan.classes[it.class as usize].lower_mm,
                plan.classes[it.class as usize].upper_mm,
                clumps.len()
            )));
        }
        placed.extend_from_slice(&world);
        // rebuild the grid: O(placed) per clump is fine at specimen scale (≈ 10⁴ pebbles)
        grid.build(&placed, |p| [p.x, p.y, p.r]);
        clumps.push(clump);
    }
    Ok(clumps)
}
