//! SCC (square) and HCP (triangular) ball arrays in a box, in a disc and as a periodic cell, with
//! the contact list built exactly from the lattice indices (never by a distance search).
//!
//! Box conventions (used by every confined scene; see spec/conventions.md and docs/scenes.md):
//! - HCP: row `j` (0 at the bottom) has its centres at `y = R + j·√3·R`; every row has `columns`
//!   balls at `x = R + 2R·i`, odd rows shifted right by `R`. Width `W = (2·columns + 1)·R`,
//!   height `H = 2R + (rows − 1)·√3·R`. Walls at `x = 0`, `x = W`, `y = 0`, `y = H`; a ball has a
//!   wall contact exactly when it is tangent to that wall: even rows touch the left wall, odd rows
//!   the right wall, row 0 the bottom and row `rows − 1` the top.
//! - SCC: ball `(i, j)` at `(R + 2R·i, R + 2R·j)`; `W = 2·columns·R`, `H = 2·rows·R`.
//!
//! Ball ids are `j·columns + i` (row-major from the bottom-left), contacts are sorted by `(i, j)`
//! with `i < j`.

use serde::{Deserialize, Serialize};

use crate::budget;
use crate::error::{Error, Result, check_positive, num};

/// Which regular packing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum LatticeKind {
    /// Hexagonal close-packed (triangular) array: 6 neighbours, bonds at 0°, 60°, 120°.
    Hcp,
    /// Simple cubic-centred (square) array: 4 neighbours, bonds at 0°, 90°.
    Scc,
}

impl LatticeKind {
    /// Lower-case name as used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            LatticeKind::Hcp => "hcp",
            LatticeKind::Scc => "scc",
        }
    }
    /// Area of the plane per ball, m² per m² of R²: HCP `2√3·R²`, SCC `4·R²`.
    pub fn area_per_ball_m2(self, radius_m: f64) -> f64 {
        match self {
            LatticeKind::Hcp => 2.0 * 3f64.sqrt() * radius_m * radius_m,
            LatticeKind::Scc => 4.0 * radius_m * radius_m,
        }
    }
}

/// One of the four walls of a box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// `y = 0`, inward normal `+y`.
    Bottom,
    /// `y = H`, inward normal `−y`.
    Top,
    /// `x = 0`, inward normal `+x`.
    Left,
    /// `x = W`, inward normal `−x`.
    Right,
}

impl Side {
    /// All four sides in a fixed order (bottom, top, left, right).
    pub const ALL: [Side; 4] = [Side::Bottom, Side::Top, Side::Left, Side::Right];
}

/// A regular array of equal balls in a rectangular box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxLattice {
    /// Packing.
    pub kind: LatticeKind,
    /// Balls per row.
    pub columns: u32,
    /// Number of rows.
    pub rows: u32,
    /// Ball radius, m.
    pub radius_m: f64,
    /// Centre x, m (index `j·columns + i`).
    pub x_m: Vec<f64>,
    /// Centre y, m.
    pub y_m: Vec<f64>,
    /// Box width `W`, m.
    pub width_m: f64,
    /// Box height `H`, m.
    pub height_m: f64,
    /// Ball–ball contacts `(i, j)`, `i < j`, sorted.
    pub contacts: Vec<(u32, u32)>,
    /// Ball–wall contacts `(ball, side)`, sorted by side (bottom, top, left, right) then ball.
    pub wall_contacts: Vec<(u32, Side)>,
}

/// Grid position of ball `(i, j)` of a lattice of `kind` with radius `r` (the box convention),
/// relative to the grid's bottom-left corner, m. Every lattice of this module places its balls
/// with this function, so positions computed from indices elsewhere agree bit for bit.
#[inline]
pub fn grid_position(kind: LatticeKind, i: i64, j: i64, r: f64) -> (f64, f64) {
    match kind {
        LatticeKind::Hcp => {
            let shift = if j.rem_euclid(2) == 1 { r } else { 0.0 };
            (r + 2.0 * r * i as f64 + shift, r + j as f64 * 3f64.sqrt() * r)
        }
        LatticeKind::Scc => (r + 2.0 * r * i as f64, r + 2.0 * r * j as f64),
    }
}

/// The "forward" neighbours of grid site `(i, j)`: each lattice bond is listed once, from the
/// site with the smaller id. Returns `(di, dj)` offsets.
fn forward_neighbours(kind: LatticeKind, j: i64) -> &'static [(i64, i64)] {
    match kind {
        // even row: up-left is (i-1, j+1), up-right (i, j+1); odd row: up-left (i, j+1), up-right (i+1, j+1)
        LatticeKind::Hcp => {
            if j.rem_euclid(2) == 0 {
                &[(1, 0), (-1, 1), (0, 1)]
            } else {
                &[(1, 0), (0, 1), (1, 1)]
            }
        }
        LatticeKind::Scc => &[(1, 0), (0, 1)],
    }
}

/// Check box-lattice dimensions; errors name `lattice.columns`, `lattice.rows`, `lattice.radius_m`.
pub(crate) fn check_dims(columns: u32, rows: u32, radius_m: f64) -> Result<()> {
    if !(1..=100_000).contains(&columns) {
        return Err(Error::OutOfRange {
            field: "lattice.columns".into(),
            value: columns as f64,
            allowed: "1 ≤ columns ≤ 100000".into(),
        });
    }
    if !(2..=100_000).contains(&rows) {
        return Err(Error::OutOfRange {
            field: "lattice.rows".into(),
            value: rows as f64,
            allowed: "2 ≤ rows ≤ 100000".into(),
        });
    }
    if (columns as u64) * (rows as u64) > 20_000_000 {
        return Err(Error::OutOfRange {
            field: "lattice.columns × lattice.rows".into(),
            value: columns as f64 * rows as f64,
            allowed: "at most 2e7 balls".into(),
        });
    }
    check_positive("lattice.radius_m", radius_m)?;
    Ok(())
}

impl BoxLattice {
    /// Build the array of `columns × rows` balls of radius `radius_m` in its box.
    pub fn new(kind: LatticeKind, columns: u32, rows: u32, radius_m: f64) -> Result<Self> {
        check_dims(columns, rows, radius_m)?;
        let (c, rw) = (columns as i64, rows as i64);
        let n = (c * rw) as usize;
        let walls = 2 * c as u64 + 2 * rw as u64;
        budget::check_memory(
            &format!("a box lattice of {n} balls"),
            budget::box_lattice_bytes(n as u64, walls),
            "lattice.columns × lattice.rows",
        )?;
        let mut x_m = Vec::with_capacity(n);
        let mut y_m = Vec::with_capacity(n);
        for j in 0..rw {
            for i in 0..c {
                let (x, y) = grid_position(kind, i, j, radius_m);
                x_m.push(x);
                y_m.push(y);
            }
        }
        let id = |i: i64, j: i64| (j * c + i) as u32;
        let mut contacts = Vec::with_capacity(n * 3);
        for j in 0..rw {
            for i in 0..c {
                for &(di, dj) in forward_neighbours(kind, j) {
                    let (ni, nj) = (i + di, j + dj);
                    if ni >= 0 && ni < c && nj < rw {
                        let (a, b) = (id(i, j), id(ni, nj));
                        contacts.push((a.min(b), a.max(b)));
                    }
                }
            }
        }
        contacts.sort_unstable();
        let (width_m, height_m) = match kind {
            LatticeKind::Hcp => {
                ((2.0 * c as f64 + 1.0) * radius_m, 2.0 * radius_m + (rw - 1) as f64 * 3f64.sqrt() * radius_m)
            }
            LatticeKind::Scc => (2.0 * c as f64 * radius_m, 2.0 * rw as f64 * radius_m),
        };
        let mut wall_contacts = Vec::new();
        for i in 0..c {
            wall_contacts.push((id(i, 0), Side::Bottom));
        }
        for i in 0..c {
            wall_contacts.push((id(i, rw - 1), Side::Top));
        }
        for j in 0..rw {
            let touches_left = kind == LatticeKind::Scc || j % 2 == 0;
            if touches_left {
                wall_contacts.push((id(0, j), Side::Left));
            }
        }
        for j in 0..rw {
            let touches_right = kind == LatticeKind::Scc || j % 2 == 1;
            if touches_right {
                wall_contacts.push((id(c - 1, j), Side::Right));
            }
        }
        Ok(BoxLattice { kind, columns, rows, radius_m, x_m, y_m, width_m, height_m, contacts, wall_contacts })
    }

    /// Number of balls.
    pub fn len(&self) -> usize {
        self.x_m.len()
    }

    /// True when the lattice has no balls (never, for a successfully built lattice).
    pub fn is_empty(&self) -> bool {
        self.x_m.is_empty()
    }
}

/// A lattice of equal balls trimmed to a disc (the specimens' HCP fill): generated on the box
/// grid covering the disc's bounding square, balls kept when they lie wholly inside the disc.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiscLattice {
    /// Packing.
    pub kind: LatticeKind,
    /// Ball radius, m.
    pub radius_m: f64,
    /// Disc centre, m.
    pub centre_m: [f64; 2],
    /// Disc radius, m.
    pub disc_radius_m: f64,
    /// Grid columns of the bounding square.
    pub grid_columns: u32,
    /// Grid rows of the bounding square.
    pub grid_rows: u32,
    /// Centre x, m.
    pub x_m: Vec<f64>,
    /// Centre y, m.
    pub y_m: Vec<f64>,
    /// For each kept ball, its grid index `(i, j)`.
    pub grid_index: Vec<(u32, u32)>,
    /// For each grid site `j·grid_columns + i`, the ball id or `u32::MAX` when trimmed.
    pub site_to_ball: Vec<u32>,
    /// Ball–ball contacts `(i, j)`, `i < j`, sorted.
    pub contacts: Vec<(u32, u32)>,
}

impl DiscLattice {
    /// Fill a disc of radius `disc_radius_m` centred at `centre_m` with balls of `radius_m`.
    /// The grid's bottom-left corner is the disc's bounding square's corner.
    pub fn new(kind: LatticeKind, radius_m: f64, centre_m: [f64; 2], disc_radius_m: f64) -> Result<Self> {
        check_positive("radius_m", radius_m)?;
        check_positive("disc_radius_m", disc_radius_m)?;
        if !(centre_m[0].is_finite() && centre_m[1].is_finite()) {
            return Err(Error::Invalid(format!("the disc centre {centre_m:?} is not finite")));
        }
        if disc_radius_m < radius_m {
            return Err(Error::Invalid(format!(
                "disc_radius_m = {} is smaller than the ball radius_m = {}",
                num(disc_radius_m),
                num(radius_m)
            )));
        }
        let side = 2.0 * disc_radius_m;
        // counts in f64 first: a tiny radius must give an error, not an overflowing integer
        let columns_f = (side / (2.0 * radius_m)).floor().max(1.0);
        let rows_f = match kind {
            LatticeKind::Hcp => ((side - 2.0 * radius_m) / (3f64.sqrt() * radius_m)).floor() + 1.0,
            LatticeKind::Scc => columns_f,
        };
        if columns_f * rows_f > 20_000_000.0 {
            return Err(Error::OutOfRange {
                field: "disc_radius_m / radius_m".into(),
                value: disc_radius_m / radius_m,
                allowed: "at most 2e7 grid sites".into(),
            });
        }
        let (grid_columns, grid_rows) = (columns_f as i64, rows_f as i64);
        budget::check_memory(
            &format!("a disc lattice of {} grid sites", grid_columns * grid_rows),
            budget::disc_lattice_bytes((grid_columns * grid_rows) as u64),
            "the ball radius (radius_m) against the disc radius",
        )?;
        let origin = [centre_m[0] - disc_radius_m, centre_m[1] - disc_radius_m];
        let mut site_to_ball = vec![u32::MAX; (grid_columns * grid_rows) as usize];
        let (mut x_m, mut y_m, mut grid_index) = (Vec::new(), Vec::new(), Vec::new());
        let limit = disc_radius_m - radius_m;
        for j in 0..grid_rows {
            for i in 0..grid_columns {
                let (gx, gy) = grid_position(kind, i, j, radius_m);
                let (x, y) = (origin[0] + gx, origin[1] + gy);
                let (dx, dy) = (x - centre_m[0], y - centre_m[1]);
                if dx * dx + dy * dy <= limit * limit {
                    site_to_ball[(j * grid_columns + i) as usize] = x_m.len() as u32;
                    x_m.push(x);
                    y_m.push(y);
                    grid_index.push((i as u32, j as u32));
                }
            }
        }
        let mut contacts = Vec::new();
        for (b, &(i, j)) in grid_index.iter().enumerate() {
            let (i, j) = (i as i64, j as i64);
            for &(di, dj) in forward_neighbours(kind, j) {
                let (ni, nj) = (i + di, j + dj);
                if ni >= 0 && ni < grid_columns && nj < grid_rows {
                    let other = site_to_ball[(nj * grid_columns + ni) as usize];
                    if other != u32::MAX {
                        let a = b as u32;
                        contacts.push((a.min(other), a.max(other)));
                    }
                }
            }
        }
        contacts.sort_unstable();
        Ok(DiscLattice {
            kind,
            radius_m,
            centre_m,
            disc_radius_m,
            grid_columns: grid_columns as u32,
            grid_rows: grid_rows as u32,
            x_m,
            y_m,
            grid_index,
            site_to_ball,
            contacts,
        })
    }

    /// Grid origin (the bounding square's bottom-left corner), m.
    pub fn origin_m(&self) -> [f64; 2] {
        [self.centre_m[0] - self.disc_radius_m, self.centre_m[1] - self.disc_radius_m]
    }
}

/// A periodic cell of a regular lattice: the balls of `columns × rows` sites and every bond with
/// its ideal bond vector (from `i` to `j`, through the periodic images).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicLattice {
    /// Packing.
    pub kind: LatticeKind,
    /// Sites per row.
    pub columns: u32,
    /// Rows (even for HCP).
    pub rows: u32,
    /// Ball radius, m.
    pub radius_m: f64,
    /// Cell width, m.
    pub cell_width_m: f64,
    /// Cell height, m.
    pub cell_height_m: f64,
    /// Bonds `(i, j, [lx, ly])`, sorted by `(i, j)` then vector.
    pub bonds: Vec<(u32, u32, [f64; 2])>,
}

impl PeriodicLattice {
    /// Periodic cell of `columns × rows` sites. HCP needs an even number of rows; both need
    /// `columns, rows ≥ 2` (HCP `rows ≥ 2`, `columns ≥ 2`) so that no bond joins a ball to itself.
    pub fn new(kind: LatticeKind, columns: u32, rows: u32, radius_m: f64) -> Result<Self> {
        check_positive("radius_m", radius_m)?;
        if columns < 2 || rows < 2 || (kind == LatticeKind::Hcp && rows % 2 == 1) {
            return Err(Error::Invalid(format!(
                "a periodic {} cell needs columns ≥ 2 and rows ≥ 2{} (got {columns} × {rows})",
                kind.name(),
                if kind == LatticeKind::Hcp { ", rows even" } else { "" }
            )));
        }
        let sites = columns as u64 * rows as u64;
        if sites > 20_000_000 {
            return Err(Error::OutOfRange {
                field: "periodic cell columns × rows".into(),
                value: sites as f64,
                allowed: "at most 2e7 sites".into(),
            });
        }
        // bonds: 3 per HCP site (2 SCC) of 24 bytes, sorted in place
        budget::check_memory(
            &format!("a periodic cell of {sites} sites"),
            sites * 3 * 24 + 4096,
            "the periodic cell's columns × rows",
        )?;
        let (c, rw) = (columns as i64, rows as i64);
        let (cell_width_m, cell_height_m) = match kind {
            LatticeKind::Hcp => (2.0 * radius_m * c as f64, 3f64.sqrt() * radius_m * rw as f64),
            LatticeKind::Scc => (2.0 * radius_m * c as f64, 2.0 * radius_m * rw as f64),
        };
        let mut bonds = Vec::new();
        for j in 0..rw {
            for i in 0..c {
                let (x0, y0) = grid_position(kind, i, j, radius_m);
                for &(di, dj) in forward_neighbours(kind, j) {
                    let (ni, nj) = (i + di, j + dj);
                    let (x1, y1) = grid_position(kind, ni, nj, radius_m);
                    let (wi, wj) = (ni.rem_euclid(c), nj.rem_euclid(rw));
                    let a = (j * c + i) as u32;
                    let b = (wj * c + wi) as u32;
                    let l = [x1 - x0, y1 - y0];
                    if a < b {
                        bonds.push((a, b, l));
                    } else {
                        bonds.push((b, a, [-l[0], -l[1]]));
                    }
                }
            }
        }
        bonds.sort_by(|p, q| {
            (p.0, p.1).cmp(&(q.0, q.1)).then(p.2[0].total_cmp(&q.2[0])).then(p.2[1].total_cmp(&q.2[1]))
        });
        Ok(PeriodicLattice { kind, columns, rows, radius_m, cell_width_m, cell_height_m, bonds })
    }

    /// Number of balls in the cell.
    pub fn len(&self) -> usize {
        self.columns as usize * self.rows as usize
    }

    /// True when the cell is empty (never for a built cell).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Cell area, m².
    pub fn area_m2(&self) -> f64 {
        self.cell_width_m * self.cell_height_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(l: &BoxLattice, a: u32, b: u32) -> f64 {
        let (a, b) = (a as usize, b as usize);
        ((l.x_m[a] - l.x_m[b]).powi(2) + (l.y_m[a] - l.y_m[b]).powi(2)).sqrt()
    }

    #[test]
    fn hcp_box_contacts_are_exactly_the_touching_pairs() {
        let r = 0.01;
        let l = BoxLattice::new(LatticeKind::Hcp, 5, 6, r).unwrap();
        // every listed contact touches (to rounding) …
        for &(a, b) in &l.contacts {
            assert!((dist(&l, a, b) - 2.0 * r).abs() < 1e-12);
        }
        // … and every touching pair is listed (brute force over pairs, tolerance 1e-9·R)
        let mut brute = Vec::new();
        for a in 0..l.len() as u32 {
            for b in a + 1..l.len() as u32 {
                if (dist(&l, a, b) - 2.0 * r).abs() < 1e-9 * r {
                    brute.push((a, b));
                }
            }
        }
        assert_eq!(brute, l.contacts);
        // bond count: 3cr − 2c − 2r + 1 ... (c−1)·r horizontal + 2·c·(r−1) − (r−1) inclined
        let (c, rw) = (5usize, 6usize);
        assert_eq!(l.contacts.len(), (c - 1) * rw + (2 * c - 1) * (rw - 1));
        // wall tangency
        for &(b, side) in &l.wall_contacts {
            let (x, y) = (l.x_m[b as usize], l.y_m[b as usize]);
            let d = match side {
                Side::Bottom => y,
                Side::Top => l.height_m - y,
                Side::Left => x,
                Side::Right => l.width_m - x,
            };
            assert!((d - r).abs() < 1e-12, "ball {b} side {side:?} distance {d}");
        }
        assert_eq!(l.wall_contacts.len(), 2 * c + rw);
    }

    #[test]
    fn scc_box_geometry() {
        let l = BoxLattice::new(LatticeKind::Scc, 4, 3, 0.5).unwrap();
        assert_eq!(l.width_m, 4.0);
        assert_eq!(l.height_m, 3.0);
        assert_eq!(l.contacts.len(), 3 * 3 + 4 * 2);
        assert_eq!(l.wall_contacts.len(), 2 * 4 + 2 * 3);
    }

    #[test]
    fn periodic_cell_has_coordination_6_and_4() {
        for (kind, z) in [(LatticeKind::Hcp, 6), (LatticeKind::Scc, 4)] {
            let p = PeriodicLattice::new(kind, 4, 4, 1.0).unwrap();
            assert_eq!(p.bonds.len(), p.len() * z / 2);
            for b in &p.bonds {
                assert!(((b.2[0].powi(2) + b.2[1].powi(2)).sqrt() - 2.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn disc_balls_lie_inside_and_contacts_touch() {
        let d = DiscLattice::new(LatticeKind::Hcp, 0.001, [0.05, 0.05], 0.05).unwrap();
        for b in 0..d.x_m.len() {
            let rr = ((d.x_m[b] - 0.05).powi(2) + (d.y_m[b] - 0.05).powi(2)).sqrt();
            assert!(rr <= 0.049 + 1e-12);
        }
        for &(a, b) in &d.contacts {
            let (a, b) = (a as usize, b as usize);
            let l = ((d.x_m[a] - d.x_m[b]).powi(2) + (d.y_m[a] - d.y_m[b]).powi(2)).sqrt();
            assert!((l - 0.002).abs() < 1e-12);
        }
    }

    #[test]
    fn bad_dimensions_name_the_field() {
        let e = BoxLattice::new(LatticeKind::Hcp, 0, 4, 1.0).unwrap_err();
        assert!(e.to_string().contains("lattice.columns"));
        let e = BoxLattice::new(LatticeKind::Hcp, 4, 4, -1.0).unwrap_err();
        assert!(e.to_string().contains("lattice.radius_m"));
    }
}
