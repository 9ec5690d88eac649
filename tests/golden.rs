//! Golden reference curves: recomputed and compared with the committed files in `golden/`.
//!
//! A mismatch fails with the differing lines. To accept a change on purpose, rerun with
//! `HCPDEM_UPDATE_GOLDEN=1 cargo test --release golden` and commit the rewritten file with a
//! message that says why the numbers moved.

use std::path::PathBuf;

use hcpdem::lab;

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
        let mut diff = String::new();
        for (k, (a, b)) in committed.lines().zip(text.lines()).enumerate() {
            if a != b {
                diff.push_str(&format!("line {}:\n  golden: {a}\n  now:    {b}\n", k + 1));
            }
        }
        if committed.lines().count() != text.lines().count() {
            diff.push_str(&format!("line count: golden {} now {}\n", committed.lines().count(), text.lines().count()));
        }
        panic!("{} differs from the recomputed curve:\n{diff}", path.display());
    }
}

/// The static oracle's confined modulus against model size, for every series of the paper's
/// Figs. 6 and 8 (and the larger sizes of the finite-size law).
#[test]
fn static_modulus_vs_size() {
    let v = lab::validate(true).expect("validate");
    let mut text = String::from(
        "# series,rows,deficit_1_minus_eapp_over_einf (hcpdem static oracle, kn = kw = 1e5 N/m, R = 0.01 m, t = 1 m)\n",
    );
    for law in &v.finite_size {
        for (rows, deficit, _) in &law.points {
            text.push_str(&format!("{},{rows},{deficit:.9e}\n", law.series));
        }
    }
    check_golden("static_modulus_vs_size.csv", &text);
}

/// Every row of the validation table (values only, no timings).
#[test]
fn validation_values() {
    let v = lab::validate(false).expect("validate");
    let mut text = String::from("# case,paper_theory,exact_theory,static_oracle,paper_dem\n");
    let f = |x: Option<f64>| x.map(|v| format!("{v:.9e}")).unwrap_or_default();
    for r in &v.rows {
        text.push_str(&format!(
            "{},{},{},{},{}\n",
            r.case,
            f(r.paper_theory),
            f(Some(r.exact_theory)),
            f(Some(r.static_oracle)),
            f(r.paper_dem)
        ));
    }
    check_golden("validation.csv", &text);
}
