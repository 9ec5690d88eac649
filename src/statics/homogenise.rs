//! Periodic-cell homogenisation: the in-plane stiffness tensor of the infinite lattice, computed
//! numerically (macro strain imposed through periodic boundary conditions, the ball displacement
//! and rotation fluctuations solved with the sparse Cholesky, stress from the virial of the
//! contact forces) — independent of the closed forms in [`crate::theory`].

use serde::Serialize;

use super::assemble::{contact_dofs, contact_rows, factor_and_solve, push_element};
use crate::error::Result;
use crate::lattice::PeriodicLattice;
use crate::theory::Stiffness2d;

/// The homogenised stiffness and what it cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Homogenised {
    /// Voigt stiffness, Pa.
    pub stiffness: Stiffness2d,
    /// Largest fluctuation displacement over the three unit strains, relative to `R` (0 for an
    /// affine lattice).
    pub max_fluctuation_over_r: f64,
    /// Largest antisymmetric part of the virial stress, relative to the largest stress (torque
    /// balance check; ~1e-16 at equilibrium).
    pub stress_asymmetry: f64,
    /// Unknowns of the cell problem.
    pub dofs: usize,
    /// Seconds for assembly + factorisation + 3 solves.
    pub seconds: f64,
}

/// Homogenise `cell` with springs `kn`, `ks` (N/m) and thickness `t` (m).
pub fn homogenise(cell: &PeriodicLattice, kn_n_per_m: f64, ks_n_per_m: f64, thickness_m: f64) -> Result<Homogenised> {
    let t0 = std::time::Instant::now();
    let rotation = ks_n_per_m != 0.0;
    let per_ball = if rotation { 3 } else { 2 };
    let nb = cell.len();
    // ball 0's translation is pinned (removes the rigid translation); a bipartite cell (the
    // square lattice) also has a force-free counter-rotating mode: pin ball 0's rotation too
    let gear = rotation && !super::assemble::gear_mode_pins(nb, cell.bonds.iter().map(|b| (b.0, b.1))).is_empty();
    let pinned = if gear { 3 } else { 2 };
    let map = |k: usize| if k < pinned { usize::MAX } else { k - pinned };
    let n = nb * per_ball - pinned;
    let frames: Vec<([f64; 2], [f64; 2])> = cell
        .bonds
        .iter()
        .map(|&(_, _, l)| {
            let len = (l[0] * l[0] + l[1] * l[1]).sqrt();
            let nrm = [l[0] / len, l[1] / len];
            (nrm, [-nrm[1], nrm[0]])
        })
        .collect();
    let mut trip = Vec::new();
    for (&(i, j, _), &(nrm, tan)) in cell.bonds.iter().zip(&frames) {
        let (bn, bs) = contact_rows(nrm, tan);
        let dofs = contact_dofs(i as usize, j as usize, per_ball, &map);
        push_element(&mut trip, &dofs, &[(bn, kn_n_per_m), (bs, ks_n_per_m)]);
    }
    let unit_strains = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    // affine parts of δn, δs for each bond and unit strain; rhs = −Σ k Bᵀ c
    let affine = |e: [f64; 3], l: [f64; 2], nrm: [f64; 2], tan: [f64; 2]| {
        let (exx, eyy, exy) = (e[0], e[1], e[2] / 2.0);
        let el = [exx * l[0] + exy * l[1], exy * l[0] + eyy * l[1]];
        (nrm[0] * el[0] + nrm[1] * el[1], tan[0] * el[0] + tan[1] * el[1])
    };
    let mut rhs = vec![vec![0.0; n]; 3];
    for (s, e) in unit_strains.iter().enumerate() {
        for (&(i, j, l), &(nrm, tan)) in cell.bonds.iter().zip(&frames) {
            let (cn, cs) = affine(*e, l, nrm, tan);
            let (bn, bs) = contact_rows(nrm, tan);
            let dofs = contact_dofs(i as usize, j as usize, per_ball, &map);
            for k in 0..6 {
                if dofs[k] != usize::MAX {
                    rhs[s][dofs[k]] -= kn_n_per_m * bn[k] * cn + ks_n_per_m * bs[k] * cs;
                }
            }
        }
    }
    let (sols, _, _, _) = factor_and_solve(n, &trip, &rhs)?;
    let area = cell.area_m2() * thickness_m;
    let mut c = [[0.0; 3]; 3];
    let (mut max_fluct, mut asym, mut smax) = (0.0f64, 0.0f64, 0.0f64);
    for (s, e) in unit_strains.iter().enumerate() {
        let q = &sols[s];
        let full = |k: usize| {
            let m = map(k);
            if m == usize::MAX { 0.0 } else { q[m] }
        };
        for b in 0..nb {
            for k in 0..2 {
                max_fluct = max_fluct.max(full(b * per_ball + k).abs() / cell.radius_m);
            }
        }
        let mut sigma = [[0.0; 2]; 2];
        for (&(i, j, l), &(nrm, tan)) in cell.bonds.iter().zip(&frames) {
            let (cn, cs) = affine(*e, l, nrm, tan);
            let (bn, bs) = contact_rows(nrm, tan);
            let dofs = contact_dofs(i as usize, j as usize, per_ball, &|k| k);
            let local: Vec<f64> = dofs.iter().map(|&d| if d == usize::MAX { 0.0 } else { full(d) }).collect();
            let dn: f64 = cn + bn.iter().zip(&local).map(|(a, b)| a * b).sum::<f64>();
            let ds: f64 = cs + bs.iter().zip(&local).map(|(a, b)| a * b).sum::<f64>();
            let f = [
                kn_n_per_m * dn * nrm[0] + ks_n_per_m * ds * tan[0],
                kn_n_per_m * dn * nrm[1] + ks_n_per_m * ds * tan[1],
            ];
            for a in 0..2 {
                for bb in 0..2 {
                    sigma[a][bb] += f[a] * l[bb] / area;
                }
            }
        }
        let sxy = 0.5 * (sigma[0][1] + sigma[1][0]);
        asym = asym.max((sigma[0][1] - sigma[1][0]).abs());
        smax = smax.max(sigma[0][0].abs()).max(sigma[1][1].abs()).max(sxy.abs());
        c[0][s] = sigma[0][0];
        c[1][s] = sigma[1][1];
        c[2][s] = sxy;
    }
    Ok(Homogenised {
        stiffness: Stiffness2d { c },
        max_fluctuation_over_r: max_fluct,
        stress_asymmetry: if smax > 0.0 { asym / smax } else { 0.0 },
        dofs: n,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::LatticeKind;
    use crate::theory::exact_stiffness;

    #[test]
    fn homogenised_tensor_equals_exact_theory() {
        for kind in [LatticeKind::Hcp, LatticeKind::Scc] {
            for (kn, ks) in [(1e5, 0.0), (1e5, 1e5), (2.0, 0.7), (1.0, 10.0)] {
                if kind == LatticeKind::Scc && ks == 0.0 {
                    continue; // SCC with k_s = 0 has no shear stiffness: a mechanism
                }
                let cell = PeriodicLattice::new(kind, 4, 4, 0.01).unwrap();
                let h = homogenise(&cell, kn, ks, 1.0).unwrap();
                let exact = exact_stiffness(kind, kn, ks, 1.0);
                let d = exact.relative_difference(&h.stiffness);
                assert!(d < 1e-12, "{kind:?} kn={kn} ks={ks}: rel diff {d}");
                assert!(h.max_fluctuation_over_r < 1e-12);
            }
        }
    }
}
