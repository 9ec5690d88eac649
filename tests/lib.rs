//! Integration tests: one crate, one module per area (fewer binaries to link).

mod budget;
mod cases;
mod dem;
mod fuzz;
mod golden;
mod idt;
mod paper;
mod rate;
mod specimen;
mod statics;
mod theory;
