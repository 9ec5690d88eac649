//! The experiment core: a [`Protocol`] run on a [`Model`] by an [`Executor`], which returns
//! [`Measurements`] while [`Observer`]s watch from outside.
//!
//! ```text
//! (Model, Protocol) ──► Executor::run ──► Measurements ──► reports, graders, twin checks
//!                          │
//!                          └──► Observer (samples, bond breaks): progress bars, history writers
//! ```
//!
//! One trait, three implementations, and the same trait another code implements to run the
//! [`conformance`](crate::conformance) suite:
//!
//! | executor | solver | reads the drives as |
//! |---|---|---|
//! | [`Dem`] | the explicit DEM ([`crate::dynamics`]) | motions in time |
//! | [`LinearStatic`] | the linear small-strain solve ([`crate::statics::solve`]) | prescribed displacements |
//! | [`SequentiallyLinear`] | the rate-free path through bond breaks ([`crate::statics::sequentially_linear`]) | a displacement direction, scaled along the path |
//!
//! Who calls them: the box tests ([`crate::lab::BoxTest`], [`crate::lab::run_static`],
//! [`crate::lab::run_dem`]), the Section 2 table ([`crate::lab::validate`]), the IDT and its twin
//! check ([`crate::lab::run_idt`], [`crate::lab::idt_twin`], [`crate::lab::idt_sla_comparison`]),
//! the conformance suite ([`crate::conformance::run_case`]) and through them the CLI (`run`,
//! `check`, `idt`, `validate`). The executors' inherent `run_with_*` methods return the solver's
//! final state as well (the DEM's [`Simulation`](crate::dynamics::Simulation), the static
//! [`StaticSolution`](crate::statics::StaticSolution)) for tests that look inside.
//!
//! Every sign of a load, force and stress in [`Measurements`] is stated once, in
//! `spec/conventions.md`: contact forces tension positive, the gauge load positive when the
//! specimen resists the gauge walls' motion ([`LoadGauge`]).
//!
//! # DEM
//! Every step: each ramp drive sets its wall to `displacement·ramp_fraction(n + 1)` (velocity and
//! servo drives move themselves inside [`Simulation::step`](crate::dynamics::Simulation::step)),
//! the solver steps, then the gauge load is read, bond breaks are taken from the solver, and the
//! stop criteria are tested in this order: equilibrium (every [`CHECK_EVERY`] steps once every
//! ramp has ended; with a servo, also within its tolerance), first break, post-peak, displacement
//! limit, step budget.
//!
//! # Linear static
//! The linear oracle solves for the drives read as displacements ([`static_displacements`]): a
//! ramp's final displacement, a constant velocity times one second (the problem is linear, so
//! only the direction matters to stiffnesses and to proportional first-break factors). A servo
//! drive is refused: hold a stress with the DEM, or scale the linear solution yourself.
//!
//! # Sequentially linear
//! The path reads the same displacements per unit gauge displacement `δ` (each drive's
//! displacement over the gauge walls' mean displacement along the gauge direction), and stops at
//! the termination's first break, or past the peak at its post-peak fraction, within its
//! displacement limit; wall contacts are unilateral and may form with every ball within
//! `displacement_limit + 2·R_max` of a wall ([`path_spec`]). Its history is the saw-tooth of the
//! path: each event's load before and after it.

mod dem;
mod linear;
mod measure;
mod path;
mod protocol;

pub use self::dem::Dem;
pub use self::linear::{LinearStatic, static_displacements};
pub use self::measure::{
    BondBreak, ContactForces, DemRun, Measurements, Observer, OnSample, PathRun, Quiet, Sample, StaticCost, StopReason,
    WallSample,
};
pub use self::path::{SequentiallyLinear, path_spec};
pub use self::protocol::{CHECK_EVERY, Drive, LoadGauge, Protocol, RampDuration, Sampling, Termination, ramp_fraction};

use crate::cases::{DynamicProblem, DynamicRun, Method};
use crate::error::Result;
use crate::model::Model;

/// The error another implementation's [`Executor::run_dynamic`] may return: anything that
/// implements [`std::error::Error`] (`?` converts).
pub type SolveError = Box<dyn std::error::Error + Send + Sync>;

/// Runs a [`Protocol`] on a [`Model`] and returns what it measured: hcpdem's three solvers
/// ([`Dem`], [`LinearStatic`], [`SequentiallyLinear`]) and any other implementation put under
/// the [`conformance`](crate::conformance) suite.
///
/// An executor never prints: it reports samples and bond breaks to the [`Observer`] and returns
/// [`Measurements`]. Its own settings (time step, damping, rotation unknowns, event budget) are
/// its fields; the protocol's settings are the protocol's.
pub trait Executor {
    /// Name in reports.
    fn name(&self) -> String;
    /// Static (a small-strain solve) or dynamic (an explicit code run in time): the protocol the
    /// conformance suite gives it and the tolerances it is held to.
    fn method(&self) -> Method;
    /// Run `protocol` on `model`.
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements>;
    /// Run one conformance problem. The default runs [`Executor::run`] on its model and
    /// protocol; hcpdem's [`DemOracle`](crate::conformance::DemOracle) takes the case's DEM
    /// settings ([`Problem::dem`](crate::conformance::Problem::dem)) as well, which hold the
    /// densities (material data that belongs to the model, issue 19).
    fn run_problem(&self, problem: &crate::conformance::Problem<'_>) -> Result<Measurements> {
        self.run(problem.model, problem.protocol, &mut Quiet)
    }
    /// Run one dynamic case (`spec/cases-dynamic.md`, [`crate::conformance::dynamic_case`]):
    /// every recorded series and the bond breaks. The default says the executor does not run
    /// dynamic cases.
    fn run_dynamic(&self, problem: &DynamicProblem) -> std::result::Result<DynamicRun, SolveError> {
        let _ = problem;
        Err(crate::conformance::not_dynamic(&self.name()).into())
    }
}

impl<E: Executor + ?Sized> Executor for &E {
    fn name(&self) -> String {
        (**self).name()
    }
    fn method(&self) -> Method {
        (**self).method()
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        (**self).run(model, protocol, observer)
    }
    fn run_problem(&self, problem: &crate::conformance::Problem<'_>) -> Result<Measurements> {
        (**self).run_problem(problem)
    }
    fn run_dynamic(&self, problem: &DynamicProblem) -> std::result::Result<DynamicRun, SolveError> {
        (**self).run_dynamic(problem)
    }
}

impl<E: Executor + ?Sized> Executor for &mut E {
    fn name(&self) -> String {
        (**self).name()
    }
    fn method(&self) -> Method {
        (**self).method()
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> Result<Measurements> {
        (**self).run(model, protocol, observer)
    }
    fn run_problem(&self, problem: &crate::conformance::Problem<'_>) -> Result<Measurements> {
        (**self).run_problem(problem)
    }
    fn run_dynamic(&self, problem: &DynamicProblem) -> std::result::Result<DynamicRun, SolveError> {
        (**self).run_dynamic(problem)
    }
}
