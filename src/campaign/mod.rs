//! Campaigns: experiments of [`crate::lab`] run as one job, written as one output set with the
//! tables and figures of [`crate::report`] — the twin check of scene files ([`check_scenes`],
//! `hcpdem check`), the IDT output set of one run
//! ([`write_idt_outputs`]), the paper's Section 4 across laws, mixes and seeds ([`run_paper`],
//! `hcpdem idt --paper`, with `--resume` and failure bookkeeping), the IDT's strip sensitivity
//! ([`strip_sensitivity`]) and the IDT speed/accuracy sweep's files ([`write_idt_tradeoff`]).
//!
//! This module sits above `lab` and `report` (`lab` never imports `report`): the command line
//! parses its arguments, calls one function here and prints what it returns. Progress lines go to
//! a `log` callback the caller wires in (the binary prints them on standard error).

mod check;
mod idt_set;
mod paper;
mod strips;

pub use self::check::{SceneCheck, check_scene, check_scenes};
pub use self::idt_set::{
    IDT_FILES, SLA_FILES, TRADEOFF_FILES, idt_curve_csv, write_idt_outputs, write_idt_tradeoff, write_sla_outputs,
};
pub use self::paper::{
    BAND_STEP_M, FailedRun, MAX_SEEDS, PAPER_FILES, PaperCampaign, PaperReport, PaperRunner, QUICK_RADIUS_M, RUN_FILES,
    run_dir, run_paper, run_paper_with,
};
pub use self::strips::{strip_sensitivity, strip_sensitivity_tests};
