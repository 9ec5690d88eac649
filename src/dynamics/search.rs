//! Cell-grid contact detection: a uniform grid with cell side ≥ the largest interaction range,
//! counting-sorted, half 3×3 stencil. Run only when motion can have created a contact (Verlet
//! skin criterion in [`super::Simulation`]); never a full pair loop.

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
    pub(crate) fn pairs_within(&mut self, x: &[f64], y: &[f64], r: &[f64], skin_m: f64, out: &mut Vec<(u32, u32)>) {
        out.clear();
        let n = x.len();
        if n < 2 {
            return;
        }
        let rmax = r.iter().fold(0.0f64, |a, &b| a.max(b));
        let cell = 2.0 * rmax + skin_m;
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for k in 0..n {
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
        self.cell_start.resize(ncell + 1, 0);
        for k in 0..n {
            let cx = (((x[k] - x0) / cell_m) as usize).min(nx - 1);
            let cy = (((y[k] - y0) / cell_m) as usize).min(ny - 1);
            let c = (cy * nx + cx) as u32;
            self.cell_of[k] = c;
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.sorted.resize(n, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..ncell]);
        for k in 0..n {
            let c = self.cell_of[k] as usize;
            self.sorted[self.fill[c] as usize] = k as u32;
            self.fill[c] += 1;
        }
        for i in 0..n {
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
        Grid::default().pairs_within(&x, &y, &r, skin, &mut out);
        assert!(!brute.is_empty());
        assert_eq!(out, brute);
    }
}
