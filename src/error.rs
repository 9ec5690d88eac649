//! The crate's error type: every variant names the offending field and the allowed range.
//!
//! Numbers in messages are printed by [`Num`]: exact-looking for ordinary magnitudes (`0.5`,
//! `-0.01`, `20000`), in scientific form for very large or very small ones (`1e300`, not 301
//! digits; `5e-324`). An error read from one of several files is wrapped by [`Error::in_file`], so
//! the message starts with that file's path.

use std::fmt;
use std::path::Path;

use thiserror::Error;

/// An `f64` as a message shows it: Rust's shortest round-trip decimal form when `1e-3 ≤ |v| <
/// 1e16` and it is at most 3 characters longer than the scientific one (`0.5`, `-0.01`, `20000`,
/// `123456.789`), else its shortest scientific form (`1e300`, `2.5e-8`, `1.7588457268119896e-5`
/// rather than `0.000017588457268119896`, `1e6` rather than `1000000`), and `0`, `-0`, `NaN`,
/// `inf`, `-inf` as such. Every form parses back to the same bits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 || !v.is_finite() {
            return write!(f, "{v}");
        }
        let (decimal, scientific) = (format!("{v}"), format!("{v:e}"));
        if (1e-3..1e16).contains(&a) && decimal.len() <= scientific.len() + 3 {
            f.write_str(&decimal)
        } else {
            f.write_str(&scientific)
        }
    }
}

/// A count held in an `f64`: in full below 1e9 (`30000000`), else to 4 significant digits
/// (`9.577e13`, `1e300`, `inf`).
pub fn count(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e9 { format!("{v:.0}") } else { approx(v).to_string() }
}

/// Shorthand for [`Num`]: `format!("{}", num(x))`. For a value the user gave (it prints the
/// value exactly).
pub fn num(v: f64) -> Num {
    Num(v)
}

/// A derived quantity in a message: [`Num`] of `v` rounded to 4 significant digits
/// (`1.149e-7`, `0.01`, `283.7`), so that a message does not print 17 digits of a computed step.
pub fn approx(v: f64) -> Num {
    if !v.is_finite() || v == 0.0 {
        return Num(v);
    }
    Num(format!("{v:.3e}").parse::<f64>().unwrap_or(v))
}

/// Errors from building, calibrating or solving a model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A scalar input outside its allowed range (also NaN or infinite values).
    #[error("`{field}` = {} is out of range: allowed {allowed}", Num(*.value))]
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
        "Poisson's ratio ν = {} is unreachable for the {lattice} lattice with normal and shear springs: \
         reachable range is {} ≤ ν ≤ {max:.6}{note}",
        Num(*.nu),
        Num(*.min)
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
    /// An input whose run would need more memory than the machine has: both numbers and the
    /// input that sets the size (see [`crate::budget`]).
    #[error(
        "{what} needs about {} of memory but {} is available ({available_source}): reduce {input}",
        crate::budget::Bytes(*.needed_bytes),
        crate::budget::Bytes(*.available_bytes)
    )]
    OutOfMemory {
        /// What would be allocated (`the static assembly of 20000000 balls`, …).
        what: String,
        /// The estimate, bytes.
        needed_bytes: u64,
        /// What the machine has, bytes.
        available_bytes: u64,
        /// Where the available figure comes from (`MemAvailable in /proc/meminfo`, …).
        available_source: String,
        /// The input(s) to change, as the user wrote them (`lattice.columns × lattice.rows`).
        input: String,
    },
    /// A run whose step count, estimated before it starts, exceeds its budget.
    #[error(
        "{what} needs about {} steps, more than {budget_key} = {}: {advice}",
        count(*.steps_needed),
        count(*.budget as f64)
    )]
    StepBudget {
        /// What the steps are for (`the top-wall ramp`, …).
        what: String,
        /// The estimate (a float: it may exceed `u64`).
        steps_needed: f64,
        /// The budget.
        budget: u64,
        /// The key that sets the budget (`dem.max_steps`).
        budget_key: String,
        /// What to change.
        advice: String,
    },
    /// Reading or writing a file failed; names the path and the operation.
    #[error("{op} {path}: {message}")]
    Io {
        /// What was being done (`creating`, `writing`, `syncing`, `renaming … to`).
        op: String,
        /// The path.
        path: String,
        /// The system's message.
        message: String,
    },
    /// An error that arose while reading a given file (one of several inputs).
    #[error("{path}: {error}")]
    InFile {
        /// The file.
        path: String,
        /// The error.
        error: Box<Error>,
    },
}

impl Error {
    /// This error, marked as coming from the file `path` (its message then starts with the path).
    /// An error that already names `path` (an [`Error::InFile`] or [`Error::Io`] of that path, or
    /// a message starting with it) is returned as it is.
    pub fn in_file(self, path: &Path) -> Error {
        let p = path.display().to_string();
        let named = match &self {
            Error::InFile { path, .. } | Error::Io { path, .. } => *path == p,
            other => other.to_string().contains(&p),
        };
        if named { self } else { Error::InFile { path: p, error: Box::new(self) } }
    }

    /// The error under any [`Error::InFile`] wrappers.
    pub fn inner(&self) -> &Error {
        match self {
            Error::InFile { error, .. } => error.inner(),
            other => other,
        }
    }

    /// This error in a command's words: every key `from` of `words` (a field or phrase such as
    /// `specimen.ball_radius_m` or `idt.allow_dynamic = true`) replaced by the user's name for it
    /// `to` (`--ball-radius-m`, `--allow-dynamic`), in the field of an [`Error::OutOfRange`] or
    /// [`Error::StepBudget`] and in every message. A key is replaced only as a whole word (not
    /// inside a longer key: `ball_radius_m` does not match in `specimen.ball_radius_m`); longer
    /// keys first.
    pub fn renamed(self, words: &[(&str, &str)]) -> Error {
        let mut sorted: Vec<(&str, &str)> = words.to_vec();
        sorted.sort_by_key(|(from, _)| std::cmp::Reverse(from.len()));
        let r = |text: String| rename_words(&text, &sorted);
        match self {
            Error::OutOfRange { field, value, allowed } => {
                Error::OutOfRange { field: r(field), value, allowed: r(allowed) }
            }
            Error::PoissonUnreachable { nu, lattice, min, max, note } => {
                Error::PoissonUnreachable { nu, lattice, min, max, note: r(note) }
            }
            Error::Scene(m) => Error::Scene(r(m)),
            Error::Solve(m) => Error::Solve(r(m)),
            Error::Unstable { step, quantity, cause } => {
                Error::Unstable { step, quantity: r(quantity), cause: r(cause) }
            }
            Error::Invalid(m) => Error::Invalid(r(m)),
            Error::OutOfMemory { what, needed_bytes, available_bytes, available_source, input } => {
                Error::OutOfMemory { what: r(what), needed_bytes, available_bytes, available_source, input: r(input) }
            }
            Error::StepBudget { what, steps_needed, budget, budget_key, advice } => {
                Error::StepBudget { what: r(what), steps_needed, budget, budget_key: r(budget_key), advice: r(advice) }
            }
            Error::Io { op, path, message } => Error::Io { op: r(op), path, message },
            Error::InFile { path, error } => Error::InFile { path, error: Box::new(error.renamed(words)) },
        }
    }

    /// An [`Error::Io`] for `op` on `path`.
    pub fn io(op: &str, path: &Path, e: &std::io::Error) -> Error {
        Error::Io { op: op.to_string(), path: path.display().to_string(), message: e.to_string() }
    }
}

/// Attach a file path to the error of a [`Result`] (see [`Error::in_file`]).
pub trait WithPath<T> {
    /// `self` with its error marked as coming from `path`.
    fn with_path(self, path: &Path) -> Result<T>;
}

impl<T> WithPath<T> for Result<T> {
    fn with_path(self, path: &Path) -> Result<T> {
        self.map_err(|e| e.in_file(path))
    }
}

/// `text` with each whole-word occurrence of a `from` replaced by its `to` (see
/// [`Error::renamed`]); `words` longest first.
fn rename_words(text: &str, words: &[(&str, &str)]) -> String {
    let is_word = |c: char| c.is_alphanumeric() || c == '_' || c == '.' || c == '-';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    'scan: while let Some(c) = rest.chars().next() {
        let before_ok = out.chars().next_back().is_none_or(|p| !is_word(p));
        if before_ok {
            for (from, to) in words {
                if let Some(after) = rest.strip_prefix(from) {
                    // a trailing `.` ends a sentence, not a key
                    let next = after.chars().next();
                    let next_ok = match next {
                        None => true,
                        Some('.') => after[1..].chars().next().is_none_or(|n| !is_word(n)),
                        Some(n) => !is_word(n),
                    };
                    if next_ok {
                        out.push_str(to);
                        rest = after;
                        continue 'scan;
                    }
                }
            }
        }
        out.push(c);
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

/// Check `lo <= value <= hi` (and finite), else an [`Error::OutOfRange`] naming `field`.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(Error::OutOfRange {
            field: field.to_string(),
            value,
            allowed: format!("{} ≤ {field} ≤ {}", Num(lo), Num(hi)),
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_well_and_round_trip() {
        let cases = [
            (0.5, "0.5"),
            (-0.01, "-0.01"),
            (20000.0, "20000"),
            (1e300, "1e300"),
            (-1e300, "-1e300"),
            (5e-324, "5e-324"),
            (1e-6, "1e-6"),
            (2.5e-8, "2.5e-8"),
            (0.0, "0"),
            (-0.0, "-0"),
            (1e16, "1e16"),
            (123456.789, "123456.789"),
            (100000.0, "100000"),
            (1e6, "1e6"),
            (1.7588457268119896e-5, "1.7588457268119896e-5"),
            (0.001, "0.001"),
            (f64::INFINITY, "inf"),
        ];
        for (v, text) in cases {
            assert_eq!(Num(v).to_string(), text);
            assert_eq!(text.parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
        // derived quantities: 4 significant digits; counts in full below 1e9
        assert_eq!(approx(1.1485776557058805e-7).to_string(), "1.149e-7");
        assert_eq!(approx(0.010000000000000002).to_string(), "0.01");
        assert_eq!(approx(283.7449547195529).to_string(), "283.7");
        assert_eq!(approx(f64::NAN).to_string(), "NaN");
        assert_eq!(count(30_000_000.0), "30000000");
        assert_eq!(count(95770625045386.0), "9.577e13");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        // a huge value names its key and stays short
        let e = check_positive("contacts.kn_n_per_m", -1e300).unwrap_err().to_string();
        assert!(e.contains("contacts.kn_n_per_m") && e.contains("-1e300") && e.len() < 120, "{e}");
        let e = check_range("load.strain", 1e300, 1e-9, 0.1).unwrap_err().to_string();
        assert!(e.contains("1e300") && e.contains("1e-9 ≤ load.strain ≤ 0.1"), "{e}");
    }

    #[test]
    fn errors_name_their_file_once() {
        let e = check_positive("asphalt_pct", -1.0).unwrap_err();
        let a = e.clone().in_file(Path::new("mixes/a.toml"));
        assert!(a.to_string().starts_with("mixes/a.toml: ") && a.to_string().contains("asphalt_pct"));
        assert_eq!(a.clone().in_file(Path::new("mixes/a.toml")), a);
        assert_eq!(a.inner(), &e);
        let r: Result<()> = Err(e);
        assert!(r.with_path(Path::new("b.json")).unwrap_err().to_string().starts_with("b.json: "));
    }

    #[test]
    fn errors_are_renamed_into_the_users_words() {
        let words = [
            ("specimen.ball_radius_m", "--ball-radius-m"),
            ("idt.allow_dynamic = true", "--allow-dynamic"),
            ("idt.rate_mm_per_s", "--rate-mm-per-s"),
        ];
        let e = check_positive("specimen.ball_radius_m", -1.0).unwrap_err().renamed(&words).to_string();
        assert!(e.starts_with("`--ball-radius-m` = -1"), "{e}");
        let e = Error::Invalid(
            "lower idt.rate_mm_per_s or set idt.allow_dynamic = true; ball_radius_m and my.idt.rate_mm_per_s stay."
                .into(),
        )
        .renamed(&words)
        .to_string();
        assert_eq!(e, "lower --rate-mm-per-s or set --allow-dynamic; ball_radius_m and my.idt.rate_mm_per_s stay.");
        // a key at the end of a sentence
        let e = Error::Invalid("raise idt.rate_mm_per_s.".into()).renamed(&words).to_string();
        assert_eq!(e, "raise --rate-mm-per-s.");
        let e = Error::InFile { path: "a.toml".into(), error: Box::new(Error::Scene("idt.rate_mm_per_s".into())) }
            .renamed(&words)
            .to_string();
        assert!(e.contains("--rate-mm-per-s") && e.starts_with("a.toml"), "{e}");
    }
}
