//! The critical time step of the explicit scheme ([`critical_step`], also computed by the
//! solver whenever contacts form) and the step's reduction when new contacts stiffen the assembly.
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

use super::params::DemParams;
use super::search::{Grid, merge_contacts, wall_candidates};
use super::simulation::{Setup, Simulation};
use super::state::{Bodies, State};
use super::walls::{WallBody, WallLink};
use crate::contact::ContactLaw;
use crate::error::{Error, Result};
use crate::model::Model;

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
/// The smallest fraction of its initial value the time step may be reduced to when new contacts
/// stiffen the assembly (1/10): contacts of the model's own laws raise the Gershgorin bound of a
/// ball by the few contacts it can gain (at most a handful in a 2D packing), a factor 2–3, so the
/// step falls by √2–√3; a hundred-fold stiffer assembly means balls driven deep into each other,
/// and the run stops with [`Error::Unstable`] naming it.
pub const MIN_DT_REDUCTION: f64 = 0.1;

/// The guaranteed-stable critical step of the explicit scheme on `model` at rest, s:
/// `dt_crit = 2/√((1 + α)·λ_bound)` over the contacts the solver starts with (the model's, and the
/// pairs and wall candidates within the Verlet skin), exactly — to the bit — the
/// [`Simulation::dt_crit_s`] that [`Simulation::new`] computes, without building the solver's
/// kernel. [`DemParams::time_step_s`] turns it into the step a run takes. An error for the same
/// bad input [`Simulation::new`] refuses.
pub fn critical_step(model: &Model, params: &DemParams) -> Result<f64> {
    let set = Setup::new(model, params)?;
    let (s, b) = (&set.state, &set.bodies);
    if let Some(k) = (0..b.len()).find(|&k| outside(set.domain, s.x_m[k], s.y_m[k])) {
        return Err(left_domain(0, set.order[k], s.x_m[k], s.y_m[k]));
    }
    let mut pairs = Vec::new();
    Grid::default().pairs_within(&s.x_m, &s.y_m, &b.radius_m, set.skin_m, &[], &mut pairs);
    let mut merged = Vec::new();
    merge_contacts(&set.contacts, &pairs, &b.group, &model.group_laws, model.group_names.len(), &mut merged);
    let mut links = set.wall_links;
    wall_candidates(&set.walls, &mut links, &s.x_m, &s.y_m, &b.radius_m, &vec![false; b.len()], set.skin_m);
    let contacts = |f: &mut dyn FnMut(u32, u32, u32)| merged.iter().for_each(|c| f(c.i, c.j, c.law));
    critical_step_of(contacts, &links, &set.walls, b, s, &model.laws, params.local_damping, &set.order)
}

/// Is `(x, y)` outside the `domain` `[x0, y0, x1, y1]`?
pub(super) fn outside(domain: [f64; 4], x: f64, y: f64) -> bool {
    let [x0, y0, x1, y1] = domain;
    !((x0..=x1).contains(&x) && (y0..=y1).contains(&y))
}

/// The error of ball `id` (model id) found outside the domain at `step`.
pub(super) fn left_domain(step: u64, id: u32, x: f64, y: f64) -> Error {
    let cause = "the motion is unbounded: time step too large for the stiffness, or a ball is not held by any \
                 contact or wall"
        .to_string();
    Error::Unstable { step, quantity: format!("ball {id} at ({x:.4e}, {y:.4e}) m left the domain"), cause }
}

/// The critical step of the ball–ball contacts `(i, j, law)` that `contacts` visits in canonical
/// `(i, j)` order (solver ids) and the wall links, at the state's positions.
#[allow(clippy::too_many_arguments)]
fn critical_step_of(
    contacts: impl FnOnce(&mut dyn FnMut(u32, u32, u32)),
    wall_links: &[WallLink],
    walls: &[WallBody],
    b: &Bodies,
    state: &State,
    laws: &[ContactLaw],
    damping: f64,
    order: &[u32],
) -> Result<f64> {
    let (x, y) = (&state.x_m, &state.y_m);
    let mut springs = Vec::with_capacity(wall_links.len());
    let mut bad = None;
    contacts(&mut |i, j, law| {
        let (i, j) = (i as usize, j as usize);
        let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
        let d = (dx * dx + dy * dy).sqrt();
        if d.is_nan() || d <= 0.0 {
            bad.get_or_insert((i, j));
            return;
        }
        let law = &laws[law as usize];
        springs.push(SpringRow {
            i,
            j: Some(j),
            normal: [dx / d, dy / d],
            kn_n_per_m: law.kn_n_per_m,
            ks_n_per_m: law.ks_n_per_m,
        });
    });
    if let Some((i, j)) = bad {
        let (i, j) = (order[i], order[j]);
        return Err(Error::Invalid(format!("balls {i} and {j} have coincident centres")));
    }
    for l in wall_links {
        let w = &walls[l.wall as usize];
        let k = l.ball as usize;
        springs.push(SpringRow {
            i: k,
            j: None,
            normal: w.gap([x[k], y[k]], b.radius_m[k]).1,
            kn_n_per_m: w.kn_n_per_m,
            ks_n_per_m: if w.friction > 0.0 { w.ks_n_per_m } else { 0.0 },
        });
    }
    Ok(critical_step_s((1.0 + damping) * lambda_bound(&springs, &b.radius_m, &b.mass_kg, &b.inertia_kg_m2)))
}

impl Simulation {
    /// The critical step of the current contacts (the kernel's layout) and wall links, s.
    pub(super) fn critical_step(&self) -> Result<f64> {
        let lay = &self.kernel.layout;
        let contacts = |f: &mut dyn FnMut(u32, u32, u32)| lay.for_each(|i, j, lane| f(i, j, lay.law[lane]));
        critical_step_of(
            contacts,
            &self.wall_links,
            &self.walls,
            &self.bodies,
            &self.state,
            &self.laws,
            self.damping,
            &self.order,
        )
    }

    /// The contacts that formed raised the stiffness bound: the step `dt_s` exceeds the new
    /// critical step `crit`. Reduce it to the run's fraction of `crit` (see [`Simulation::dt_s`]);
    /// below [`MIN_DT_REDUCTION`] of the initial step, stop with the reason.
    pub(super) fn reduce_step(&mut self, crit: f64) -> Result<()> {
        let reduced = self.dt_fraction * crit;
        if !(reduced.is_finite() && reduced >= MIN_DT_REDUCTION * self.initial_dt_s) {
            return Err(Error::Unstable {
                step: self.counters.steps,
                quantity: format!(
                    "the critical time step fell to {:.4e} s, below {} of the initial step {:.4e} s, after new contacts \
                     formed",
                    crit, MIN_DT_REDUCTION, self.initial_dt_s
                ),
                cause: "balls are driven deep into each other or into a wall (the contacts' stiffness bound rose more \
                        than a hundredfold): the loading is far from quasi-static, or a wall is much stiffer than the \
                        balls"
                    .into(),
            });
        }
        self.dt_s = reduced;
        self.dt_crit_s = crit;
        self.counters.dt_reductions += 1;
        Ok(())
    }
}
