//! Snapshots (filled in below).
