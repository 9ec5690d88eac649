//! The crate's error type: every variant names the offending field and the allowed range.

use thiserror::Error;

/// Errors from building, calibrating or solving a model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A scalar input outside its allowed range (also NaN or infinite values).
    #[error("`{field}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// The field or key, as the user wrote it (e.g. `lattice.radius_m`).
        field: String,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A Poisson's ratio the lattice cannot produce.
    #[error(
        "Poisson's ratio ν = {nu} is unreachable for the {lattice} lattice with normal and shear springs: \
         reachable range is {min} ≤ ν ≤ {max:.6}{note}"
    )]
    PoissonUnreachable {
        /// The requested ratio.
        nu: f64,
        /// `hcp` or `scc`.
        lattice: &'static str,
        /// Lowest reachable value.
        min: f64,
        /// Highest reachable value.
        max: f64,
        /// Extra explanation (what the paper's parameters give instead, …).
        note: String,
    },
    /// A scene or input file that is malformed.
    #[error("invalid scene: {0}")]
    Scene(String),
    /// The sparse factorisation or the solve failed.
    #[error("linear solve failed: {0}")]
    Solve(String),
    /// An explicit simulation that went unstable.
    #[error("simulation unstable at step {step}: {quantity} — {cause}")]
    Unstable {
        /// Step index at which it was detected.
        step: u64,
        /// What was observed (e.g. `kinetic energy grew 1e3×`, `NaN in ball 17 x`).
        quantity: String,
        /// The likely cause and what to change.
        cause: String,
    },
    /// A request that cannot be met for another reason (named in the message).
    #[error("{0}")]
    Invalid(String),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

/// Check `lo <= value <= hi` (and finite), else an [`Error::OutOfRange`] naming `field`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(Error::OutOfRange { field: field.to_string(), value, allowed: format!("{lo:e} ≤ {field} ≤ {hi:e}") })
    }
}

/// Check `value > 0` (and finite), else an [`Error::OutOfRange`] naming `field`.
pub fn check_positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::OutOfRange { field: field.to_string(), value, allowed: "a finite value > 0".to_string() })
    }
}

/// Check `value >= 0` (and finite), else an [`Error::OutOfRange`] naming `field`.
pub fn check_non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::OutOfRange { field: field.to_string(), value, allowed: "a finite value ≥ 0".to_string() })
    }
}
