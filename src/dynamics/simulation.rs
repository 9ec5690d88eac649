//! The explicit solver's state and its step: set-up and renumbering into the solver's order, the
//! force–integrate step (walls, the kernel's fused pass, prescribed motion, supports), queries
//! (contacts, positions, velocities) and accessors. The other jobs are in their own files:
//! walls and drives ([`super::walls`]), diagnostics and energy ([`super::diagnostics`]), the
//! neighbour search ([`super::search`]), the critical step ([`super::timestep`]), the step's
//! workspace ([`super::workspace`]).

use serde::Serialize;

use super::diagnostics::{BreakRecord, Counters, EjectionRecord, Energy, StepProfile};
use super::kernel::layout::locality_order;
use super::kernel::{Kernel, MemoryFigures, SimdPath};
use super::params::DemParams;
use super::state::{Bodies, State};
use super::walls::{WallBody, WallLink, check_wall};
use super::workspace::Workspace;
use crate::contact::{ContactLaw, ContactState};
use crate::error::{Error, Result};
use crate::model::Model;

/// A ball–ball contact of the running simulation (forces in the convention of [`crate::contact`]),
/// as [`Simulation::contacts`] reports it: model ball ids, `i < j`. The normal force is the one of
/// the last step (`k_n·gap` at the positions the forces were evaluated at; zero before the first
/// step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Contact {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Law index into [`Model::laws`].
    pub law: u32,
    /// Index into [`Model::contacts`] for an initial contact, `u32::MAX` for one formed later.
    pub origin: u32,
    /// Forces and bond flag.
    pub state: ContactState,
}

/// The explicit DEM solver on one model.
///
/// Internally the balls are in the locality order of the kernel's layout
/// (`dynamics::kernel::layout`; the identity for every lattice this crate builds); every id the
/// solver reports or accepts is the model's, except [`WallLink::ball`], which is the solver's own
/// index ([`Simulation::model_ball`] maps it).
///
/// The fields are private: read them through the accessors ([`Simulation::walls`],
/// [`Simulation::dt_s`], [`Simulation::energy`], [`Simulation::counters`], …).
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Constant ball properties (solver order).
    pub(super) bodies: Bodies,
    /// Ball state (solver order; the force arrays are the accumulators of the step).
    pub(super) state: State,
    /// The contact layout and the force pass.
    pub(super) kernel: Kernel,
    /// Solver index → model id.
    pub(super) order: Vec<u32>,
    /// Model id → solver index.
    pub(super) rank: Vec<u32>,
    /// Walls ([`Simulation::walls`]).
    pub(super) walls: Vec<WallBody>,
    /// Ball–wall contacts ([`Simulation::wall_links`]).
    pub(super) wall_links: Vec<WallLink>,
    /// Time step, s ([`Simulation::dt_s`]).
    pub(super) dt_s: f64,
    /// The step at the start, s.
    pub(super) initial_dt_s: f64,
    /// `dt_s / dt_crit_s` at the start ([`Simulation::dt_fraction`]).
    pub(super) dt_fraction: f64,
    /// Guaranteed-stable critical step, s ([`Simulation::dt_crit_s`]).
    pub(super) dt_crit_s: f64,
    /// Energies (tracked when `track_energy` is on).
    pub(super) energy: Energy,
    /// Counters.
    pub(super) counters: Counters,
    /// Track energy terms (costs ~20 % per step; off in benchmarks).
    pub(super) track_energy: bool,
    /// Bond breaks not yet taken by the caller.
    pub(super) breaks: Vec<BreakRecord>,
    /// Ejections not yet taken by the caller.
    pub(super) ejections: Vec<EjectionRecord>,
    /// Balls taken out of the simulation (solver order).
    pub(super) ejected: Vec<bool>,
    /// Where the step's time goes, when `Some`.
    pub(super) profile: Option<StepProfile>,
    /// Supports: `(ball (solver index), x, y, rotation, x₀, y₀)` — held degrees of freedom and the
    /// position they are held at.
    pub(super) fixed: Vec<(usize, bool, bool, bool, f64, f64)>,
    /// Balls with a prescribed motion ([`Simulation::prescribe_motion`]), in the order prescribed.
    kinematic: Vec<Kinematic>,
    pub(super) laws: Vec<ContactLaw>,
    pub(super) group_laws: Vec<u32>,
    pub(super) n_groups: usize,
    pub(super) damping: f64,
    pub(super) skin_m: f64,
    /// The model's extent plus its size on every side: `[x0, y0, x1, y1]`, m.
    pub(super) domain: [f64; 4],
    /// The step's private workspace (search buffers, Verlet travel, the walls' last step).
    pub(super) ws: Workspace,
    pub(super) time_s: f64,
    pub(super) any_driven: bool,
}

/// A ball whose motion is prescribed: its velocity for the coming steps and its position and
/// rotation at the start of the current step (solver index).
#[derive(Debug, Clone, Copy)]
struct Kinematic {
    ball: usize,
    velocity_m_per_s: [f64; 2],
    omega_rad_per_s: f64,
    at_step_start: [f64; 3],
}

/// The model set up for the solver (validated, renumbered into the solver's order, at rest): what
/// [`Simulation::new`] and [`super::critical_step`] share.
pub(super) struct Setup {
    pub(super) bodies: Bodies,
    pub(super) state: State,
    pub(super) order: Vec<u32>,
    pub(super) rank: Vec<u32>,
    /// The model's contacts, solver ids, sorted by `(i, j)`.
    pub(super) contacts: Vec<Contact>,
    pub(super) walls: Vec<WallBody>,
    /// The model's wall contacts, solver ids, sorted by `(wall, ball)`.
    pub(super) wall_links: Vec<WallLink>,
    pub(super) skin_m: f64,
    pub(super) domain: [f64; 4],
}

impl Setup {
    /// Validate `params` and the model's walls and supports, renumber the balls into the
    /// kernel's locality order and put the model at rest.
    pub(super) fn new(model: &Model, params: &DemParams) -> Result<Self> {
        params.validate()?;
        let order = locality_order(&model.balls.x_m, &model.balls.y_m, &model.balls.radius_m);
        let mut rank = vec![0u32; order.len()];
        for (k, &m) in order.iter().enumerate() {
            rank[m as usize] = k as u32;
        }
        let bodies = Bodies::from_model(model, &params.group_densities(model)?).permuted(&order);
        let state = State::at_rest(model).permuted(&order);
        let mut contacts: Vec<Contact> = model
            .contacts
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let (a, b) = (rank[c.i as usize], rank[c.j as usize]);
                Contact {
                    i: a.min(b),
                    j: a.max(b),
                    law: c.law,
                    origin: k as u32,
                    state: ContactState { fn_n: 0.0, fs_n: 0.0, bonded: c.bonded },
                }
            })
            .collect();
        contacts.sort_by_key(|c| (c.i, c.j));
        let walls: Vec<WallBody> = model.walls.iter().map(WallBody::from_model).collect();
        for (k, w) in model.walls.iter().enumerate() {
            check_wall(k, w)?;
        }
        if let Some(f) = model.fixed.iter().find(|f| f.ball as usize >= model.balls.len()) {
            return Err(Error::Invalid(format!(
                "model.fixed: ball {} does not exist (the model has {} balls)",
                f.ball,
                model.balls.len()
            )));
        }
        let mut wall_links: Vec<WallLink> = model
            .wall_contacts
            .iter()
            .map(|wc| WallLink {
                wall: wc.wall,
                ball: rank[wc.ball as usize],
                glued: wc.bilateral,
                fn_n: 0.0,
                fs_n: 0.0,
            })
            .collect();
        wall_links.sort_by_key(|l| (l.wall, l.ball));
        let rmin = bodies.radius_m.iter().fold(f64::INFINITY, |a, &b| a.min(b));
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for k in 0..bodies.len() {
            let r = bodies.radius_m[k];
            x0 = x0.min(state.x_m[k] - r);
            x1 = x1.max(state.x_m[k] + r);
            y0 = y0.min(state.y_m[k] - r);
            y1 = y1.max(state.y_m[k] + r);
        }
        let span = (x1 - x0).max(y1 - y0);
        Ok(Setup {
            bodies,
            state,
            order,
            rank,
            contacts,
            walls,
            wall_links,
            skin_m: params.skin_fraction * rmin,
            domain: [x0 - span, y0 - span, x1 + span, y1 + span],
        })
    }
}

impl Simulation {
    /// Set up the model at rest, with the bond state of [`Model::contacts`] (a bonded contact of a
    /// law without strengths never breaks) and the model's initial wall contacts (bilateral or
    /// compression-only as [`crate::model::WallContact::bilateral`] says).
    pub fn new(model: &Model, params: &DemParams) -> Result<Self> {
        let Setup { bodies, state, order, rank, contacts, walls, wall_links, skin_m, domain } =
            Setup::new(model, params)?;
        let n = bodies.len();
        let fixed = model
            .fixed
            .iter()
            .map(|f| {
                let k = f.ball as usize;
                (rank[k] as usize, f.x, f.y, f.rotation, model.balls.x_m[k], model.balls.y_m[k])
            })
            .collect();
        let mut sim = Simulation {
            kernel: Kernel::new(&model.laws, n, params.simd_path),
            bodies,
            state,
            order,
            rank,
            wall_links,
            dt_s: 0.0,
            initial_dt_s: 0.0,
            dt_fraction: 0.0,
            dt_crit_s: 0.0,
            energy: Energy::default(),
            counters: Counters::default(),
            track_energy: params.track_energy,
            breaks: Vec::new(),
            ejections: Vec::new(),
            ejected: vec![false; n],
            profile: params.profile.then(StepProfile::default),
            fixed,
            kinematic: Vec::new(),
            laws: model.laws.clone(),
            group_laws: model.group_laws.clone(),
            n_groups: model.group_names.len(),
            damping: params.local_damping,
            skin_m,
            domain,
            // the model's contacts wait in the scratch list; the first search merges them
            ws: Workspace::new(&walls, contacts),
            walls,
            time_s: 0.0,
            any_driven: false,
        };
        sim.search()?;
        sim.dt_crit_s = sim.critical_step()?;
        sim.dt_s = params.time_step_s(sim.dt_crit_s)?;
        sim.initial_dt_s = sim.dt_s;
        sim.dt_fraction = sim.dt_s / sim.dt_crit_s;
        Ok(sim)
    }

    /// The bond breaks since the last call, in the order they happened.
    pub fn take_breaks(&mut self) -> Vec<BreakRecord> {
        std::mem::take(&mut self.breaks)
    }

    /// The balls ejected since the last call: each broke loose from the specimen (none of its
    /// bonds left) and left the domain (the model's extent plus its size on every side), and was
    /// taken out of the simulation there — held where it was, in no contact.
    pub fn take_ejections(&mut self) -> Vec<EjectionRecord> {
        std::mem::take(&mut self.ejections)
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The walls, in the model's order, with their current positions, drives and the force the
    /// balls exerted on each at the last step.
    pub fn walls(&self) -> &[WallBody] {
        &self.walls
    }

    /// Ball–wall contacts, sorted by `(wall, ball)`, glued ones first per wall (`ball` is the
    /// solver's index, [`Simulation::model_ball`] maps it).
    pub fn wall_links(&self) -> &[WallLink] {
        &self.wall_links
    }

    /// Drop every ball–wall contact, the glued (bilateral) ones included: from now on a ball
    /// meets a wall only through the compression-only contacts the next searches form from the
    /// geometry.
    pub fn release_wall_contacts(&mut self) {
        self.wall_links.clear();
    }

    /// Time step, s: `dt_factor · dt_crit` (or the fixed `dt_s`) at the start. When contacts that
    /// form during the run raise the critical step's stiffness bound so that the step exceeds the
    /// new critical step, the step is reduced to the same fraction of the new critical step
    /// ([`Simulation::dt_fraction`]) — a deterministic function of the state, so the same input
    /// gives the same bits — and counted in [`Counters::dt_reductions`]; a run that never meets
    /// the condition keeps its initial step and its bits.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The step at the start, s.
    pub fn initial_dt_s(&self) -> f64 {
        self.initial_dt_s
    }

    /// `dt_s / dt_crit_s` at the start (`dem.dt_factor`, or a fixed `dt_s` over the critical
    /// step): the fraction a reduced step keeps.
    pub fn dt_fraction(&self) -> f64 {
        self.dt_fraction
    }

    /// Guaranteed-stable critical step `2/√((1 + α)·λ_bound)`, λ_bound a Gershgorin bound of the
    /// mass-scaled stiffness (see the [module docs](super) and [`super::critical_step`]), s.
    pub fn dt_crit_s(&self) -> f64 {
        self.dt_crit_s
    }

    /// Energies (tracked when [`Simulation::track_energy`] is on; the strain energy is updated by
    /// [`Simulation::update_strain_energy`]).
    pub fn energy(&self) -> &Energy {
        &self.energy
    }

    /// Counters of what happened during the run.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Are the energy terms tracked (costs ~20 % per step)?
    pub fn track_energy(&self) -> bool {
        self.track_energy
    }

    /// Track the energy terms from the next step on, or stop (benchmarks).
    pub fn set_track_energy(&mut self, on: bool) {
        self.track_energy = on;
    }

    /// Bond breaks not yet taken by the caller ([`Simulation::take_breaks`]).
    pub fn breaks(&self) -> &[BreakRecord] {
        &self.breaks
    }

    /// Ejections not yet taken by the caller ([`Simulation::take_ejections`]).
    pub fn ejections(&self) -> &[EjectionRecord] {
        &self.ejections
    }

    /// Where the step's time goes, when measured (`dem.profile`).
    pub fn profile(&self) -> Option<StepProfile> {
        self.profile
    }

    /// Measure where the step's time goes from now on (`true`: from zero; four clock reads per
    /// step), or stop measuring (`false`).
    pub fn set_profile(&mut self, on: bool) {
        self.profile = on.then(StepProfile::default);
    }

    /// One step: forces at `x_n` (walls, then contacts), damped velocities `v_{n+½}` and positions
    /// `x_{n+1}` — the contacts and the integration fused in one pass of the kernel
    /// (`dynamics::kernel`). Allocates nothing unless a contact search is due or a bond breaks.
    pub fn step(&mut self) -> Result<()> {
        let clock = self.profile.is_some().then(std::time::Instant::now);
        if 2.0 * self.ws.travel_m + self.ws.wall_travel_m >= self.skin_m {
            self.search()?;
        }
        let t_search = clock.map(|c| c.elapsed().as_secs_f64());
        // the wall forces at x_n go into the (zero) force accumulators; the sweep adds the contacts
        self.wall_forces();
        if self.any_driven {
            self.drive_walls();
        }
        let t_walls = clock.map(|c| c.elapsed().as_secs_f64());
        let (dt, alpha) = (self.dt_s, self.damping);
        for m in &mut self.kinematic {
            let s = &self.state;
            m.at_step_start = [s.x_m[m.ball], s.y_m[m.ball], s.rotation_rad[m.ball]];
        }
        let out = if self.track_energy {
            self.kernel.sweep::<true>(&mut self.state, &self.bodies, &self.laws, dt, alpha)
        } else {
            self.kernel.sweep::<false>(&mut self.state, &self.bodies, &self.laws, dt, alpha)
        };
        let t_sweep = clock.map(|c| c.elapsed().as_secs_f64());
        let ev = out.events;
        self.counters.tensile_breaks += ev.tensile;
        self.counters.shear_breaks += ev.shear;
        if !ev.breaks.is_empty() {
            let step = self.counters.steps;
            self.counters.first_break_step.get_or_insert(step);
            let first = self.breaks.len();
            for b in &ev.breaks {
                let (i, j) = (self.order[b.i as usize], self.order[b.j as usize]);
                self.breaks.push(BreakRecord {
                    step,
                    i: i.min(j),
                    j: i.max(j),
                    origin: b.origin,
                    mode: b.mode,
                    fn_n: b.fn_n,
                    fs_n: b.fs_n,
                });
            }
            self.breaks[first..].sort_by_key(|b| (b.i, b.j));
        }
        if let Some((i, j)) = out.bad {
            let (i, j) = (self.order[i as usize], self.order[j as usize]);
            return Err(Error::Unstable {
                step: self.counters.steps,
                quantity: format!("balls {} and {} have coincident centres", i.min(j), i.max(j)),
                cause: "a blow-up or an invalid model put two centres on top of each other".into(),
            });
        }
        if self.track_energy {
            self.energy.slip_j += ev.slip_j;
            self.energy.break_j += ev.break_j;
            self.energy.kinetic_j = out.kinetic_j;
            self.energy.damping_j += out.damping_j;
        }
        self.ws.travel_m += out.vmax2.sqrt() * dt;
        if !self.kinematic.is_empty() {
            // prescribed motion replaces the integrated one (positions from x_n, not x_{n+1})
            let s = &mut self.state;
            let mut fastest = 0.0f64;
            for m in &self.kinematic {
                let (k, [vx, vy], w, [x, y, th]) = (m.ball, m.velocity_m_per_s, m.omega_rad_per_s, m.at_step_start);
                (s.vx_m_per_s[k], s.vy_m_per_s[k], s.omega_rad_per_s[k]) = (vx, vy, w);
                (s.x_m[k], s.y_m[k], s.rotation_rad[k]) = (x + vx * dt, y + vy * dt, th + w * dt);
                fastest = fastest.max((vx * vx + vy * vy).sqrt());
            }
            self.ws.travel_m += fastest * dt;
        }
        if !self.fixed.is_empty() {
            // supports: the held velocities are zero at every half step, so they contribute no
            // kinetic energy or damping to the bookkeeping of `integrate`
            let s = &mut self.state;
            for &(k, fx, fy, fr, x0, y0) in &self.fixed {
                if fx {
                    s.vx_m_per_s[k] = 0.0;
                    s.x_m[k] = x0;
                }
                if fy {
                    s.vy_m_per_s[k] = 0.0;
                    s.y_m[k] = y0;
                }
                if fr {
                    s.omega_rad_per_s[k] = 0.0;
                    s.rotation_rad[k] = 0.0;
                }
            }
        }
        if let (Some(c), Some(p)) = (clock, self.profile.as_mut()) {
            let (a, w, b) = (t_search.unwrap_or(0.0), t_walls.unwrap_or(0.0), t_sweep.unwrap_or(0.0));
            p.search_s += a;
            p.walls_s += w - a;
            p.ball_contacts_s += b - w;
            p.integrate_s += c.elapsed().as_secs_f64() - b;
            p.steps += 1;
        }
        if !out.vsum2.is_finite() {
            return Err(self.unstable_nan());
        }
        self.time_s += self.dt_s;
        self.counters.steps += 1;
        Ok(())
    }

    /// Forces of the model's initial contacts, in the order of [`Model::contacts`] (zero for a
    /// contact no longer in the list).
    pub fn initial_contact_forces(&self, n_initial: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut fnn, mut fs) = (vec![0.0; n_initial], vec![0.0; n_initial]);
        self.for_each_contact(|c| {
            if (c.origin as usize) < n_initial {
                fnn[c.origin as usize] = c.state.fn_n;
                fs[c.origin as usize] = c.state.fs_n;
            }
        });
        (fnn, fs)
    }

    /// Number of ball–ball contacts (bonds and touching or near pairs).
    pub fn contact_count(&self) -> usize {
        self.kernel.layout.count
    }

    /// The ball–ball contacts with model ids (`i < j`), sorted by `(i, j)`, with the forces of the
    /// last step (allocates; for reports, not for a loop over steps).
    pub fn contacts(&self) -> Vec<Contact> {
        let mut out = Vec::with_capacity(self.kernel.layout.count);
        self.for_each_contact(|c| out.push(c));
        for c in &mut out {
            let (i, j) = (self.order[c.i as usize], self.order[c.j as usize]);
            (c.i, c.j) = (i.min(j), i.max(j));
        }
        if !self.is_identity_order() {
            out.sort_by_key(|c| (c.i, c.j));
        }
        out
    }

    /// Every contact in the solver's canonical order, solver ids, with its forces.
    pub(super) fn for_each_contact(&self, mut f: impl FnMut(Contact)) {
        let lay = &self.kernel.layout;
        lay.for_each(|i, j, lane| {
            f(Contact {
                i,
                j,
                law: lay.law[lane],
                origin: lay.origin[lane],
                state: ContactState {
                    fn_n: self.normal_force(i as usize, j as usize, lane),
                    fs_n: lay.fs_n[lane],
                    bonded: lay.bonded(lane),
                },
            })
        });
    }

    /// The current contacts in canonical order into `out` (normal forces only when `with_normal`).
    pub(super) fn collect_contacts(&self, out: &mut Vec<Contact>, with_normal: bool) {
        let lay = &self.kernel.layout;
        lay.for_each(|i, j, lane| {
            let fn_n = if with_normal { self.normal_force(i as usize, j as usize, lane) } else { 0.0 };
            out.push(Contact {
                i,
                j,
                law: lay.law[lane],
                origin: lay.origin[lane],
                state: ContactState { fn_n, fs_n: lay.fs_n[lane], bonded: lay.bonded(lane) },
            });
        });
    }

    /// The normal force of a contact at the last force evaluation: `k_n·gap` at the positions of
    /// that evaluation, zero for an unbonded contact whose gap is open — the same operations as
    /// the force pass, so the same bits as the force it applied (a broken bond is unbonded; a
    /// tensile break had an open gap, a shear break keeps `k_n·gap` in compression).
    fn normal_force(&self, i: usize, j: usize, lane: usize) -> f64 {
        if !self.kernel.evaluated {
            return 0.0;
        }
        let (x, y, r) = (&self.kernel.x_prev, &self.kernel.y_prev, &self.bodies.radius_m);
        let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
        let gap = (dx * dx + dy * dy).sqrt() - r[i] - r[j];
        let lay = &self.kernel.layout;
        if !lay.bonded(lane) && gap > 0.0 { 0.0 } else { self.kernel.laws.kn[lay.law[lane] as usize] * gap }
    }

    fn is_identity_order(&self) -> bool {
        self.order.iter().enumerate().all(|(k, &m)| m as usize == k)
    }

    /// Number of balls.
    pub fn ball_count(&self) -> usize {
        self.bodies.len()
    }

    /// The solver index of a model ball (see [`WallLink::ball`]).
    pub fn solver_ball(&self, model_ball: u32) -> u32 {
        self.rank[model_ball as usize]
    }

    /// The model id of a solver index.
    pub fn model_ball(&self, solver_ball: u32) -> u32 {
        self.order[solver_ball as usize]
    }

    /// Centre of model ball `k`, m.
    pub fn position_m(&self, k: usize) -> [f64; 2] {
        let q = self.rank[k] as usize;
        [self.state.x_m[q], self.state.y_m[q]]
    }

    /// Velocity `v_{n+½}` of model ball `k` after the last step, m/s, and its angular velocity,
    /// rad/s.
    pub fn velocity(&self, k: usize) -> ([f64; 2], f64) {
        let (s, q) = (&self.state, self.rank[k] as usize);
        ([s.vx_m_per_s[q], s.vy_m_per_s[q]], s.omega_rad_per_s[q])
    }

    /// A copy of the kinematic state in the model's ball order (the force arrays are zero: they
    /// are the step's accumulators).
    pub fn state_snapshot(&self) -> State {
        let mut s = self.state.permuted(&self.rank);
        for f in [&mut s.fx_n, &mut s.fy_n, &mut s.moment_n_m] {
            f.fill(0.0);
        }
        s
    }

    /// Accumulated rotation of model ball `k`, rad.
    pub fn rotation_rad(&self, k: usize) -> f64 {
        self.state.rotation_rad[self.rank[k] as usize]
    }

    /// Set the velocity of model ball `k` (m/s) and its angular velocity (rad/s), taking effect
    /// at the next step.
    pub fn set_velocity(&mut self, k: usize, velocity_m_per_s: [f64; 2], omega_rad_per_s: f64) {
        let (s, q) = (&mut self.state, self.rank[k] as usize);
        (s.vx_m_per_s[q], s.vy_m_per_s[q], s.omega_rad_per_s[q]) =
            (velocity_m_per_s[0], velocity_m_per_s[1], omega_rad_per_s);
    }

    /// Prescribe the motion of model ball `k` from the next step on: after each step's force pass
    /// its velocity `v_{n+½}` is `velocity_m_per_s` and its angular velocity `omega_rad_per_s`
    /// (instead of being integrated from its forces and local damping), and it moves by
    /// `dt·v_{n+½}` and turns by `dt·ω_{n+½}` — PFC's `ball fix velocity spin` with the velocities
    /// set. The forces on it are still computed (its contacts act on their other balls with them)
    /// but do not move it. Call it again to change the velocities (a rigid rotation changes them
    /// every step); `None` makes the ball free again (it keeps its last velocity `v_{n−½}`).
    /// Supports ([`Model::fixed`]) still hold their degrees of freedom. The energy terms of
    /// [`Simulation::energy`] count the integrated, not the prescribed, velocity of such a ball: do
    /// not read the energy balance of a run with prescribed balls.
    pub fn prescribe_motion(&mut self, k: usize, motion: Option<([f64; 2], f64)>) -> Result<()> {
        let n = self.bodies.len();
        if k >= n {
            return Err(Error::Invalid(format!("prescribe_motion: ball {k} does not exist (the model has {n} balls)")));
        }
        let q = self.rank[k] as usize;
        self.kinematic.retain(|m| m.ball != q);
        if let Some((v, w)) = motion {
            if !(v[0].is_finite() && v[1].is_finite() && w.is_finite()) {
                return Err(Error::Invalid(format!("prescribe_motion: ball {k}: the velocities must be finite")));
            }
            self.kinematic.push(Kinematic {
                ball: q,
                velocity_m_per_s: v,
                omega_rad_per_s: w,
                at_step_start: [0.0; 3],
            });
        }
        Ok(())
    }

    /// Mass of model ball `k`, kg.
    pub fn mass_kg(&self, k: usize) -> f64 {
        self.bodies.mass_kg[self.rank[k] as usize]
    }

    /// The SIMD path of the force pass (default: the widest this CPU supports).
    pub fn simd_path(&self) -> SimdPath {
        self.kernel.path
    }

    /// Run the force pass on `path` from now on; an error when this CPU cannot. Every path gives
    /// the same bits.
    pub fn set_simd_path(&mut self, path: SimdPath) -> Result<()> {
        if !path.is_supported() {
            return Err(Error::Invalid(format!(
                "SIMD path {} is not supported by this CPU (supported: {})",
                path.name(),
                SimdPath::supported().iter().map(|p| p.name()).collect::<Vec<_>>().join(", ")
            )));
        }
        self.kernel.path = path;
        Ok(())
    }

    /// Bytes per ball and per contact, and the bytes one step moves per ball.
    pub fn memory(&self) -> MemoryFigures {
        self.kernel.memory(&self.bodies, &self.state)
    }
}
