//! The conformance suite (issue 9 §1) on hcpdem's own two solvers, and its failure reports.
//!
//! The static oracle passes every case (the IDT case through the protocol's static reading, which
//! must reproduce the twin check's `lab::idt_static` path); the DEM passes the light cases here and
//! runs the heavy ones with `cargo test --release --test lib -- --ignored conformance::dem`. The
//! independent implementation and its wrong variants are `examples/oracle_in_a_test.rs` (run by
//! `cargo test` too).

use hcpdem::cases::Method;
use hcpdem::conformance::{self, Quantity, StaticOracle};
use hcpdem::exec::{Executor, Measurements, Observer, Protocol};
use hcpdem::model::Model;

mod static_oracle {
    hcpdem::conformance_tests!(hcpdem::conformance::StaticOracle);
}

mod dem {
    hcpdem::conformance_tests!(hcpdem::conformance::DemOracle, heavy: #[ignore = "heavy for the DEM: cargo test --release --test lib -- --ignored conformance::dem"]);
}

/// The static oracle with its answer edited: `edit` changes the measurements.
struct Edited<F: Fn(&mut Measurements)>(F);

impl<F: Fn(&mut Measurements)> Executor for Edited<F> {
    fn name(&self) -> String {
        "edited static oracle".into()
    }
    fn method(&self) -> Method {
        Method::Static
    }
    fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> hcpdem::Result<Measurements> {
        let mut m = StaticOracle.run(model, protocol, observer)?;
        (self.0)(&mut m);
        Ok(m)
    }
}

const CASE: &str = "scene.sec2.2.3_hcp_ks_eq_kn_5x10";

/// A wall force 3e-6 too large (three times the static tolerance) fails, and the report names the
/// case, the quantity, expected, got, the relative error and the tolerance, and says why; the
/// contact forces, untouched, still pass.
#[test]
fn a_small_error_fails_with_a_readable_report() {
    let case = conformance::case(CASE).unwrap();
    let report = conformance::run_case(
        &Edited(|m: &mut Measurements| {
            for w in &mut m.walls {
                w.force_n[1] *= 1.0 + 3e-6;
            }
        }),
        &case,
    );
    assert!(!report.pass());
    let text = report.to_string();
    eprintln!("{text}");
    for part in [
        "FAIL case scene.sec2.2.3_hcp_ks_eq_kn_5x10",
        "apparent_modulus_pa",
        "expected",
        "got",
        "relative error",
        "tolerance 1.0e-6 of |expected|",
        "why this tolerance",
    ] {
        assert!(text.contains(part), "the report lacks `{part}`:\n{text}");
    }
    let m = report.checks.iter().find(|c| c.quantity == Quantity::ApparentModulus).unwrap();
    assert!(!m.pass && (m.error.unwrap() - 3e-6).abs() < 1e-9, "error {:?}", m.error);
    let c = report.checks.iter().find(|c| c.quantity == Quantity::ContactForces).unwrap();
    assert!(c.pass, "{c}");
}

/// Within the tolerance (an error of 3e-7) passes.
#[test]
fn an_error_within_the_tolerance_passes() {
    let case = conformance::case(CASE).unwrap();
    let report = conformance::run_case(
        &Edited(|m: &mut Measurements| {
            for w in &mut m.walls {
                w.force_n[1] *= 1.0 + 3e-7;
            }
        }),
        &case,
    );
    assert!(report.pass(), "{report}");
}

/// One contact's shear force off by 1e-3 of the largest contact force fails the contact check,
/// which names that contact; reporting the contacts as `(j, i)` (shear sign reversed with the
/// normal) is read correctly.
#[test]
fn contact_forces_are_graded_per_contact() {
    let case = conformance::case(CASE).unwrap();
    let largest = case.contacts.as_ref().unwrap().fn_n.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let report = conformance::run_case(&Edited(|m: &mut Measurements| m.contacts.fs_n[7] += 1e-3 * largest), &case);
    let c = report.checks.iter().find(|c| c.quantity == Quantity::ContactForces).unwrap();
    let k = case.model.contacts[7];
    assert!(!c.pass && c.detail.contains(&format!("contact ({}, {}) fs_n", k.i, k.j)), "{c}");
    assert!(c.detail.contains("1 of "), "{c}");
    let swapped = conformance::run_case(
        &Edited(|m: &mut Measurements| {
            let c = &mut m.contacts;
            for k in 0..c.len() {
                (c.i[k], c.j[k], c.fs_n[k]) = (c.j[k], c.i[k], -c.fs_n[k]);
            }
        }),
        &case,
    );
    assert!(swapped.pass(), "{swapped}");
}

/// Missing results fail and say what is missing; a solver's error is reported, not swallowed.
#[test]
fn missing_results_and_solver_errors_fail_readably() {
    let case = conformance::case(CASE).unwrap();
    let report = conformance::run_case(
        &Edited(|m: &mut Measurements| {
            let c = &mut m.contacts;
            c.i.pop();
            c.j.pop();
            c.origin.pop();
            c.fn_n.pop();
            c.fs_n.pop();
            c.bonded.pop();
            m.walls.clear();
        }),
        &case,
    );
    let text = report.to_string();
    assert!(!report.pass());
    assert!(text.contains("the response has 0 wall forces for the model's 4 walls"), "{text}");
    assert!(text.contains("the response has no force for 1 of the model's"), "{text}");
    struct Refuses;
    impl Executor for Refuses {
        fn name(&self) -> String {
            "refuses".into()
        }
        fn method(&self) -> Method {
            Method::Static
        }
        fn run(&self, _: &Model, _: &Protocol, _: &mut dyn Observer) -> hcpdem::Result<Measurements> {
            unreachable!("the suite runs a problem")
        }
        fn run_problem(&self, p: &conformance::Problem<'_>) -> hcpdem::Result<Measurements> {
            Err(hcpdem::Error::Invalid(format!("cannot do {}", p.case_id)))
        }
    }
    let report = conformance::run_case(&Refuses, &case);
    assert!(!report.pass());
    assert!(report.to_string().contains("the solver returned an error: cannot do scene.sec2.2.3_hcp_ks_eq_kn_5x10"));
}

/// The generated extremes: the two-phase square lattice's closed form is the uniform box's with
/// the stiff half's springs (1e4 × stiffer) nearly removed from each column — 21/(12 + 9e-4) × the
/// uniform soft box's modulus `rows/(t((rows − 1)/kn + 2/kw))`; the 1 µm and 1 km boxes have their
/// radius and a first-break quantity.
#[test]
fn extremes_stress_contrast_and_scale() {
    let c = conformance::case("extreme.scc_bimaterial_kn_contrast_1e4_10x20").unwrap();
    assert_eq!(c.stiffness_contrast(), 1e4);
    let modulus = c.expected.iter().find(|e| e.quantity == Quantity::ApparentModulus).unwrap().value;
    let uniform = 20.0 / (19.0 / 1e5 + 2.0 / 1e5);
    assert!((modulus / uniform / (21.0 / (12.0 + 9e-4)) - 1.0).abs() < 1e-12, "{modulus} vs uniform {uniform}");
    for (id, r) in
        [("extreme.hcp_ks_eq_kn_radius_1e-6_5x10_tension", 1e-6), ("extreme.hcp_ks_eq_kn_radius_1e3_5x10_tension", 1e3)]
    {
        let c = conformance::case(id).unwrap();
        assert!(c.model.balls.radius_m.iter().all(|&x| x == r));
        assert!(c.expected.iter().any(|e| e.quantity == Quantity::FirstBreakStress));
    }
}

/// The IDT case's static reading (the protocol turned into a path) gives the twin check's path to
/// rounding, and the DEM at the case's rate meets the dynamic IDT tolerances (the twin check's,
/// 0.5 % and 1 %) — the DEM half is `dem::idt_ci_mix1_seed7`, ignored for time.
#[test]
fn idt_case_static_reading_is_the_twin_check_path() {
    let case = conformance::case(conformance::IDT_CASE).unwrap();
    let report = conformance::run_case(&StaticOracle, &case);
    eprintln!("{report}");
    assert!(report.pass());
    for c in &report.checks {
        assert!(c.error.unwrap().abs() < 1e-10, "{c}");
    }
}
