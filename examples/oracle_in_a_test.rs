//! hcpdem as the oracle in another implementation's `cargo test`, and the zoo of wrong
//! implementations the suite must kill.
//!
//! [`BandSolver`] is a small static solver written for the purpose from the model's equations —
//! it calls nothing of hcpdem's statics, only reads its `Model` and `Protocol` (or a neutral case
//! file's contents) — : the linear stiffness of the ball lattice and its wall springs, factored by
//! a banded Cholesky of its own, the compression-only unbonded contacts by an active-set iteration,
//! and, for a protocol that stops at the first bond break (the IDT case), the sequentially linear
//! path with unilateral wall contacts. It implements [`Executor`] and passes the whole
//! suite; [`Variant::Wrong`] makes it wrong on purpose, one [`Mutant`] (a mistake a real code can
//! make) at a time, and the test `zoo_kill_table` runs every mutant through the neutral cases,
//! grades its results with `hcpdem::cases` (the grader of `hcpdem check --results`) and asserts
//! that each is killed, printing the kill table:
//!
//! ```sh
//! cargo test --release --example oracle_in_a_test   # the suite as #[test]s, the wrong variants failing
//! cargo test --release --example oracle_in_a_test zoo_kill_table -- --nocapture   # the kill table
//! cargo run --release --example oracle_in_a_test    # the reports of the solver and two wrong variants
//! ```
//!
//! In another crate the same needs `hcpdem` as a dev-dependency and
//! `hcpdem::conformance_tests!(BandSolver::new(Variant::Correct));` in a test file.
// the band, the contact rows and the wall springs are parallel arrays indexed together
#![allow(clippy::needless_range_loop)]

use hcpdem::cases::{self, Method, NeutralCase, ResultRow, Results};
use hcpdem::conformance::{self, ContactForce, GaugePoint, SolveError};
use hcpdem::contact::BondCheck;
use hcpdem::exec::{BondBreak, ContactForces, Executor, Measurements, Observer, Sample, StopReason, WallSample};
use hcpdem::lab::{Drive, Protocol};
use hcpdem::model::{Model, Wall};

/// A deliberate mistake of a static DEM-like solver (the static half of the zoo).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mutant {
    /// Stresses computed with `t = 1 m` whatever the case's thickness.
    IgnoreThickness,
    /// `δ_s = (u_j − u_i)·t − (R_j ω_i + R_i ω_j)`: the radii swapped in the rotation term.
    SwapRadii,
    /// `δ_s = (u_j − u_i)·t − (R_i ω_i − R_j ω_j)`: ball `j`'s rotation mis-signed.
    OneSidedRotationSign,
    /// Wall springs of half their stiffness.
    HalfWallStiffness,
    /// The springs of the wall of this name are missing.
    MissingWall(&'static str),
    /// Unbonded contacts treated as bonded (they carry tension and shear).
    UnbondedCarriesTension,
    /// First break by the combined rule `F_n/T + |F_s|/S = 1` instead of PFC's separate tests.
    CombinedBreakRule,
    /// Contact forces reported compression positive.
    ContactForceSignFlipped,
    /// Each wall normal replaced by the nearest coordinate axis.
    AxisAlignedWalls,
    /// The modulus computed with the nominal strain 1e-4 whatever the case's strain.
    FixedStrain,
}

/// Every static mutant, with its name and what it gets wrong (the rows of the kill table).
pub const STATIC_ZOO: [(&str, &str, Mutant); 10] = [
    ("ignore_thickness", "stresses with t = 1 m", Mutant::IgnoreThickness),
    ("swap_radii", "R_j·ω_i + R_i·ω_j in the shear term", Mutant::SwapRadii),
    ("one_sided_rotation_sign", "R_i·ω_i − R_j·ω_j in the shear term", Mutant::OneSidedRotationSign),
    ("half_wall_stiffness", "wall springs k_w/2", Mutant::HalfWallStiffness),
    ("missing_left_wall", "no springs on the left wall", Mutant::MissingWall("left")),
    ("unbonded_carries_tension", "unbonded contacts as linear springs", Mutant::UnbondedCarriesTension),
    ("combined_break_rule", "first break at F_n/T + |F_s|/S = 1", Mutant::CombinedBreakRule),
    ("contact_sign_flipped", "contact forces compression positive", Mutant::ContactForceSignFlipped),
    ("axis_aligned_walls", "wall normals rounded to an axis", Mutant::AxisAlignedWalls),
    ("fixed_strain", "modulus with strain 1e-4", Mutant::FixedStrain),
];

/// Which solver: the correct one or a deliberately wrong one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Variant {
    /// The model's equations.
    Correct,
    /// One mistake.
    Wrong(Mutant),
}

impl Variant {
    fn is(self, m: Mutant) -> bool {
        self == Variant::Wrong(m)
    }
}

/// A static lattice solver: banded Cholesky, rotations as `a = R·ω` (m) when any contact has a
/// shear spring, a zero pivot (a force-free mechanism: the counter-rotation of a square lattice)
/// pins its unknown.
#[derive(Debug, Clone, Copy)]
pub struct BandSolver {
    variant: Variant,
}

impl BandSolver {
    /// A solver of `variant`.
    pub fn new(variant: Variant) -> Self {
        BandSolver { variant }
    }
}

/// A symmetric band matrix (lower band stored row by row) and its in-place Cholesky factor.
struct Band {
    n: usize,
    bw: usize,
    a: Vec<f64>,
    pinned: Vec<bool>,
}

impl Band {
    fn new(n: usize, bw: usize) -> Self {
        Band { n, bw, a: vec![0.0; n * (bw + 1)], pinned: vec![false; n] }
    }
    fn at(&self, i: usize, j: usize) -> usize {
        i * (self.bw + 1) + (i - j)
    }
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        let k = self.at(i, j);
        self.a[k] += v;
    }
    /// `A = L·Lᵀ` in place; a pivot below 1e-10 of its diagonal (or a zero diagonal) pins the
    /// unknown: its row and column become those of the identity.
    fn factor(&mut self) {
        for i in 0..self.n {
            let lo = i.saturating_sub(self.bw);
            for j in lo..=i {
                let mut s = self.a[self.at(i, j)];
                for k in lo.max(j.saturating_sub(self.bw))..j {
                    s -= self.a[self.at(i, k)] * self.a[self.at(j, k)];
                }
                if j < i {
                    let l = if self.pinned[j] { 0.0 } else { s / self.a[self.at(j, j)] };
                    let k = self.at(i, j);
                    self.a[k] = l;
                } else {
                    let diagonal = self.a[self.at(i, i)];
                    if s.is_nan() || s <= 1e-10 * diagonal {
                        self.pinned[i] = true;
                        for k in lo..i {
                            let at = self.at(i, k);
                            self.a[at] = 0.0;
                        }
                        let at = self.at(i, i);
                        self.a[at] = 1.0;
                    } else {
                        let at = self.at(i, i);
                        self.a[at] = s.sqrt();
                    }
                }
            }
        }
    }
    /// Solve `L·Lᵀ·x = b` (pinned unknowns are 0).
    fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for i in 0..self.n {
            if self.pinned[i] {
                continue;
            }
            let mut s = b[i];
            for k in i.saturating_sub(self.bw)..i {
                s -= self.a[self.at(i, k)] * y[k];
            }
            y[i] = s / self.a[self.at(i, i)];
        }
        for i in (0..self.n).rev() {
            let mut s = y[i];
            for r in i + 1..(i + self.bw + 1).min(self.n) {
                s -= self.a[self.at(r, i)] * y[r];
            }
            y[i] = s / self.a[self.at(i, i)];
        }
        y
    }
}

/// A wall spring: ball `ball` against wall `wall` along the normal `m` at the start, gap
/// `g = g₀ + u·m + δ·rate`.
struct Spring {
    wall: usize,
    ball: usize,
    m: [f64; 2],
    k: f64,
    gap0_m: f64,
    rate: f64,
    bilateral: bool,
}

/// The assembled problem: unknown numbering, contact rows and wall springs.
struct Lattice<'a> {
    model: &'a Model,
    per: usize,
    held: Vec<bool>,
    /// Per contact: unknowns `[ix, iy, ia, jx, jy, ja]` (rotations absent when `per = 2`), the
    /// normal and shear rows.
    rows: Vec<([usize; 6], [f64; 6], [f64; 6])>,
    /// Per contact: compression-only and frictionless (an unbonded contact), with a status.
    unilateral: Vec<bool>,
    springs: Vec<Spring>,
    bw: usize,
    variant: Variant,
}

/// One linear solve: everything affine in `δ` (`x(δ) = x0 + δ·x1`).
struct Affine {
    fn0: Vec<f64>,
    fn1: Vec<f64>,
    fs0: Vec<f64>,
    fs1: Vec<f64>,
    /// Normal displacement `δ_n` of every contact (open ones too).
    dn0: Vec<f64>,
    dn1: Vec<f64>,
    w0: Vec<f64>,
    w1: Vec<f64>,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// The gap of a ball (centre `x`, radius `r`) to a wall and the contact normal: the line, or the
/// segment with its end points acting as points.
fn wall_gap(x: [f64; 2], r: f64, w: &Wall) -> (f64, [f64; 2]) {
    if let Some([a, b]) = w.segment_m {
        let e = [b[0] - a[0], b[1] - a[1]];
        let s = dot([x[0] - a[0], x[1] - a[1]], e) / dot(e, e);
        if !(0.0..=1.0).contains(&s) {
            let c = if s < 0.0 { a } else { b };
            let d = [x[0] - c[0], x[1] - c[1]];
            let dist = dot(d, d).sqrt();
            return (dist - r, [d[0] / dist, d[1] / dist]);
        }
    }
    (dot([x[0] - w.point_m[0], x[1] - w.point_m[1]], w.normal) - r, w.normal)
}

/// The wall displacements the drives prescribe (a velocity for one second: only the direction of
/// a linear problem's load matters).
fn prescribed(model: &Model, protocol: &Protocol) -> Result<Vec<[f64; 2]>, SolveError> {
    protocol
        .drives
        .iter()
        .zip(&model.walls)
        .map(|(d, w)| match d {
            Drive::Fixed => Ok([0.0, 0.0]),
            Drive::Ramp { displacement_m, .. } => Ok(*displacement_m),
            Drive::Velocity { velocity_m_per_s } => Ok(*velocity_m_per_s),
            Drive::Servo(_) => Err(format!("wall {}: a static solver cannot hold a stress", w.name).into()),
        })
        .collect()
}

impl<'a> Lattice<'a> {
    /// `direction[w]`: wall `w`'s displacement per unit `δ`; `candidate_gap_m`: unilateral wall
    /// contacts are sought within this gap (`None`: only the model's wall contacts).
    fn new(
        model: &'a Model,
        variant: Variant,
        direction: &[[f64; 2]],
        candidate_gap_m: Option<f64>,
    ) -> Result<Self, SolveError> {
        let b = &model.balls;
        let per = if model.laws.iter().any(|l| l.ks_n_per_m != 0.0) { 3 } else { 2 };
        let mut held = vec![false; b.len() * per];
        for f in &model.fixed {
            let k = f.ball as usize * per;
            (held[k], held[k + 1]) = (f.x, f.y);
            if per == 3 {
                held[k + 2] = f.rotation;
            }
        }
        let j_rotation = if variant.is(Mutant::OneSidedRotationSign) { 1.0 } else { -1.0 };
        let mut bw = per - 1;
        let mut rows = Vec::with_capacity(model.contacts.len());
        let mut unilateral = Vec::with_capacity(model.contacts.len());
        for c in &model.contacts {
            if !c.bonded && candidate_gap_m.is_some() {
                return Err(format!(
                    "contact ({}, {}) is unbonded: this small solver's first-break path models bonded contacts",
                    c.i, c.j
                )
                .into());
            }
            unilateral.push(!c.bonded && !variant.is(Mutant::UnbondedCarriesTension));
            let (i, j) = (c.i as usize, c.j as usize);
            let d = [b.x_m[j] - b.x_m[i], b.y_m[j] - b.y_m[i]];
            let len = dot(d, d).sqrt();
            let n = [d[0] / len, d[1] / len];
            let t = [-n[1], n[0]];
            let rot = |ball: usize| if per == 3 { ball * 3 + 2 } else { usize::MAX };
            let dofs = [i * per, i * per + 1, rot(i), j * per, j * per + 1, rot(j)];
            // δ_n = (u_j − u_i)·n ; δ_s = (u_j − u_i)·t − (a_i + a_j), a = R·ω; the radii-swapped
            // mutant has R_j·ω_i + R_i·ω_j = (R_j/R_i)·a_i + (R_i/R_j)·a_j
            let (ri, rj) = (b.radius_m[i], b.radius_m[j]);
            let (li, lj) = if variant.is(Mutant::SwapRadii) { (rj / ri, ri / rj) } else { (1.0, 1.0) };
            let bn = [-n[0], -n[1], 0.0, n[0], n[1], 0.0];
            let bs = [-t[0], -t[1], -li, t[0], t[1], j_rotation * lj];
            bw = bw.max(j * per + per - 1 - i * per);
            rows.push((dofs, bn, bs));
        }
        let mut springs = Vec::new();
        let skipped =
            |w: usize| matches!(variant, Variant::Wrong(Mutant::MissingWall(name)) if model.walls[w].name == name);
        let stiffness = if variant.is(Mutant::HalfWallStiffness) { 0.5 } else { 1.0 };
        for (w, wall) in model.walls.iter().enumerate() {
            if skipped(w) {
                continue;
            }
            let listed = |ball: usize| {
                model
                    .wall_contacts
                    .iter()
                    .find(|c| c.wall as usize == w && c.ball as usize == ball)
                    .map(|c| c.bilateral)
            };
            for k in 0..b.len() {
                let (gap0, mut m) = wall_gap([b.x_m[k], b.y_m[k]], b.radius_m[k], wall);
                let listed = listed(k);
                if listed.is_none() && candidate_gap_m.is_none_or(|g| gap0 >= g) {
                    continue;
                }
                if variant.is(Mutant::AxisAlignedWalls) {
                    m = if m[0].abs() >= m[1].abs() { [m[0].signum(), 0.0] } else { [0.0, m[1].signum()] };
                }
                let bilateral = listed == Some(true);
                // a listed contact touches at the start: a spring about the initial geometry
                let gap0_m = if listed.is_some() { 0.0 } else { gap0 };
                springs.push(Spring {
                    wall: w,
                    ball: k,
                    m,
                    k: stiffness * wall.kn_n_per_m,
                    gap0_m,
                    rate: -dot(direction[w], m),
                    bilateral,
                });
            }
        }
        Ok(Lattice { model, per, held, rows, unilateral, springs, bw, variant })
    }

    /// Assemble and solve with the wall springs `closed`, both right-hand sides (at δ = 0 and per
    /// unit δ).
    fn solve(&self, closed: &[bool], touching: &[bool]) -> Affine {
        let n = self.held.len();
        let mut k = Band::new(n, self.bw);
        let (mut r0, mut r1) = (vec![0.0; n], vec![0.0; n]);
        let free = |d: usize| d != usize::MAX && !self.held[d];
        for (k_c, (c, (dofs, bn, bs))) in self.model.contacts.iter().zip(&self.rows).enumerate() {
            let (kn, ks) = self.springs_of(c.law, k_c, touching);
            for a in 0..6 {
                for e in 0..=a {
                    if free(dofs[a]) && free(dofs[e]) {
                        let v = kn * bn[a] * bn[e] + ks * bs[a] * bs[e];
                        k.add(dofs[a], dofs[e], v);
                    }
                }
            }
        }
        for (s, &on) in self.springs.iter().zip(closed) {
            if !on {
                continue;
            }
            let d = [s.ball * self.per, s.ball * self.per + 1];
            for a in 0..2 {
                if !free(d[a]) {
                    continue;
                }
                for e in 0..=a {
                    if free(d[e]) {
                        k.add(d[a], d[e], s.k * s.m[a] * s.m[e]);
                    }
                }
                // energy k/2·(g₀ + u·m + δ·rate)²
                r0[d[a]] -= s.k * s.gap0_m * s.m[a];
                r1[d[a]] -= s.k * s.rate * s.m[a];
            }
        }
        k.factor();
        let (u0, u1) = (k.solve(&r0), k.solve(&r1));
        let at = |u: &[f64], d: usize| if free(d) { u[d] } else { 0.0 };
        let project =
            |u: &[f64], row: &[f64; 6], dofs: &[usize; 6]| (0..6).map(|a| row[a] * at(u, dofs[a])).sum::<f64>();
        let mut af = Affine {
            fn0: vec![],
            fn1: vec![],
            fs0: vec![],
            fs1: vec![],
            dn0: vec![],
            dn1: vec![],
            w0: vec![],
            w1: vec![],
        };
        for (k_c, (c, (dofs, bn, bs))) in self.model.contacts.iter().zip(&self.rows).enumerate() {
            let (kn, ks) = self.springs_of(c.law, k_c, touching);
            af.dn0.push(project(&u0, bn, dofs));
            af.dn1.push(project(&u1, bn, dofs));
            af.fn0.push(kn * project(&u0, bn, dofs));
            af.fn1.push(kn * project(&u1, bn, dofs));
            af.fs0.push(ks * project(&u0, bs, dofs));
            af.fs1.push(ks * project(&u1, bs, dofs));
        }
        for s in &self.springs {
            let d = [s.ball * self.per, s.ball * self.per + 1];
            let um = |u: &[f64]| at(u, d[0]) * s.m[0] + at(u, d[1]) * s.m[1];
            af.w0.push(s.gap0_m + um(&u0));
            af.w1.push(s.rate + um(&u1));
        }
        af
    }

    /// The springs of contact `k`: its law's, a normal spring only when it is compression-only and
    /// touching, none when it is open.
    fn springs_of(&self, law: u32, k: usize, touching: &[bool]) -> (f64, f64) {
        let law = &self.model.laws[law as usize];
        match (self.unilateral[k], touching[k]) {
            (false, _) => (law.kn_n_per_m, law.ks_n_per_m),
            (true, true) => (law.kn_n_per_m, 0.0),
            (true, false) => (0.0, 0.0),
        }
    }

    /// The linear problem at `δ = 1` with the compression-only contacts settled by an active set:
    /// solve, then flip the unbonded contact or unilateral wall spring on the wrong side of zero
    /// the most (pulling while closed, penetrating while open), one at a time, until none is.
    fn settled(&self) -> Result<(Affine, Vec<bool>, Vec<bool>), SolveError> {
        let mut closed = vec![true; self.springs.len()];
        let mut touching = vec![true; self.model.contacts.len()];
        let scale = self.springs.iter().map(|s| s.rate.abs()).fold(0.0, f64::max);
        let tol = 1e-12 * scale;
        for _ in 0..4 * (self.springs.len() + touching.len()) + 16 {
            let af = self.solve(&closed, &touching);
            let mut worst: Option<(f64, bool, usize)> = None;
            for k in (0..touching.len()).filter(|&k| self.unilateral[k]) {
                let g = af.dn0[k] + af.dn1[k];
                let v = if touching[k] { g } else { -g };
                if v > tol && worst.is_none_or(|w| v > w.0) {
                    worst = Some((v, true, k));
                }
            }
            for m in (0..closed.len()).filter(|&m| !self.springs[m].bilateral) {
                let g = af.w0[m] + af.w1[m];
                let v = if closed[m] { g } else { -g };
                if v > tol && worst.is_none_or(|w| v > w.0) {
                    worst = Some((v, false, m));
                }
            }
            match worst {
                None => return Ok((af, closed, touching)),
                Some((_, true, k)) => touching[k] = !touching[k],
                Some((_, false, m)) => closed[m] = !closed[m],
            }
        }
        Err("the compression-only contacts did not settle".into())
    }

    /// Forces on the walls at `δ` (`k·g·m` of each closed spring), N.
    fn wall_forces(&self, af: &Affine, closed: &[bool], delta: f64) -> Vec<[f64; 2]> {
        let mut f = vec![[0.0; 2]; self.model.walls.len()];
        for (m, s) in self.springs.iter().enumerate() {
            if closed[m] {
                let force = s.k * (af.w0[m] + delta * af.w1[m]);
                f[s.wall][0] += force * s.m[0];
                f[s.wall][1] += force * s.m[1];
            }
        }
        f
    }

    /// Every contact's forces at `δ` (the sign-flipped mutant reports compression positive).
    fn contacts(&self, af: &Affine, delta: f64) -> Vec<ContactForce> {
        let sign = if self.variant.is(Mutant::ContactForceSignFlipped) { -1.0 } else { 1.0 };
        self.model
            .contacts
            .iter()
            .enumerate()
            .map(|(k, c)| ContactForce {
                i: c.i,
                j: c.j,
                fn_n: sign * (af.fn0[k] + delta * af.fn1[k]),
                fs_n: sign * (af.fs0[k] + delta * af.fs1[k]),
            })
            .collect()
    }
}

/// The gauge load `−Σ F_w·d` over the protocol's gauge walls, N.
fn gauge_load(protocol: &Protocol, wall_force_n: &[[f64; 2]]) -> f64 {
    -protocol.gauge.walls.iter().map(|&w| dot(wall_force_n[w as usize], protocol.gauge.direction)).sum::<f64>()
}

/// The answer as [`Measurements`]: the wall forces, every contact's forces, the gauge curve and
/// the first break (what the suite reads).
fn measurements(
    stop: StopReason,
    wall_force_n: Vec<[f64; 2]>,
    contacts: Vec<ContactForce>,
    curve: Vec<GaugePoint>,
    first_break: Option<BondBreak>,
) -> Measurements {
    let mut m = Measurements::new("band solver", stop);
    m.walls = wall_force_n
        .into_iter()
        .map(|f| WallSample { displacement_m: [0.0; 2], velocity_m_per_s: [0.0; 2], force_n: f })
        .collect();
    m.contacts = ContactForces {
        i: contacts.iter().map(|c| c.i).collect(),
        j: contacts.iter().map(|c| c.j).collect(),
        origin: (0..contacts.len() as u32).collect(),
        fn_n: contacts.iter().map(|c| c.fn_n).collect(),
        fs_n: contacts.iter().map(|c| c.fs_n).collect(),
        bonded: vec![true; contacts.len()],
    };
    m.history = curve.iter().enumerate().map(|(k, p)| Sample::gauge(k as u64, p.displacement_m, p.load_n)).collect();
    m.breaks = first_break.into_iter().collect();
    m
}

impl Executor for BandSolver {
    fn name(&self) -> String {
        match self.variant {
            Variant::Correct => "band solver (examples/oracle_in_a_test.rs)".into(),
            Variant::Wrong(m) => {
                let (name, defect, _) = STATIC_ZOO.iter().find(|z| z.2 == m).copied().unwrap_or(("?", "?", m));
                format!("band solver, mutant {name} ({defect})")
            }
        }
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn run(&self, model: &Model, protocol: &Protocol, _: &mut dyn Observer) -> hcpdem::Result<Measurements> {
        self.answer(model, protocol).map_err(|e| hcpdem::Error::Invalid(e.to_string()))
    }
}

impl BandSolver {
    fn answer(&self, model: &Model, protocol: &Protocol) -> Result<Measurements, SolveError> {
        let disp = prescribed(model, protocol)?;
        if protocol.termination.first_break {
            return self.path(model, protocol, &disp);
        }
        // the linear problem: the prescribed displacements are δ = 1
        let lattice = Lattice::new(model, self.variant, &disp, None)?;
        let (af, closed, _) = lattice.settled()?;
        let wall_force_n = lattice.wall_forces(&af, &closed, 1.0);
        let g = &protocol.gauge;
        let gauge_m = g.walls.iter().map(|&w| dot(disp[w as usize], g.direction)).sum::<f64>() / g.walls.len() as f64;
        let curve = vec![
            GaugePoint { displacement_m: 0.0, load_n: 0.0 },
            GaugePoint { displacement_m: gauge_m, load_n: gauge_load(protocol, &wall_force_n) },
        ];
        Ok(measurements(StopReason::Solved, wall_force_n, lattice.contacts(&af, 1.0), curve, None))
    }
}

impl BandSolver {
    /// The sequentially linear path up to the first bond that reaches a strength: between events
    /// everything is affine in the gauge displacement `δ`; the next event is the smallest `δ` at
    /// which a bond reaches `F_n = T` or `|F_s| = S`, an open wall contact's gap reaches 0 or a
    /// closed one's force does.
    fn path(&self, model: &Model, protocol: &Protocol, disp: &[[f64; 2]]) -> Result<Measurements, SolveError> {
        let g = &protocol.gauge;
        let rate = g.walls.iter().map(|&w| dot(disp[w as usize], g.direction)).sum::<f64>() / g.walls.len() as f64;
        let direction: Vec<[f64; 2]> = disp.iter().map(|d| [d[0] / rate, d[1] / rate]).collect();
        let limit =
            protocol.termination.displacement_limit_m.ok_or("a first-break protocol needs a displacement limit")?;
        let r = &model.balls.radius_m;
        let (r_min, r_max) = r.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        let lattice = Lattice::new(model, self.variant, &direction, Some(limit + 2.0 * r_max))?;
        let tol = 1e-9 * r_min;
        let mut closed: Vec<bool> = lattice.springs.iter().map(|s| s.bilateral || s.gap0_m <= tol).collect();
        let strength: Vec<(f64, f64)> = model
            .contacts
            .iter()
            .map(|c| {
                model.laws[c.law as usize].bond.map_or((f64::INFINITY, f64::INFINITY), |b| (b.tensile_n, b.shear_n))
            })
            .collect();
        let load =
            |af: &Affine, closed: &[bool], delta: f64| gauge_load(protocol, &lattice.wall_forces(af, closed, delta));
        let bonded = vec![true; model.contacts.len()];
        let mut af = lattice.solve(&closed, &bonded);
        let mut delta = 0.0f64;
        let mut curve = vec![GaugePoint { displacement_m: 0.0, load_n: load(&af, &closed, 0.0) }];
        let respond = |af: &Affine, closed: &[bool], delta: f64, curve: Vec<GaugePoint>, first_break: Option<usize>| {
            // the bond `k` that broke, with its forces at δ and the load just before
            let first_break = first_break.map(|k| {
                let c = model.contacts[k];
                let (fnn, fs) = (af.fn0[k] + delta * af.fn1[k], af.fs0[k] + delta * af.fs1[k]);
                let tensile = fnn >= strength[k].0 * (1.0 - 1e-9);
                BondBreak {
                    step: curve.len() as u64,
                    time_s: None,
                    contact: k as u32,
                    i: c.i,
                    j: c.j,
                    groups: [model.balls.group[c.i as usize], model.balls.group[c.j as usize]],
                    mode: if tensile { BondCheck::TensileBreak } else { BondCheck::ShearBreak },
                    fn_n: fnn,
                    fs_n: fs,
                    load_n: load(af, closed, delta),
                    displacement_m: delta,
                }
            });
            let stop = if first_break.is_some() { StopReason::FirstBreak } else { StopReason::DisplacementLimit };
            measurements(stop, lattice.wall_forces(af, closed, delta), lattice.contacts(af, delta), curve, first_break)
        };
        loop {
            // a bond over its strength at δ breaks now; an unilateral contact on the wrong side of
            // zero changes status now (the worst first)
            let over = (0..model.contacts.len()).find(|&k| {
                let (t, s) = strength[k];
                af.fn0[k] + delta * af.fn1[k] > t * (1.0 + 1e-12)
                    || (af.fs0[k] + delta * af.fs1[k]).abs() > s * (1.0 + 1e-12)
            });
            if let Some(k) = over {
                return Ok(respond(&af, &closed, delta, curve, Some(k)));
            }
            let wrong = (0..lattice.springs.len())
                .filter(|&m| !lattice.springs[m].bilateral)
                .map(|m| {
                    let gap = af.w0[m] + delta * af.w1[m];
                    (m, if closed[m] { gap } else { -gap })
                })
                .filter(|&(_, v)| v > tol)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((m, _)) = wrong {
                closed[m] = !closed[m];
                af = lattice.solve(&closed, &bonded);
                curve.push(GaugePoint { displacement_m: delta, load_n: load(&af, &closed, delta) });
                continue;
            }
            // the next event along δ
            let mut next = (f64::INFINITY, Event::Bond(0));
            let mut consider = |x: f64, e: Event| {
                if x > delta * (1.0 + 1e-12) + f64::MIN_POSITIVE && x < next.0 {
                    next = (x, e);
                }
            };
            for k in 0..model.contacts.len() {
                let (t, s) = strength[k];
                if af.fn1[k] > 0.0 {
                    consider((t - af.fn0[k]) / af.fn1[k], Event::Bond(k));
                }
                if af.fs1[k] != 0.0 {
                    let target = if af.fs1[k] > 0.0 { s } else { -s };
                    consider((target - af.fs0[k]) / af.fs1[k], Event::Bond(k));
                }
            }
            for m in 0..lattice.springs.len() {
                let opening = closed[m] && af.w1[m] > 0.0;
                let closing = !closed[m] && af.w1[m] < 0.0;
                if !lattice.springs[m].bilateral && (opening || closing) {
                    consider(-af.w0[m] / af.w1[m], Event::Wall(m));
                }
            }
            let (x, event) = next;
            if x > limit {
                curve.push(GaugePoint { displacement_m: limit, load_n: load(&af, &closed, limit) });
                return Ok(respond(&af, &closed, limit, curve, None));
            }
            delta = x;
            let before = load(&af, &closed, delta);
            curve.push(GaugePoint { displacement_m: delta, load_n: before });
            match event {
                Event::Bond(k) => {
                    return Ok(respond(&af, &closed, delta, curve, Some(k)));
                }
                Event::Wall(m) => {
                    closed[m] = !closed[m];
                    af = lattice.solve(&closed, &bonded);
                    curve.push(GaugePoint { displacement_m: delta, load_n: load(&af, &closed, delta) });
                }
            }
        }
    }
}

/// What happens next on the path.
#[derive(Debug, Clone, Copy)]
enum Event {
    /// Contact `k`'s bond reaches a strength.
    Bond(usize),
    /// Wall spring `m` closes or opens.
    Wall(usize),
}

/// The results rows of a neutral case (what a code writes for `hcpdem check --results`): the
/// band solve of the case's model with its wall displacements, the force on the measured wall
/// against its motion, the modulus, the first-break stress (PFC's separate tests, or the combined
/// rule of the mutant) and every contact force.
pub fn neutral_rows(case: &NeutralCase, variant: Variant) -> Result<Vec<ResultRow>, SolveError> {
    let model = case.to_model()?;
    let load = &case.load;
    let lattice = Lattice::new(&model, variant, &load.wall_displacement_m, None)?;
    let (af, closed, _) = lattice.settled()?;
    let walls = lattice.wall_forces(&af, &closed, 1.0);
    let w = load.measured_wall as usize;
    let d = load.wall_displacement_m[w];
    let top_n = -dot(walls[w], d) / dot(d, d).sqrt();
    let thickness = if variant.is(Mutant::IgnoreThickness) { 1.0 } else { case.thickness_m };
    let strain = if variant.is(Mutant::FixedStrain) { 1e-4 } else { load.strain };
    let stress = top_n / (load.width_m * thickness);
    let row = |quantity: String, value: f64| ResultRow { case: case.id.clone(), quantity, value };
    let mut rows = vec![row("top_wall_force_n".into(), top_n), row("apparent_modulus_pa".into(), stress / strain)];
    let forces = lattice.contacts(&af, 1.0);
    if case.required.iter().any(|q| q == "first_break_stress_pa") {
        let largest = forces.iter().fold(0.0f64, |m, c| m.max(c.fn_n.abs()).max(c.fs_n.abs()));
        let floor = 1e-12 * largest;
        let mut factor = f64::INFINITY;
        for (c, f) in case.contacts.iter().zip(&forces) {
            let (Some(t), Some(s), true) = (c.tensile_strength_n, c.shear_strength_n, c.bonded) else { continue };
            let (fnn, fs) =
                (if f.fn_n.abs() > floor { f.fn_n } else { 0.0 }, if f.fs_n.abs() > floor { f.fs_n } else { 0.0 });
            let tension = if fnn > 0.0 { fnn / t } else { 0.0 };
            let shear = fs.abs() / s;
            let load = if variant.is(Mutant::CombinedBreakRule) { tension + shear } else { tension.max(shear) };
            if load > 0.0 {
                factor = factor.min(1.0 / load);
            }
        }
        rows.push(row("first_break_stress_pa".into(), if factor.is_finite() { factor * stress } else { f64::NAN }));
    }
    for f in &forces {
        rows.push(row(format!("contact.{}.{}.fn_n", f.i, f.j), f.fn_n));
        rows.push(row(format!("contact.{}.{}.fs_n", f.i, f.j), f.fs_n));
    }
    Ok(rows)
}

/// The neutral cases the zoo runs on: every case of the suite with at most `max_balls` balls.
pub fn zoo_cases(max_balls: usize) -> hcpdem::Result<Vec<NeutralCase>> {
    let mut out = Vec::new();
    for c in cases::suite()? {
        let (n, _) = NeutralCase::of(&c)?;
        if n.balls.x_m.len() <= max_balls {
            out.push(n);
        }
    }
    Ok(out)
}

/// Run `variant` on `cases` through the results-file grader; the cases that fail.
pub fn killed_by(cases: &[NeutralCase], variant: Variant) -> Result<conformance::zoo::Killed, SolveError> {
    let mut rows = Vec::new();
    for c in cases {
        rows.extend(neutral_rows(c, variant)?);
    }
    let results = Results { method: Method::Static, rows };
    let grade = cases::grade_neutral(&results, cases, &cases::GradeOptions::default())?;
    Ok(conformance::zoo::Killed::of_grade(&grade))
}

fn main() -> Result<(), SolveError> {
    for variant in
        [Variant::Correct, Variant::Wrong(Mutant::OneSidedRotationSign), Variant::Wrong(Mutant::MissingWall("left"))]
    {
        let report = conformance::run(&BandSolver::new(variant), |_| true)?;
        println!("{report}");
    }
    let cases = zoo_cases(usize::MAX)?;
    let table = conformance::zoo::KillTable::run(cases.len(), &STATIC_ZOO, |m| killed_by(&cases, Variant::Wrong(m)))?;
    println!("{table}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    // every case of the suite as a #[test] of this example
    hcpdem::conformance_tests!(BandSolver::new(Variant::Correct));

    fn assert_fails_readably(variant: Variant, id: &str, quantity: conformance::Quantity, at_least: f64) {
        let case = conformance::case(id).unwrap();
        let report = conformance::run_case(&BandSolver::new(variant), &case);
        let text = report.to_string();
        eprintln!("{text}");
        assert!(!report.pass(), "the wrong variant {variant:?} passed {id}");
        for part in [&format!("FAIL case {id}"), quantity.name(), "expected", "got", "relative error", "tolerance"] {
            assert!(text.contains(part), "the report lacks `{part}`:\n{text}");
        }
        let check = report.checks.iter().find(|c| c.quantity == quantity).unwrap();
        assert!(!check.pass && check.error.unwrap().abs() >= at_least, "{check}");
    }

    /// The mis-signed shear term softens the bonded HCP box: its modulus is off by −13 % (measured
    /// −1.313e-1, 1.3e5 tolerances away).
    #[test]
    fn wrong_shear_sign_fails_readably() {
        let id = "scene.sec2.2.3_hcp_ks_eq_kn_5x10";
        assert_fails_readably(
            Variant::Wrong(Mutant::OneSidedRotationSign),
            id,
            conformance::Quantity::ApparentModulus,
            1e-1,
        );
    }

    /// Without the left wall's springs an HCP box spreads sideways: its modulus is off by −6.7 %
    /// (measured −6.687e-2).
    #[test]
    fn missing_wall_fails_readably() {
        let id = "scene.sec2.1.3_hcp_ks0_5x10";
        assert_fails_readably(
            Variant::Wrong(Mutant::MissingWall("left")),
            id,
            conformance::Quantity::ApparentModulus,
            5e-2,
        );
    }

    /// Each defect fails only where it acts: with ks = 0 there is no shear term, and a square
    /// lattice with ks = 0 does not push on its side walls — so both wrong variants pass the SCC
    /// ks = 0 box. The suite's failures point at the defect.
    #[test]
    fn the_wrong_variants_pass_where_their_defect_does_not_act() {
        let case = conformance::case("scene.sec2.1.3_scc_ks0_5x10").unwrap();
        for variant in [Variant::Wrong(Mutant::OneSidedRotationSign), Variant::Wrong(Mutant::MissingWall("left"))] {
            let report = conformance::run_case(&BandSolver::new(variant), &case);
            assert!(report.pass(), "{report}");
        }
    }

    /// The zoo: every static mutant is killed by the neutral suite (the cases of at most 800 balls,
    /// graded by the grader of `hcpdem check --results`), and the correct solver passes them all.
    /// `--nocapture` prints the kill table of spec/cases-export.md.
    #[test]
    fn zoo_kill_table() {
        let cases = zoo_cases(800).unwrap();
        let correct = killed_by(&cases, Variant::Correct).unwrap();
        assert!(correct.by.is_empty(), "the correct solver fails {:?}: {:?}", correct.by, correct.worst);
        let table =
            conformance::zoo::KillTable::run(cases.len(), &STATIC_ZOO, |m| killed_by(&cases, Variant::Wrong(m)))
                .unwrap();
        println!("{table}");
        assert!(table.survivors().is_empty(), "mutants the suite does not kill: {:?}\n{table}", table.survivors());
    }
}

#[cfg(test)]
mod radii {
    use super::*;

    /// The swap R_i ↔ R_j in the rotation term changes the required scalars themselves, not only
    /// the (optional) contact forces, on the three-radii case: the modulus by more than the static
    /// tolerance (measured below).
    #[test]
    fn swapping_the_radii_moves_the_modulus_beyond_tolerance() {
        let sc = cases::find("static.three_radii_hcp_6x8_per_pair_laws").unwrap().unwrap();
        let (case, _) = NeutralCase::of(&sc).unwrap();
        let modulus = |v: Variant| {
            neutral_rows(&case, v).unwrap().into_iter().find(|r| r.quantity == "apparent_modulus_pa").unwrap().value
        };
        let (right, swapped) = (modulus(Variant::Correct), modulus(Variant::Wrong(Mutant::SwapRadii)));
        let error = (swapped - right) / right;
        eprintln!("three radii: modulus {right:e} Pa, radii swapped {swapped:e} Pa, relative error {error:+.3e}");
        assert!((right / case.expected.apparent_modulus_pa - 1.0).abs() < 1e-10);
        assert!(error.abs() > 100.0 * cases::STATIC_REL, "{error}");
    }
}
