//! Integration tests: statics — the spec/cases.json vectors, properties of the static oracle,
//! snapshots of the validation table and of Table 2.

#[path = "statics/cases.rs"]
mod cases;
#[path = "statics/properties.rs"]
mod properties;
#[path = "statics/snapshots.rs"]
mod snapshots;
#[path = "statics/support.rs"]
mod support;
