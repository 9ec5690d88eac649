//! The explicit solver: contacts, walls, the force–integrate step, energy and stability checks.

use serde::Serialize;

use super::kernel::layout::locality_order;
use super::kernel::{Kernel, MemoryFigures, SimdPath};
use super::params::DemParams;
use super::search::Grid;
use super::state::{Bodies, State};
use super::timestep::{SpringRow, critical_step_s, lambda_bound};
use crate::contact::{ContactLaw, ContactState, ball_wall};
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

/// A ball–wall contact. Initial contacts (`glued`, the model's bilateral wall contacts) are linear
/// springs that never break, exactly as in the static oracle; the others are compression-only.
/// On a wall with friction, a compressive contact also carries an incremental shear spring with
/// Coulomb slip (PFC's linear model, the wall taking the role of ball `i` without rotation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallLink {
    /// Wall index.
    pub wall: u32,
    /// Ball: the solver's index ([`Simulation::model_ball`] gives the model id).
    pub ball: u32,
    /// Initial (bilateral) contact.
    pub glued: bool,
    /// Normal force, N, tension positive.
    pub fn_n: f64,
    /// Shear force, N, along the contact tangent `t = (−n_y, n_x)` of the wall normal `n` (the
    /// ball–ball convention with the wall as `i`; zero on frictionless walls).
    pub fs_n: f64,
}

/// How a wall moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum WallDrive {
    /// Its position is prescribed from outside ([`Simulation::set_wall_displacement`]; fixed when
    /// never called). The default.
    Position,
    /// It moves at a constant prescribed velocity, m/s ([`Simulation::set_wall_velocity`]).
    Velocity([f64; 2]),
    /// Its normal velocity is controlled to hold a normal stress ([`Simulation::set_servo`]).
    Servo(Servo),
}

/// A stress servo on a wall (PFC's servo). Every step, after the forces at `x_n`, the wall's
/// inward normal velocity is set to
///
/// `v_n = clamp(G·(σ_target − σ_measured), ±v_max)`, `G = gain_factor · A / (Σk_n · dt)`,
///
/// with `σ = −(F_wall·n)/A` the compressive normal stress on the wall (**compression positive**,
/// `F_wall` the balls' force on the wall, `n` its inward normal), `A` the loaded area and `Σk_n` the
/// summed stiffness of the wall's force-carrying contacts (recomputed every step). Why this gain:
/// with the balls held still, one step changes the wall stress by `Σk_n·v_n·dt/A =
/// gain_factor·(σ_target − σ_measured)`, so the stress error shrinks by the factor
/// `1 − gain_factor` per step: stable for `0 < gain_factor < 2`, without overshoot for `≤ 1`. The
/// compliance of the specimen behind the contacts only lowers the effective factor. The wall is
/// massless, so `v_max` bounds how hard it can hit the specimen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Servo {
    /// Target compressive normal stress σ*, Pa (compression positive, tension negative).
    pub target_stress_pa: f64,
    /// Loaded area `A` (wall length × thickness), m².
    pub area_m2: f64,
    /// Relaxation factor of the gain, `0 < gain_factor ≤ 1`.
    pub gain_factor: f64,
    /// Velocity cap, m/s (> 0).
    pub max_velocity_m_per_s: f64,
}

/// A rigid wall (line or segment) with a prescribed position, a prescribed velocity or a servo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WallBody {
    /// Name.
    pub name: String,
    /// Current point of the line, m.
    pub point_m: [f64; 2],
    /// Initial point, m.
    pub initial_point_m: [f64; 2],
    /// Inward unit normal.
    pub normal: [f64; 2],
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m (used when `friction > 0`).
    pub ks_n_per_m: f64,
    /// Coulomb friction coefficient (0: frictionless).
    pub friction: f64,
    /// Force the balls exert on the wall at the current step, N.
    pub force_n: [f64; 2],
    /// End points of the segment at the start (`None`: an infinite line), m. The segment moves
    /// with the wall: its current ends are these plus `point_m − initial_point_m`.
    pub initial_segment_m: Option<[[f64; 2]; 2]>,
    /// How the wall moves.
    pub drive: WallDrive,
    /// Velocity of the wall over the last step, m/s (for a servo: the velocity it takes next).
    pub velocity_m_per_s: [f64; 2],
}

impl WallBody {
    /// Current end points of the segment (`None` for a line).
    pub fn segment_m(&self) -> Option<[[f64; 2]; 2]> {
        let o = [self.point_m[0] - self.initial_point_m[0], self.point_m[1] - self.initial_point_m[1]];
        self.initial_segment_m.map(|[a, b]| [[a[0] + o[0], a[1] + o[1]], [b[0] + o[0], b[1] + o[1]]])
    }

    /// Gap and unit normal (from the wall towards the ball) of a ball of radius `r` at `x`, see
    /// [`wall_gap`].
    pub fn gap(&self, x: [f64; 2], r: f64) -> (f64, [f64; 2]) {
        wall_gap(x, r, self.point_m, self.normal, self.segment_m())
    }

    /// Compressive normal stress on the wall over `area_m2`, Pa: `−(F·n)/A` (compression positive).
    pub fn normal_stress_pa(&self, area_m2: f64) -> f64 {
        -(self.force_n[0] * self.normal[0] + self.force_n[1] * self.normal[1]) / area_m2
    }
}

/// Gap (negative: overlap) and unit contact normal (pointing from the wall towards the ball) of a
/// ball of radius `r` centred at `x` against the wall line through `point` with inward normal
/// `normal`, or against the finite `segment` on that line. A line, or a ball whose centre projects
/// onto the segment's interior (end points included) on its inward side, gets the signed line
/// distance `(x − p)·n − r` and the wall normal (the same bits as [`ball_wall`]); a ball beyond an
/// end point is measured against that point: gap `|x − e| − r`, normal `(x − e)/|x − e|` (the end
/// caps act as points). A segment is a thin two-sided plate: a ball whose centre is behind it (it
/// went around an end, as material does around the edge of a loading strip) touches its back face,
/// gap `|(x − p)·n| − r` with the normal reversed — an infinite line is one-sided (balls stay inside
/// a box).
pub fn wall_gap(
    x: [f64; 2],
    r: f64,
    point: [f64; 2],
    normal: [f64; 2],
    segment: Option<[[f64; 2]; 2]>,
) -> (f64, [f64; 2]) {
    if let Some([a, b]) = segment {
        let e = [b[0] - a[0], b[1] - a[1]];
        let t = ((x[0] - a[0]) * e[0] + (x[1] - a[1]) * e[1]) / (e[0] * e[0] + e[1] * e[1]);
        if !(0.0..=1.0).contains(&t) {
            let c = if t < 0.0 { a } else { b };
            let d = [x[0] - c[0], x[1] - c[1]];
            let dist = (d[0] * d[0] + d[1] * d[1]).sqrt();
            if dist > 0.0 {
                return (dist - r, [d[0] / dist, d[1] / dist]);
            }
        }
        // the signed centre distance; `d − r` has the bits of `ball_wall`
        let d = (x[0] - point[0]) * normal[0] + (x[1] - point[1]) * normal[1];
        if d < 0.0 {
            return (-d - r, [-normal[0], -normal[1]]);
        }
        return (d - r, normal);
    }
    (ball_wall(x, r, point, normal), normal)
}

/// Energy bookkeeping, J. Balance: `wall_work = strain + kinetic + damping + slip + break`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Energy {
    /// Elastic energy in contact and wall springs `Σ F_n²/2k_n + F_s²/2k_s`.
    pub strain_j: f64,
    /// Kinetic energy (translation + rotation) `½ v_{n−½}·M v_{n+½}` (the leapfrog-consistent form).
    pub kinetic_j: f64,
    /// Dissipated by local damping.
    pub damping_j: f64,
    /// Dissipated by Coulomb slip.
    pub slip_j: f64,
    /// Elastic energy released by bond breaks.
    pub break_j: f64,
    /// Work done by the walls on the balls.
    pub wall_work_j: f64,
    /// Kinetic energy carried off by ejected balls ([`Simulation::take_ejections`]).
    pub ejected_j: f64,
}

impl Energy {
    /// `wall_work − (strain + kinetic + damping + slip + break + ejected)`.
    pub fn imbalance_j(&self) -> f64 {
        self.wall_work_j
            - (self.strain_j + self.kinetic_j + self.damping_j + self.slip_j + self.break_j + self.ejected_j)
    }
}

/// Counters of what happened during the run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Counters {
    /// Steps taken.
    pub steps: u64,
    /// Cell-grid contact searches run.
    pub contact_searches: u64,
    /// Bonds broken in tension.
    pub tensile_breaks: u64,
    /// Bonds broken in shear.
    pub shear_breaks: u64,
    /// Step of the first bond break.
    pub first_break_step: Option<u64>,
    /// Balls ejected (see [`Simulation::take_ejections`]).
    pub ejected: u64,
    /// Times the step was reduced because contacts that formed during the run raised the
    /// critical step's stiffness bound above it (see [`Simulation::dt_s`]).
    pub dt_reductions: u64,
}

/// The smallest fraction of its initial value the time step may be reduced to when new contacts
/// stiffen the assembly (1/10): contacts of the model's own laws raise the Gershgorin bound of a
/// ball by the few contacts it can gain (at most a handful in a 2D packing), a factor 2–3, so the
/// step falls by √2–√3; a hundred-fold stiffer assembly means balls driven deep into each other,
/// and the run stops with [`Error::Unstable`] naming it.
pub const MIN_DT_REDUCTION: f64 = 0.1;

/// A ball that broke loose and left the domain: taken out of the simulation (see
/// [`Simulation::take_ejections`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EjectionRecord {
    /// Step at which it was found outside the domain.
    pub step: u64,
    /// Simulated time then, s.
    pub time_s: f64,
    /// Ball id (the model's).
    pub ball: u32,
    /// Where it was, m.
    pub x_m: f64,
    /// Where it was, m.
    pub y_m: f64,
    /// Its speed, m/s.
    pub speed_m_per_s: f64,
    /// Its kinetic energy (translation and rotation), J.
    pub kinetic_j: f64,
}

/// A bond that broke during a step (drained by the caller with [`Simulation::take_breaks`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BreakRecord {
    /// Step at which it broke (the step's index before it was counted).
    pub step: u64,
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Index into [`Model::contacts`].
    pub origin: u32,
    /// Tensile or shear.
    pub mode: crate::contact::BondCheck,
    /// Trial normal force that broke it, N (tension positive).
    pub fn_n: f64,
    /// Trial shear force, N.
    pub fs_n: f64,
}

/// Wall-clock seconds spent in each phase of [`Simulation::step`] (machine-dependent).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct StepProfile {
    /// Cell-grid contact searches (only when the Verlet skin is used up).
    pub search_s: f64,
    /// The kernel's fused pass: the ball–ball contacts (kinematics, the contact-bond law,
    /// breakage, slip) and, chunk by chunk as their balls complete, damping and integration.
    pub ball_contacts_s: f64,
    /// Ball–wall contacts and wall drives.
    pub walls_s: f64,
    /// After the fused pass: supports, break records and the step's bookkeeping (the
    /// integration itself is in [`StepProfile::ball_contacts_s`]).
    pub integrate_s: f64,
    /// Steps measured.
    pub steps: u64,
}

/// The explicit DEM solver on one model.
///
/// Internally the balls are in the locality order of the kernel's layout
/// (`dynamics::kernel::layout`; the identity for every lattice this crate builds); every id the
/// solver reports or accepts is the model's, except [`WallLink::ball`], which is the solver's own
/// index ([`Simulation::model_ball`] maps it).
#[derive(Debug, Clone)]
pub struct Simulation {
    /// Constant ball properties (solver order).
    bodies: Bodies,
    /// Ball state (solver order; the force arrays are the accumulators of the step).
    state: State,
    /// The contact layout and the force pass.
    kernel: Kernel,
    /// Solver index → model id.
    order: Vec<u32>,
    /// Model id → solver index.
    rank: Vec<u32>,
    /// Walls.
    pub walls: Vec<WallBody>,
    /// Ball–wall contacts, sorted by `(wall, ball)`, glued ones first per wall (`ball` is the
    /// solver's index).
    pub wall_links: Vec<WallLink>,
    /// Time step, s: `dt_factor · dt_crit` (or the fixed `dt_s`) at the start. When contacts that
    /// form during the run raise the critical step's stiffness bound so that the step exceeds the
    /// new critical step, the step is reduced to the same fraction of the new critical step
    /// ([`Simulation::dt_fraction`]) — a deterministic function of the state, so the same input
    /// gives the same bits — and counted in [`Counters::dt_reductions`]; a run that never meets
    /// the condition keeps its initial step and its bits.
    pub dt_s: f64,
    /// The step at the start, s.
    pub initial_dt_s: f64,
    /// `dt_s / dt_crit_s` at the start (`dem.dt_factor`, or a fixed `dt_s` over the critical
    /// step): the fraction a reduced step keeps.
    pub dt_fraction: f64,
    /// Guaranteed-stable critical step `2/√((1 + α)·λ_bound)`, λ_bound a Gershgorin bound of the
    /// mass-scaled stiffness (see the [module docs](super)), s.
    pub dt_crit_s: f64,
    /// Energies (tracked when [`Simulation::track_energy`] is on).
    pub energy: Energy,
    /// Counters.
    pub counters: Counters,
    /// Track energy terms (costs ~20 % per step; off in benchmarks).
    pub track_energy: bool,
    /// Bond breaks not yet taken by the caller.
    pub breaks: Vec<BreakRecord>,
    /// Ejections not yet taken by the caller.
    pub ejections: Vec<EjectionRecord>,
    /// Balls taken out of the simulation (solver order).
    ejected: Vec<bool>,
    /// Where the step's time goes, when `Some` (set it to `Some(Default::default())` to measure;
    /// four clock reads per step).
    pub profile: Option<StepProfile>,
    /// Supports: `(ball (solver index), x, y, rotation, x₀, y₀)` — held degrees of freedom and the
    /// position they are held at.
    fixed: Vec<(usize, bool, bool, bool, f64, f64)>,
    /// Balls with a prescribed motion ([`Simulation::prescribe_motion`]), in the order prescribed.
    kinematic: Vec<Kinematic>,
    laws: Vec<ContactLaw>,
    group_laws: Vec<u32>,
    n_groups: usize,
    damping: f64,
    skin_m: f64,
    travel_m: f64,
    wall_travel_m: f64,
    wall_at_search_m: Vec<[f64; 2]>,
    domain: [f64; 4],
    grid: Grid,
    pairs: Vec<(u32, u32)>,
    scratch: Vec<Contact>,
    merged: Vec<Contact>,
    prev_wall_force_n: Vec<[f64; 2]>,
    prev_wall_point_m: Vec<[f64; 2]>,
    time_s: f64,
    any_driven: bool,
}

/// What the solver reports for a step (or a sample of the run).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Balance {
    /// Mean |net force| over balls, N.
    pub mean_unbalanced_n: f64,
    /// Mean |contact force| over active (force-carrying) contacts, ball–ball and ball–wall, N.
    pub mean_contact_n: f64,
    /// Their ratio (PFC's mean force ratio).
    pub ratio: f64,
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

impl Simulation {
    /// Set up the model at rest, with the bond state of [`Model::contacts`] (a bonded contact of a
    /// law without strengths never breaks) and the model's initial wall contacts (bilateral or
    /// compression-only as [`crate::model::WallContact::bilateral`] says).
    pub fn new(model: &Model, params: &DemParams) -> Result<Self> {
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
        let walls: Vec<WallBody> = model
            .walls
            .iter()
            .map(|w| WallBody {
                name: w.name.clone(),
                point_m: w.point_m,
                initial_point_m: w.point_m,
                normal: w.normal,
                kn_n_per_m: w.kn_n_per_m,
                ks_n_per_m: w.ks_n_per_m,
                friction: w.friction,
                force_n: [0.0; 2],
                initial_segment_m: w.segment_m,
                drive: WallDrive::Position,
                velocity_m_per_s: [0.0; 2],
            })
            .collect();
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
        let nw = walls.len();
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
            skin_m: params.skin_fraction * rmin,
            travel_m: 0.0,
            wall_travel_m: 0.0,
            wall_at_search_m: walls.iter().map(|w| w.point_m).collect(),
            domain: [x0 - span, y0 - span, x1 + span, y1 + span],
            grid: Grid::default(),
            pairs: Vec::new(),
            scratch: contacts,
            merged: Vec::new(),
            prev_wall_force_n: vec![[0.0; 2]; nw],
            prev_wall_point_m: walls.iter().map(|w| w.point_m).collect(),
            walls,
            time_s: 0.0,
            any_driven: false,
        };
        // the model's contacts wait in the scratch list; the first search merges them
        sim.search()?;
        sim.dt_crit_s = sim.critical_step()?;
        sim.dt_s = match params.dt_s {
            Some(dt) if dt > sim.dt_crit_s => {
                return Err(Error::OutOfRange {
                    field: "dem.dt_s".into(),
                    value: dt,
                    allowed: format!("0 < dt_s ≤ dt_crit = {:.6e} s (the guaranteed-stable step)", sim.dt_crit_s),
                });
            }
            Some(dt) => dt,
            None => params.dt_factor * sim.dt_crit_s,
        };
        if !sim.dt_s.is_finite() {
            return Err(Error::Invalid(
                "no contact or wall holds any ball: the critical time step is undefined".into(),
            ));
        }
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

    fn critical_step(&self) -> Result<f64> {
        let (x, y) = (&self.state.x_m, &self.state.y_m);
        let lay = &self.kernel.layout;
        let mut springs = Vec::with_capacity(lay.count + self.wall_links.len());
        let mut bad = None;
        lay.for_each(|i, j, lane| {
            let (i, j) = (i as usize, j as usize);
            let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
            let d = (dx * dx + dy * dy).sqrt();
            if d.is_nan() || d <= 0.0 {
                bad.get_or_insert((i, j));
                return;
            }
            let law = &self.laws[lay.law[lane] as usize];
            springs.push(SpringRow {
                i,
                j: Some(j),
                normal: [dx / d, dy / d],
                kn_n_per_m: law.kn_n_per_m,
                ks_n_per_m: law.ks_n_per_m,
            });
        });
        if let Some((i, j)) = bad {
            let (i, j) = (self.order[i], self.order[j]);
            return Err(Error::Invalid(format!("balls {i} and {j} have coincident centres")));
        }
        for l in &self.wall_links {
            let w = &self.walls[l.wall as usize];
            let k = l.ball as usize;
            springs.push(SpringRow {
                i: k,
                j: None,
                normal: w.gap([x[k], y[k]], self.bodies.radius_m[k]).1,
                kn_n_per_m: w.kn_n_per_m,
                ks_n_per_m: if w.friction > 0.0 { w.ks_n_per_m } else { 0.0 },
            });
        }
        let b = &self.bodies;
        Ok(critical_step_s((1.0 + self.damping) * lambda_bound(&springs, &b.radius_m, &b.mass_kg, &b.inertia_kg_m2)))
    }

    /// Move wall `w` to `initial point + displacement_m` (applied at the next step). An error
    /// when the wall is driven by a velocity or a servo (a wall has one drive).
    pub fn set_wall_displacement(&mut self, w: usize, displacement_m: [f64; 2]) -> Result<()> {
        let dt = self.dt_s;
        let wall = self.wall_mut(w)?;
        if wall.drive != WallDrive::Position {
            return Err(Error::Invalid(format!(
                "wall '{}' has a prescribed velocity or a servo: its displacement cannot also be prescribed",
                wall.name
            )));
        }
        let p = [wall.initial_point_m[0] + displacement_m[0], wall.initial_point_m[1] + displacement_m[1]];
        if dt > 0.0 {
            wall.velocity_m_per_s = [(p[0] - wall.point_m[0]) / dt, (p[1] - wall.point_m[1]) / dt];
        }
        self.move_wall(w, p);
        Ok(())
    }

    /// Give wall `w` a constant prescribed velocity, m/s (from the next step on).
    pub fn set_wall_velocity(&mut self, w: usize, velocity_m_per_s: [f64; 2]) -> Result<()> {
        let wall = self.wall_mut(w)?;
        if !velocity_m_per_s.iter().all(|v| v.is_finite()) {
            return Err(Error::Invalid(format!("wall '{}': the prescribed velocity must be finite", wall.name)));
        }
        if matches!(wall.drive, WallDrive::Servo(_)) {
            return Err(Error::Invalid(format!(
                "wall '{}' has a servo: its velocity cannot also be prescribed",
                wall.name
            )));
        }
        wall.drive = WallDrive::Velocity(velocity_m_per_s);
        wall.velocity_m_per_s = velocity_m_per_s;
        self.any_driven = true;
        Ok(())
    }

    /// Put a stress servo on wall `w` (see [`Servo`] for the control law and its gain). An error
    /// naming the bad field when a parameter is out of range or the wall already has a prescribed
    /// velocity or servo.
    pub fn set_servo(&mut self, w: usize, servo: Servo) -> Result<()> {
        let wall = self.wall_mut(w)?;
        if wall.drive != WallDrive::Position {
            return Err(Error::Invalid(format!(
                "wall '{}' already has a prescribed velocity or a servo: a wall has one drive",
                wall.name
            )));
        }
        if !(servo.target_stress_pa.is_finite() && servo.target_stress_pa != 0.0) {
            return Err(Error::OutOfRange {
                field: "dem.servo_stress_pa".into(),
                value: servo.target_stress_pa,
                allowed: "finite and ≠ 0 (compression positive)".into(),
            });
        }
        for (field, v, allowed) in [
            ("servo.area_m2", servo.area_m2, "> 0"),
            ("dem.servo_gain_factor", servo.gain_factor, "0 < gain_factor ≤ 1"),
            ("dem.servo_max_velocity_m_per_s", servo.max_velocity_m_per_s, "> 0"),
        ] {
            if !(v.is_finite() && v > 0.0) || (field == "dem.servo_gain_factor" && v > 1.0) {
                return Err(Error::OutOfRange { field: field.into(), value: v, allowed: allowed.into() });
            }
        }
        wall.drive = WallDrive::Servo(servo);
        self.any_driven = true;
        Ok(())
    }

    fn wall_mut(&mut self, w: usize) -> Result<&mut WallBody> {
        let n = self.walls.len();
        self.walls
            .get_mut(w)
            .ok_or_else(|| Error::Invalid(format!("wall index {w} out of range (the model has {n} walls)")))
    }

    fn move_wall(&mut self, w: usize, p: [f64; 2]) {
        self.walls[w].point_m = p;
        self.wall_travel_m = self
            .wall_travel_m
            .max(((p[0] - self.wall_at_search_m[w][0]).powi(2) + (p[1] - self.wall_at_search_m[w][1]).powi(2)).sqrt());
    }

    /// Velocity-driven and servo walls take their velocity for the next step (after the forces at
    /// `x_n`) and move by `v·dt`.
    fn drive_walls(&mut self) {
        let dt = self.dt_s;
        for w in 0..self.walls.len() {
            let wall = &self.walls[w];
            let v = match wall.drive {
                WallDrive::Position => continue,
                WallDrive::Velocity(v) => v,
                WallDrive::Servo(sv) => {
                    let sigma = wall.normal_stress_pa(sv.area_m2);
                    let err = sv.target_stress_pa - sigma;
                    let k_sum: f64 = self
                        .wall_links
                        .iter()
                        .filter(|l| l.wall as usize == w && (l.glued || l.fn_n != 0.0))
                        .map(|_| wall.kn_n_per_m)
                        .sum();
                    let cap = sv.max_velocity_m_per_s;
                    let vn = if k_sum > 0.0 {
                        (sv.gain_factor * sv.area_m2 / (k_sum * dt) * err).clamp(-cap, cap)
                    } else {
                        cap * err.signum()
                    };
                    [vn * wall.normal[0], vn * wall.normal[1]]
                }
            };
            let p = [wall.point_m[0] + v[0] * dt, wall.point_m[1] + v[1] * dt];
            self.walls[w].velocity_m_per_s = v;
            self.move_wall(w, p);
        }
    }

    /// Rebuild the contact lists from a cell-grid search; keeps the state of surviving contacts,
    /// keeps every bonded contact, adds touching-candidate pairs within the skin.
    fn search(&mut self) -> Result<()> {
        self.check_domain()?;
        let s = &self.state;
        let b = &self.bodies;
        self.grid.pairs_within(&s.x_m, &s.y_m, &b.radius_m, self.skin_m, &self.ejected, &mut self.pairs);
        // the current contacts in canonical order: the layout's, or before the first search the
        // model's (left in `scratch` by `new`)
        let mut old = std::mem::take(&mut self.scratch);
        if self.kernel.layout.chunk_blocks.is_empty() {
            self.kernel.layout.n = b.len();
        } else {
            old.clear();
            self.collect_contacts(&mut old, false);
        }
        let mut merged = std::mem::take(&mut self.merged);
        merged.clear();
        let (mut a, mut p) = (0, 0);
        let mut added = false;
        while a < old.len() || p < self.pairs.len() {
            let ka = old.get(a).map(|c| (c.i, c.j));
            let kp = self.pairs.get(p).copied();
            match (ka, kp) {
                (Some(x), Some(y)) if x == y => {
                    merged.push(old[a]);
                    a += 1;
                    p += 1;
                }
                (Some(x), Some(y)) if x < y => {
                    if old[a].state.bonded {
                        merged.push(old[a]);
                    }
                    a += 1;
                }
                (Some(_), None) => {
                    if old[a].state.bonded {
                        merged.push(old[a]);
                    }
                    a += 1;
                }
                (_, Some((i, j))) => {
                    let (gi, gj) = (b.group[i as usize] as usize, b.group[j as usize] as usize);
                    merged.push(Contact {
                        i,
                        j,
                        law: self.group_laws[gi * self.n_groups + gj],
                        origin: u32::MAX,
                        state: ContactState::default(),
                    });
                    added = true;
                    p += 1;
                }
                (None, None) => break,
            }
        }
        self.kernel.layout.rebuild(b.len(), self.laws.len(), &merged);
        old.clear();
        self.scratch = old;
        self.merged = merged;
        // wall candidates: glued links stay; other balls within the skin of a wall become candidates
        let ejected = &self.ejected;
        self.wall_links.retain(|l| (l.glued || l.fn_n != 0.0) && !ejected[l.ball as usize]);
        let mut links = std::mem::take(&mut self.wall_links);
        let have: Vec<(u32, u32)> = links.iter().map(|l| (l.wall, l.ball)).collect();
        for (w, wall) in self.walls.iter().enumerate() {
            for k in (0..b.len()).filter(|&k| !self.ejected[k]) {
                let gap = wall.gap([s.x_m[k], s.y_m[k]], b.radius_m[k]).0;
                if gap < self.skin_m && have.binary_search(&(w as u32, k as u32)).is_err() {
                    links.push(WallLink { wall: w as u32, ball: k as u32, glued: false, fn_n: 0.0, fs_n: 0.0 });
                    added = true;
                }
            }
        }
        links.sort_by_key(|l| (l.wall, l.ball));
        self.wall_links = links;
        self.travel_m = 0.0;
        self.wall_travel_m = 0.0;
        for (w, wall) in self.walls.iter().enumerate() {
            self.wall_at_search_m[w] = wall.point_m;
        }
        self.counters.contact_searches += 1;
        if added && self.dt_s > 0.0 {
            let crit = self.critical_step()?;
            if self.dt_s > crit {
                self.reduce_step(crit)?;
            }
        }
        Ok(())
    }

    /// The contacts that formed raised the stiffness bound: the step `dt_s` exceeds the new
    /// critical step `crit`. Reduce it to the run's fraction of `crit` (see [`Simulation::dt_s`]);
    /// below [`MIN_DT_REDUCTION`] of the initial step, stop with the reason.
    fn reduce_step(&mut self, crit: f64) -> Result<()> {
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

    /// A ball outside the domain is an error — unless it broke loose (none of its bonds left, bonds
    /// have broken): then it is a fragment ejected from the specimen, and it is taken out of the
    /// simulation (held where it is, in no contact, its kinetic energy booked as
    /// [`Energy::ejected_j`]) and recorded ([`Simulation::take_ejections`]), as PFC deletes a ball
    /// that leaves its domain.
    fn check_domain(&mut self) -> Result<()> {
        let [x0, y0, x1, y1] = self.domain;
        for k in 0..self.bodies.len() {
            if self.ejected[k] {
                continue;
            }
            let (x, y) = (self.state.x_m[k], self.state.y_m[k]);
            if !((x0..=x1).contains(&x) && (y0..=y1).contains(&y)) {
                let (kk, id) = (k as u32, self.order[k]);
                let mut held = false;
                let lay = &self.kernel.layout;
                lay.for_each(|i, j, lane| held |= (i == kk || j == kk) && lay.bonded(lane));
                let broke = self.counters.tensile_breaks + self.counters.shear_breaks > 0;
                if !held && broke {
                    self.eject(k);
                    continue;
                }
                let cause = "the motion is unbounded: time step too large for the stiffness, or a ball is not held \
                             by any contact or wall"
                    .to_string();
                return Err(Error::Unstable {
                    step: self.counters.steps,
                    quantity: format!("ball {id} at ({x:.4e}, {y:.4e}) m left the domain"),
                    cause,
                });
            }
        }
        Ok(())
    }

    /// Take ball `k` (solver order) out of the simulation: see [`Simulation::check_domain`].
    fn eject(&mut self, k: usize) {
        let (s, b) = (&mut self.state, &self.bodies);
        let (vx, vy, w) = (s.vx_m_per_s[k], s.vy_m_per_s[k], s.omega_rad_per_s[k]);
        let kinetic_j = 0.5 * b.mass_kg[k] * (vx * vx + vy * vy) + 0.5 * b.inertia_kg_m2[k] * w * w;
        self.ejections.push(EjectionRecord {
            step: self.counters.steps,
            time_s: self.time_s,
            ball: self.order[k],
            x_m: s.x_m[k],
            y_m: s.y_m[k],
            speed_m_per_s: (vx * vx + vy * vy).sqrt(),
            kinetic_j,
        });
        (s.vx_m_per_s[k], s.vy_m_per_s[k], s.omega_rad_per_s[k]) = (0.0, 0.0, 0.0);
        // held where it is, as a support is (in no contact, it feels no force either)
        self.fixed.push((k, true, true, true, s.x_m[k], s.y_m[k]));
        self.ejected[k] = true;
        self.energy.ejected_j += kinetic_j;
        self.counters.ejected += 1;
    }

    /// One step: forces at `x_n` (walls, then contacts), damped velocities `v_{n+½}` and positions
    /// `x_{n+1}` — the contacts and the integration fused in one pass of the kernel
    /// (`dynamics::kernel`). Allocates nothing unless a contact search is due or a bond breaks.
    pub fn step(&mut self) -> Result<()> {
        let clock = self.profile.is_some().then(std::time::Instant::now);
        if 2.0 * self.travel_m + self.wall_travel_m >= self.skin_m {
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
        self.travel_m += out.vmax2.sqrt() * dt;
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
            self.travel_m += fastest * dt;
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

    fn unstable_nan(&self) -> Error {
        let s = &self.state;
        let bad = (0..self.bodies.len())
            .find(|&k| !(s.x_m[k].is_finite() && s.vx_m_per_s[k].is_finite() && s.vy_m_per_s[k].is_finite()))
            .map_or(0, |k| self.order[k]);
        Error::Unstable {
            step: self.counters.steps,
            quantity: format!("non-finite velocity or position of ball {bad}"),
            cause: format!(
                "numerical blow-up: dt = {:.4e} s against dt_crit = {:.4e} s, or non-finite input",
                self.dt_s, self.dt_crit_s
            ),
        }
    }

    /// Ball–wall forces; wall forces and (trapezoidal) wall work.
    fn wall_forces(&mut self) {
        let s = &mut self.state;
        let dt = self.dt_s;
        for wall in self.walls.iter_mut() {
            wall.force_n = [0.0; 2];
        }
        let mut slip_j = 0.0;
        for l in self.wall_links.iter_mut() {
            let wall = &mut self.walls[l.wall as usize];
            let k = l.ball as usize;
            let r = self.bodies.radius_m[k];
            let (gap, n) = wall.gap([s.x_m[k], s.y_m[k]], r);
            let f = if l.glued || gap < 0.0 { wall.kn_n_per_m * gap } else { 0.0 };
            l.fn_n = f;
            if wall.friction > 0.0 {
                // shear at the contact point: the wall is `i` (no rotation), the ball `j`
                let t = [-n[1], n[0]];
                let (wv, w) = (wall.velocity_m_per_s, s.omega_rad_per_s[k]);
                let ds = ((s.vx_m_per_s[k] - wv[0]) * t[0] + (s.vy_m_per_s[k] - wv[1]) * t[1] - r * w) * dt;
                if f < 0.0 {
                    let trial = l.fs_n + wall.ks_n_per_m * ds;
                    let cap = wall.friction * -f;
                    l.fs_n = if trial.abs() > cap { cap.copysign(trial) } else { trial };
                    if self.track_energy && trial.abs() > cap {
                        // the capped force's work over the slip (as the kernel's ball–ball slip work)
                        slip_j += cap * (trial.abs() - cap) / wall.ks_n_per_m;
                    }
                } else {
                    l.fs_n = 0.0;
                }
                let fs = l.fs_n;
                s.fx_n[k] -= f * n[0] + fs * t[0];
                s.fy_n[k] -= f * n[1] + fs * t[1];
                s.moment_n_m[k] += r * fs;
                wall.force_n[0] += f * n[0] + fs * t[0];
                wall.force_n[1] += f * n[1] + fs * t[1];
                continue;
            }
            s.fx_n[k] -= f * n[0];
            s.fy_n[k] -= f * n[1];
            wall.force_n[0] += f * n[0];
            wall.force_n[1] += f * n[1];
        }
        self.energy.slip_j += slip_j;
        if self.track_energy {
            for (w, wall) in self.walls.iter().enumerate() {
                let (p0, f0) = (self.prev_wall_point_m[w], self.prev_wall_force_n[w]);
                let dp = [wall.point_m[0] - p0[0], wall.point_m[1] - p0[1]];
                self.energy.wall_work_j -=
                    0.5 * ((f0[0] + wall.force_n[0]) * dp[0] + (f0[1] + wall.force_n[1]) * dp[1]);
            }
        }
        for (w, wall) in self.walls.iter().enumerate() {
            self.prev_wall_point_m[w] = wall.point_m;
            self.prev_wall_force_n[w] = wall.force_n;
        }
    }

    /// Recompute the elastic energy of contacts and walls (O(contacts); call when sampling).
    pub fn update_strain_energy(&mut self) {
        let mut e = 0.0;
        let laws = &self.laws;
        self.for_each_contact(|c| {
            let law = &laws[c.law as usize];
            e += c.state.fn_n * c.state.fn_n / (2.0 * law.kn_n_per_m);
            if law.ks_n_per_m > 0.0 {
                e += c.state.fs_n * c.state.fs_n / (2.0 * law.ks_n_per_m);
            }
        });
        for l in &self.wall_links {
            let w = &self.walls[l.wall as usize];
            e += l.fn_n * l.fn_n / (2.0 * w.kn_n_per_m);
            if w.friction > 0.0 {
                e += l.fs_n * l.fs_n / (2.0 * w.ks_n_per_m);
            }
        }
        self.energy.strain_j = e;
    }

    /// PFC's mean force ratio at the current step (forces of the last [`Simulation::step`]).
    pub fn balance(&self) -> Balance {
        let n = self.bodies.len();
        let unb = self.kernel.unbalanced_sum_n;
        let (mut sum, mut count) = (0.0, 0usize);
        self.for_each_contact(|c| {
            let f = (c.state.fn_n * c.state.fn_n + c.state.fs_n * c.state.fs_n).sqrt();
            if f > 0.0 {
                sum += f;
                count += 1;
            }
        });
        for l in &self.wall_links {
            if l.fn_n != 0.0 {
                sum += l.fn_n.abs();
                count += 1;
            }
        }
        let mean_unbalanced_n = if n > 0 { unb / n as f64 } else { 0.0 };
        let mean_contact_n = if count > 0 { sum / count as f64 } else { 0.0 };
        let ratio = if mean_contact_n > 0.0 { mean_unbalanced_n / mean_contact_n } else { f64::INFINITY };
        Balance { mean_unbalanced_n, mean_contact_n, ratio }
    }

    /// Check the energy against blow-up: kinetic energy far above the work put in.
    pub fn check_energy(&self) -> Result<()> {
        let e = &self.energy;
        let budget = e.wall_work_j.abs() + e.strain_j + 1e-300;
        if !e.kinetic_j.is_finite() || e.kinetic_j > 10.0 * budget {
            return Err(Error::Unstable {
                step: self.counters.steps,
                quantity: format!("kinetic energy {:.4e} J against {:.4e} J of wall work", e.kinetic_j, e.wall_work_j),
                cause: format!(
                    "energy is growing: dt = {:.4e} s, dt_crit = {:.4e} s — lower [dem] dt_factor",
                    self.dt_s, self.dt_crit_s
                ),
            });
        }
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
    fn for_each_contact(&self, mut f: impl FnMut(Contact)) {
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
    fn collect_contacts(&self, out: &mut Vec<Contact>, with_normal: bool) {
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

    /// FNV-1a hash of the bits of the whole state (positions, velocities, rotations, contact
    /// forces and bond flags, in the model's order): equal digests mean bit-identical states.
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: u64| {
            for byte in v.to_le_bytes() {
                h ^= byte as u64;
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        let s = &self.state;
        for arr in [&s.x_m, &s.y_m, &s.vx_m_per_s, &s.vy_m_per_s, &s.omega_rad_per_s, &s.rotation_rad] {
            for &k in &self.rank {
                eat(arr[k as usize].to_bits());
            }
        }
        for c in self.contacts() {
            eat(((c.i as u64) << 32) | c.j as u64);
            eat(c.state.fn_n.to_bits());
            eat(c.state.fs_n.to_bits());
            eat(c.state.bonded as u64);
        }
        for w in &self.walls {
            eat(w.force_n[0].to_bits());
            eat(w.force_n[1].to_bits());
        }
        h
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

/// A wall's geometry: unit normal, and a segment of positive length on the wall's line.
fn check_wall(k: usize, w: &crate::model::Wall) -> Result<()> {
    let n2 = w.normal[0] * w.normal[0] + w.normal[1] * w.normal[1];
    if (n2 - 1.0).abs() > 1e-12 || n2.is_nan() {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].normal ('{}')", w.name),
            value: n2.sqrt(),
            allowed: "a unit vector (|n| = 1 within 1e-12)".into(),
        });
    }
    if !(w.friction.is_finite() && w.friction >= 0.0 && w.ks_n_per_m.is_finite() && w.ks_n_per_m >= 0.0) {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].friction / ks_n_per_m ('{}')", w.name),
            value: w.friction,
            allowed: "finite values ≥ 0".into(),
        });
    }
    if w.friction > 0.0 && w.ks_n_per_m <= 0.0 {
        return Err(Error::OutOfRange {
            field: format!("walls[{k}].ks_n_per_m ('{}')", w.name),
            value: w.ks_n_per_m,
            allowed: "> 0 when the wall has friction (the shear spring carries the friction force)".into(),
        });
    }
    if let Some([a, b]) = w.segment_m {
        let e = [b[0] - a[0], b[1] - a[1]];
        let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
        let along = (e[0] * w.normal[0] + e[1] * w.normal[1]).abs();
        let off = ((a[0] - w.point_m[0]) * w.normal[0] + (a[1] - w.point_m[1]) * w.normal[1]).abs();
        if !(len.is_finite() && len > 0.0 && along <= 1e-9 * len && off <= 1e-9 * len) {
            return Err(Error::Invalid(format!(
                "walls[{k}].segment_m ('{}'): the end points must be distinct and lie on the wall line \
                 through point_m perpendicular to normal",
                w.name
            )));
        }
    }
    Ok(())
}
