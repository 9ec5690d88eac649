//! Sequentially linear analysis (documented in the [`statics`](crate::statics) module docs).

use std::time::Instant;

use faer::Side;
use faer::prelude::*;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{Pair, SparseColMat, SymbolicSparseColMat};
use serde::Serialize;

use super::assemble::{contact_dofs, contact_frames, contact_rows, number_dofs};
use crate::contact::wall_gap;
use crate::contact::{BondCheck, ball_ball};
use crate::error::{Error, Result};
use crate::model::{Model, WallContact};

/// When the path stops.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PathStop {
    /// At the first bond break (the elastic twin check).
    FirstBreak,
    /// Once a bond has broken and the load has fallen below this fraction of its peak.
    PostPeak(f64),
}

/// What the path solver is asked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathSpec {
    /// Displacement of each wall per unit `δ`, m/m (in the model's wall order).
    pub wall_direction: Vec<[f64; 2]>,
    /// Walls whose summed force is the load.
    pub gauge_walls: Vec<u32>,
    /// Direction the load is read along: `P = −Σ F_w·d` (positive when the specimen resists).
    pub gauge_direction: [f64; 2],
    /// Balls within this gap of a wall at the start are its candidate contacts, m.
    pub candidate_gap_m: f64,
    /// When to stop.
    pub stop: PathStop,
    /// Stop at this displacement, m.
    pub max_displacement_m: f64,
    /// Stop after this many events.
    pub max_events: u64,
}

/// What happened at a point of the path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PathEvent {
    /// The start (δ = 0).
    Start,
    /// A wall contact closed.
    WallClose,
    /// A wall contact opened.
    WallOpen,
    /// A bond broke in tension.
    TensileBreak,
    /// A bond broke in shear.
    ShearBreak,
    /// A broken ball–ball contact closed again.
    ContactClose,
    /// A broken ball–ball contact opened.
    ContactOpen,
    /// The displacement limit or the event budget was reached.
    End,
}

/// One point of the path: the state just after the event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathPoint {
    /// Event index (0 = start).
    pub index: u64,
    /// Wall displacement parameter `δ`, m.
    pub delta_m: f64,
    /// Load just before the event (the end of the linear segment), N.
    pub load_before_n: f64,
    /// Load after the event and the re-solve, N.
    pub load_n: f64,
    /// The event.
    pub event: PathEvent,
    /// The contact concerned: a model contact index for bond and ball-contact events, a
    /// candidate index for wall events.
    pub item: u32,
    /// Closed wall contacts after the event.
    pub wall_contacts_closed: u32,
    /// Bonds broken so far.
    pub bonds_broken: u32,
}

/// A bond break on the path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathBreak {
    /// Event index.
    pub index: u64,
    /// Model contact index.
    pub contact: u32,
    /// Tensile or shear.
    pub mode: BondCheck,
    /// `δ`, m.
    pub delta_m: f64,
    /// Load at the break (before the re-solve), N.
    pub load_n: f64,
    /// Normal force at the break, N (tension positive).
    pub fn_n: f64,
    /// Shear force at the break, N.
    pub fs_n: f64,
}

/// Why the path ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PathEnd {
    /// The first bond broke.
    FirstBreak,
    /// The load fell below the post-peak fraction.
    PostPeak,
    /// The displacement limit.
    DisplacementLimit,
    /// The event budget.
    MaxEvents,
    /// No further event exists (every force is constant or falls with `δ`) and the displacement
    /// limit is infinite.
    NoEvent,
}

/// The path and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathResult {
    /// Every event.
    pub points: Vec<PathPoint>,
    /// Every bond break.
    pub breaks: Vec<PathBreak>,
    /// Why it ended.
    pub end: PathEnd,
    /// Largest load, N, and its `δ`, m.
    pub peak_load_n: f64,
    /// See `peak_load_n`.
    pub peak_delta_m: f64,
    /// Tangent stiffness `dP/dδ` of the segment ending at the first break (or the last one), N/m.
    pub tangent_stiffness_n_per_m: f64,
    /// Contact forces at the end (model order): normal, N.
    pub contact_fn_n: Vec<f64>,
    /// Shear, N.
    pub contact_fs_n: Vec<f64>,
    /// Bond intact at the end.
    pub bonded: Vec<bool>,
    /// Largest support reaction over the path divided by the load at that point.
    pub max_pin_reaction_over_load: f64,
    /// Largest support reaction at the end divided by the load there.
    pub end_pin_reaction_over_load: f64,
    /// Candidate wall contacts `(wall, ball)`.
    pub candidates: Vec<(u32, u32)>,
    /// Unknowns.
    pub dofs: usize,
    /// Numeric factorisations.
    pub factorisations: u64,
    /// Seconds spent (machine-dependent).
    pub seconds: f64,
}

struct Candidate {
    wall: u32,
    ball: u32,
    normal: [f64; 2],
    gap0_m: f64,
    kn: f64,
    /// `d_w·n`: gap change per unit δ from the wall's motion.
    wall_rate: f64,
    /// One of the model's bilateral wall contacts: always closed.
    bilateral: bool,
}

/// The affine state of every contact for one status configuration.
struct Affine {
    /// Ball–ball: `(F_n, F_s)` at δ = 0 and per unit δ.
    fn0: Vec<f64>,
    fn1: Vec<f64>,
    fs0: Vec<f64>,
    fs1: Vec<f64>,
    /// Ball–ball gap (broken contacts), at 0 and per unit δ.
    g0: Vec<f64>,
    g1: Vec<f64>,
    /// Candidates: gap at 0 and per unit δ.
    w0: Vec<f64>,
    w1: Vec<f64>,
    /// Load at 0 and per unit δ.
    p0: f64,
    p1: f64,
    /// Support reactions `[x, y]` of the fixed balls, at 0 and per unit δ.
    r0: Vec<[f64; 2]>,
    r1: Vec<[f64; 2]>,
}

/// Run the sequentially linear analysis of `model` (see the [`statics`](crate::statics) module docs).
#[allow(clippy::needless_range_loop)] // the statuses, forces and candidates are parallel arrays
pub fn sequentially_linear(model: &Model, spec: &PathSpec) -> Result<PathResult> {
    let started = Instant::now();
    if spec.wall_direction.len() != model.walls.len() {
        return Err(Error::Invalid(format!(
            "path: {} wall directions for {} walls",
            spec.wall_direction.len(),
            model.walls.len()
        )));
    }
    let nb = model.balls.len();
    let b = &model.balls;
    let rotation = model.needs_rotation();
    let per_ball = if rotation { 3 } else { 2 };
    let mut dof_index = vec![0usize; nb * per_ball];
    if rotation {
        for p in super::gear_mode_pins(nb, model.contacts.iter().map(|c| (c.i, c.j))) {
            dof_index[p as usize * 3 + 2] = usize::MAX;
        }
    }
    let n = number_dofs(model, &mut dof_index, per_ball, rotation)?;
    let frames = contact_frames(model)?;
    let rows: Vec<([f64; 6], [f64; 6])> = frames.iter().map(|&(nr, t)| contact_rows(nr, t)).collect();
    let map = |k: usize| dof_index[k];
    let cdofs: Vec<[usize; 6]> =
        model.contacts.iter().map(|c| contact_dofs(c.i as usize, c.j as usize, per_ball, &map)).collect();
    let gap_ij: Vec<f64> = model
        .contacts
        .iter()
        .map(|c| {
            let (i, j) = (c.i as usize, c.j as usize);
            ball_ball(b.x_m[i], b.y_m[i], b.radius_m[i], b.x_m[j], b.y_m[j], b.radius_m[j]).map_or(0.0, |k| k.gap_m)
        })
        .collect();
    // candidate wall contacts
    let mut cands: Vec<Candidate> = Vec::new();
    for (w, wall) in model.walls.iter().enumerate() {
        let d = spec.wall_direction[w];
        for k in 0..nb {
            let (g, nrm) = wall_gap([b.x_m[k], b.y_m[k]], b.radius_m[k], wall.point_m, wall.normal, wall.segment_m);
            let bilateral = model
                .wall_contacts
                .binary_search(&WallContact { wall: w as u32, ball: k as u32, bilateral: true })
                .is_ok();
            if g < spec.candidate_gap_m || bilateral {
                cands.push(Candidate {
                    wall: w as u32,
                    ball: k as u32,
                    normal: nrm,
                    gap0_m: g,
                    kn: wall.kn_n_per_m,
                    wall_rate: -(d[0] * nrm[0] + d[1] * nrm[1]),
                    bilateral,
                });
            }
        }
    }
    let is_gauge: Vec<bool> = (0..model.walls.len()).map(|w| spec.gauge_walls.contains(&(w as u32))).collect();
    // the pattern: every contact and candidate (lower triangle)
    let mut pairs: Vec<Pair<usize, usize>> = Vec::new();
    for d in &cdofs {
        for a in 0..6 {
            for c in 0..6 {
                if d[a] != usize::MAX && d[c] != usize::MAX && d[c] <= d[a] {
                    pairs.push(Pair { row: d[a], col: d[c] });
                }
            }
        }
    }
    let cand_dofs: Vec<[usize; 2]> = cands
        .iter()
        .map(|c| [dof_index[c.ball as usize * per_ball], dof_index[c.ball as usize * per_ball + 1]])
        .collect();
    for d in &cand_dofs {
        for (a, c) in [(0, 0), (1, 0), (1, 1)] {
            if d[a] != usize::MAX && d[c] != usize::MAX {
                let (r, cc) = (d[a].max(d[c]), d[a].min(d[c]));
                pairs.push(Pair { row: r, col: cc });
            }
        }
    }
    // a tiny spring to ground on every unknown, so that a fragment whose bonds have all broken (a
    // loose ball) leaves the stiffness positive definite: ε·k_n,min with ε = 1e-12, which changes
    // the loaded structure's response by ~1e-12 relative per ball
    for d in 0..n {
        pairs.push(Pair { row: d, col: d });
    }
    let kn_min = model.laws.iter().map(|l| l.kn_n_per_m).fold(f64::INFINITY, f64::min);
    let ground = 1e-12 * if kn_min.is_finite() { kn_min } else { 0.0 };
    let (symbolic, argsort) = SymbolicSparseColMat::<usize>::try_new_from_indices(n, n, &pairs)
        .map_err(|e| Error::Solve(format!("path: pattern: {e:?}")))?;
    let sym_llt = SymbolicLlt::try_new(symbolic.as_ref(), Side::Lower)
        .map_err(|e| Error::Solve(format!("path: symbolic factorisation: {e:?}")))?;
    // statuses
    let mut bonded: Vec<bool> = model.contacts.iter().map(|c| c.bonded).collect();
    let mut closed_ij: Vec<bool> = vec![false; model.contacts.len()];
    let tol_gap = 1e-9 * b.radius_m.iter().copied().fold(f64::INFINITY, f64::min);
    let mut closed_w: Vec<bool> = cands.iter().map(|c| c.bilateral || c.gap0_m <= tol_gap).collect();
    let strengths: Vec<(f64, f64)> = model
        .contacts
        .iter()
        .map(|c| model.laws[c.law as usize].bond.map_or((f64::INFINITY, f64::INFINITY), |s| (s.tensile_n, s.shear_n)))
        .collect();
    let mut vals = vec![0.0; pairs.len()];
    let mut factorisations = 0u64;
    let solve = |bonded: &[bool],
                 closed_ij: &[bool],
                 closed_w: &[bool],
                 vals: &mut Vec<f64>,
                 count: &mut u64|
     -> Result<Affine> {
        // values in the pattern's order
        let mut v = 0usize;
        let mut rhs0 = vec![0.0; n];
        let mut rhs1 = vec![0.0; n];
        for (k, c) in model.contacts.iter().enumerate() {
            let law = &model.laws[c.law as usize];
            let (kn, ks) = if bonded[k] {
                (law.kn_n_per_m, law.ks_n_per_m)
            } else if closed_ij[k] {
                (law.kn_n_per_m, 0.0)
            } else {
                (0.0, 0.0)
            };
            let (bn, bs) = rows[k];
            let d = &cdofs[k];
            for a in 0..6 {
                for cc in 0..6 {
                    if d[a] != usize::MAX && d[cc] != usize::MAX && d[cc] <= d[a] {
                        vals[v] = kn * bn[a] * bn[cc] + ks * bs[a] * bs[cc];
                        v += 1;
                    }
                }
            }
            if !bonded[k] && closed_ij[k] {
                // −k_n·g₀·B_n
                for a in 0..6 {
                    if d[a] != usize::MAX {
                        rhs0[d[a]] -= kn * gap_ij[k] * bn[a];
                    }
                }
            }
        }
        for (m, c) in cands.iter().enumerate() {
            let k = if closed_w[m] { c.kn } else { 0.0 };
            let nr = c.normal;
            let d = cand_dofs[m];
            for (a, cc) in [(0, 0), (1, 0), (1, 1)] {
                if d[a] != usize::MAX && d[cc] != usize::MAX {
                    vals[v] = k * nr[a] * nr[cc];
                    v += 1;
                }
            }
            if closed_w[m] {
                // gap g = g₀ + u·n + δ·rate: rhs = −k(g₀ + δ·rate)·n
                for a in 0..2 {
                    if d[a] != usize::MAX {
                        rhs0[d[a]] -= k * c.gap0_m * nr[a];
                        rhs1[d[a]] -= k * c.wall_rate * nr[a];
                    }
                }
            }
        }
        for val in vals[v..].iter_mut() {
            *val = ground;
        }
        let a = SparseColMat::<usize, f64>::new_from_argsort(symbolic.clone(), &argsort, vals)
            .map_err(|e| Error::Solve(format!("path: values: {e:?}")))?;
        let llt = Llt::try_new_with_symbolic(sym_llt.clone(), a.as_ref(), Side::Lower).map_err(|e| {
            Error::Solve(format!(
                "path: the stiffness is not positive definite ({e:?}): a ball or a cluster is held by nothing \
                 (too few wall contacts closed, or a fragment broken off)"
            ))
        })?;
        *count += 1;
        let s0 = llt.solve(&Col::<f64>::from_fn(n, |k| rhs0[k]));
        let s1 = llt.solve(&Col::<f64>::from_fn(n, |k| rhs1[k]));
        let q = |s: &Col<f64>, ball: usize, k: usize| {
            if k >= per_ball {
                return 0.0;
            }
            let d = dof_index[ball * per_ball + k];
            if d == usize::MAX { 0.0 } else { s[d] }
        };
        let ne = model.contacts.len();
        let mut af = Affine {
            fn0: vec![0.0; ne],
            fn1: vec![0.0; ne],
            fs0: vec![0.0; ne],
            fs1: vec![0.0; ne],
            g0: vec![0.0; ne],
            g1: vec![0.0; ne],
            w0: vec![0.0; cands.len()],
            w1: vec![0.0; cands.len()],
            p0: 0.0,
            p1: 0.0,
            r0: vec![[0.0; 2]; model.fixed.len()],
            r1: vec![[0.0; 2]; model.fixed.len()],
        };
        // force balance on the supported balls: the reaction is minus the springs' net force
        let (mut fx0, mut fx1, mut fy0, mut fy1) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
        for (k, c) in model.contacts.iter().enumerate() {
            let law = &model.laws[c.law as usize];
            let (i, j) = (c.i as usize, c.j as usize);
            let (bn, bs) = rows[k];
            let loc = |s: &Col<f64>| [q(s, i, 0), q(s, i, 1), q(s, j, 0), q(s, j, 1), q(s, i, 2), q(s, j, 2)];
            let (l0, l1) = (loc(&s0), loc(&s1));
            let dot = |r: &[f64; 6], l: &[f64; 6]| r.iter().zip(l).map(|(a, b)| a * b).sum::<f64>();
            let (dn0, dn1, ds0, ds1) = (dot(&bn, &l0), dot(&bn, &l1), dot(&bs, &l0), dot(&bs, &l1));
            af.g0[k] = gap_ij[k] + dn0;
            af.g1[k] = dn1;
            if bonded[k] {
                (af.fn0[k], af.fn1[k]) = (law.kn_n_per_m * dn0, law.kn_n_per_m * dn1);
                (af.fs0[k], af.fs1[k]) = (law.ks_n_per_m * ds0, law.ks_n_per_m * ds1);
            } else if closed_ij[k] {
                (af.fn0[k], af.fn1[k]) = (law.kn_n_per_m * af.g0[k], law.kn_n_per_m * af.g1[k]);
            }
            // force on i is F_n·n + F_s·t (x component)
            let (nr, t) = frames[k];
            fx0[i] += af.fn0[k] * nr[0] + af.fs0[k] * t[0];
            fx1[i] += af.fn1[k] * nr[0] + af.fs1[k] * t[0];
            fx0[j] -= af.fn0[k] * nr[0] + af.fs0[k] * t[0];
            fx1[j] -= af.fn1[k] * nr[0] + af.fs1[k] * t[0];
            fy0[i] += af.fn0[k] * nr[1] + af.fs0[k] * t[1];
            fy1[i] += af.fn1[k] * nr[1] + af.fs1[k] * t[1];
            fy0[j] -= af.fn0[k] * nr[1] + af.fs0[k] * t[1];
            fy1[j] -= af.fn1[k] * nr[1] + af.fs1[k] * t[1];
        }
        for (m, c) in cands.iter().enumerate() {
            let ball = c.ball as usize;
            let un0 = q(&s0, ball, 0) * c.normal[0] + q(&s0, ball, 1) * c.normal[1];
            let un1 = q(&s1, ball, 0) * c.normal[0] + q(&s1, ball, 1) * c.normal[1];
            af.w0[m] = c.gap0_m + un0;
            af.w1[m] = un1 + c.wall_rate;
            if closed_w[m] {
                // force on the wall f·n, f = k·g (≤ 0); on the ball −f·n
                let (f0, f1) = (c.kn * af.w0[m], c.kn * af.w1[m]);
                fx0[ball] -= f0 * c.normal[0];
                fx1[ball] -= f1 * c.normal[0];
                fy0[ball] -= f0 * c.normal[1];
                fy1[ball] -= f1 * c.normal[1];
                if is_gauge[c.wall as usize] {
                    let dd = spec.gauge_direction;
                    let proj = c.normal[0] * dd[0] + c.normal[1] * dd[1];
                    af.p0 -= f0 * proj;
                    af.p1 -= f1 * proj;
                }
            }
        }
        for (k, f) in model.fixed.iter().enumerate() {
            let p = f.ball as usize;
            af.r0[k] = [if f.x { -fx0[p] } else { 0.0 }, if f.y { -fy0[p] } else { 0.0 }];
            af.r1[k] = [if f.x { -fx1[p] } else { 0.0 }, if f.y { -fy1[p] } else { 0.0 }];
        }
        Ok(af)
    };
    // the largest support reaction magnitude at δ, N
    let reaction = |af: &Affine, delta: f64| {
        af.r0
            .iter()
            .zip(&af.r1)
            .map(|(a, b)| ((a[0] + delta * b[0]).powi(2) + (a[1] + delta * b[1]).powi(2)).sqrt())
            .fold(0.0, f64::max)
    };
    let mut af = solve(&bonded, &closed_ij, &closed_w, &mut vals, &mut factorisations)?;
    let mut delta = 0.0f64;
    let closed_count = |c: &[bool]| c.iter().filter(|&&x| x).count() as u32;
    let mut points = vec![PathPoint {
        index: 0,
        delta_m: 0.0,
        load_before_n: 0.0,
        load_n: af.p0,
        event: PathEvent::Start,
        item: 0,
        wall_contacts_closed: closed_count(&closed_w),
        bonds_broken: 0,
    }];
    let mut breaks: Vec<PathBreak> = Vec::new();
    let (mut peak, mut peak_delta) = (af.p0, 0.0);
    let mut tangent = af.p1;
    let mut max_pin = 0.0f64;
    let mut index = 0u64;
    let rel = 1e-12;
    // the most violated status at δ, if any: unilateral statuses first, then overstressed bonds
    let violation = |af: &Affine, delta: f64, bonded: &[bool], closed_ij: &[bool], closed_w: &[bool]| {
        let mut fix: Option<(PathEvent, usize)> = None;
        let mut worst = 0.0;
        for m in 0..cands.len() {
            let g = af.w0[m] + delta * af.w1[m];
            if !closed_w[m] && g < -tol_gap && -g > worst {
                (worst, fix) = (-g, Some((PathEvent::WallClose, m)));
            }
            if closed_w[m] && !cands[m].bilateral && g > tol_gap && g > worst {
                (worst, fix) = (g, Some((PathEvent::WallOpen, m)));
            }
        }
        for k in 0..model.contacts.len() {
            if bonded[k] {
                continue;
            }
            let g = af.g0[k] + delta * af.g1[k];
            if !closed_ij[k] && g < -tol_gap && -g > worst {
                (worst, fix) = (-g, Some((PathEvent::ContactClose, k)));
            }
            if closed_ij[k] && g > tol_gap && g > worst {
                (worst, fix) = (g, Some((PathEvent::ContactOpen, k)));
            }
        }
        if fix.is_some() {
            return fix;
        }
        let mut ratio = 1.0 + rel;
        for k in 0..model.contacts.len() {
            if !bonded[k] {
                continue;
            }
            let (t, s) = strengths[k];
            let fnn = af.fn0[k] + delta * af.fn1[k];
            let fs = af.fs0[k] + delta * af.fs1[k];
            if fnn / t > ratio {
                (ratio, fix) = (fnn / t, Some((PathEvent::TensileBreak, k)));
            }
            if fs.abs() / s > ratio {
                (ratio, fix) = (fs.abs() / s, Some((PathEvent::ShearBreak, k)));
            }
        }
        fix
    };
    let end = 'path: loop {
        // the next event along δ: its displacement, kind and item
        let mut pending: Option<(PathEvent, usize)> = violation(&af, delta, &bonded, &closed_ij, &closed_w);
        if pending.is_none() {
            let load = af.p0 + delta * af.p1;
            if load > peak {
                (peak, peak_delta) = (load, delta);
            }
            if load.abs() > 0.0 {
                max_pin = max_pin.max(reaction(&af, delta) / load.abs());
            }
            if breaks.is_empty() {
                tangent = af.p1;
            }
            let ahead = |x: f64| x > delta * (1.0 + rel) + f64::MIN_POSITIVE;
            let mut next = (f64::INFINITY, PathEvent::End, 0usize);
            let mut consider = |x: f64, e: PathEvent, k: usize| {
                if ahead(x) && x < next.0 {
                    next = (x, e, k);
                }
            };
            for k in 0..model.contacts.len() {
                if bonded[k] {
                    let (t, s) = strengths[k];
                    if af.fn1[k] > 0.0 {
                        consider((t - af.fn0[k]) / af.fn1[k], PathEvent::TensileBreak, k);
                    }
                    if af.fs1[k] > 0.0 {
                        consider((s - af.fs0[k]) / af.fs1[k], PathEvent::ShearBreak, k);
                    }
                    if af.fs1[k] < 0.0 {
                        consider((-s - af.fs0[k]) / af.fs1[k], PathEvent::ShearBreak, k);
                    }
                } else if closed_ij[k] && af.g1[k] > 0.0 {
                    consider(-af.g0[k] / af.g1[k], PathEvent::ContactOpen, k);
                } else if !closed_ij[k] && af.g1[k] < 0.0 {
                    consider(-af.g0[k] / af.g1[k], PathEvent::ContactClose, k);
                }
            }
            for m in 0..cands.len() {
                if cands[m].bilateral {
                    continue;
                }
                if closed_w[m] && af.w1[m] > 0.0 {
                    consider(-af.w0[m] / af.w1[m], PathEvent::WallOpen, m);
                } else if !closed_w[m] && af.w1[m] < 0.0 {
                    consider(-af.w0[m] / af.w1[m], PathEvent::WallClose, m);
                }
            }
            let (x, e, k) = next;
            if !x.is_finite() && !spec.max_displacement_m.is_finite() {
                break 'path PathEnd::NoEvent;
            }
            if x > spec.max_displacement_m {
                delta = spec.max_displacement_m;
                index += 1;
                let load = af.p0 + delta * af.p1;
                if load > peak {
                    (peak, peak_delta) = (load, delta);
                }
                points.push(PathPoint {
                    index,
                    delta_m: delta,
                    load_before_n: load,
                    load_n: load,
                    event: PathEvent::End,
                    item: 0,
                    wall_contacts_closed: closed_count(&closed_w),
                    bonds_broken: breaks.len() as u32,
                });
                break 'path PathEnd::DisplacementLimit;
            }
            delta = x;
            pending = Some((e, k));
        }
        // apply the event at δ and re-solve
        let Some((event, item)) = pending else { unreachable!("an event is pending") };
        let load = af.p0 + delta * af.p1;
        index += 1;
        match event {
            PathEvent::WallClose => closed_w[item] = true,
            PathEvent::WallOpen => closed_w[item] = false,
            PathEvent::ContactClose => closed_ij[item] = true,
            PathEvent::ContactOpen => closed_ij[item] = false,
            PathEvent::TensileBreak | PathEvent::ShearBreak => {
                let (fnn, fs) = (af.fn0[item] + delta * af.fn1[item], af.fs0[item] + delta * af.fs1[item]);
                bonded[item] = false;
                // a shear break in compression keeps the normal spring closed
                closed_ij[item] = event == PathEvent::ShearBreak && fnn < 0.0;
                let mode =
                    if event == PathEvent::TensileBreak { BondCheck::TensileBreak } else { BondCheck::ShearBreak };
                breaks.push(PathBreak {
                    index,
                    contact: item as u32,
                    mode,
                    delta_m: delta,
                    load_n: load,
                    fn_n: fnn,
                    fs_n: fs,
                });
            }
            PathEvent::Start | PathEvent::End => {}
        }
        af = solve(&bonded, &closed_ij, &closed_w, &mut vals, &mut factorisations)?;
        let after = af.p0 + delta * af.p1;
        points.push(PathPoint {
            index,
            delta_m: delta,
            load_before_n: load,
            load_n: after,
            event,
            item: item as u32,
            wall_contacts_closed: closed_count(&closed_w),
            bonds_broken: breaks.len() as u32,
        });
        if !breaks.is_empty() && spec.stop == PathStop::FirstBreak {
            break 'path PathEnd::FirstBreak;
        }
        if let PathStop::PostPeak(f) = spec.stop
            && !breaks.is_empty()
            && after < f * peak
        {
            break 'path PathEnd::PostPeak;
        }
        if index >= spec.max_events {
            break 'path PathEnd::MaxEvents;
        }
    };
    let end_load = af.p0 + delta * af.p1;
    let end_pin = reaction(&af, delta) / end_load.abs().max(f64::MIN_POSITIVE);
    let ne = model.contacts.len();
    let contact_fn_n = (0..ne).map(|k| af.fn0[k] + delta * af.fn1[k]).collect();
    let contact_fs_n = (0..ne).map(|k| af.fs0[k] + delta * af.fs1[k]).collect();
    Ok(PathResult {
        points,
        breaks,
        end,
        peak_load_n: peak,
        peak_delta_m: peak_delta,
        tangent_stiffness_n_per_m: tangent,
        contact_fn_n,
        contact_fs_n,
        bonded,
        max_pin_reaction_over_load: max_pin,
        end_pin_reaction_over_load: end_pin,
        candidates: cands.iter().map(|c| (c.wall, c.ball)).collect(),
        dofs: n,
        factorisations,
        seconds: started.elapsed().as_secs_f64(),
    })
}
