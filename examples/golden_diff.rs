//! Reviewing a change to the golden numbers.
//!
//! `golden/validation.csv` and `golden/static_modulus_vs_size.csv` pin the static oracle's
//! validation values at 9 significant digits; `cargo test` fails when a recomputation differs.
//! Before accepting such a change, see what moved and by how much:
//!
//! ```sh
//! cargo run --release --example golden_diff       # every differing line, and each number's relative change
//! HCPDEM_BLESS=1 cargo test --release golden          # accept it on purpose, then commit with why
//! ```
//!
//! A change at the 1e-9 level is rounding (a different CPU, a reordered sum: see docs/robustness.md, "Same
//! bits on every machine"); a change of a paper-relevant size is a change of the model.

use std::path::PathBuf;
use std::process::ExitCode;

use hcpdem::{golden, lab, report};

fn main() -> hcpdem::Result<ExitCode> {
    let golden = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("golden");
    // the finite-size law needs the large sizes; the table's values come from the quick run
    let files = [
        ("static_modulus_vs_size.csv", report::golden_modulus_vs_size_csv(&lab::validate(true)?)),
        ("validation.csv", report::golden_validation_csv(&lab::validate(false)?)),
    ];
    let mut changed = false;
    for (name, now) in &files {
        let path = golden.join(name);
        let committed = std::fs::read_to_string(&path)
            .map_err(|e| hcpdem::Error::Invalid(format!("cannot read {}: {e}", path.display())))?;
        if committed == *now {
            println!("{}: unchanged ({} lines)", path.display(), now.lines().count());
            continue;
        }
        changed = true;
        println!("{}: differs", path.display());
        print!("{}", golden::text_diff(&committed, now, 50));
    }
    Ok(if changed { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}
