//! Experiments: an experiment builds a [`Model`](crate::model::Model) and a [`Protocol`], an
//! [`Executor`](crate::exec::Executor) runs them and returns [`Measurements`], and the reports read
//! the experiment, the model and the measurements — never a scene file. Each experiment states
//! what it needs so the solver models only that. The protocol, the measurements, the observers
//! and the three executors are the experiment core, [`crate::exec`] (re-exported here).
//!
//! - [`BoxTest`]: the confined box tests of the paper's Section 2, the [`twin_check`] and the
//!   [`tradeoff`] sweep; [`validate`] the Section 2 table;
//! - [`IdtTest`]: the indirect tensile test of Section 4, [`run_idt`], its twin check
//!   [`idt_twin`] and the rate-free comparison [`idt_sla_comparison`]; the paper's campaign
//!   ([`paper_table`], [`idt_tradeoff`]).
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
mod idt;
mod idt_twin;
mod paper;
mod rate;
mod tradeoff;
mod twin;
pub(crate) mod validate;

pub use self::confined::{
    BoxRun, BoxTest, ConfinedReport, ConfinedTheory, DemCost, DemReport, FirstBreak, HistorySample, LoadSchedule,
    confined_theory, dem_box_run, first_break, run_dem, run_static, static_box_run,
};
pub use self::idt::{
    BrokenByPair, CURVE_RESOLUTION_M, CurvePoint, DEFAULT_MAX_STEPS_CEILING, ForceBalance, IDT_SCENE_WORDS,
    IdtFirstBreak, IdtRun, IdtSetup, IdtSummary, IdtTest, IdtTiming, MAX_STRIP_CENTRE_LOSS, QUASI_STATIC_RATE_LIMIT,
    RateCheck, RatePlan, curved_strip_centre_factor, max_curved_strip_width_m, phase_densities, run_idt,
};
pub use self::idt_twin::{
    IDT_TWIN_FIRST_BREAK_TOLERANCE, IDT_TWIN_STIFFNESS_TOLERANCE, IdtTwin, IdtTwinRate, SlaRun, idt_sla_comparison,
    idt_static, idt_supports, idt_twin, with_supports,
};
pub use self::paper::{
    CurveBand, FIRST_SEED, IdtTradeoffPoint, IdtTradeoffRow, MeanSd, PAPER_DEM_PEAK_N, PAPER_LAB_PEAK_N,
    PAPER_RUN_CSV_HEADER, PAPER_SPECIMEN_M, PaperRun, PaperStat, curve_bands, idt_tradeoff, idt_tradeoff_grid,
    paper_st_pa, paper_table, paper_tests, run_paper_test, seed_noise_floor,
};
pub use self::rate::{RateRun, RateSample, constant_rate_run};
pub use self::tradeoff::{TradeoffRow, tradeoff};
pub use self::twin::{TWIN_TOLERANCE, TwinCheck, twin_check};
pub use self::validate::{FiniteSizeLaw, Validation, ValidationRow, validate, validate_with_dem};
pub use crate::exec::{
    BondBreak, CHECK_EVERY, ContactForces, DemRun, Drive, LoadGauge, Measurements, Observer, OnSample, PathRun,
    Protocol, Quiet, RampDuration, Sample, Sampling, StaticCost, StopReason, Termination, WallSample, ramp_fraction,
    static_displacements,
};
