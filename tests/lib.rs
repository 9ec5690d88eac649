//! Integration tests: one crate, one module per area (fewer binaries to link).

mod dem;
mod golden;
mod kernel;
mod specimen;
mod statics;
