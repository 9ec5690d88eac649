//! Grouping the HCP balls by clump geometry, three ways (the paper's "objective search").
//!
//! The rule (paper, Section 3): a ball belongs to a clump when its centre falls inside one of the
//! clump's pebbles, `dx² + dy² ≤ r²` evaluated in `f64` exactly as written; a ball inside pebbles
//! of two clumps (possible only where a residual overlap remains) goes to the clump of the
//! **lowest pebble index** (pebbles are numbered clump by clump). All three methods implement
//! exactly this rule, so their groupings are identical, bit for bit.
//!
//! 1. [`group_naive`] — the paper's original loop (Fig. 11): every ball against every pebble;
//!    steps = balls × pebbles by construction (no early exit, as the paper counts).
//! 2. [`group_narrowed`] — the paper's improved search (Fig. 12): for each pebble, (i) its position
//!    and diameter, (ii) an extended search area — we read it as the pebble's bounding square
//!    grown by one ball diameter, turned into grid rows and columns of the ball list — (iii) the
//!    ball-in-pebble test for every ball of that area. One test = one step.
//! 3. [`group_lattice`] — ours: the lattice is regular, so for each pebble and each grid row the
//!    sites inside the circle form an interval that the chord `x_p ± √(r² − dy²)` gives directly.
//!    No ball is tested unless the chord end lies within the floating-point error bound of a site
//!    (then the exact test decides). Steps counted: one per pebble (row range), one per row
//!    (chord), one per exact test, one per site visited (written).

use serde::{Deserialize, Serialize};

use super::templates::Pebble;
use crate::lattice::{DiscLattice, LatticeKind};

/// Ball group value for mastic (no clump).
pub const MASTIC: u32 = u32::MAX;

/// A grouping and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grouping {
    /// For each ball (or each ball of the subsample), its clump id or [`MASTIC`].
    pub clump_of_ball: Vec<u32>,
    /// Steps as defined per method.
    pub steps: u64,
}

/// The exact rule: is `(bx, by)` inside pebble `p`?
#[inline(always)]
pub fn inside(bx: f64, by: f64, p: &Pebble) -> bool {
    let (dx, dy) = (bx - p.x, by - p.y);
    dx * dx + dy * dy <= p.r * p.r
}

/// Method 1, the paper's original loop, over the balls `subset` (ball ids; `None` = all).
pub fn group_naive(lat: &DiscLattice, pebbles: &[Pebble], owner: &[u32], subset: Option<&[u32]>) -> Grouping {
    let all: Vec<u32>;
    let ids = match subset {
        Some(s) => s,
        None => {
            all = (0..lat.x_m.len() as u32).collect();
            &all
        }
    };
    let mut out = vec![MASTIC; ids.len()];
    for (k, &b) in ids.iter().enumerate() {
        let (bx, by) = (lat.x_m[b as usize], lat.y_m[b as usize]);
        let mut g = MASTIC;
        for (p, &o) in pebbles.iter().zip(owner) {
            if inside(bx, by, p) && g == MASTIC {
                g = o;
            }
        }
        out[k] = g;
    }
    Grouping { clump_of_ball: out, steps: ids.len() as u64 * pebbles.len() as u64 }
}

/// Lattice geometry needed to turn positions into grid indices (the same `f64` expressions as
/// [`DiscLattice::new`], so site positions agree bit for bit).
#[derive(Debug, Clone, Copy)]
struct Grid {
    origin: [f64; 2],
    r: f64,
    row_pitch: f64,
    cols: i64,
    rows: i64,
}

impl Grid {
    fn of(lat: &DiscLattice) -> Self {
        assert_eq!(lat.kind, LatticeKind::Hcp, "the grouping searches are written for the HCP fill");
        Grid {
            origin: lat.origin_m(),
            r: lat.radius_m,
            row_pitch: 3f64.sqrt() * lat.radius_m,
            cols: lat.grid_columns as i64,
            rows: lat.grid_rows as i64,
        }
    }
    #[inline(always)]
    fn site_x(&self, i: i64, j: i64) -> f64 {
        self.origin[0] + crate::lattice::grid_position(LatticeKind::Hcp, i, j, self.r).0
    }
    #[inline(always)]
    fn site_y(&self, j: i64) -> f64 {
        self.origin[1] + crate::lattice::grid_position(LatticeKind::Hcp, 0, j, self.r).1
    }
    /// Rows whose centre line lies within `reach` of `y`, widened by 1e-9 of a row for rounding
    /// (the row positions' own rounding is ~1e-13 of a row at specimen scale).
    fn rows_near(&self, y: f64, reach: f64) -> (i64, i64) {
        let lo = ((y - reach - self.origin[1] - self.r) / self.row_pitch - 1e-9).ceil() as i64;
        let hi = ((y + reach - self.origin[1] - self.r) / self.row_pitch + 1e-9).floor() as i64;
        (lo.max(0), hi.min(self.rows - 1))
    }
}

/// Method 2, the paper's narrowed search (Fig. 12), over all balls.
pub fn group_narrowed(lat: &DiscLattice, pebbles: &[Pebble], owner: &[u32]) -> Grouping {
    let g = Grid::of(lat);
    let mut out = vec![MASTIC; lat.x_m.len()];
    let mut steps = 0u64;
    for (p, &o) in pebbles.iter().zip(owner) {
        // (ii) the extended coverage area: the pebble's square grown by one ball diameter
        let reach = p.r + 2.0 * g.r;
        let (j0, j1) = (
            (((p.y - reach - g.origin[1] - g.r) / g.row_pitch).floor() as i64).max(0),
            (((p.y + reach - g.origin[1] - g.r) / g.row_pitch).ceil() as i64).min(g.rows - 1),
        );
        for j in j0..=j1 {
            let x0 = g.site_x(0, j);
            let i0 = (((p.x - reach - x0) / (2.0 * g.r)).floor() as i64).max(0);
            let i1 = (((p.x + reach - x0) / (2.0 * g.r)).ceil() as i64).min(g.cols - 1);
            for i in i0..=i1 {
                let b = lat.site_to_ball[(j * g.cols + i) as usize];
                if b == u32::MAX {
                    continue;
                }
                // (iii) the ball-in-pebble test
                steps += 1;
                if inside(lat.x_m[b as usize], lat.y_m[b as usize], p) && out[b as usize] == MASTIC {
                    out[b as usize] = o;
                }
            }
        }
    }
    Grouping { clump_of_ball: out, steps }
}

/// Method 3, direct enumeration of the lattice sites inside each pebble, over all balls.
pub fn group_lattice(lat: &DiscLattice, pebbles: &[Pebble], owner: &[u32]) -> Grouping {
    let g = Grid::of(lat);
    let mut out = vec![MASTIC; lat.x_m.len()];
    let mut steps = 0u64;
    let eps = f64::EPSILON;
    for (p, &o) in pebbles.iter().zip(owner) {
        steps += 1;
        let r2 = p.r * p.r;
        let (j0, j1) = g.rows_near(p.y, p.r);
        // absolute size of the coordinates: bounds the rounding of every difference below
        let scale = p.x.abs().max(p.y.abs()) + p.r + g.origin[0].abs().max(g.origin[1].abs()) + 4.0 * g.r;
        for j in j0..=j1 {
            steps += 1;
            let y = g.site_y(j);
            let dy = y - p.y;
            let h2 = r2 - dy * dy;
            // bound on the rounding of h2 and of the exact predicate (a few ulps of r², dy² and of
            // dy·scale), with a safety factor of ≥ 4
            let tol_h2 = 16.0 * eps * (r2 + dy * dy + 4.0 * (dy.abs() + p.r) * scale);
            if h2 < -tol_h2 {
                continue; // the row misses the circle for certain
            }
            let h = h2.max(0.0).sqrt();
            // |h − h_exact| ≤ min(tol/h, √tol); plus the rounding of the x differences; in index units
            let err_h = if h > 0.0 { (tol_h2 / h).min(tol_h2.sqrt()) } else { tol_h2.sqrt() };
            let guard = (err_h + 16.0 * eps * scale) / (2.0 * g.r);
            let x0 = g.site_x(0, j);
            let u_lo = (p.x - h - x0) / (2.0 * g.r);
            let u_hi = (p.x + h - x0) / (2.0 * g.r);
            // sites within `guard` of a chord end are uncertain and get the exact test; sites
            // further inside are inside for certain; the rest are outside for certain
            let outer = (((u_lo - guard).ceil() as i64).max(0), ((u_hi + guard).floor() as i64).min(g.cols - 1));
            let inner = ((u_lo + guard).floor() as i64 + 1, (u_hi - guard).ceil() as i64 - 1);
            let row = (j * g.cols) as usize;
            for i in outer.0..=outer.1 {
                steps += 1;
                let certain = i >= inner.0 && i <= inner.1;
                if !certain {
                    steps += 1;
                    if !inside(g.site_x(i, j), y, p) {
                        continue;
                    }
                }
                let ball = lat.site_to_ball[row + i as usize];
                if ball != u32::MAX && out[ball as usize] == MASTIC {
                    out[ball as usize] = o;
                }
            }
        }
    }
    Grouping { clump_of_ball: out, steps }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn site_positions_match_the_lattice_bit_for_bit() {
        let lat = DiscLattice::new(LatticeKind::Hcp, 0.000476, [0.05, 0.05], 0.05).unwrap();
        let g = Grid::of(&lat);
        for (b, &(i, j)) in lat.grid_index.iter().enumerate() {
            assert_eq!(g.site_x(i as i64, j as i64).to_bits(), lat.x_m[b].to_bits());
            assert_eq!(g.site_y(j as i64).to_bits(), lat.y_m[b].to_bits());
        }
    }

    #[test]
    fn circles_through_lattice_sites_are_grouped_alike() {
        // adversarial: pebbles centred on sites with radius exactly a lattice distance, so many
        // sites lie on the circle to rounding
        let lat = DiscLattice::new(LatticeKind::Hcp, 0.001, [0.05, 0.05], 0.05).unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
        let mut pebbles = Vec::new();
        for _ in 0..300 {
            let b = rng.random_range(0..lat.x_m.len());
            let k: f64 = [2.0, 2.0 * 3f64.sqrt(), 4.0, 2.0 * 7f64.sqrt(), 6.0][rng.random_range(0..5)];
            pebbles.push(Pebble { x: lat.x_m[b], y: lat.y_m[b], r: k * 0.001 });
        }
        let owner: Vec<u32> = (0..pebbles.len() as u32).map(|k| k / 3).collect();
        let a = group_naive(&lat, &pebbles, &owner, None);
        let b = group_narrowed(&lat, &pebbles, &owner);
        let c = group_lattice(&lat, &pebbles, &owner);
        assert_eq!(a.clump_of_ball, b.clump_of_ball);
        assert_eq!(a.clump_of_ball, c.clump_of_ball);
        assert_eq!(a.steps, lat.x_m.len() as u64 * 300);
    }
}
