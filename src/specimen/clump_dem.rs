//! Rigid clumps of pebbles for the grain-size expansion: the contact model of the clump
//! relaxation, stepped with the rigid-body kick/drift, local damping and cell grid of
//! [`crate::dynamics`] ([`RigidState`], [`crate::dynamics::local_damping`], [`CellGrid`]).
//!
//! - **Bodies.** A clump is a rigid body whose mass, centroid and polar moment come from the
//!   aggregate's *outline* (exact polygon integrals, [`super::templates::Template`]), not from its
//!   pebbles: pebbles overlap, and summing their discs would count the overlaps twice and miss the
//!   parts of the outline they leave uncovered. The pebbles only carry contacts. Size `L`
//!   (breadth × current scale): mass `ρ·t·A₁·L²`, moment `ρ·t·J₁·L⁴`.
//! - **Contacts.** Pebble–pebble between different clumps: linear normal spring
//!   `F = k_n·δ` (δ the overlap), frictionless (friction is not modelled: the expansion only has to
//!   remove overlaps). Pebble–container: a rigid circular wall, `F = k_wall·δ` inward. Both are the
//!   pebble penalty of [`crate::contact::pebble`].
//! - **Broad phase.** A uniform cell grid over the clumps' bounding circles; each is entered in
//!   every cell its bounding box touches, and a pair is tested only in the one cell holding the
//!   lower-left corner of the intersection of their boxes (so once). For two clumps whose bounding
//!   circles overlap, only the pebbles of each that reach into the other's circle are paired. No
//!   pair loop over all clumps or pebbles.
//! - **Integration.** Kick–drift–kick leapfrog (velocity Verlet) with local (Cundall) damping per
//!   degree of freedom `F·(1 − α·sign(F·v))` ([`RigidState::kick`], [`RigidState::drift`]); time step `dt = safety·min √(m_eff/k_n)`, with
//!   `m_eff = min(m, J/r_b²)` (`r_b` the clump's bounding radius). Fixed loop orders: same input →
//!   same bits.

use serde::{Deserialize, Serialize};

use super::templates::{Pebble, Template};
use crate::contact::{pebble_container, pebble_pair};
pub use crate::dynamics::CellGrid;
use crate::dynamics::RigidState;
use crate::error::{Error, Result, check_positive, check_range};
use crate::portable;

/// Parameters of the clump DEM.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClumpDemParams {
    /// Aggregate density, kg/m³ (default 2650).
    pub density_kg_per_m3: f64,
    /// Out-of-plane thickness, m (default 0.063).
    pub thickness_m: f64,
    /// Pebble–pebble normal stiffness, N/m (default 7.23e8, Table 2's aggregate `k_n`).
    pub kn_n_per_m: f64,
    /// Pebble–container normal stiffness, N/m (default = `kn_n_per_m`).
    pub wall_kn_n_per_m: f64,
    /// Local damping coefficient α (default 0.7, the paper's).
    pub damping: f64,
    /// Time-step safety factor on `√(m_eff/k_n)` (default 0.2).
    pub dt_safety: f64,
    /// Container centre, m.
    pub container_centre_m: [f64; 2],
    /// Container radius, m.
    pub container_radius_m: f64,
}

impl Default for ClumpDemParams {
    fn default() -> Self {
        ClumpDemParams {
            density_kg_per_m3: 2650.0,
            thickness_m: 0.063,
            kn_n_per_m: 7.23e8,
            wall_kn_n_per_m: 7.23e8,
            damping: 0.7,
            dt_safety: 0.15,
            container_centre_m: [0.05, 0.05],
            container_radius_m: 0.05,
        }
    }
}

impl ClumpDemParams {
    /// Validate; errors name `clump_dem.*`.
    pub fn check(&self) -> Result<()> {
        check_positive("clump_dem.density_kg_per_m3", self.density_kg_per_m3)?;
        check_positive("clump_dem.thickness_m", self.thickness_m)?;
        check_positive("clump_dem.kn_n_per_m", self.kn_n_per_m)?;
        check_positive("clump_dem.wall_kn_n_per_m", self.wall_kn_n_per_m)?;
        check_range("clump_dem.damping", self.damping, 0.0, 0.99)?;
        check_range("clump_dem.dt_safety", self.dt_safety, 1e-4, 0.5)?;
        check_positive("clump_dem.container_radius_m", self.container_radius_m)?;
        Ok(())
    }
}

/// A rigid clump: shape (unit template), full-size breadth and state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidClump {
    /// Template id.
    pub template: u32,
    /// Size class index.
    pub class: u32,
    /// Breadth at full size (scale 1), m.
    pub breadth_m: f64,
    /// Pebbles in the unit template frame (breadth 1, centroid at the origin).
    pub pebbles: Vec<Pebble>,
    /// Unit-outline area (breadth 1).
    pub unit_area: f64,
    /// Unit-outline polar moment about the centroid (breadth 1).
    pub unit_polar_moment: f64,
    /// Unit bounding radius of the pebbles about the centroid.
    pub unit_bounding_radius: f64,
    /// Centroid, orientation and their rates.
    pub body: RigidState,
}

impl RigidClump {
    /// A clump of `template` at rest, with `pebbles` (unit frame).
    pub fn new(
        template: &Template,
        pebbles: Vec<Pebble>,
        class: u32,
        breadth_m: f64,
        pos_m: [f64; 2],
        angle_rad: f64,
    ) -> Self {
        let unit_bounding_radius = pebbles.iter().map(|p| (p.x * p.x + p.y * p.y).sqrt() + p.r).fold(0.0, f64::max);
        RigidClump {
            template: template.id,
            class,
            breadth_m,
            pebbles,
            unit_area: template.area,
            unit_polar_moment: template.polar_moment,
            unit_bounding_radius,
            body: RigidState::at_rest(pos_m, angle_rad),
        }
    }

    /// Mass at `scale`, kg.
    pub fn mass_kg(&self, p: &ClumpDemParams, scale: f64) -> f64 {
        p.density_kg_per_m3 * p.thickness_m * self.unit_area * (self.breadth_m * scale).powi(2)
    }

    /// Polar moment of inertia about the centroid at `scale`, kg·m².
    pub fn inertia_kg_m2(&self, p: &ClumpDemParams, scale: f64) -> f64 {
        p.density_kg_per_m3 * p.thickness_m * self.unit_polar_moment * portable::powi(self.breadth_m * scale, 4)
    }

    /// Equivalent radius `√(A/π)` of the outline at `scale`, m: the size the overlap ratio is
    /// measured against.
    pub fn equivalent_radius_m(&self, scale: f64) -> f64 {
        (self.unit_area / std::f64::consts::PI).sqrt() * self.breadth_m * scale
    }

    /// World position and radius of pebble `k` at `scale`.
    #[inline]
    pub fn world_pebble(&self, k: usize, scale: f64) -> Pebble {
        let l = self.breadth_m * scale;
        let (s, c) = portable::sin_cos(self.body.angle_rad);
        let q = self.pebbles[k];
        let p = self.body.pos_m;
        Pebble { x: p[0] + l * (c * q.x - s * q.y), y: p[1] + l * (s * q.x + c * q.y), r: l * q.r }
    }
}

/// What one force evaluation saw.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ContactStats {
    /// Pebble–pebble contacts (overlapping pairs of different clumps).
    pub contacts: u32,
    /// Pebble–wall contacts.
    pub wall_contacts: u32,
    /// Largest exact overlap ratio `δ / min(R_a, R_b)` over the pebble contacts, with `R` the
    /// equivalent radius `√(A/π)` of the clump's outline (wall: the clump's own `R`).
    pub max_overlap_ratio: f64,
    /// Largest contact force, N (the paper's "leading contact force").
    pub max_force_n: f64,
    /// Pairs given to the narrow phase.
    pub pair_tests: u64,
}

/// The clump system: clumps, parameters, current scale and workspace.
#[derive(Debug, Clone)]
pub struct ClumpDem {
    /// Clumps.
    pub clumps: Vec<RigidClump>,
    /// Parameters.
    pub params: ClumpDemParams,
    /// Current size scale (0.7 → 1 during the expansion).
    pub scale: f64,
    /// Steps taken so far.
    pub steps: u64,
    /// Time step, s (recomputed when the scale changes).
    pub dt_s: f64,
    force: Vec<[f64; 3]>,
    pebbles: Vec<Pebble>,
    owner: Vec<u32>,
    grid: CellGrid,
    forces_valid: bool,
    /// Equivalent radius `√(A/π)` of each clump at the current scale, m.
    req: Vec<f64>,
    bounds: Vec<Pebble>,
    first: Vec<u32>,
    near_a: Vec<u32>,
    near_b: Vec<u32>,
}

impl ClumpDem {
    /// A system of `clumps` at `scale`.
    pub fn new(clumps: Vec<RigidClump>, params: ClumpDemParams, scale: f64) -> Result<Self> {
        params.check()?;
        check_range("clump_dem.scale", scale, 1e-3, 10.0)?;
        if clumps.iter().any(|c| c.pebbles.is_empty()) {
            return Err(Error::Invalid("a clump without pebbles: raise pebbles.max_pebbles".into()));
        }
        let mut s = ClumpDem {
            clumps,
            params,
            scale,
            steps: 0,
            dt_s: 0.0,
            force: Vec::new(),
            pebbles: Vec::new(),
            owner: Vec::new(),
            grid: CellGrid::default(),
            forces_valid: false,
            req: Vec::new(),
            bounds: Vec::new(),
            first: Vec::new(),
            near_a: Vec::new(),
            near_b: Vec::new(),
        };
        s.set_scale(scale);
        Ok(s)
    }

    /// Change the size scale (masses and inertias follow); recomputes the time step.
    pub fn set_scale(&mut self, scale: f64) {
        self.scale = scale;
        let p = self.params;
        self.req = self.clumps.iter().map(|c| c.equivalent_radius_m(scale)).collect();
        let mut dt = f64::INFINITY;
        for c in &self.clumps {
            let m = c.mass_kg(&p, scale);
            let rb = c.unit_bounding_radius * c.breadth_m * scale;
            let m_eff = m.min(c.inertia_kg_m2(&p, scale) / (rb * rb));
            dt = dt.min((m_eff / p.kn_n_per_m.max(p.wall_kn_n_per_m)).sqrt());
        }
        self.dt_s = if dt.is_finite() { p.dt_safety * dt } else { 1.0 };
        // grid cell ≈ twice the median clump bounding radius, at most 512 cells a side
        let mut radii: Vec<f64> = self.clumps.iter().map(|c| c.unit_bounding_radius * c.breadth_m * scale).collect();
        radii.sort_by(f64::total_cmp);
        let side = 2.0 * p.container_radius_m * 1.02;
        let median = radii.get(radii.len() / 2).copied().unwrap_or(side);
        let cell = (2.0 * median).max(side / 512.0);
        let n = ((side / cell).ceil() as usize).max(1);
        let c0 = p.container_centre_m;
        let r = 1.01 * p.container_radius_m;
        self.grid = CellGrid::new([c0[0] - r, c0[1] - r], cell, n);
        self.forces_valid = false;
    }

    /// World pebbles of every clump at the current state, and their owner clump.
    pub fn world_pebbles(&self) -> (Vec<Pebble>, Vec<u32>) {
        let mut peb = Vec::new();
        let mut own = Vec::new();
        for (ci, c) in self.clumps.iter().enumerate() {
            for k in 0..c.pebbles.len() {
                peb.push(c.world_pebble(k, self.scale));
                own.push(ci as u32);
            }
        }
        (peb, own)
    }

    /// Evaluate contact forces at the current positions into the workspace.
    pub fn compute_forces(&mut self, external: &[[f64; 3]]) -> ContactStats {
        let (peb, own) = self.world_pebbles();
        self.pebbles = peb;
        self.owner = own;
        // broad phase on the clumps' bounding circles
        self.bounds.clear();
        self.first.clear();
        let mut offset = 0u32;
        for c in &self.clumps {
            self.first.push(offset);
            offset += c.pebbles.len() as u32;
            let r = c.unit_bounding_radius * c.breadth_m * self.scale;
            self.bounds.push(Pebble { x: c.body.pos_m[0], y: c.body.pos_m[1], r });
        }
        self.first.push(offset);
        self.grid.build(&self.bounds, |b| [b.x, b.y, b.r]);
        self.force.clear();
        self.force.resize(self.clumps.len(), [0.0; 3]);
        for (f, e) in self.force.iter_mut().zip(external) {
            *f = *e;
        }
        let p = self.params;
        let mut st = ContactStats::default();
        let (pebbles, clumps, force, req, bounds, first) =
            (&self.pebbles, &self.clumps, &mut self.force, &self.req, &self.bounds, &self.first);
        let (near_a, near_b) = (&mut self.near_a, &mut self.near_b);
        let mut pair_tests = 0u64;
        let touches = |q: &Pebble, c: &Pebble| (q.x - c.x).powi(2) + (q.y - c.y).powi(2) < (q.r + c.r).powi(2);
        self.grid.for_each_pair(|ca, cb| {
            let (ca, cb) = (ca as usize, cb as usize);
            if !touches(&bounds[ca], &bounds[cb]) {
                return;
            }
            // narrow phase: only the pebbles of each clump that reach into the other's bound
            near_a.clear();
            near_a.extend((first[ca]..first[ca + 1]).filter(|&k| touches(&pebbles[k as usize], &bounds[cb])));
            near_b.clear();
            near_b.extend((first[cb]..first[cb + 1]).filter(|&k| touches(&pebbles[k as usize], &bounds[ca])));
            for &a in near_a.iter() {
                for &b in near_b.iter() {
                    pair_tests += 1;
                    let (pa, pb) = (pebbles[a as usize], pebbles[b as usize]);
                    let Some(push) = pebble_pair([pa.x, pa.y, pa.r], [pb.x, pb.y, pb.r], p.kn_n_per_m) else {
                        continue;
                    };
                    let (overlap, fmag) = (push.overlap_m, push.force_n);
                    // on a: −F·n; on b: +F·n; torques about each centroid
                    let [fx, fy] = push.on_first_n;
                    let (ra, rb) = (clumps[ca].body.pos_m, clumps[cb].body.pos_m);
                    force[ca][0] += fx;
                    force[ca][1] += fy;
                    force[ca][2] += (pa.x - ra[0]) * fy - (pa.y - ra[1]) * fx;
                    force[cb][0] -= fx;
                    force[cb][1] -= fy;
                    force[cb][2] -= (pb.x - rb[0]) * fy - (pb.y - rb[1]) * fx;
                    st.contacts += 1;
                    st.max_overlap_ratio = st.max_overlap_ratio.max(overlap / req[ca].min(req[cb]));
                    st.max_force_n = st.max_force_n.max(fmag);
                }
            }
        });
        st.pair_tests = pair_tests;
        let (cx, cy, rc) = (p.container_centre_m[0], p.container_centre_m[1], p.container_radius_m);
        for (k, q) in self.pebbles.iter().enumerate() {
            if let Some(push) = pebble_container([q.x, q.y, q.r], [cx, cy], rc, p.wall_kn_n_per_m) {
                let c = self.owner[k] as usize;
                let (overlap, fmag) = (push.overlap_m, push.force_n);
                let [fx, fy] = push.on_first_n;
                let r0 = self.clumps[c].body.pos_m;
                self.force[c][0] += fx;
                self.force[c][1] += fy;
                self.force[c][2] += (q.x - r0[0]) * fy - (q.y - r0[1]) * fx;
                st.wall_contacts += 1;
                st.max_overlap_ratio = st.max_overlap_ratio.max(overlap / self.req[c]);
                st.max_force_n = st.max_force_n.max(fmag);
            }
        }
        self.forces_valid = true;
        st
    }

    fn kick(&mut self, half_dt: f64) {
        let (p, s) = (self.params, self.scale);
        for (c, f) in self.clumps.iter_mut().zip(&self.force) {
            let (m, j) = (c.mass_kg(&p, s), c.inertia_kg_m2(&p, s));
            c.body.kick(*f, m, j, half_dt, p.damping);
        }
    }

    /// One kick–drift–kick step with `external` force and torque per clump (`[fx, fy, τ]`, N, N·m;
    /// empty = none). Returns what the new positions' force evaluation saw.
    pub fn step(&mut self, external: &[[f64; 3]]) -> ContactStats {
        if !self.forces_valid {
            self.compute_forces(external);
        }
        let dt = self.dt_s;
        self.kick(0.5 * dt);
        for c in &mut self.clumps {
            c.body.drift(dt);
        }
        let st = self.compute_forces(external);
        self.kick(0.5 * dt);
        self.steps += 1;
        st
    }

    /// Smallest clump equivalent radius at the current scale, m: the one reference size the
    /// paper's single-number overlap estimate can use (it does not know which clumps touch).
    pub fn smallest_equivalent_radius_m(&self) -> f64 {
        self.req.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Run until the exact maximum overlap ratio is below `target` (checked after every step).
    pub fn relax(&mut self, target: f64, max_steps: u64) -> Result<Relaxation> {
        let start = self.steps;
        let mut st = self.compute_forces(&[]);
        let first = st;
        let (mut best, mut best_step) = (st.max_overlap_ratio, self.steps);
        while st.max_overlap_ratio >= target {
            if st.max_overlap_ratio < 0.99 * best {
                (best, best_step) = (st.max_overlap_ratio, self.steps);
            }
            if self.steps - best_step >= STALL_STEPS {
                return Err(Error::Unstable {
                    step: self.steps,
                    quantity: format!(
                        "max overlap ratio stuck at {:.3e} (no 1% improvement in {STALL_STEPS} steps)",
                        st.max_overlap_ratio
                    ),
                    cause: "the clumps are jammed: the coarse aggregate is too dense for the container — lower the \
                            coarse fractions or raise the cut-off sieve"
                        .into(),
                });
            }
            if self.steps - start >= max_steps {
                return Err(Error::Unstable {
                    step: self.steps,
                    quantity: format!("max overlap ratio still {:.3e} after {max_steps} steps", st.max_overlap_ratio),
                    cause:
                        "the clumps cannot separate: the gradation is too dense for the container — lower the coarse \
                            content or raise expansion.max_steps"
                            .into(),
                });
            }
            st = self.step(&[]);
            let bad = self.clumps.iter().any(|c| !(c.body.pos_m[0].is_finite() && c.body.angle_rad.is_finite()));
            if bad || st.max_overlap_ratio > 0.5 {
                return Err(Error::Unstable {
                    step: self.steps,
                    quantity: format!("max overlap ratio {:.3e}", st.max_overlap_ratio),
                    cause: "time step too large for the clump stiffness: lower clump_dem.dt_safety".into(),
                });
            }
        }
        let r_ref = self.smallest_equivalent_radius_m();
        Ok(Relaxation {
            steps: self.steps - start,
            initial_max_overlap_ratio: first.max_overlap_ratio,
            max_overlap_ratio: st.max_overlap_ratio,
            estimated_max_overlap_ratio: st.max_force_n
                / self.params.kn_n_per_m.min(self.params.wall_kn_n_per_m)
                / r_ref,
            contacts: st.contacts + st.wall_contacts,
        })
    }
}

/// A relaxation whose maximum overlap ratio has not improved by 1% in this many steps is jammed.
pub const STALL_STEPS: u64 = 20_000;

/// The result of one relaxation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Relaxation {
    /// Steps taken.
    pub steps: u64,
    /// Exact maximum overlap ratio before relaxing.
    pub initial_max_overlap_ratio: f64,
    /// Exact maximum overlap ratio at the end (see [`ContactStats::max_overlap_ratio`]).
    pub max_overlap_ratio: f64,
    /// The paper's cheap estimate at the end: leading contact force / `k_n` / smallest clump
    /// equivalent radius.
    pub estimated_max_overlap_ratio: f64,
    /// Contacts at the end.
    pub contacts: u32,
}

/// One step of the grain-size expansion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExpansionRecord {
    /// Step 1…n.
    pub step: u32,
    /// Size scale after this step.
    pub scale: f64,
    /// Its relaxation.
    pub relaxation: Relaxation,
}

/// Expansion schedule and stopping rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExpansionParams {
    /// Initial size scale (default 0.7, the paper's).
    pub initial_scale: f64,
    /// Number of expansion steps (default 10); factor `(1/initial)^(1/steps)` each.
    pub steps: u32,
    /// Relax until the maximum overlap ratio is below this (default 1e-3, the paper's 0.1%).
    pub target_overlap_ratio: f64,
    /// Most DEM steps per relaxation.
    pub max_steps: u64,
}

impl Default for ExpansionParams {
    fn default() -> Self {
        ExpansionParams { initial_scale: 0.7, steps: 10, target_overlap_ratio: 1e-3, max_steps: 1_000_000 }
    }
}

impl ExpansionParams {
    /// The per-step factor `(1/initial)^(1/steps)` (≈ 1.03631121 for 0.7 and 10).
    pub fn factor(&self) -> f64 {
        portable::powf(1.0 / self.initial_scale, 1.0 / self.steps as f64)
    }
}

/// Grow the clumps from `initial_scale` to 1 in `steps` steps, relaxing after each; the last step
/// lands on exactly 1. `observe` sees each record as it is made.
pub fn expand(
    dem: &mut ClumpDem,
    params: &ExpansionParams,
    mut observe: impl FnMut(&ExpansionRecord),
) -> Result<Vec<ExpansionRecord>> {
    check_range("expansion.initial_scale", params.initial_scale, 0.1, 1.0)?;
    check_range("expansion.target_overlap_ratio", params.target_overlap_ratio, 1e-9, 0.5)?;
    if params.steps == 0 || params.steps > 1000 {
        return Err(Error::OutOfRange {
            field: "expansion.steps".into(),
            value: params.steps as f64,
            allowed: "1 ≤ steps ≤ 1000".into(),
        });
    }
    let f = params.factor();
    let mut out = Vec::new();
    for k in 1..=params.steps {
        let scale = if k == params.steps { 1.0 } else { params.initial_scale * portable::powi(f, k as i32) };
        dem.set_scale(scale);
        let relaxation = dem.relax(params.target_overlap_ratio, params.max_steps)?;
        let rec = ExpansionRecord { step: k, scale, relaxation };
        observe(&rec);
        out.push(rec);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::specimen::templates::{FourierSpec, Template};

    fn square_template() -> Template {
        let fs = FourierSpec { d2: 0.0, d3: 0.0, d8: 0.0, alpha: -2.0, beta: -2.0 };
        Template::from_outline(0, fs, &[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]])
    }

    fn lone(pos: [f64; 2]) -> ClumpDem {
        let t = square_template();
        let pebbles = vec![Pebble { x: -0.5, y: 0.0, r: 0.5 }, Pebble { x: 0.5, y: 0.0, r: 0.5 }];
        let c = RigidClump::new(&t, pebbles, 0, 0.01, pos, 0.0);
        let params = ClumpDemParams { container_radius_m: 10.0, container_centre_m: [0.0, 0.0], ..Default::default() };
        ClumpDem::new(vec![c], params, 1.0).unwrap()
    }

    #[test]
    fn mass_and_inertia_of_a_rectangle() {
        // 2 × 1 template scaled to breadth 1 cm: a 2 cm × 1 cm plate, t = 0.063 m, ρ = 2650
        let d = lone([0.0, 0.0]);
        let c = &d.clumps[0];
        let m = 2650.0 * 0.063 * 0.02 * 0.01;
        assert!((c.mass_kg(&d.params, 1.0) / m - 1.0).abs() < 1e-12);
        let j = m * (0.02f64.powi(2) + 0.01f64.powi(2)) / 12.0;
        assert!((c.inertia_kg_m2(&d.params, 1.0) / j - 1.0).abs() < 1e-12);
        // scaling: mass ∝ s², inertia ∝ s⁴
        assert!((c.mass_kg(&d.params, 0.7) / (m * 0.49) - 1.0).abs() < 1e-12);
        assert!((c.inertia_kg_m2(&d.params, 0.7) / (j * 0.7f64.powi(4)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn lone_clump_under_constant_force_and_torque_moves_rigidly() {
        // No damping: x = x0 + F t²/(2m), θ = τ t²/(2J) — velocity Verlet is exact for constant
        // acceleration, so only rounding remains (tolerance 1e-9 relative over 1000 steps).
        let mut d = lone([0.0, 0.0]);
        d.params.damping = 0.0;
        let (m, j) = (d.clumps[0].mass_kg(&d.params, 1.0), d.clumps[0].inertia_kg_m2(&d.params, 1.0));
        let ext = [[3.0, -2.0, 20.0]];
        let n = 1000;
        let p0 = d.clumps[0].world_pebble(0, 1.0);
        for _ in 0..n {
            d.step(&ext);
        }
        let t = n as f64 * d.dt_s;
        let c = &d.clumps[0];
        let (xe, ye, th) = (3.0 * t * t / (2.0 * m), -2.0 * t * t / (2.0 * m), 20.0 * t * t / (2.0 * j));
        assert!(
            (c.body.pos_m[0] / xe - 1.0).abs() < 1e-9 && (c.body.pos_m[1] / ye - 1.0).abs() < 1e-9,
            "{:?}",
            c.body.pos_m
        );
        assert!((c.body.angle_rad / th - 1.0).abs() < 1e-9, "{} vs {th}", c.body.angle_rad);
        assert!(th > 0.1, "the test should rotate noticeably: θ = {th}");
        // the pebbles moved with the body: pebble 0 is at pos + R(θ)·(−0.5 cm, 0)
        let p = c.world_pebble(0, 1.0);
        let expect =
            [c.body.pos_m[0] - 0.005 * c.body.angle_rad.cos(), c.body.pos_m[1] - 0.005 * c.body.angle_rad.sin()];
        assert!((p.x - expect[0]).abs() < 1e-15 && (p.y - expect[1]).abs() < 1e-15);
        assert!((p.r - p0.r).abs() < 1e-18);
    }

    #[test]
    fn local_damping_scales_the_driving_force_by_one_minus_alpha() {
        // Moving along the force from v0 > 0: F_d = −α|F|sign(v) gives a = (1 − α)F/m, exactly.
        let mut d = lone([0.0, 0.0]);
        let m = d.clumps[0].mass_kg(&d.params, 1.0);
        d.clumps[0].body.vel_m_per_s = [1e-3, 0.0];
        let n = 500;
        for _ in 0..n {
            d.step(&[[2.0, 0.0, 0.0]]);
        }
        let t = n as f64 * d.dt_s;
        let xe = 1e-3 * t + 0.5 * (1.0 - 0.7) * 2.0 / m * t * t;
        assert!((d.clumps[0].body.pos_m[0] / xe - 1.0).abs() < 1e-9);
    }

    #[test]
    fn two_clumps_push_apart_conserving_momentum() {
        // Undamped, overlapping pair: contact forces are equal and opposite, so total momentum
        // stays zero to rounding (1e-12 of the largest single momentum).
        let t = square_template();
        let peb = vec![Pebble { x: 0.0, y: 0.0, r: 0.5 }];
        let a = RigidClump::new(&t, peb.clone(), 0, 0.01, [0.0, 0.0], 0.0);
        let b = RigidClump::new(&t, peb, 0, 0.01, [0.009, 0.001], 0.3);
        let params = ClumpDemParams {
            container_radius_m: 1.0,
            container_centre_m: [0.0, 0.0],
            damping: 0.0,
            ..Default::default()
        };
        let mut d = ClumpDem::new(vec![a, b], params, 1.0).unwrap();
        let m = d.clumps[0].mass_kg(&params, 1.0);
        for _ in 0..200 {
            d.step(&[]);
        }
        let (va, vb) = (d.clumps[0].body.vel_m_per_s, d.clumps[1].body.vel_m_per_s);
        assert!(va[0] < 0.0 && vb[0] > 0.0);
        assert!(((va[0] + vb[0]) * m).abs() < 1e-12 * (va[0] * m).abs());
        assert!(((va[1] + vb[1]) * m).abs() < 1e-12 * (va[0] * m).abs());
        let st = d.compute_forces(&[]);
        assert_eq!(st.contacts, 0, "they separated");
    }

    #[test]
    fn cell_grid_finds_every_overlapping_pair_once() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let peb: Vec<Pebble> = (0..300)
            .map(|_| Pebble {
                x: rng.random_range(0.0..1.0),
                y: rng.random_range(0.0..1.0),
                r: rng.random_range(0.001..0.08),
            })
            .collect();
        let mut g = CellGrid::new([0.0, 0.0], 0.03, 34);
        g.build(&peb, |p| [p.x, p.y, p.r]);
        let mut found = Vec::new();
        g.for_each_pair(|a, b| {
            let (p, q) = (peb[a as usize], peb[b as usize]);
            if (p.x - q.x).powi(2) + (p.y - q.y).powi(2) < (p.r + q.r).powi(2) {
                found.push((a, b));
            }
        });
        let mut brute = Vec::new();
        for a in 0..peb.len() {
            for b in a + 1..peb.len() {
                let (p, q) = (peb[a], peb[b]);
                if (p.x - q.x).powi(2) + (p.y - q.y).powi(2) < (p.r + q.r).powi(2) {
                    brute.push((a as u32, b as u32));
                }
            }
        }
        found.sort_unstable();
        let n = found.len();
        found.dedup();
        assert_eq!(n, found.len(), "a pair was reported twice");
        assert_eq!(found, brute);
    }
}
