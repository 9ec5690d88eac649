//! Integration tests: one crate, one module per area (fewer binaries to link).

mod budget;
mod cases;
mod conformance;
mod dem;
mod fuzz;
mod golden;
mod idt;
mod rate;
mod specimen;
mod statics;
mod theory;
