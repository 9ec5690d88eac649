//! Snapshots at fixed precision (no timings): the validation table of the paper's Section 2 and
//! Table 2 recomputed. Any changed number is a diff to review (insta writes `NAME.snap.new`):
//! accept a deliberate change with `HCPDEM_BLESS=1 cargo test --release` (the one accept flow,
//! `tests/accept.rs`; `INSTA_UPDATE=always` still works) and commit the `.snap`.

use hcpdem::{calibrate, lab, report};

/// Snapshots live in `tests/snapshots/` under a fixed name (independent of the module path), and
/// follow the project's accept flow.
macro_rules! snapshot {
    ($name:expr, $value:expr) => {
        crate::accept::prepare_snapshots();
        insta::with_settings!({ snapshot_path => "../snapshots", prepend_module_to_snapshot => false }, {
            insta::assert_snapshot!($name, $value);
        });
        crate::accept::snapshot_passed(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/snapshots/", $name, ".snap"))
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
