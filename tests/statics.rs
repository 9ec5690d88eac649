//! Integration tests: statics.
