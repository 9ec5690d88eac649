//! Golden reference curves: recomputed and compared with the committed files in `golden/`.
//!
//! The files are text at 9 significant digits, compared exactly. A mismatch fails with the changed
//! lines and fields and writes `NAME.new` beside the golden; accept with
//! `HCPDEM_BLESS=1 cargo test --release` (the one accept flow, `tests/accept.rs`) and commit the
//! rewritten file with a message that says why the numbers moved. The review machinery for curves
//! (resampling, tolerances, readable diff, overlay SVG) is tested in `golden_review`.

use hcpdem::{lab, report};

use crate::accept::check_text;

/// The static oracle's confined modulus against model size, for every series of the paper's
/// Figs. 6 and 8 (and the larger sizes of the finite-size law).
#[test]
fn static_modulus_vs_size() {
    let v = lab::validate(true).expect("validate");
    let text = report::golden_modulus_vs_size_csv(&v);
    check_text("static_modulus_vs_size.csv", &text);
}

/// Every row of the validation table (values only, no timings).
#[test]
fn validation_values() {
    let v = lab::validate(false).expect("validate");
    let text = report::golden_validation_csv(&v);
    check_text("validation.csv", &text);
}
