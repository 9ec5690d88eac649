//! Integration tests: statics — the spec/cases.json vectors, properties of the static oracle,
//! snapshots of the validation table and of Table 2.

mod cases;
mod properties;
mod snapshots;
mod support;
