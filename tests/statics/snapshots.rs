//! Snapshots at fixed precision (no timings): the validation table of the paper's Section 2 and
//! Table 2 recomputed. Any changed number is a diff to review: accept a deliberate change with
//! `INSTA_UPDATE=always cargo test --release` and commit the `.snap`.

use hcpdem::{calibrate, lab, report};

/// Snapshots live in `tests/snapshots/` under a fixed name (the test crate's module path differs
/// between the `lib` and `statics` test targets, which both compile this file).
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!($name, $value);
        })
    };
}

#[test]
fn validation_table_snapshot() {
    let v = lab::validate(false).expect("validate");
    snapshot!("validation_table", report::validation_table(&v));
}

#[test]
fn table2_recomputed_snapshot() {
    let mut s = String::new();
    for r in calibrate::table2_recomputed() {
        s.push_str(&format!(
            "{:<10} {:<20} printed {:>13.6e} recomputed {:>13.6e} ratio {:>9.6}  {}\n",
            r.material, r.quantity, r.printed, r.recomputed, r.ratio, r.how
        ));
    }
    snapshot!("table2_recomputed", s);
}
