//! Integration tests: one crate, one module per area (fewer binaries to link).

mod cases;
mod dem;
mod golden;
mod specimen;
mod statics;
