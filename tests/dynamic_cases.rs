//! The dynamic cases (spec/cases-dynamic.md) on hcpdem's own DEM.

use hcpdem::conformance::{self, DemOracle};

mod dem {
    hcpdem::dynamic_conformance_tests!(hcpdem::conformance::DemOracle);
}

/// hcpdem's DEM on every dynamic case: the worst |error|/tolerance of each (printed with --nocapture).
#[test]
fn hcpdem_errors_on_every_dynamic_case() {
    for case in conformance::dynamic_suite().expect("suite") {
        let report = conformance::run_dynamic_case(&mut DemOracle, &case);
        let worst = report
            .rows
            .iter()
            .filter_map(|r| r.error.map(|e| (r.quantity.clone(), e)))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
        eprintln!("{:<45} pass {} worst {:?}", case.id, report.pass(), worst);
        if !report.pass() {
            eprintln!("{report}");
        }
    }
}

/// The stored expected series of the box case are hcpdem's DEM output, bit for bit (the accept
/// flow: `HCPDEM_BLESS=1 cargo test --release --test lib dynamic_cases::box_regression`).
#[test]
fn box_regression_file_is_hcpdem_output() {
    let problem = hcpdem::cases::box_problem().expect("box problem");
    let run = conformance::run_hcpdem(&problem).expect("hcpdem DEM");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(hcpdem::cases::BOX_REGRESSION_FILE);
    let text = hcpdem::cases::regression_csv(&run);
    if let crate::accept::Outcome::Differs(message) =
        crate::accept::compare_text_at(&path, &text, crate::accept::accepting())
    {
        panic!("{message}");
    }
}
