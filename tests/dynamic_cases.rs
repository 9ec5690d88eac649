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
