//! Integration tests: dem.
