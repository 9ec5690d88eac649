//! What an implementation under test is given and what the grader reads of its answer: an
//! [`Executor`] runs a [`Problem`] (the crate's own [`Model`] and [`Protocol`]) and returns
//! [`Measurements`], which the grader reads as a [`Response`]; hcpdem's oracles are executors too
//! ([`StaticOracle`], [`DemOracle`]).

use crate::cases::{DynamicProblem, DynamicRun, Method};
use crate::dynamics::DemParams;
use crate::error::Result;
use crate::exec::{Dem, Executor, LinearStatic, Measurements, Observer, Protocol, SequentiallyLinear, SolveError};
use crate::model::Model;

/// What a solver is asked to compute for one case.
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// The case id (for messages).
    pub case_id: &'a str,
    /// The bodies, contacts with their laws and bond state, walls, wall contacts and supports.
    pub model: &'a Model,
    /// One drive per wall, the load gauge and the termination: the protocol for the solver's
    /// [`Method`] (see the [module docs](super#how-a-solver-reads-a-problem)).
    pub protocol: &'a Protocol,
    /// The settings hcpdem's own DEM runs this case with. Only the densities (kg/m³, per group)
    /// matter to another explicit code: the protocol's ramp durations and velocities were chosen
    /// for them, so a code that uses other masses may not be quasi-static.
    pub dem: &'a DemParams,
}

/// The force of one of the model's initial ball–ball contacts at the end of the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Normal force, N, tension positive (the sign convention of [`crate::contact`]).
    pub fn_n: f64,
    /// Shear force, N, along `t = (−n_y, n_x)` with `n` from `i` to `j`.
    pub fs_n: f64,
}

/// One point of the load–displacement curve of the protocol's gauge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaugePoint {
    /// Gauge displacement along the gauge direction, m (see [`crate::lab::LoadGauge`]).
    pub displacement_m: f64,
    /// Gauge load, N, positive when the specimen resists the motion.
    pub load_n: f64,
}

/// The first bond that broke.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FirstBreak {
    /// Lower ball id of the bond.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Gauge load when it broke, N (just before the break's load drop).
    pub load_n: f64,
    /// Gauge displacement when it broke, m.
    pub displacement_m: f64,
}

/// What the grader reads of an executor's [`Measurements`]: the smallest set of results every
/// case of the suite can be graded on (the wall forces, the initial contacts' forces, the gauge
/// curve, the first break).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Response {
    /// Force the balls exert on each wall at the end of the run, N, in the model's wall order
    /// (empty when the solver does not report wall forces; box cases need them).
    pub wall_force_n: Vec<[f64; 2]>,
    /// Forces of the model's initial contacts at the end of the run, any order (box cases need
    /// every one of them).
    pub contacts: Vec<ContactForce>,
    /// The gauge's load against its displacement, in order from the start (a DEM's history
    /// samples, a static path's points; IDT cases need it up to the first break).
    pub curve: Vec<GaugePoint>,
    /// The first bond that broke during the run, if one did.
    pub first_break: Option<FirstBreak>,
}

impl From<&Measurements> for Response {
    fn from(m: &Measurements) -> Self {
        let c = &m.contacts;
        Response {
            wall_force_n: m.walls.iter().map(|w| w.force_n).collect(),
            contacts: (0..c.len())
                .filter(|&k| c.origin[k] != u32::MAX)
                .map(|k| ContactForce { i: c.i[k], j: c.j[k], fn_n: c.fn_n[k], fs_n: c.fs_n[k] })
                .collect(),
            curve: m
                .history
                .iter()
                .map(|s| GaugePoint { displacement_m: s.displacement_m, load_n: s.load_n })
                .collect(),
            first_break: m.breaks.first().map(|b| FirstBreak {
                i: b.i,
                j: b.j,
                load_n: b.load_n,
                displacement_m: b.displacement_m,
            }),
        }
    }
}

/// hcpdem's static oracle as an [`Executor`]: the linear solve ([`LinearStatic`], with the
/// active-set iteration for compression-only contacts), or, for a protocol that stops at the first
/// break, the sequentially linear path ([`SequentiallyLinear`], see the
/// [module docs](super#how-a-solver-reads-a-problem)).
#[derive(Debug, Clone, Copy, Default)]
pub struct StaticOracle;

impl Executor for StaticOracle {
    fn name(&self) -> String {
        "hcpdem static oracle".into()
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        if protocol.termination.first_break {
            SequentiallyLinear::default().run(model, protocol, observer)
        } else {
            LinearStatic::default().run(model, protocol, observer)
        }
    }
}

/// hcpdem's explicit DEM as an [`Executor`] ([`Dem`]) with each case's settings
/// ([`Problem::dem`]); [`Executor::run`] outside the suite uses the default settings.
#[derive(Debug, Clone, Copy, Default)]
pub struct DemOracle;

impl Executor for DemOracle {
    fn name(&self) -> String {
        "hcpdem DEM".into()
    }
    fn method(&self) -> Method {
        Method::Dynamic
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        Dem::default().run(model, protocol, observer)
    }
    fn run_problem(&self, problem: &Problem<'_>) -> Result<Measurements> {
        Dem::new(problem.dem.clone()).run(problem.model, problem.protocol, &mut crate::exec::Quiet)
    }
    fn run_dynamic(&self, problem: &DynamicProblem) -> std::result::Result<DynamicRun, SolveError> {
        Ok(super::dynamic::run_hcpdem(problem)?)
    }
}
