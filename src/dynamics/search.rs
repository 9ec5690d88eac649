//! The neighbour search: cell-grid contact detection (a uniform grid with cell side ≥ the largest
//! interaction range, counting-sorted, half 3×3 stencil; never a full pair loop) and the Verlet
//! list built on it — the merge of the current contacts with the new candidate pairs, the ball–wall
//! candidates, and the domain check with the ejection of loose fragments. It runs only when motion
//! can have created a contact: when twice the largest ball travel plus the largest wall travel
//! since the last search reaches the skin ([`super::Simulation::step`]).

use super::diagnostics::EjectionRecord;
use super::simulation::{Contact, Simulation};
use super::timestep::{left_domain, outside};
use super::walls::{WallBody, WallLink};
use crate::contact::ContactState;
use crate::error::Result;

/// Reusable buffers of the grid search (allocated once, grown when needed).
#[derive(Debug, Default, Clone)]
pub(crate) struct Grid {
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    fill: Vec<u32>,
}

impl Grid {
    /// Every pair `(i, j)`, `i < j`, whose gap is below `skin_m`, sorted by `(i, j)`, into `out`.
    /// Balls with `skip[k]` (an empty `skip`: none) take no part: they are in no pair and do not
    /// widen the grid.
    pub(crate) fn pairs_within(
        &mut self,
        x: &[f64],
        y: &[f64],
        r: &[f64],
        skin_m: f64,
        skip: &[bool],
        out: &mut Vec<(u32, u32)>,
    ) {
        out.clear();
        let n = x.len();
        let skipped = |k: usize| skip.get(k).copied().unwrap_or(false);
        if (0..n).filter(|&k| !skipped(k)).nth(1).is_none() {
            return;
        }
        let rmax = r.iter().fold(0.0f64, |a, &b| a.max(b));
        let cell = 2.0 * rmax + skin_m;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for k in (0..n).filter(|&k| !skipped(k)) {
            x0 = x0.min(x[k]);
            x1 = x1.max(x[k]);
            y0 = y0.min(y[k]);
            y1 = y1.max(y[k]);
        }
        // cap the grid at ~4 cells per ball so that a scattered assembly cannot exhaust memory
        let mut cell_m = cell;
        let max_cells = (4 * n).max(16) as f64;
        while ((x1 - x0) / cell_m + 1.0) * ((y1 - y0) / cell_m + 1.0) > max_cells {
            cell_m *= 2.0;
        }
        let nx = ((x1 - x0) / cell_m) as usize + 1;
        let ny = ((y1 - y0) / cell_m) as usize + 1;
        let ncell = nx * ny;
        self.cell_of.resize(n, 0);
        self.cell_start.clear();
        // one more bucket after the grid's cells for the skipped balls (no stencil reaches it)
        self.cell_start.resize(ncell + 2, 0);
        for k in 0..n {
            if skipped(k) {
                self.cell_of[k] = ncell as u32;
                self.cell_start[ncell + 1] += 1;
                continue;
            }
            let cx = (((x[k] - x0) / cell_m) as usize).min(nx - 1);
            let cy = (((y[k] - y0) / cell_m) as usize).min(ny - 1);
            let c = (cy * nx + cx) as u32;
            self.cell_of[k] = c;
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..=ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..=ncell]);
        for k in 0..n {
            let c = self.cell_of[k] as usize;
            self.sorted[self.fill[c] as usize] = k as u32;
            self.fill[c] += 1;
        }
        for i in (0..n).filter(|&k| !skipped(k)) {
            let first = out.len();
            let c = self.cell_of[i] as usize;
            let (cx, cy) = (c % nx, c / nx);
            for dy in -1i64..=1 {
                let yy = cy as i64 + dy;
                if yy < 0 || yy >= ny as i64 {
                    continue;
                }
                for dx in -1i64..=1 {
                    let xx = cx as i64 + dx;
                    if xx < 0 || xx >= nx as i64 {
                        continue;
                    }
                    let cc = yy as usize * nx + xx as usize;
                    for s in self.cell_start[cc]..self.cell_start[cc + 1] {
                        let j = self.sorted[s as usize] as usize;
                        if j <= i {
                            continue;
                        }
                        let (ddx, ddy) = (x[j] - x[i], y[j] - y[i]);
                        let reach = r[i] + r[j] + skin_m;
                        if ddx * ddx + ddy * ddy < reach * reach {
                            out.push((i as u32, j as u32));
                        }
                    }
                }
            }
            // the pairs of `i` are contiguous (the outer loop is over `i`): sorting each run
            // sorts the whole list by `(i, j)`
            out[first..].sort_unstable();
        }
    }
}

/// A cell grid over a square region for bodies of very different sizes: each circle is entered in
/// every cell its bounding box touches (compressed rows, counting sort: deterministic, allocation
/// reused), and a pair is reported only in the one cell holding the lower-left corner of the
/// intersection of their boxes, so once. The broad phase of the rigid-clump relaxation and of the
/// clump placement.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    origin: [f64; 2],
    cell_m: f64,
    n: usize,
    start: Vec<u32>,
    items: Vec<u32>,
    boxes: Vec<[u32; 4]>,
}

impl CellGrid {
    /// Grid of `n × n` cells of side `cell_m` from `origin`.
    pub fn new(origin: [f64; 2], cell_m: f64, n: usize) -> Self {
        CellGrid { origin, cell_m, n, ..Default::default() }
    }

    fn cell_of(&self, v: f64, axis: usize) -> u32 {
        (((v - self.origin[axis]) / self.cell_m).floor().max(0.0) as usize).min(self.n - 1) as u32
    }

    /// Rebuild with `items`, each a circle `[x, y, r]` (m) given by `circle`.
    pub fn build<T>(&mut self, items: &[T], circle: impl Fn(&T) -> [f64; 3]) {
        self.boxes.clear();
        for item in items {
            let [x, y, r] = circle(item);
            self.boxes.push([
                self.cell_of(x - r, 0),
                self.cell_of(x + r, 0),
                self.cell_of(y - r, 1),
                self.cell_of(y + r, 1),
            ]);
        }
        self.start.clear();
        self.start.resize(self.n * self.n + 1, 0);
        for b in &self.boxes {
            for iy in b[2]..=b[3] {
                for ix in b[0]..=b[1] {
                    self.start[iy as usize * self.n + ix as usize + 1] += 1;
                }
            }
        }
        for k in 0..self.n * self.n {
            self.start[k + 1] += self.start[k];
        }
        self.items.clear();
        self.items.resize(self.start[self.n * self.n] as usize, 0);
        let mut fill = self.start.clone();
        for (id, b) in self.boxes.iter().enumerate() {
            for iy in b[2]..=b[3] {
                for ix in b[0]..=b[1] {
                    let c = iy as usize * self.n + ix as usize;
                    self.items[fill[c] as usize] = id as u32;
                    fill[c] += 1;
                }
            }
        }
    }

    /// Call `f(a, b)` once for every pair `a < b` whose boxes share a cell.
    pub fn for_each_pair(&self, mut f: impl FnMut(u32, u32)) {
        for cy in 0..self.n {
            for cx in 0..self.n {
                let c = cy * self.n + cx;
                let list = &self.items[self.start[c] as usize..self.start[c + 1] as usize];
                for (k, &a) in list.iter().enumerate() {
                    let ba = self.boxes[a as usize];
                    for &b in &list[k + 1..] {
                        let bb = self.boxes[b as usize];
                        if ba[0].max(bb[0]) as usize == cx && ba[2].max(bb[2]) as usize == cy {
                            f(a, b);
                        }
                    }
                }
            }
        }
    }

    /// Ids of the items whose boxes touch the box `[x0, x1] × [y0, y1]` (may repeat; unsorted).
    pub fn query(&self, x0: f64, x1: f64, y0: f64, y1: f64, out: &mut Vec<u32>) {
        out.clear();
        for iy in self.cell_of(y0, 1)..=self.cell_of(y1, 1) {
            for ix in self.cell_of(x0, 0)..=self.cell_of(x1, 0) {
                let c = iy as usize * self.n + ix as usize;
                out.extend_from_slice(&self.items[self.start[c] as usize..self.start[c + 1] as usize]);
            }
        }
    }
}

/// Merge the current contacts `old` (canonical `(i, j)` order) with the candidate `pairs` of a
/// grid search into `merged`: a contact still near survives with its state, a bonded one survives
/// however far, a new pair gets the law of its groups (`group_laws[g_i·n_groups + g_j]`) and zero
/// forces. Returns whether a pair was added.
pub(super) fn merge_contacts(
    old: &[Contact],
    pairs: &[(u32, u32)],
    group: &[u32],
    group_laws: &[u32],
    n_groups: usize,
    merged: &mut Vec<Contact>,
) -> bool {
    merged.clear();
    let (mut a, mut p) = (0, 0);
    let mut added = false;
    while a < old.len() || p < pairs.len() {
        let ka = old.get(a).map(|c| (c.i, c.j));
        let kp = pairs.get(p).copied();
        match (ka, kp) {
            (Some(x), Some(y)) if x == y => {
                merged.push(old[a]);
                a += 1;
                p += 1;
            }
            (Some(x), Some(y)) if x < y => {
                if old[a].state.bonded {
                    merged.push(old[a]);
                }
                a += 1;
            }
            (Some(_), None) => {
                if old[a].state.bonded {
                    merged.push(old[a]);
                }
                a += 1;
            }
            (_, Some((i, j))) => {
                let (gi, gj) = (group[i as usize] as usize, group[j as usize] as usize);
                merged.push(Contact {
                    i,
                    j,
                    law: group_laws[gi * n_groups + gj],
                    origin: u32::MAX,
                    state: ContactState::default(),
                });
                added = true;
                p += 1;
            }
            (None, None) => break,
        }
    }
    added
}

/// Ball–wall candidates: the glued links and the force-carrying ones stay, every other ball within
/// the skin of a wall becomes a (compression-only) candidate; `links` sorted by `(wall, ball)`.
/// Returns whether a link was added.
pub(super) fn wall_candidates(
    walls: &[WallBody],
    links: &mut Vec<WallLink>,
    x_m: &[f64],
    y_m: &[f64],
    radius_m: &[f64],
    ejected: &[bool],
    skin_m: f64,
) -> bool {
    links.retain(|l| (l.glued || l.fn_n != 0.0) && !ejected[l.ball as usize]);
    let mut added = false;
    let have: Vec<(u32, u32)> = links.iter().map(|l| (l.wall, l.ball)).collect();
    for (w, wall) in walls.iter().enumerate() {
        for k in (0..radius_m.len()).filter(|&k| !ejected[k]) {
            let gap = wall.gap([x_m[k], y_m[k]], radius_m[k]).0;
            if gap < skin_m && have.binary_search(&(w as u32, k as u32)).is_err() {
                links.push(WallLink { wall: w as u32, ball: k as u32, glued: false, fn_n: 0.0, fs_n: 0.0 });
                added = true;
            }
        }
    }
    links.sort_by_key(|l| (l.wall, l.ball));
    added
}

impl Simulation {
    /// Rebuild the contact lists from a cell-grid search (the Verlet list); keeps the state of
    /// surviving contacts, keeps every bonded contact, adds touching-candidate pairs within the
    /// skin.
    pub(super) fn search(&mut self) -> Result<()> {
        self.check_domain()?;
        let s = &self.state;
        let b = &self.bodies;
        let ws = &mut self.ws;
        ws.grid.pairs_within(&s.x_m, &s.y_m, &b.radius_m, self.skin_m, &self.ejected, &mut ws.pairs);
        // the current contacts in canonical order: the layout's, or before the first search the
        // model's (left in `scratch` by `new`)
        let mut old = std::mem::take(&mut self.ws.scratch);
        if self.kernel.layout.chunk_blocks.is_empty() {
            self.kernel.layout.n = b.len();
        } else {
            old.clear();
            self.collect_contacts(&mut old, false);
        }
        let mut merged = std::mem::take(&mut self.ws.merged);
        let mut added = merge_contacts(&old, &self.ws.pairs, &b.group, &self.group_laws, self.n_groups, &mut merged);
        self.kernel.layout.rebuild(b.len(), self.laws.len(), &merged);
        old.clear();
        self.ws.scratch = old;
        self.ws.merged = merged;
        added |=
            wall_candidates(&self.walls, &mut self.wall_links, &s.x_m, &s.y_m, &b.radius_m, &self.ejected, self.skin_m);
        self.ws.travel_m = 0.0;
        self.ws.wall_travel_m = 0.0;
        for (w, wall) in self.walls.iter().enumerate() {
            self.ws.wall_at_search_m[w] = wall.point_m;
        }
        self.counters.contact_searches += 1;
        if added && self.dt_s > 0.0 {
            let crit = self.critical_step()?;
            if self.dt_s > crit {
                self.reduce_step(crit)?;
            }
        }
        Ok(())
    }

    /// A ball outside the domain is an error — unless it broke loose (none of its bonds left, bonds
    /// have broken): then it is a fragment ejected from the specimen, and it is taken out of the
    /// simulation (held where it is, in no contact, its kinetic energy booked as
    /// [`Energy::ejected_j`](super::Energy::ejected_j)) and recorded ([`Simulation::take_ejections`]), as PFC deletes a ball
    /// that leaves its domain.
    fn check_domain(&mut self) -> Result<()> {
        for k in 0..self.bodies.len() {
            if self.ejected[k] {
                continue;
            }
            let (x, y) = (self.state.x_m[k], self.state.y_m[k]);
            if outside(self.domain, x, y) {
                let (kk, id) = (k as u32, self.order[k]);
                let mut held = false;
                let lay = &self.kernel.layout;
                lay.for_each(|i, j, lane| held |= (i == kk || j == kk) && lay.bonded(lane));
                let broke = self.counters.tensile_breaks + self.counters.shear_breaks > 0;
                if !held && broke {
                    self.eject(k);
                    continue;
                }
                return Err(left_domain(self.counters.steps, id, x, y));
            }
        }
        Ok(())
    }

    /// Take ball `k` (solver order) out of the simulation: see [`Simulation::check_domain`].
    fn eject(&mut self, k: usize) {
        let (s, b) = (&mut self.state, &self.bodies);
        let (vx, vy, w) = (s.vx_m_per_s[k], s.vy_m_per_s[k], s.omega_rad_per_s[k]);
        let kinetic_j = 0.5 * b.mass_kg[k] * (vx * vx + vy * vy) + 0.5 * b.inertia_kg_m2[k] * w * w;
        self.ejections.push(EjectionRecord {
            step: self.counters.steps,
            time_s: self.time_s,
            ball: self.order[k],
            x_m: s.x_m[k],
            y_m: s.y_m[k],
            speed_m_per_s: (vx * vx + vy * vy).sqrt(),
            kinetic_j,
        });
        (s.vx_m_per_s[k], s.vy_m_per_s[k], s.omega_rad_per_s[k]) = (0.0, 0.0, 0.0);
        // held where it is, as a support is (in no contact, it feels no force either)
        self.fixed.push((k, true, true, true, s.x_m[k], s.y_m[k]));
        self.ejected[k] = true;
        self.energy.ejected_j += kinetic_j;
        self.counters.ejected += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_pcg::Pcg64;

    #[test]
    fn grid_finds_exactly_the_brute_force_pairs() {
        let mut rng = Pcg64::seed_from_u64(7);
        let n = 400;
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..0.5)).collect();
        let r: Vec<f64> = (0..n).map(|_| rng.random_range(0.005..0.03)).collect();
        let skin = 0.004;
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let reach = r[i] + r[j] + skin;
                if (x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2) < reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let mut out = Vec::new();
        Grid::default().pairs_within(&x, &y, &r, skin, &[], &mut out);
        assert!(!brute.is_empty());
        assert_eq!(out, brute);
    }

    /// Skipped balls are in no pair, and the others' pairs are the brute-force ones, wherever the
    /// skipped balls are (here one is 1e3 m away: it does not widen the grid).
    #[test]
    fn skipped_balls_take_no_part() {
        let mut rng = Pcg64::seed_from_u64(8);
        let n = 300;
        let mut x: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
        let y: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..0.5)).collect();
        let r: Vec<f64> = (0..n).map(|_| rng.random_range(0.005..0.03)).collect();
        let skip: Vec<bool> = (0..n).map(|k| k % 7 == 3).collect();
        x[3] = 1e3;
        let skin = 0.004;
        let mut brute = Vec::new();
        for i in (0..n).filter(|&k| !skip[k]) {
            for j in (i + 1..n).filter(|&k| !skip[k]) {
                let reach = r[i] + r[j] + skin;
                if (x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2) < reach * reach {
                    brute.push((i as u32, j as u32));
                }
            }
        }
        let mut grid = Grid::default();
        let mut out = Vec::new();
        grid.pairs_within(&x, &y, &r, skin, &skip, &mut out);
        assert!(!brute.is_empty());
        assert_eq!(out, brute);
        let cells_far = grid.cell_start.len();
        x[3] = 0.5;
        grid.pairs_within(&x, &y, &r, skin, &skip, &mut out);
        assert_eq!(out, brute);
        assert_eq!(grid.cell_start.len(), cells_far, "the far skipped ball widened the grid");
    }
}
