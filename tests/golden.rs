//! Golden reference curves: recomputed and compared with the committed files in `golden/`.
//!
//! The files are text at 9 significant digits, compared exactly. A mismatch fails with the changed
//! lines and fields and writes `NAME.new` beside the golden; accept with
//! `HCPDEM_BLESS=1 cargo test --release` (the one accept flow, `tests/accept.rs`) and commit the
//! rewritten file with a message that says why the numbers moved. The review machinery for curves
//! (resampling, tolerances, readable diff, overlay SVG) is tested in `golden_review`.

use hcpdem::lab;

use crate::accept::check_text;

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
    check_text("static_modulus_vs_size.csv", &text);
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
    check_text("validation.csv", &text);
}
