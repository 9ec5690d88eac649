//! The interface an implementation under test provides: a [`Solver`] reads a [`Problem`] (the
//! crate's own [`Model`] and [`Protocol`]) and returns a [`Response`]; hcpdem's two oracles
//! implement it ([`StaticOracle`], [`DemOracle`]).

use crate::cases::Method;
use crate::dynamics::DemParams;
use crate::error::Error;
use crate::lab::{self, Measurements, Protocol, Quiet};
use crate::model::Model;
use crate::statics::{self, PathSpec, PathStop, RotationDofs};

/// The error a solver may return: anything that implements [`std::error::Error`] (`?` converts).
pub type SolveError = Box<dyn std::error::Error + Send + Sync>;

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

/// What a solver returns: the smallest set of results every case of the suite can be graded on.
/// [`Measurements`] (what hcpdem's solvers return) converts into it.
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

/// An implementation under test.
pub trait Solver {
    /// Name in reports.
    fn name(&self) -> String;
    /// Static (a linear small-strain solve) or dynamic (an explicit code run in time): decides
    /// the protocol the solver is given and the tolerances it is held to.
    fn method(&self) -> Method;
    /// Solve one problem.
    fn solve(&mut self, problem: &Problem<'_>) -> Result<Response, SolveError>;
    /// Run one dynamic case (`spec/cases-dynamic.md`, [`super::dynamic_case`]): every recorded
    /// series and the bond breaks. The default says the solver does not run dynamic cases.
    fn run_dynamic(&mut self, problem: &crate::cases::DynamicProblem) -> Result<crate::cases::DynamicRun, SolveError> {
        let _ = problem;
        Err(super::dynamic::not_dynamic(&self.name()).into())
    }
}

impl<S: Solver + ?Sized> Solver for &mut S {
    fn name(&self) -> String {
        (**self).name()
    }
    fn method(&self) -> Method {
        (**self).method()
    }
    fn solve(&mut self, problem: &Problem<'_>) -> Result<Response, SolveError> {
        (**self).solve(problem)
    }
    fn run_dynamic(&mut self, problem: &crate::cases::DynamicProblem) -> Result<crate::cases::DynamicRun, SolveError> {
        (**self).run_dynamic(problem)
    }
}

/// hcpdem's static oracle as a [`Solver`]: the linear solve [`lab::run_static_protocol`], or, for
/// a protocol that stops at the first break, the sequentially linear path
/// [`statics::sequentially_linear`] (see the [module docs](super#how-a-solver-reads-a-problem)).
#[derive(Debug, Clone, Copy, Default)]
pub struct StaticOracle;

impl Solver for StaticOracle {
    fn name(&self) -> String {
        "hcpdem static oracle".into()
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn solve(&mut self, problem: &Problem<'_>) -> Result<Response, SolveError> {
        if problem.protocol.termination.first_break {
            return Ok(static_path(problem.model, problem.protocol)?);
        }
        if statics::has_unilateral(problem.model) {
            return Ok(unilateral(problem.model, problem.protocol)?);
        }
        let (m, _) = lab::run_static_protocol(problem.model, problem.protocol, RotationDofs::Auto, &mut Quiet)?;
        Ok(Response::from(&m))
    }
}

/// hcpdem's explicit DEM as a [`Solver`]: [`lab::run_dem_protocol`] with the case's settings.
#[derive(Debug, Clone, Copy, Default)]
pub struct DemOracle;

impl Solver for DemOracle {
    fn name(&self) -> String {
        "hcpdem DEM".into()
    }
    fn method(&self) -> Method {
        Method::Dynamic
    }
    fn solve(&mut self, problem: &Problem<'_>) -> Result<Response, SolveError> {
        let (m, _) = lab::run_dem_protocol(problem.model, problem.protocol, problem.dem, &mut Quiet)?;
        Ok(Response::from(&m))
    }
    fn run_dynamic(&mut self, problem: &crate::cases::DynamicProblem) -> Result<crate::cases::DynamicRun, SolveError> {
        Ok(super::dynamic::run_hcpdem(problem)?)
    }
}

/// The static reading of a box protocol on a model with compression-only contacts
/// ([`statics::solve_unilateral`]): the wall forces and every initial contact's forces.
fn unilateral(model: &Model, protocol: &Protocol) -> Result<Response, Error> {
    protocol.check(model)?;
    let disp = lab::static_displacements(model, protocol)?;
    let sol = statics::solve_unilateral(model, &disp, RotationDofs::Auto)?.solution;
    let contacts = model
        .contacts
        .iter()
        .enumerate()
        .map(|(k, c)| ContactForce { i: c.i, j: c.j, fn_n: sol.contact_fn_n[k], fs_n: sol.contact_fs_n[k] })
        .collect();
    Ok(Response { wall_force_n: sol.wall_force_n, contacts, curve: Vec::new(), first_break: None })
}

/// The static reading of a protocol that stops at the first break: the drives' displacements per
/// unit gauge displacement `δ`, contacts may form with every ball within
/// `displacement_limit + 2·R_max` of a wall, the path up to the first break.
fn static_path(model: &Model, protocol: &Protocol) -> Result<Response, Error> {
    protocol.check(model)?;
    let disp = lab::static_displacements(model, protocol)?;
    let g = &protocol.gauge;
    let rate = g.walls.iter().map(|&w| disp[w as usize][0] * g.direction[0] + disp[w as usize][1] * g.direction[1]);
    let rate = rate.sum::<f64>() / g.walls.len() as f64;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::Invalid(format!(
            "protocol.gauge: the drives move the gauge walls by {rate} along the gauge direction (must be > 0)"
        )));
    }
    let limit = protocol.termination.displacement_limit_m.ok_or_else(|| {
        Error::Invalid("protocol.termination: a first-break protocol needs displacement_limit_m (static path)".into())
    })?;
    let r_max = model.balls.radius_m.iter().copied().fold(0.0, f64::max);
    let spec = PathSpec {
        wall_direction: disp.iter().map(|d| [d[0] / rate, d[1] / rate]).collect(),
        gauge_walls: g.walls.clone(),
        gauge_direction: g.direction,
        candidate_gap_m: limit + 2.0 * r_max,
        stop: PathStop::FirstBreak,
        max_displacement_m: limit,
        max_events: 100_000,
    };
    let path = statics::sequentially_linear(model, &spec)?;
    let mut curve = Vec::with_capacity(2 * path.points.len());
    for p in &path.points {
        if p.index > 0 {
            curve.push(GaugePoint { displacement_m: p.delta_m, load_n: p.load_before_n });
        }
        curve.push(GaugePoint { displacement_m: p.delta_m, load_n: p.load_n });
    }
    let first_break = path.breaks.first().map(|b| {
        let c = model.contacts[b.contact as usize];
        FirstBreak { i: c.i, j: c.j, load_n: b.load_n, displacement_m: b.delta_m }
    });
    Ok(Response { wall_force_n: Vec::new(), contacts: Vec::new(), curve, first_break })
}
