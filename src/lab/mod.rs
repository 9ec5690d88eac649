//! Experiments: an experiment builds a [`Model`](crate::model::Model)(crate::model::Model) and a [`Protocol`], a
//! solver runs them and returns [`Measurements`], and the reports read the experiment, the model
//! and the measurements — never a scene file. Each experiment states what it needs so the solver
//! models only that.
//!
//! - [`protocol`](Protocol): one [`Drive`] per wall (ramp, constant velocity, stress servo), the
//!   [`LoadGauge`] and the [`Termination`];
//! - [`executor`](run_dem_protocol): the DEM and the static oracle on any model and protocol;
//! - [`measure`](Measurements): what both return, and the [`Observer`]s that watch a run;
//! - [`BoxTest`]: the confined box tests of the paper's Section 2, the [`twin_check`] and the
//!   [`tradeoff`] sweep; [`validate`] the Section 2 table.
//!
//! # The executors
//! The executors: one runs a [`Protocol`] on a [`Model`](crate::model::Model) with the explicit DEM, one with the static
//! oracle, and both return [`Measurements`]. Observers watch from outside.
//!
//! ## DEM
//! Every step: each ramp drive sets its wall to `displacement·ramp_fraction(n + 1)` (velocity and
//! servo drives move themselves inside [`Simulation::step`](crate::dynamics::Simulation::step)), the solver steps, then the gauge load
//! is read, bond breaks are taken from the solver, and the stop criteria are tested in this order:
//! equilibrium (every [`CHECK_EVERY`] steps once every ramp has ended; with a servo, also within
//! its tolerance), post-peak, displacement limit, step budget.
//!
//! ## Static
//! The linear oracle solves for the drives read as displacements: a ramp's final displacement, a
//! constant velocity times one second (the problem is linear, so only the direction matters to
//! stiffnesses and to proportional first-break factors). A servo drive is refused: hold a stress
//! with the DEM, or scale the linear solution yourself.
//!
//! # The confined box tests
//! The confined box tests of the paper's Section 2 (stiffness and bond strength): a
//! [`BoxTest`] builds the lattice [`Model`](crate::model::Model) and its [`Protocol`]s, either solver runs them, and
//! the reports read the test, the model and the [`Measurements`].
//!
//! ## Quasi-static DEM protocol
//! The top wall is moved from rest to its target displacement `Δ = ±strain·H` along the
//! half-cosine ramp of [`ramp_fraction`] over `ramp_transits` P-wave transit times `H/c`,
//! `c = √(M/ρ_eff)` (`M` the exact constrained modulus, `ρ_eff = m/(A_ball·t)`). It is then held
//! while local damping removes the kinetic energy, until PFC's mean force ratio falls below
//! `[dem] unbalanced_ratio`, checked every [`CHECK_EVERY`] steps.
//!
//! ## Stress servo
//! With `[dem] servo_wall` and `servo_stress_pa` the named wall is driven by the stress servo of
//! [`crate::dynamics::Servo`] instead of the ramp (the other walls stay fixed unless they have a
//! prescribed velocity): it closes in on the target stress σ* (compression positive) no faster
//! than `servo_max_velocity_m_per_s`, then holds until `|σ − σ*| ≤ servo_tolerance·|σ*|` and the
//! mean force ratio is below `unbalanced_ratio`. The report's strain is then the result, the
//! wall's inward displacement over the specimen length along its normal, and the apparent modulus
//! is `σ/strain`.
//!
//! The model's lattice contacts are bonded (with the scene's strengths, unbreakable without
//! `[bonds]`) and its wall contacts bilateral: the same model for both oracles.

mod confined;
mod executor;
mod idt;
mod idt_twin;
mod measure;
mod paper;
mod protocol;
mod rate;
mod tradeoff;
mod twin;
pub(crate) mod validate;

pub use self::confined::{
    BoxTest, ConfinedReport, ConfinedTheory, DemCost, DemReport, FirstBreak, HistorySample, LoadSchedule, StaticCost,
    confined_theory, first_break, run_dem, run_static,
};
pub use self::executor::{run_dem as run_dem_protocol, run_static as run_static_protocol, static_displacements};
pub use self::idt::{
    BrokenByPair, CURVE_RESOLUTION_M, CurvePoint, DEFAULT_MAX_STEPS_CEILING, ForceBalance, IDT_SCENE_WORDS,
    IdtFirstBreak, IdtRun, IdtSetup, IdtSummary, IdtTest, IdtTiming, MAX_STRIP_CENTRE_LOSS, QUASI_STATIC_RATE_LIMIT,
    RateCheck, RatePlan, curved_strip_centre_factor, max_curved_strip_width_m, phase_densities, run_idt,
};
pub use self::idt_twin::{
    IDT_TWIN_FIRST_BREAK_TOLERANCE, IDT_TWIN_STIFFNESS_TOLERANCE, IdtTwin, IdtTwinRate, SlaRun, idt_sla_comparison,
    idt_static, idt_supports, idt_twin, path_load_at, with_supports,
};
pub use self::measure::{
    BondBreak, ContactForces, DemRun, Measurements, Observer, OnSample, Quiet, Sample, StopReason, WallSample,
};
pub use self::paper::{
    CurveBand, FIRST_SEED, IdtTradeoffPoint, IdtTradeoffRow, MeanSd, PAPER_DEM_PEAK_N, PAPER_LAB_PEAK_N,
    PAPER_RUN_CSV_HEADER, PAPER_SPECIMEN_M, PaperRun, PaperStat, curve_bands, idt_tradeoff, idt_tradeoff_grid,
    paper_st_pa, paper_table, paper_tests, run_paper_test, seed_noise_floor,
};
pub use self::protocol::{CHECK_EVERY, Drive, LoadGauge, Protocol, RampDuration, Sampling, Termination, ramp_fraction};
pub use self::rate::{RateRun, RateSample, constant_rate_run};
pub use self::tradeoff::{TradeoffRow, tradeoff};
pub use self::twin::{TWIN_TOLERANCE, TwinCheck, twin_check};
pub use self::validate::{FiniteSizeLaw, Validation, ValidationRow, validate, validate_with_dem};
