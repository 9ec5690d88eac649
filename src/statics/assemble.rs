//! Stiffness assembly, factorisation, solve and post-processing (forces, residual, timing).

use std::time::Instant;

use faer::prelude::*;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use serde::Serialize;

use crate::budget;
use crate::contact::ball_ball;
use crate::error::{Error, Result};
use crate::model::Model;

/// Whether to give each ball a rotational degree of freedom.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationDofs {
    /// Only when a contact has `k_s > 0` (otherwise rotations are decoupled and are dropped).
    Auto,
    /// Always (a ball whose rotation nothing resists makes the matrix singular).
    Always,
}

/// Result of a static solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticSolution {
    /// Ball displacement x, m.
    pub ux_m: Vec<f64>,
    /// Ball displacement y, m.
    pub uy_m: Vec<f64>,
    /// Ball rotation, rad (all zero when rotations were not modelled).
    pub rotation_rad: Vec<f64>,
    /// Whether rotation DOFs were modelled.
    pub rotation_modelled: bool,
    /// Balls whose rotation was pinned to remove a force-free gear mechanism (see
    /// [`gear_mode_pins`]); empty for HCP lattices.
    pub gear_pins: Vec<u32>,
    /// Normal force of each of [`Model::contacts`], N, tension positive.
    pub contact_fn_n: Vec<f64>,
    /// Shear force of each contact, N (sign convention of [`crate::contact`]).
    pub contact_fs_n: Vec<f64>,
    /// Total force exerted by the balls on each wall, N.
    pub wall_force_n: Vec<[f64; 2]>,
    /// Number of unknowns.
    pub dofs: usize,
    /// Stored entries of the lower triangle of the stiffness matrix.
    pub matrix_nonzeros: usize,
    /// Equilibrium residual: ‖net force on every ball‖₂ / ‖applied wall forces‖₂, computed
    /// element by element from the solved displacements (independent of the matrix). This is a
    /// backward error: with a stiffness contrast `c` between regions the forward error of the
    /// displacements can be ~`c`·1e-16 while this stays ~1e-16 (measured in tests/statics).
    pub relative_residual: f64,
    /// Seconds spent assembling triplets and building the sparse matrix.
    pub assembly_s: f64,
    /// Seconds spent in the sparse Cholesky factorisation.
    pub factor_s: f64,
    /// Seconds spent in the triangular solves and post-processing.
    pub solve_s: f64,
}

/// Unit normal and tangent of each initial contact, from the model's geometry.
pub(crate) fn contact_frames(model: &Model) -> Result<Vec<([f64; 2], [f64; 2])>> {
    let b = &model.balls;
    model
        .contacts
        .iter()
        .map(|c| {
            let (i, j) = (c.i as usize, c.j as usize);
            ball_ball(b.x_m[i], b.y_m[i], b.radius_m[i], b.x_m[j], b.y_m[j], b.radius_m[j])
                .map(|k| (k.normal, k.tangent))
                .ok_or_else(|| Error::Invalid(format!("balls {i} and {j} have coincident centres")))
        })
        .collect()
}

/// The two strain rows of a contact over its local DOFs
/// `[u_ix, u_iy, u_jx, u_jy, a_i, a_j]`: `δ_n = B_n·q`, `δ_s = B_s·q`.
#[inline]
pub(crate) fn contact_rows(n: [f64; 2], t: [f64; 2]) -> ([f64; 6], [f64; 6]) {
    ([-n[0], -n[1], n[0], n[1], 0.0, 0.0], [-t[0], -t[1], t[0], t[1], -1.0, -1.0])
}

/// Global DOF indices of a contact's local DOFs (`usize::MAX` for an absent rotation, or a DOF
/// removed by `map`).
#[inline]
pub(crate) fn contact_dofs(i: usize, j: usize, per_ball: usize, map: &dyn Fn(usize) -> usize) -> [usize; 6] {
    let d = |ball: usize, k: usize| if k < per_ball { map(ball * per_ball + k) } else { usize::MAX };
    [d(i, 0), d(i, 1), d(j, 0), d(j, 1), d(i, 2), d(j, 2)]
}

/// Push `k · B_aᵀ B_b` lower-triangle entries for a contact.
pub(crate) fn push_element(trip: &mut Vec<Triplet<usize, usize, f64>>, dofs: &[usize; 6], rows: &[([f64; 6], f64)]) {
    for a in 0..6 {
        if dofs[a] == usize::MAX {
            continue;
        }
        for b in 0..6 {
            if dofs[b] == usize::MAX || dofs[b] > dofs[a] {
                continue;
            }
            let v: f64 = rows.iter().map(|(r, k)| k * r[a] * r[b]).sum();
            if v != 0.0 {
                trip.push(Triplet::new(dofs[a], dofs[b], v));
            }
        }
    }
}

fn cholesky(a: &SparseColMat<usize, f64>) -> Result<Llt<usize, f64>> {
    a.sp_cholesky(faer::Side::Lower).map_err(|e| {
        Error::Solve(format!(
            "sparse Cholesky failed ({e:?}): the stiffness matrix is not positive definite — a ball or a \
             cluster of balls is not held by any contact or wall, or a rotation is unresisted"
        ))
    })
}

fn solve_one(llt: &Llt<usize, f64>, f: &[f64]) -> Result<Vec<f64>> {
    let b = Col::<f64>::from_fn(f.len(), |k| f[k]);
    let x = llt.solve(&b);
    let v: Vec<f64> = (0..f.len()).map(|k| x[k]).collect();
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Error::Solve("the solve produced a non-finite displacement".into()));
    }
    Ok(v)
}

/// Factor and solve `K x = f` for one or more right-hand sides.
pub(crate) fn factor_and_solve(
    n: usize,
    trip: &[Triplet<usize, usize, f64>],
    rhs: &[Vec<f64>],
) -> Result<(Vec<Vec<f64>>, f64, f64, f64)> {
    let t0 = Instant::now();
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, trip)
        .map_err(|e| Error::Solve(format!("assembly: {e:?}")))?;
    let assembly_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let llt = cholesky(&a)?;
    let factor_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let out = rhs.iter().map(|f| solve_one(&llt, f)).collect::<Result<Vec<_>>>()?;
    Ok((out, assembly_s, factor_s, t2.elapsed().as_secs_f64()))
}

/// The assembled linear system of a model: the lower triangle of the stiffness matrix `K`, the
/// load vector `f` of the prescribed wall displacements and the DOF numbering.
pub struct Assembly {
    /// Lower triangle of `K` (faer sparse, column-major).
    pub matrix: SparseColMat<usize, f64>,
    /// Right-hand side `f`, N.
    pub rhs: Vec<f64>,
    /// For ball `b` and local DOF `k` (0 = x, 1 = y, 2 = `R·ω`), the unknown's index at
    /// `b·per_ball + k`, or `usize::MAX` when pinned.
    pub dof_index: Vec<usize>,
    /// 2 or 3.
    pub per_ball: usize,
    /// Whether rotation DOFs were modelled.
    pub rotation_modelled: bool,
    /// Balls whose rotation was pinned automatically, one per bipartite component of the contact
    /// graph (see [`gear_mode_pins`]).
    pub gear_pins: Vec<u32>,
    /// Triplets pushed (lower triangle, before summing duplicates).
    pub triplets: usize,
    frames: Vec<([f64; 2], [f64; 2])>,
}

/// Assemble `K` and `f` for `model` with each wall displaced rigidly by `wall_displacement_m[w]` (m).
/// See [`solve`] for `rotation` and `pinned_rotations`.
pub fn assemble(
    model: &Model,
    wall_displacement_m: &[[f64; 2]],
    rotation: RotationDofs,
    pinned_rotations: &[u32],
) -> Result<Assembly> {
    if wall_displacement_m.len() != model.walls.len() {
        return Err(Error::Invalid(format!(
            "{} wall displacements given for {} walls",
            wall_displacement_m.len(),
            model.walls.len()
        )));
    }
    let nb = model.balls.len();
    let rotation_modelled = rotation == RotationDofs::Always || model.needs_rotation();
    let per_ball = if rotation_modelled { 3 } else { 2 };
    check_budget(model, wall_displacement_m, per_ball)?;
    let mut dof_index: Vec<usize> = vec![0; nb * per_ball];
    // rotations are coupled only through shear springs: the mechanisms live on the graph of the
    // contacts with k_s > 0 (a ball with none is a lone component, its rotation pinned)
    let sheared = model.contacts.iter().filter(|c| model.laws[c.law as usize].ks_n_per_m != 0.0);
    let gear_pins = if rotation_modelled { gear_mode_pins(nb, sheared.map(|c| (c.i, c.j))) } else { Vec::new() };
    if rotation_modelled {
        for &b in pinned_rotations.iter().chain(&gear_pins) {
            if let Some(slot) = dof_index.get_mut(b as usize * 3 + 2) {
                *slot = usize::MAX;
            }
        }
    }
    let n = number_dofs(model, &mut dof_index, per_ball, rotation_modelled)?;
    let frames = contact_frames(model)?;
    let identity = |k: usize| dof_index[k];
    // a contact couples 2·per_ball DOFs: at most 10 (no rotations) or 21 lower-triangle entries
    let per_contact = if rotation_modelled { 21 } else { 10 };
    let mut trip = Vec::with_capacity(model.contacts.len() * per_contact + model.wall_contacts.len() * 3);
    for (c, &(nrm, tan)) in model.contacts.iter().zip(&frames) {
        let law = &model.laws[c.law as usize];
        let (bn, bs) = contact_rows(nrm, tan);
        let dofs = contact_dofs(c.i as usize, c.j as usize, per_ball, &identity);
        push_element(&mut trip, &dofs, &[(bn, law.kn_n_per_m), (bs, law.ks_n_per_m)]);
    }
    let mut rhs = vec![0.0; n];
    for wc in &model.wall_contacts {
        let wall = &model.walls[wc.wall as usize];
        let (m, kw) = (wall.normal, wall.kn_n_per_m);
        let (bx, by) = (dof_index[wc.ball as usize * per_ball], dof_index[wc.ball as usize * per_ball + 1]);
        let d = wall_displacement_m[wc.wall as usize];
        let dm = d[0] * m[0] + d[1] * m[1];
        if bx != usize::MAX {
            trip.push(Triplet::new(bx, bx, kw * m[0] * m[0]));
        }
        if by != usize::MAX {
            trip.push(Triplet::new(by, by, kw * m[1] * m[1]));
        }
        if bx != usize::MAX && by != usize::MAX {
            trip.push(Triplet::new(bx.max(by), bx.min(by), kw * m[0] * m[1]));
        }
        if bx != usize::MAX {
            rhs[bx] += kw * dm * m[0];
        }
        if by != usize::MAX {
            rhs[by] += kw * dm * m[1];
        }
    }
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| Error::Solve(format!("assembly: {e:?}")))?;
    Ok(Assembly { matrix, rhs, dof_index, per_ball, rotation_modelled, gear_pins, triplets: trip.len(), frames })
}

/// Before anything is allocated: the memory of the solve against what the machine has, and the
/// force scale of every stiffness ([`budget::check_force_scales`]).
fn check_budget(model: &Model, wall_displacement_m: &[[f64; 2]], per_ball: usize) -> Result<()> {
    let (nb, nc, nw) = (model.balls.len() as u64, model.contacts.len() as u64, model.wall_contacts.len() as u64);
    budget::check_memory(
        &format!("the static solve of {nb} balls and {nc} contacts"),
        budget::static_solve_bytes(nb, nc, nw, per_ball as u64),
        "the number of balls (lattice.columns × lattice.rows, or a larger ball radius for a specimen)",
    )?;
    budget::check_force_scales(model, wall_displacement_m)
}

/// `‖v‖₂`, computed directly, or scaled by the largest entry when the squares would underflow or
/// overflow (then it is exact to rounding where the direct sum would be 0 or infinite). The direct
/// sum is kept whenever it is safe, so ordinary models give the same bits as a plain sum.
fn norm_l2(v: &[f64]) -> f64 {
    let plain: f64 = v.iter().map(|x| x * x).sum();
    if plain.is_finite() && ((plain == 0.0 && v.iter().all(|&x| x == 0.0)) || plain >= SAFE_SQUARE_SUM) {
        return plain.sqrt();
    }
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    v.iter().map(|x| (x / big) * (x / big)).sum::<f64>().sqrt() * big
}

/// Smallest sum of squares trusted without scaling: 2⁵³ times the smallest normal number, so that a
/// square lost to underflow is below the sum's last bit.
const SAFE_SQUARE_SUM: f64 = f64::MIN_POSITIVE * 9_007_199_254_740_992.0;

/// The force-free rotation mechanisms of a ball assembly and one ball per mechanism to pin.
///
/// With rotations free, a pattern `ω_j = −ω_i` on every contact (neighbours counter-rotating like
/// gears) leaves every `δs = (u_j − u_i)·t − (R_iω_i + R_jω_j)` unchanged, so it carries no force
/// and the stiffness matrix is singular. Such a pattern exists on a connected component of the
/// contact graph exactly when the component is bipartite (no odd cycle: the square lattice, a
/// one-column HCP zig-zag, a lone ball); the triangles of the HCP lattice forbid it. Pinning one
/// ball's rotation per bipartite component removes the mechanism and changes no force. Returns the
/// lowest ball id of each bipartite component, in increasing order.
pub fn gear_mode_pins(balls: usize, contacts: impl Iterator<Item = (u32, u32)> + Clone) -> Vec<u32> {
    // adjacency in compressed form, built in a fixed order
    let mut degree = vec![0usize; balls + 1];
    for (i, j) in contacts.clone() {
        degree[i as usize + 1] += 1;
        degree[j as usize + 1] += 1;
    }
    for k in 0..balls {
        degree[k + 1] += degree[k];
    }
    let mut fill = degree.clone();
    let mut adjacent = vec![0u32; degree[balls]];
    for (i, j) in contacts {
        adjacent[fill[i as usize]] = j;
        fill[i as usize] += 1;
        adjacent[fill[j as usize]] = i;
        fill[j as usize] += 1;
    }
    let mut colour = vec![u8::MAX; balls];
    let mut pins = Vec::new();
    let mut stack = Vec::new();
    for start in 0..balls {
        if colour[start] != u8::MAX {
            continue;
        }
        colour[start] = 0;
        stack.push(start);
        let mut bipartite = true;
        while let Some(b) = stack.pop() {
            for &other in &adjacent[degree[b]..degree[b + 1]] {
                let o = other as usize;
                if colour[o] == u8::MAX {
                    colour[o] = 1 - colour[b];
                    stack.push(o);
                } else if colour[o] == colour[b] {
                    bipartite = false;
                }
            }
        }
        if bipartite {
            pins.push(start as u32);
        }
    }
    pins
}

/// Number the unknowns: `dof_index[b·per_ball + k]` already holds `usize::MAX` for the DOFs
/// pinned by the caller (gear mechanisms); the model's supports ([`Model::fixed`]) are removed too,
/// then every remaining slot gets the next index. Returns the number of unknowns.
pub(crate) fn number_dofs(model: &Model, dof_index: &mut [usize], per_ball: usize, rotation: bool) -> Result<usize> {
    let nb = model.balls.len();
    for f in &model.fixed {
        let k = f.ball as usize;
        if k >= nb {
            return Err(Error::Invalid(format!("model.fixed: ball {k} does not exist (the model has {nb} balls)")));
        }
        for (held, d) in [(f.x, 0), (f.y, 1), (f.rotation && rotation, 2)] {
            if held {
                dof_index[k * per_ball + d] = usize::MAX;
            }
        }
    }
    let mut n = 0;
    for slot in dof_index.iter_mut() {
        if *slot != usize::MAX {
            *slot = n;
            n += 1;
        }
    }
    Ok(n)
}

/// Sparse Cholesky factorisation of an assembled system.
pub fn factor(assembly: &Assembly) -> Result<Llt<usize, f64>> {
    cholesky(&assembly.matrix)
}

/// Solve the model with each wall displaced rigidly by `wall_displacement_m[w]` (m).
///
/// `pinned_rotations` lists balls whose rotation is held at zero: needed only to remove a
/// zero-energy mechanism, such as the counter-rotating ("gear") mode of the square lattice with
/// `k_s > 0`, which carries no force — pinning one ball's rotation leaves every force unchanged.
pub fn solve(
    model: &Model,
    wall_displacement_m: &[[f64; 2]],
    rotation: RotationDofs,
    pinned_rotations: &[u32],
) -> Result<StaticSolution> {
    let t0 = Instant::now();
    let asm = assemble(model, wall_displacement_m, rotation, pinned_rotations)?;
    let assembly_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let llt = factor(&asm)?;
    let factor_s = t1.elapsed().as_secs_f64();
    let t2 = Instant::now();
    let q = solve_one(&llt, &asm.rhs)?;
    let solve_s = t2.elapsed().as_secs_f64();
    let (nb, per_ball, dof_index, frames) = (model.balls.len(), asm.per_ball, &asm.dof_index, &asm.frames);
    let rotation_modelled = asm.rotation_modelled;
    let n = asm.rhs.len();
    let nnz = asm.triplets;
    let identity = |k: usize| dof_index[k];
    let t3 = Instant::now();
    let dof = |ball: usize, k: usize| {
        if k < per_ball {
            let d = dof_index[ball * per_ball + k];
            if d == usize::MAX { 0.0 } else { q[d] }
        } else {
            0.0
        }
    };
    // post-processing: contact forces and the per-ball net force (equilibrium residual)
    let mut net = vec![0.0; n];
    let mut contact_fn_n = Vec::with_capacity(model.contacts.len());
    let mut contact_fs_n = Vec::with_capacity(model.contacts.len());
    for (c, &(nrm, tan)) in model.contacts.iter().zip(frames) {
        let law = &model.laws[c.law as usize];
        let (i, j) = (c.i as usize, c.j as usize);
        let local = [dof(i, 0), dof(i, 1), dof(j, 0), dof(j, 1), dof(i, 2), dof(j, 2)];
        let (bn, bs) = contact_rows(nrm, tan);
        let dn: f64 = bn.iter().zip(&local).map(|(a, b)| a * b).sum();
        let ds: f64 = bs.iter().zip(&local).map(|(a, b)| a * b).sum();
        let (fnn, fs) = (law.kn_n_per_m * dn, law.ks_n_per_m * ds);
        contact_fn_n.push(fnn);
        contact_fs_n.push(fs);
        // generalised force −∂E/∂q = −(F_n B_n + F_s B_s)
        let dofs = contact_dofs(i, j, per_ball, &identity);
        for k in 0..6 {
            if dofs[k] != usize::MAX {
                net[dofs[k]] -= fnn * bn[k] + fs * bs[k];
            }
        }
    }
    let mut wall_force_n = vec![[0.0; 2]; model.walls.len()];
    let mut applied = Vec::with_capacity(model.wall_contacts.len());
    for wc in &model.wall_contacts {
        let wall = &model.walls[wc.wall as usize];
        let (m, kw) = (wall.normal, wall.kn_n_per_m);
        let ball = wc.ball as usize;
        let d = wall_displacement_m[wc.wall as usize];
        let delta = (dof(ball, 0) - d[0]) * m[0] + (dof(ball, 1) - d[1]) * m[1];
        let f_wall = kw * delta;
        wall_force_n[wc.wall as usize][0] += f_wall * m[0];
        wall_force_n[wc.wall as usize][1] += f_wall * m[1];
        let (bx, by) = (dof_index[ball * per_ball], dof_index[ball * per_ball + 1]);
        if bx != usize::MAX {
            net[bx] -= f_wall * m[0];
        }
        if by != usize::MAX {
            net[by] -= f_wall * m[1];
        }
        let dm = d[0] * m[0] + d[1] * m[1];
        applied.push(kw * dm);
    }
    let res = norm_l2(&net);
    let applied = norm_l2(&applied);
    let relative_residual = if applied > 0.0 { res / applied } else { res };
    let ux_m = (0..nb).map(|b| dof(b, 0)).collect();
    let uy_m = (0..nb).map(|b| dof(b, 1)).collect();
    let rotation_rad = (0..nb).map(|b| dof(b, 2) / model.balls.radius_m[b]).collect();
    Ok(StaticSolution {
        ux_m,
        uy_m,
        rotation_rad,
        rotation_modelled,
        gear_pins: asm.gear_pins.clone(),
        contact_fn_n,
        contact_fs_n,
        wall_force_n,
        dofs: n,
        matrix_nonzeros: nnz,
        relative_residual,
        assembly_s,
        factor_s,
        solve_s: solve_s + t3.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::{BoxLattice, LatticeKind, PeriodicLattice};

    #[test]
    fn gear_modes_exist_exactly_on_bipartite_components() {
        let scc = BoxLattice::new(LatticeKind::Scc, 4, 3, 1.0).unwrap();
        assert_eq!(gear_mode_pins(scc.len(), scc.contacts.iter().copied()), vec![0]);
        let hcp = BoxLattice::new(LatticeKind::Hcp, 4, 3, 1.0).unwrap();
        assert!(gear_mode_pins(hcp.len(), hcp.contacts.iter().copied()).is_empty());
        let zigzag = BoxLattice::new(LatticeKind::Hcp, 1, 9, 1.0).unwrap();
        assert_eq!(gear_mode_pins(zigzag.len(), zigzag.contacts.iter().copied()), vec![0]);
        // two separate components, one lone ball
        assert_eq!(gear_mode_pins(3, [(0u32, 1u32)].into_iter()), vec![0, 2]);
        // periodic cells: SCC bipartite for even sizes, odd periodic SCC ring is not
        let p = PeriodicLattice::new(LatticeKind::Scc, 4, 4, 1.0).unwrap();
        assert_eq!(gear_mode_pins(p.len(), p.bonds.iter().map(|b| (b.0, b.1))), vec![0]);
        let p = PeriodicLattice::new(LatticeKind::Scc, 3, 4, 1.0).unwrap();
        assert!(gear_mode_pins(p.len(), p.bonds.iter().map(|b| (b.0, b.1))).is_empty());
    }
}
