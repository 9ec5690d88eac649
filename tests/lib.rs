//! Integration tests: one crate, one module per area (fewer binaries to link).

mod accept;
mod budget;
mod campaign;
mod cases;
mod cases_fuzz;
mod conformance;
mod dem;
mod dynamic_cases;
mod fuzz;
mod golden;
mod golden_fuzz;
mod golden_review;
#[cfg(target_os = "linux")]
mod guards;
mod idt;
mod kernel;
mod lammps_idt;
mod paper;
mod rate;
mod specimen;
mod statics;
mod theory;
