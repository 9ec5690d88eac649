//! The critical time step of the explicit scheme.
//!
//! The staggered central difference is stable for a linear undamped system when
//! `dt < 2/ω_max`, `ω_max² = λ_max(M^{-1/2} K M^{-1/2})`. We bound `λ_max` from above by
//! Gershgorin's theorem on the mass-scaled stiffness, summing each contact's element rows
//! (`K_e = k_n B_nB_nᵀ + k_s B_sB_sᵀ` over `[u_i, u_j, θ_i, θ_j]`, the rows of [`crate::contact`]):
//! `λ_max ≤ max_a Σ_e Σ_b |K_{e,ab}| / √(M_a M_b)`. So `dt_crit = 2/√λ_bound` is a step that is
//! *guaranteed* stable (it is ≤ the true critical step; on the HCP lattice it is within ~10–25 % of
//! it). PFC's per-body `√(m/Σk)` is the same idea with a different constant.
//!
//! Local damping lowers the limit: at the highest (Nyquist) mode the force and the previous
//! velocity always have opposite signs, so `F·(1 − α·sign(F·v))` scales the force by `1 + α`, and
//! the scheme is stable only for `ω_max·dt·√(1 + α) < 2`. We therefore use
//! `dt_crit = 2/√((1 + α)·λ_bound)`. (Measured: the 10×20 SCC lattice, whose Gershgorin bound is
//! exact, blows up at 0.8 of the undamped `2/√λ` with α = 0.7, as this predicts.)

/// One spring between two balls (or a ball and a wall when `j` is `None`).
pub(crate) struct SpringRow {
    pub i: usize,
    pub j: Option<usize>,
    pub normal: [f64; 2],
    pub kn_n_per_m: f64,
    pub ks_n_per_m: f64,
}

/// Gershgorin bound of `λ_max` for the springs; `radius`, `mass`, `inertia` per ball.
pub(crate) fn lambda_bound(springs: &[SpringRow], radius_m: &[f64], mass_kg: &[f64], inertia_kg_m2: &[f64]) -> f64 {
    let nb = radius_m.len();
    let mut rows = vec![0.0f64; nb * 3];
    for s in springs {
        let (n, kn, ks) = (s.normal, s.kn_n_per_m, s.ks_n_per_m);
        match s.j {
            Some(j) => {
                let i = s.i;
                let t = [-n[1], n[0]];
                let bn = [-n[0], -n[1], n[0], n[1], 0.0, 0.0];
                let bs = [-t[0], -t[1], t[0], t[1], -radius_m[i], -radius_m[j]];
                let dof = [i * 3, i * 3 + 1, j * 3, j * 3 + 1, i * 3 + 2, j * 3 + 2];
                // the six dofs carry four masses (m_i, m_i, m_j, m_j, I_i, I_j): the 36 scalings
                // √(m_a·m_b) take 10 values, each computed once (the same bits as 36 times)
                let kind = [0, 0, 1, 1, 2, 3];
                let mk = [mass_kg[i], mass_kg[j], inertia_kg_m2[i], inertia_kg_m2[j]];
                let mut root = [[0.0f64; 4]; 4];
                for p in 0..4 {
                    for q in p..4 {
                        root[p][q] = (mk[p] * mk[q]).sqrt();
                        root[q][p] = (mk[q] * mk[p]).sqrt();
                    }
                }
                for a in 0..6 {
                    let mut sum = 0.0;
                    for b in 0..6 {
                        sum += (kn * bn[a] * bn[b] + ks * bs[a] * bs[b]).abs() / root[kind[a]][kind[b]];
                    }
                    rows[dof[a]] += sum;
                }
            }
            None if ks == 0.0 => {
                let i = s.i;
                rows[i * 3] += kn * (n[0] * n[0] + (n[0] * n[1]).abs()) / mass_kg[i];
                rows[i * 3 + 1] += kn * (n[1] * n[1] + (n[0] * n[1]).abs()) / mass_kg[i];
            }
            None => {
                // a wall with friction: normal and shear rows over the ball's [x, y, θ]
                let i = s.i;
                let t = [-n[1], n[0]];
                let bn = [n[0], n[1], 0.0];
                let bs = [t[0], t[1], -radius_m[i]];
                let m = [mass_kg[i], mass_kg[i], inertia_kg_m2[i]];
                for a in 0..3 {
                    let mut sum = 0.0;
                    for b in 0..3 {
                        sum += (kn * bn[a] * bn[b] + ks * bs[a] * bs[b]).abs() / (m[a] * m[b]).sqrt();
                    }
                    rows[i * 3 + a] += sum;
                }
            }
        }
    }
    rows.iter().fold(0.0f64, |a, &b| a.max(b))
}

/// `dt_crit = 2/√λ_bound`, s (infinite when nothing is connected).
pub(crate) fn critical_step_s(lambda_bound: f64) -> f64 {
    if lambda_bound > 0.0 { 2.0 / lambda_bound.sqrt() } else { f64::INFINITY }
}
