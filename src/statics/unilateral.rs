//! The small-strain static solve of a model with compression-only contacts: the unbonded
//! ball–ball contacts and the unilateral (`bilateral = false`) wall contacts of
//! [`Model`](crate::model::Model) (documented in the [`statics`](crate::statics) module docs,
//! "Compression-only contacts").

use super::assemble::{RotationDofs, StaticSolution, contact_frames, solve};
use crate::error::{Error, Result};
use crate::model::{BallContact, Model, WallContact};

/// What the active-set iteration of [`solve_unilateral`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct UnilateralSolution {
    /// The solution, with every contact of the model (open ones carry exactly zero force) and the
    /// wall forces of the closed wall contacts.
    pub solution: StaticSolution,
    /// Indices into [`Model::contacts`] of the unbonded contacts that are open (in tension they
    /// would have had to pull).
    pub open_contacts: Vec<u32>,
    /// Indices into [`Model::wall_contacts`] of the unilateral wall contacts that are open.
    pub open_wall_contacts: Vec<u32>,
    /// Linear solves used.
    pub solves: u32,
}

/// Whether `model` has a compression-only contact: an unbonded ball–ball contact or a unilateral
/// wall contact (then [`solve_unilateral`] is its static answer, not [`solve`]).
pub fn has_unilateral(model: &Model) -> bool {
    model.contacts.iter().any(|c| !c.bonded) || model.wall_contacts.iter().any(|w| !w.bilateral)
}

/// Solve `model` with each wall displaced rigidly by `wall_displacement_m[w]`, every bonded
/// contact a linear spring pair ([`solve`]), and every unbonded ball–ball contact and unilateral
/// wall contact **compression-only and frictionless**: touching at the start (gap 0), a normal
/// spring `k_n·min(δ_n, 0)` (ball–ball, `δ_n = (u_j − u_i)·n`) or `k_w·min((u − d)·m, 0)` (wall),
/// no shear.
///
/// The energy is convex (each `min(g, 0)²` is convex in the displacements), so its minimiser is
/// the same whatever the loading path: an active-set iteration finds it — solve with a set of
/// closed contacts, then open the closed contact that pulls hardest (`g > tol`) or close the open
/// one that penetrates deepest (`g < −tol`), one at a time, until no contact is on the wrong side;
/// `tol = 1e-12 ×` the largest wall displacement. At most `4·(unilateral contacts) + 16` solves;
/// more is an error (no such cycle has been seen).
pub fn solve_unilateral(
    model: &Model,
    wall_displacement_m: &[[f64; 2]],
    rotation: RotationDofs,
) -> Result<UnilateralSolution> {
    let frames = contact_frames(model)?;
    let unilateral_balls: Vec<usize> = (0..model.contacts.len()).filter(|&k| !model.contacts[k].bonded).collect();
    let unilateral_walls: Vec<usize> =
        (0..model.wall_contacts.len()).filter(|&k| !model.wall_contacts[k].bilateral).collect();
    let mut closed_ball = vec![true; model.contacts.len()];
    let mut closed_wall = vec![true; model.wall_contacts.len()];
    let scale = wall_displacement_m.iter().map(|d| d[0].hypot(d[1])).fold(0.0, f64::max);
    let tol = 1e-12 * scale;
    let limit = 4 * (unilateral_balls.len() + unilateral_walls.len()) as u32 + 16;
    // a reduced model: the closed contacts only, each unbonded one as a normal spring (ks = 0) and
    // each closed unilateral wall contact as a spring about the initial geometry
    let mut reduced = model.clone();
    let mut frictionless: Vec<u32> = vec![u32::MAX; model.laws.len()];
    for solves in 1..=limit {
        reduced.contacts.clear();
        let mut kept = Vec::with_capacity(model.contacts.len());
        for (k, c) in model.contacts.iter().enumerate() {
            if !closed_ball[k] {
                continue;
            }
            let mut c: BallContact = *c;
            if !c.bonded {
                let law = c.law as usize;
                if frictionless[law] == u32::MAX {
                    let mut l = model.laws[law];
                    (l.ks_n_per_m, l.friction, l.bond) = (0.0, 0.0, None);
                    reduced.laws.push(l);
                    frictionless[law] = reduced.laws.len() as u32 - 1;
                }
                c.law = frictionless[law];
                c.bonded = true;
            }
            reduced.contacts.push(c);
            kept.push(k);
        }
        reduced.wall_contacts = model
            .wall_contacts
            .iter()
            .zip(&closed_wall)
            .filter(|(_, closed)| **closed)
            .map(|(w, _)| WallContact { bilateral: true, ..*w })
            .collect();
        let mut sol = solve(&reduced, wall_displacement_m, rotation, &[])?;
        let u = |b: u32| [sol.ux_m[b as usize], sol.uy_m[b as usize]];
        let gap_ball = |k: usize| {
            let c = &model.contacts[k];
            let (ui, uj) = (u(c.i), u(c.j));
            let n = frames[k].0;
            (uj[0] - ui[0]) * n[0] + (uj[1] - ui[1]) * n[1]
        };
        let gap_wall = |k: usize| {
            let w = &model.wall_contacts[k];
            let (m, d, ub) = (model.walls[w.wall as usize].normal, wall_displacement_m[w.wall as usize], u(w.ball));
            (ub[0] - d[0]) * m[0] + (ub[1] - d[1]) * m[1]
        };
        // the worst status: (violation, is_ball, index)
        let mut worst: Option<(f64, bool, usize)> = None;
        let mut consider = |g: f64, closed: bool, ball: bool, k: usize| {
            let v = if closed { g } else { -g };
            if v > tol && worst.is_none_or(|(w, _, _)| v > w) {
                worst = Some((v, ball, k));
            }
        };
        for &k in &unilateral_balls {
            consider(gap_ball(k), closed_ball[k], true, k);
        }
        for &k in &unilateral_walls {
            consider(gap_wall(k), closed_wall[k], false, k);
        }
        match worst {
            Some((_, true, k)) => closed_ball[k] = !closed_ball[k],
            Some((_, false, k)) => closed_wall[k] = !closed_wall[k],
            None => {
                let (mut fnn, mut fs) = (vec![0.0; model.contacts.len()], vec![0.0; model.contacts.len()]);
                for (r, &k) in kept.iter().enumerate() {
                    (fnn[k], fs[k]) = (sol.contact_fn_n[r], sol.contact_fs_n[r]);
                }
                (sol.contact_fn_n, sol.contact_fs_n) = (fnn, fs);
                return Ok(UnilateralSolution {
                    solution: sol,
                    open_contacts: unilateral_balls.iter().filter(|&&k| !closed_ball[k]).map(|&k| k as u32).collect(),
                    open_wall_contacts: unilateral_walls
                        .iter()
                        .filter(|&&k| !closed_wall[k])
                        .map(|&k| k as u32)
                        .collect(),
                    solves,
                });
            }
        }
    }
    Err(Error::Solve(format!(
        "the compression-only contacts did not settle in {limit} solves (an active-set cycle): the model's \
         unbonded or unilateral contacts have no consistent open/closed state the iteration could find"
    )))
}
