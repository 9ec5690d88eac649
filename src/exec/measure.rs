//! Measurements: what every [`Executor`](super::Executor) returns for a [`super::Protocol`] on a
//! [`crate::model::Model`], in one shape, so that reports, graders and theory never need to know
//! which solver ran. Observers see samples and events while a run goes (progress bars, history
//! writers live outside the library). Signs: `spec/conventions.md`.

use serde::Serialize;

use crate::contact::BondCheck;
use crate::dynamics::Energy;
use crate::statics::{PathEnd, StaticSolution};

/// State of one wall at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WallSample {
    /// Displacement from the initial position, m.
    pub displacement_m: [f64; 2],
    /// Velocity over the last step, m/s (zero in the static oracle).
    pub velocity_m_per_s: [f64; 2],
    /// Force the balls exert on the wall, N.
    pub force_n: [f64; 2],
}

/// One history sample of a run (a DEM sample, the linear solution, or one side of a path event).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// Step (DEM), or the event index of a static path.
    pub step: u64,
    /// Simulated time, s (0 for the static oracle).
    pub time_s: f64,
    /// The gauge's load, N (positive when the specimen resists, see [`super::LoadGauge`]).
    pub load_n: f64,
    /// The gauge's displacement along its direction, m.
    pub displacement_m: f64,
    /// Every wall, in the model's order (empty for the sequentially linear path, which does not
    /// compute wall forces).
    pub walls: Vec<WallSample>,
    /// Bonds broken so far `[tensile, shear]`.
    pub bonds_broken: [u64; 2],
    /// The last computed mean force ratio (infinite before the first check; 0 for the static
    /// oracle, which is in equilibrium by construction).
    pub unbalanced_ratio: f64,
    /// Energies, J, when the solver tracks them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<Energy>,
}

impl Sample {
    /// A sample of the gauge alone (no walls, time 0, no energies): what another implementation
    /// reports for one point of its load–displacement curve.
    pub fn gauge(step: u64, displacement_m: f64, load_n: f64) -> Self {
        Sample {
            step,
            time_s: 0.0,
            load_n,
            displacement_m,
            walls: Vec::new(),
            bonds_broken: [0, 0],
            unbalanced_ratio: 0.0,
            energy: None,
        }
    }
}

/// A bond that broke.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BondBreak {
    /// Step of the DEM (the event index of a static path).
    pub step: u64,
    /// Simulated time, s (`None` for the static oracle).
    pub time_s: Option<f64>,
    /// Index into [`crate::model::Model::contacts`].
    pub contact: u32,
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Groups (phases) of `i` and `j`, indices into [`crate::model::Model::group_names`].
    pub groups: [u32; 2],
    /// `tensile_break` or `shear_break`.
    pub mode: BondCheck,
    /// Normal force that exceeded the strength (tension positive), N.
    pub fn_n: f64,
    /// Shear force at the break, N.
    pub fs_n: f64,
    /// The gauge's load at that step, N.
    pub load_n: f64,
    /// The gauge's displacement at that step, m.
    pub displacement_m: f64,
}

/// Forces of every contact the solver carried at the end.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct ContactForces {
    /// Lower ball id.
    pub i: Vec<u32>,
    /// Higher ball id.
    pub j: Vec<u32>,
    /// Index into [`crate::model::Model::contacts`], `u32::MAX` for a contact formed during the run.
    pub origin: Vec<u32>,
    /// Normal force, N, tension positive.
    pub fn_n: Vec<f64>,
    /// Shear force, N.
    pub fs_n: Vec<f64>,
    /// Bond intact.
    pub bonded: Vec<bool>,
}

impl ContactForces {
    /// Forces of the model's `n_initial` initial contacts in the model's order (zero for one the
    /// solver no longer carries).
    pub fn initial(&self, n_initial: usize) -> (Vec<f64>, Vec<f64>) {
        let (mut fnn, mut fs) = (vec![0.0; n_initial], vec![0.0; n_initial]);
        for k in 0..self.origin.len() {
            let o = self.origin[k] as usize;
            if o < n_initial {
                fnn[o] = self.fn_n[k];
                fs[o] = self.fs_n[k];
            }
        }
        (fnn, fs)
    }
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.i.len()
    }
    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The static oracle solved the linear problem.
    Solved,
    /// The equilibrium criterion (and a servo's tolerance) was met.
    Equilibrium,
    /// The gauge displacement reached its limit.
    DisplacementLimit,
    /// The load fell below the set fraction of its peak after a bond broke.
    PostPeak,
    /// The first bond broke.
    FirstBreak,
    /// The step budget (the path's event budget) ran out before any criterion was met.
    MaxSteps,
    /// The sequentially linear path found no further event and has no displacement limit.
    NoEvent,
}

impl StopReason {
    /// Name as in JSON.
    pub fn name(self) -> &'static str {
        match self {
            StopReason::Solved => "solved",
            StopReason::Equilibrium => "equilibrium",
            StopReason::DisplacementLimit => "displacement_limit",
            StopReason::PostPeak => "post_peak",
            StopReason::FirstBreak => "first_break",
            StopReason::MaxSteps => "max_steps",
            StopReason::NoEvent => "no_event",
        }
    }
}

/// The DEM's own figures of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DemRun {
    /// Time step, s.
    pub dt_s: f64,
    /// Guaranteed-stable critical step, s.
    pub dt_crit_s: f64,
    /// Steps after the last ramp ended (the hold), or after the servo first reached its target.
    pub hold_steps: u64,
    /// Cell-grid contact searches.
    pub contact_searches: u64,
    /// Wall-clock seconds of the stepping (machine-dependent).
    pub wall_s: f64,
    /// Ball-steps per wall-clock second (machine-dependent).
    pub ball_steps_per_s: f64,
    /// First step at which a servo was within its tolerance of the target.
    pub servo_reached_step: Option<u64>,
    /// Where the step's time went, when the solver was asked to measure it.
    pub profile: Option<crate::dynamics::StepProfile>,
    /// Times the solver reduced its step because contacts that formed stiffened the assembly
    /// ([`crate::dynamics::Simulation::dt_s`]; `dt_s` is then the final step).
    #[serde(skip_serializing_if = "is_zero")]
    pub dt_reductions: u64,
    /// The step at the start, s, when it was reduced (`None`: never reduced).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_dt_s: Option<f64>,
    /// The step budget the run had at its end: the protocol's `max_steps`, stretched by the
    /// ratio of the steps when the step was reduced (the same simulated time).
    #[serde(skip)]
    pub max_steps: u64,
    /// FNV-1a digest of the final state ([`crate::dynamics::Simulation::digest`]).
    #[serde(skip)]
    pub final_state_digest: u64,
}

/// What the linear static solve cost and what was modelled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticCost {
    /// Unknowns solved for.
    pub dofs: usize,
    /// Whether rotation DOFs were modelled (dropped when `ks = 0`: they are then decoupled).
    pub rotation_modelled: bool,
    /// Stored lower-triangle matrix entries.
    pub matrix_nonzeros: usize,
    /// Assembly seconds.
    pub assembly_s: f64,
    /// Factorisation seconds.
    pub factor_s: f64,
    /// Solve + post-processing seconds.
    pub solve_s: f64,
    /// Equilibrium residual (see [`StaticSolution::relative_residual`]).
    pub relative_residual: f64,
    /// Balls whose rotation was pinned to remove a force-free counter-rotating (gear) mechanism:
    /// one per bipartite component of the contact graph (the square lattice; never HCP with ≥ 2
    /// columns). Forces are unaffected.
    pub rotations_pinned: Vec<u32>,
}

impl StaticCost {
    /// The cost of a solution.
    pub fn of(sol: &StaticSolution) -> Self {
        StaticCost {
            dofs: sol.dofs,
            rotation_modelled: sol.rotation_modelled,
            matrix_nonzeros: sol.matrix_nonzeros,
            assembly_s: sol.assembly_s,
            factor_s: sol.factor_s,
            solve_s: sol.solve_s,
            relative_residual: sol.relative_residual,
            rotations_pinned: sol.gear_pins.clone(),
        }
    }
    /// Seconds of assembly, factorisation and solve (machine-dependent).
    pub fn seconds(&self) -> f64 {
        self.assembly_s + self.factor_s + self.solve_s
    }
}

/// The sequentially linear path's own figures of a run ([`crate::statics::PathResult`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathRun {
    /// Why the path ended, in the path's own words.
    pub end: PathEnd,
    /// Events after the start.
    pub events: u64,
    /// Tangent stiffness `dP/dδ` of the segment ending at the first break (or the last one), N/m.
    pub tangent_stiffness_n_per_m: f64,
    /// Numeric factorisations (linear solves).
    pub factorisations: u64,
    /// Largest support reaction over the path divided by the load at that point.
    pub max_pin_reaction_over_load: f64,
    /// Largest support reaction at the end divided by the load there.
    pub end_pin_reaction_over_load: f64,
    /// Candidate wall contacts.
    pub candidates: usize,
    /// Unknowns.
    pub dofs: usize,
    /// Seconds spent (machine-dependent).
    pub seconds: f64,
}

fn is_zero(v: &u64) -> bool {
    *v == 0
}

/// What an executor measured over a protocol: the same shape for the DEM, the linear solve and the
/// sequentially linear path (each fills what it computes; its own figures are in `dem`, `statics`
/// or `path`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measurements {
    /// `static`, `sequentially_linear` or `dem` (another implementation: its own name).
    pub solver: &'static str,
    /// Why the run ended.
    pub stop: StopReason,
    /// Steps taken (DEM) or events (static path; 1 for a linear solve).
    pub steps: u64,
    /// Simulated time at the end, s.
    pub time_s: f64,
    /// Every wall at the end.
    pub walls: Vec<WallSample>,
    /// The gauge's load at the end, N.
    pub load_n: f64,
    /// The gauge's displacement at the end, m.
    pub displacement_m: f64,
    /// Largest gauge load seen, N, with its step and displacement.
    pub peak_load_n: f64,
    /// Step of the peak.
    pub peak_step: u64,
    /// Gauge displacement at the peak, m.
    pub peak_displacement_m: f64,
    /// The last mean force ratio computed (0 for the static oracle).
    pub final_ratio: f64,
    /// History samples (every `sample_every` steps and at the end; the linear solution; the
    /// path's saw-tooth, each event's load before and after it).
    pub history: Vec<Sample>,
    /// Bond breaks in the order they happened.
    pub breaks: Vec<BondBreak>,
    /// Balls that broke loose and left the domain, taken out of the run (DEM only; see
    /// [`crate::dynamics::Simulation::take_ejections`]).
    pub ejections: Vec<crate::dynamics::EjectionRecord>,
    /// Contact forces at the end (tension positive, spec/conventions.md).
    pub contacts: ContactForces,
    /// Energies at the end, J (when tracked).
    pub energy: Option<Energy>,
    /// The linear solve's figures (`None` for the other executors).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub statics: Option<StaticCost>,
    /// The sequentially linear path's figures (`None` for the other executors).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<PathRun>,
    /// DEM figures (`None` for the static executors).
    pub dem: Option<DemRun>,
}

impl Measurements {
    /// An empty record that stopped for `stop`: no walls, contacts, history or breaks, every load
    /// and displacement 0 — what another implementation starts from and fills in with what it
    /// computes (the [`conformance`](crate::conformance) suite reads the wall forces, the
    /// contact forces, the history's gauge curve and the first break).
    pub fn new(solver: &'static str, stop: StopReason) -> Self {
        Measurements {
            solver,
            stop,
            steps: 0,
            time_s: 0.0,
            walls: Vec::new(),
            load_n: 0.0,
            displacement_m: 0.0,
            peak_load_n: 0.0,
            peak_step: 0,
            peak_displacement_m: 0.0,
            final_ratio: 0.0,
            history: Vec::new(),
            breaks: Vec::new(),
            ejections: Vec::new(),
            contacts: ContactForces::default(),
            energy: None,
            statics: None,
            path: None,
            dem: None,
        }
    }
    /// Bonds broken `[tensile, shear]`.
    pub fn bonds_broken(&self) -> [u64; 2] {
        let t = self.breaks.iter().filter(|b| b.mode == BondCheck::TensileBreak).count() as u64;
        [t, self.breaks.len() as u64 - t]
    }
    /// The equilibrium criterion was met (always true for a linear static solve).
    pub fn converged(&self) -> bool {
        matches!(self.stop, StopReason::Equilibrium | StopReason::Solved)
    }
    /// The gauge load at `displacement_m`, N: linear between consecutive history samples that are
    /// apart in displacement (the first such pair that brackets it; a path's jumps at one
    /// displacement are skipped), else the last sample's load (0 without history).
    pub fn load_at(&self, displacement_m: f64) -> f64 {
        for w in self.history.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if displacement_m >= a.displacement_m
                && displacement_m <= b.displacement_m
                && b.displacement_m > a.displacement_m
            {
                let f = (displacement_m - a.displacement_m) / (b.displacement_m - a.displacement_m);
                return a.load_n + f * (b.load_n - a.load_n);
            }
        }
        self.history.last().map_or(0.0, |s| s.load_n)
    }
}

/// Watches a run from outside: progress bars, history writers and plots are observers that the
/// binary wires in; solvers and protocols never print.
pub trait Observer {
    /// A history sample; `fraction_done` is a rough estimate in `[0, 1]`.
    fn sample(&mut self, _sample: &Sample, _fraction_done: f64) {}
    /// A bond broke.
    fn bond_break(&mut self, _event: &BondBreak) {}
}

/// An observer that ignores everything.
pub struct Quiet;

impl Observer for Quiet {}

/// An observer from a closure over samples.
pub struct OnSample<F: FnMut(&Sample, f64)>(pub F);

impl<F: FnMut(&Sample, f64)> Observer for OnSample<F> {
    fn sample(&mut self, sample: &Sample, fraction_done: f64) {
        (self.0)(sample, fraction_done)
    }
}
