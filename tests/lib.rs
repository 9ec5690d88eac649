//! Integration tests: one crate, one module per area (fewer binaries to link).

mod accept;
mod dem;
mod golden;
mod golden_review;
mod rate;
mod specimen;
mod statics;
mod theory;
