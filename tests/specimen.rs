//! Integration tests: specimen.
