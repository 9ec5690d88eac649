//! Experiments: an experiment builds a [`Model`](crate::model::Model) and a [`Protocol`], a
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
    BrokenByPair, CURVE_RESOLUTION_M, CurvePoint, ForceBalance, IdtFirstBreak, IdtRun, IdtSetup, IdtSummary, IdtTest,
    IdtTiming, QUASI_STATIC_RATE_LIMIT, RateCheck, phase_densities, run_idt,
};
pub use self::idt_twin::{
    IDT_TWIN_FIRST_BREAK_TOLERANCE, IDT_TWIN_STIFFNESS_TOLERANCE, IdtTwin, IdtTwinRate, idt_static, idt_supports,
    idt_twin, path_load_at, with_supports,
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
