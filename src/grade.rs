//! The judges' shared parts: a [`Tolerance`] (an absolute and a relative part), a [`Stated`]
//! tolerance (what the relative part multiplies, [`Scale`], and why the bound is what it is), the
//! verdict on one compared value ([`judge`] → [`Judged`], [`within`]), and the digits that show
//! why a value near its bound passed or failed ([`boundary_digits`]).
//!
//! Every verdict of the crate on a number goes through here: [`crate::cases`] (another code's
//! results file), [`crate::conformance`] (the suite other implementations run) and
//! [`crate::golden`] (curve diffs — which add each side's stored precision and a screen between
//! grid points to the tolerance before the same comparison).
//!
//! The comparison is one inequality, `|got − expected| ≤ abs + rel·|scale|`, with a value that
//! is not a finite number never within (NaN compares false; ±inf is never an answer).

use serde::{Deserialize, Serialize};

use crate::error::{Result, check_non_negative};

/// A tolerance: `|got − expected| ≤ abs + rel·|scale|`, where `scale` is what the judge measures
/// against (the expected value, the reference curve's value, the largest contact force of a case).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Absolute part, in the unit of the compared value.
    pub abs: f64,
    /// Relative part, of `|scale|`.
    pub rel: f64,
}

impl Tolerance {
    /// A purely relative tolerance (`abs = 0`).
    pub const fn relative(rel: f64) -> Self {
        Tolerance { abs: 0.0, rel }
    }

    /// The allowed `|got − expected|` against `scale`: `abs + rel·|scale|`.
    pub fn allowed(&self, scale: f64) -> f64 {
        self.abs + self.rel * scale.abs()
    }

    /// Both parts finite and ≥ 0, else an error naming `abs_key` or `rel_key` (the user's names).
    pub fn check(&self, abs_key: &str, rel_key: &str) -> Result<()> {
        check_non_negative(abs_key, self.abs)?;
        check_non_negative(rel_key, self.rel)?;
        Ok(())
    }
}

/// What a stated tolerance's relative part multiplies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// `|expected|` of the quantity itself.
    Value,
    /// The largest `|F_n|` or `|F_s|` of the case's expected contact forces: a small force (the
    /// unstrained horizontal bonds of a confined box carry ~0) cannot be graded relative to itself.
    LargestContactForce,
}

impl Scale {
    /// In words, for a verdict's note (`relative to …`).
    pub fn name(self) -> &'static str {
        match self {
            Scale::Value => "the expected value",
            Scale::LargestContactForce => "the largest contact force",
        }
    }
}

/// A tolerance as a judge states it: the bound, what its relative part multiplies, and why it is
/// what it is (measured margins, what a modelling error moves). Reads through to its
/// [`Tolerance`] (`stated.rel`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stated {
    /// The bound.
    pub tolerance: Tolerance,
    /// What `tolerance.rel` multiplies.
    pub scale: Scale,
    /// Why the bound is what it is.
    pub why: &'static str,
}

impl Stated {
    /// A relative bound on `scale`, with its reason.
    pub const fn relative(rel: f64, scale: Scale, why: &'static str) -> Self {
        Stated { tolerance: Tolerance::relative(rel), scale, why }
    }
}

impl std::ops::Deref for Stated {
    type Target = Tolerance;
    fn deref(&self) -> &Tolerance {
        &self.tolerance
    }
}

/// The verdict on one compared value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judged {
    /// `(got − expected)/scale`, signed (±inf or NaN when `got` is not finite or `scale` is 0).
    pub error: f64,
    /// The allowed `|got − expected|` ([`Tolerance::allowed`]).
    pub allowed: f64,
    /// `got` is a finite number within `allowed` of `expected`.
    pub pass: bool,
}

/// Judge `got` against `expected` within `tolerance` of `scale` (see the module doc).
pub fn judge(expected: f64, got: f64, scale: f64, tolerance: Tolerance) -> Judged {
    let allowed = tolerance.allowed(scale);
    Judged { error: (got - expected) / scale, allowed, pass: got.is_finite() && within(got - expected, allowed) }
}

/// `|delta| ≤ allowed` (false for a NaN `delta`): the one comparison every judge makes.
pub fn within(delta: f64, allowed: f64) -> bool {
    delta.abs() <= allowed
}

/// When `|error|` is within a factor of 2 of `tolerance` (either side), the numbers that decide
/// the verdict in full: `expected`, `got`, `|error|` and the tolerance as shortest round-trip
/// decimals (each names its double exactly: with the 3 digits of a table a value just outside
/// can print as equal to the bound).
pub fn boundary_digits(expected: f64, got: f64, error: f64, tolerance: f64) -> Option<String> {
    let e = error.abs();
    (e.is_finite() && e >= 0.5 * tolerance && e <= 2.0 * tolerance).then(|| {
        format!(
            "at the tolerance boundary: |error| = {e:e} {} tolerance {tolerance:e}; expected {expected:e}, got {got:e}",
            if e <= tolerance { "≤" } else { ">" }
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_bound_is_inclusive_and_non_finite_never_passes() {
        let t = Tolerance { abs: 0.5, rel: 0.25 };
        assert_eq!(t.allowed(-4.0), 1.5);
        assert!(judge(4.0, 5.5, 4.0, t).pass, "on the bound passes");
        assert!(!judge(4.0, 5.5 + 1e-12, 4.0, t).pass);
        for got in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(!judge(4.0, got, 4.0, Tolerance { abs: f64::INFINITY, rel: 1.0 }).pass, "{got}");
        }
        assert!(!within(f64::NAN, f64::INFINITY));
        let j = judge(2.0, 2.2, 2.0, Tolerance::relative(0.1));
        assert!((j.error - 0.1).abs() < 1e-15 && (j.allowed - 0.2).abs() < 1e-15);
    }

    #[test]
    fn bad_tolerances_are_refused_by_name() {
        let e = Tolerance { abs: -1.0, rel: 0.0 }.check("--abs-tol", "--rel-tol").unwrap_err().to_string();
        assert!(e.contains("--abs-tol"), "{e}");
        let e = Tolerance { abs: 0.0, rel: f64::NAN }.check("--abs-tol", "--rel-tol").unwrap_err().to_string();
        assert!(e.contains("--rel-tol"), "{e}");
    }

    #[test]
    fn boundary_digits_say_which_side() {
        let inside = boundary_digits(1.0, 1.0 + 0.9e-6, 0.9e-6, 1e-6).unwrap();
        assert!(inside.contains("≤ tolerance 1e-6"), "{inside}");
        let outside = boundary_digits(1.0, 1.0 + 1.1e-6, 1.1e-6, 1e-6).unwrap();
        assert!(outside.contains("> tolerance 1e-6"), "{outside}");
        assert_eq!(boundary_digits(1.0, 1.0, 0.0, 1e-6), None, "far inside: no digits");
        assert_eq!(boundary_digits(1.0, 2.0, 1.0, 1e-6), None, "far outside: no digits");
    }

    proptest! {
        /// Both directions: a value within the bound (any fraction of it, either sign) passes; a
        /// value beyond it by more than rounding fails.
        #[test]
        fn within_passes_and_beyond_fails(
            expected in -1e6f64..1e6, rel in 1e-9f64..1e-1, abs in 0f64..1e-3, frac in -1f64..1.0, over in 1.001f64..1e3,
        ) {
            let t = Tolerance { abs, rel };
            let allowed = t.allowed(expected);
            // (expected + d) − expected rounds by ≤ 1 ulp of expected: stay that far inside
            let slack = 4.0 * f64::EPSILON * expected.abs();
            let inside = frac * (allowed - slack).max(0.0);
            prop_assert!(judge(expected, expected + inside, expected, t).pass);
            let beyond = over * allowed + slack + f64::MIN_POSITIVE;
            prop_assert!(!judge(expected, expected + beyond, expected, t).pass);
            prop_assert!(!judge(expected, expected - beyond, expected, t).pass);
        }
    }
}
