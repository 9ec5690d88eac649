//! Integration tests: one crate, one module per area (fewer binaries to link).

mod budget;
mod dem;
mod fuzz;
mod golden;
mod specimen;
mod statics;
