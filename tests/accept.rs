//! The one accept flow for every pinned output of the project: golden text files (`golden/*.csv`),
//! golden curves (`golden/idt/…`), bit-for-bit digests (`golden/**/*.digest`) and insta snapshots
//! (`tests/snapshots/*.snap`).
//!
//! - A mismatch fails the test with a diff a reviewer can read, and writes the new version beside
//!   the old: `NAME.new`, and for a curve the overlay `NAME.diff.svg` (insta writes
//!   `NAME.snap.new`). These files are gitignored; a passing run removes stale ones.
//! - To accept every change at once, after review:
//!   `HCPDEM_BLESS=1 cargo test --release` — it rewrites the goldens, digests and snapshots that
//!   differ (and says which on stderr); commit them with a message that says why they moved.
//! - Deprecated aliases that do the same: `HCPDEM_UPDATE_GOLDEN=1` and `INSTA_UPDATE=always`.

use std::path::{Path, PathBuf};
use std::sync::Once;

use hcpdem::golden::{self, DiffOptions, Table, Tolerance};

/// The variable that accepts every change.
pub const ACCEPT_VAR: &str = "HCPDEM_BLESS";

/// Older variables that still accept everything (with a warning).
const DEPRECATED_VARS: [&str; 2] = ["HCPDEM_UPDATE_GOLDEN", "INSTA_UPDATE"];

fn is_on(var: &str) -> bool {
    match std::env::var(var) {
        Ok(v) if var == "INSTA_UPDATE" => matches!(v.as_str(), "always" | "1" | "force"),
        Ok(v) => !v.is_empty() && v != "0",
        Err(_) => false,
    }
}

/// True when this run accepts changes ([`ACCEPT_VAR`], or a deprecated alias).
pub fn accepting() -> bool {
    static WARN: Once = Once::new();
    if is_on(ACCEPT_VAR) {
        return true;
    }
    let alias = DEPRECATED_VARS.iter().find(|v| is_on(v));
    if let Some(v) = alias {
        WARN.call_once(|| eprintln!("note: {v} is deprecated; use {ACCEPT_VAR}=1 (it accepts every kind of golden)"));
    }
    alias.is_some()
}

/// Make insta follow the accept flow; call before any insta assertion (the `snapshot!` macro of
/// the statics tests does).
pub fn prepare_snapshots() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if is_on(ACCEPT_VAR) || is_on("HCPDEM_UPDATE_GOLDEN") {
            // insta reads its update mode from INSTA_UPDATE once, when the first snapshot is
            // asserted, and has no setting for it; this runs before that first assertion (every
            // snapshot goes through here, inside a Once that the other threads wait on).
            // SAFETY: set_var races only with environment reads that bypass std's lock (libc
            // getenv from C code); the test threads of this crate read the environment through
            // std only.
            unsafe { std::env::set_var("INSTA_UPDATE", "always") };
        }
    });
}

/// After a snapshot assertion passed: remove a stale `NAME.snap.new` of an earlier failing run
/// (insta leaves it when it rewrites the snapshot in place).
pub fn snapshot_passed(snap: &str) {
    let _ = std::fs::remove_file(beside(Path::new(snap), ".new"));
}

/// `golden/<name>` in the source tree.
pub fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden").join(name)
}

/// `path` with `suffix` appended to its file name (`a.csv` → `a.csv.new`).
pub fn beside(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// What a check found.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// As pinned (within tolerance for curves).
    Same,
    /// Differed and was rewritten (accepting).
    Accepted,
    /// Differs: the message for the reviewer.
    Differs(String),
}

fn remove_stale(path: &Path) {
    for suffix in [".new", ".diff.svg"] {
        let _ = std::fs::remove_file(beside(path, suffix));
    }
}

fn accept(path: &Path, text: &str) -> Outcome {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).expect("create the golden's directory");
    }
    std::fs::write(path, text).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
    remove_stale(path);
    eprintln!("accepted {}", path.display());
    Outcome::Accepted
}

fn how_to_accept(path: &Path, also: &str) -> String {
    format!(
        "wrote {}{also}; review, then accept every change with {ACCEPT_VAR}=1 cargo test --release \
         and commit with a message that says why",
        beside(path, ".new").display()
    )
}

/// Compare `text` with the file at `path`, exactly (the values are fixed-precision text); on a
/// mismatch write `path.new` and return a line diff naming the fields that moved.
pub fn compare_text_at(path: &Path, text: &str, accepting: bool) -> Outcome {
    let committed = std::fs::read_to_string(path).ok();
    if committed.as_deref() == Some(text) {
        remove_stale(path);
        return Outcome::Same;
    }
    if accepting {
        return accept(path, text);
    }
    std::fs::write(beside(path, ".new"), text).expect("write the .new file");
    let diff = match &committed {
        Some(old) => golden::text_diff(old, text, 40),
        None => "(no committed file)\n".into(),
    };
    Outcome::Differs(format!(
        "{} differs from the recomputed output:\n{diff}{}",
        path.display(),
        how_to_accept(path, "")
    ))
}

/// Compare a digest (hex, one line) with the file at `path`, bit for bit.
pub fn compare_digest_at(path: &Path, digest: u64, accepting: bool) -> Outcome {
    let text = format!("{digest:016x}\n");
    match compare_text_at(path, &text, accepting) {
        Outcome::Differs(_) => {
            let old = std::fs::read_to_string(path).unwrap_or_else(|_| "(none)".into());
            Outcome::Differs(format!(
                "{}: the state digest changed: golden {}, now {digest:016x}. The digest pins every bit of \
                 the state, so any change to the arithmetic, an iteration order or the inputs moves it.\n{}",
                path.display(),
                old.trim(),
                how_to_accept(path, "")
            ))
        }
        other => other,
    }
}

/// Which columns of a golden curve are compared, and how closely.
#[derive(Debug, Clone, PartialEq)]
pub struct CurveCheck {
    /// Columns with their tolerance; empty: every column with `options.tolerance`.
    pub columns: Vec<(String, Tolerance)>,
    /// Tolerance of the summary, grid, digest policy (and the default tolerance).
    pub options: DiffOptions,
}

/// Compare a golden curve file at `path` with the new curve `text` (the same format) within the
/// tolerances of `check`; on a mismatch write `path.new` and the overlay `path.diff.svg`, and
/// return the readable diff.
pub fn compare_curve_at(path: &Path, text: &str, check: &CurveCheck, accepting: bool) -> Outcome {
    let Ok(committed) = std::fs::read_to_string(path) else {
        return compare_text_at(path, text, accepting);
    };
    if committed == text {
        remove_stale(path);
        return Outcome::Same;
    }
    let old = Table::parse(&committed, &path.display().to_string()).expect("parse the golden curve");
    let new = Table::parse(text, &beside(path, ".new").display().to_string()).expect("parse the new curve");
    let x = old.declared_x().map(str::to_string).unwrap_or_else(|| old.header[0].clone());
    let columns: Vec<(String, Tolerance)> = if check.columns.is_empty() {
        old.header.iter().filter(|h| **h != x).map(|h| (h.clone(), check.options.tolerance)).collect()
    } else {
        check.columns.clone()
    };
    let d = golden::diff_tables_with(&old, &new, &x, &columns, &check.options).expect("compare the curves");
    if accepting {
        return accept(path, text);
    }
    if d.same {
        remove_stale(path);
        eprintln!(
            "{}: within tolerance, but the file would change (sub-tolerance moves or a new digest); \
             {ACCEPT_VAR}=1 records it",
            path.display()
        );
        return Outcome::Same;
    }
    std::fs::write(beside(path, ".new"), text).expect("write the .new file");
    let curve = d.curves.iter().find(|c| !c.same()).unwrap_or(&d.curves[0]);
    let svg = golden::overlay_svg(curve, "golden", "recomputed").expect("overlay SVG");
    let svg_path = beside(path, ".diff.svg");
    std::fs::write(&svg_path, svg).expect("write the overlay SVG");
    Outcome::Differs(format!("{}{}", d.text(), how_to_accept(path, &format!(" and {}", svg_path.display()))))
}

fn enforce(outcome: Outcome) {
    if let Outcome::Differs(message) = outcome {
        panic!("{message}");
    }
}

/// Check `text` against `golden/<name>` (exact text).
pub fn check_text(name: &str, text: &str) {
    enforce(compare_text_at(&golden_path(name), text, accepting()));
}

/// Check a state digest against `golden/<name>` (bit for bit).
pub fn check_digest(name: &str, digest: u64) {
    enforce(compare_digest_at(&golden_path(name), digest, accepting()));
}

/// Check a golden curve (the text of a [`golden::GoldenCurve`]) against `golden/<name>`.
pub fn check_curve(name: &str, text: &str, check: &CurveCheck) {
    enforce(compare_curve_at(&golden_path(name), text, check, accepting()));
}
