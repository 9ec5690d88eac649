//! Golden reference curves: recomputed and compared with the committed files in `golden/`.
//!
//! A mismatch fails with the differing lines. To accept a change on purpose, rerun with
//! `HCPDEM_UPDATE_GOLDEN=1 cargo test --release golden` and commit the rewritten file with a
//! message that says why the numbers moved.

use std::path::PathBuf;

use hcpdem::{lab, report};

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden").join(name)
}

/// Compare `text` with `golden/<name>`; values are printed at 9 significant digits, so the
/// comparison is exact text (a real change of 1e-9 relative shows as a diff).
fn check_golden(name: &str, text: &str) {
    let path = golden_path(name);
    if std::env::var_os("HCPDEM_UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, text).expect("write golden file");
        return;
    }
    let committed = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (create it with HCPDEM_UPDATE_GOLDEN=1)", path.display()));
    if committed != text {
        let changes = report::golden_diff(&committed, text);
        let diff = if changes.is_empty() {
            "only the line endings or the final newline differ\n".to_string()
        } else {
            report::golden_diff_text(&changes)
        };
        panic!("{} differs from the recomputed curve:\n{diff}", path.display());
    }
}

/// The static oracle's confined modulus against model size, for every series of the paper's
/// Figs. 6 and 8 (and the larger sizes of the finite-size law).
#[test]
fn static_modulus_vs_size() {
    let v = lab::validate(true).expect("validate");
    let text = report::golden_modulus_vs_size_csv(&v);
    check_golden("static_modulus_vs_size.csv", &text);
}

/// Every row of the validation table (values only, no timings).
#[test]
fn validation_values() {
    let v = lab::validate(false).expect("validate");
    let text = report::golden_validation_csv(&v);
    check_golden("validation.csv", &text);
}

/// The review diff names each changed line and the relative change of each number that moved
/// (here 1.000000000e5 → 1.000000100e5: +1.0e-7), and an added line.
#[test]
fn golden_diff_names_lines_and_relative_changes() {
    let committed = "# h\ncase.a,1.000000000e5,2.0\ncase.b,3.0,4.0\n";
    let now = "# h\ncase.a,1.000000100e5,2.0\ncase.b,3.0,4.0\ncase.c,5.0,6.0\n";
    let changes = report::golden_diff(committed, now);
    assert_eq!(changes.len(), 2);
    assert_eq!(changes[0].line, 2);
    let (field, _, _, rel) = changes[0].numbers[0];
    assert_eq!(field, 1);
    assert!((rel - 1e-7).abs() < 1e-15, "{rel}");
    assert_eq!((changes[1].line, changes[1].committed.as_deref()), (4, None));
    let text = report::golden_diff_text(&changes);
    assert!(text.contains("line 2:") && text.contains("(+1.000e-7 relative)") && text.contains("(no line)"), "{text}");
    assert!(report::golden_diff(committed, committed).is_empty());
}
