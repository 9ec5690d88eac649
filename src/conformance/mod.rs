//! The conformance suite: hcpdem as the oracle another implementation runs in its own
//! `cargo test`.
//!
//! An implementation implements [`Executor`] — the trait hcpdem's own
//! three solvers implement — on the crate's own types: a [`Model`](crate::model::Model) and a
//! [`Protocol`](crate::exec::Protocol) in (a [`Problem`] of the suite), [`Measurements`](crate::exec::Measurements) out (the
//! grader reads them as a [`Response`]); [`conformance_tests!`](crate::conformance_tests) turns
//! the suite into one `#[test]` per case:
//!
//! ```
//! use hcpdem::cases::Method;
//! use hcpdem::conformance;
//! use hcpdem::exec::{Executor, Measurements, Observer, Protocol};
//! use hcpdem::model::Model;
//!
//! /// Here hcpdem's own static oracle stands in for the implementation under test.
//! struct MySolver;
//!
//! impl Executor for MySolver {
//!     fn name(&self) -> String {
//!         "my solver".into()
//!     }
//!     fn method(&self) -> Method {
//!         Method::Static // a linear solve: tight tolerances; `Method::Dynamic` for explicit codes
//!     }
//!     fn run(&self, model: &Model, protocol: &Protocol, observer: &mut dyn Observer) -> hcpdem::Result<Measurements> {
//!         conformance::StaticOracle.run(model, protocol, observer)
//!     }
//! }
//!
//! // in a test file: hcpdem::conformance_tests!(MySolver);  — or one case, or a report:
//! let case = conformance::case("scene.sec2.2.3_hcp_ks_eq_kn_5x10")?;
//! let report = conformance::run_case(&MySolver, &case);
//! assert!(report.pass(), "{report}");
//! # Ok::<(), hcpdem::Error>(())
//! ```
//!
//! `examples/oracle_in_a_test.rs` is a complete implementation written for the purpose (a banded
//! Cholesky lattice solve from the equations, and its sequentially linear path for the IDT) that
//! passes, and two deliberately wrong variants of it that fail.
//!
//! # The suite
//! [`ids`] lists every case; [`case`] builds one. Each [`Case`] holds a model, a protocol per
//! [`Method`](crate::cases::Method), the expected value of every graded [`Quantity`] with its source, and (box cases)
//! every contact force:
//! - every spec scene (`spec/scenes/*.toml`: the paper's Section 2 stiffness tests and its bond
//!   tests in confined tension) and every model vector of `spec/cases.json` — the cases of
//!   [`crate::cases::suite`], with the expected values of their neutral export (a closed form or
//!   a stated regression value where `spec/cases.json` gives one, else the static oracle);
//! - generated extremes ([`EXTREMES`]): a two-phase square lattice with a stiffness contrast of
//!   1e4 against a closed form (springs in series), the same on HCP with shear springs, and HCP
//!   boxes with balls of 1 µm and 1 km against the 1 cm box scaled (the lattice has no length
//!   scale);
//! - an IDT ([`IDT_CASE`]): the CI-size specimen (912 balls, six phases, curved strips) loaded to
//!   its first bond break, graded on the secant stiffness and the first-break load.
//!
//! - the dynamic cases ([`DYNAMIC_CASES`], `spec/cases-dynamic.md`): tiny models run in time with
//!   closed-form answers (periods, bond breaks, slip, a rigid rotation, local damping) and the
//!   CI-size box as a regression; an explicit code runs them through
//!   [`Executor::run_dynamic`], and
//!   [`dynamic_conformance_tests!`](crate::dynamic_conformance_tests) writes their tests.
//!
//! # How a solver reads a problem
//! - **Static** ([`Method::Static`](crate::cases::Method::Static)): the drives are prescribed wall displacements (a ramp's final
//!   displacement; a constant velocity times one second — the problem is linear, so only its
//!   direction matters). Small displacements: the geometry and contact frames are the initial
//!   ones; every initial contact is a pair of linear springs `F_n = k_n·δ_n`,
//!   `F_s = k_s·δ_s` with $\delta_s = (u_j - u_i)\cdot t - (R_i\omega_i + R_j\omega_j)$ (signs:
//!   [`crate::contact`]); each bilateral wall contact a spring `k_w` on `(u − d)·m`; supports hold
//!   their degrees of freedom. When the termination stops at the **first break**
//!   ([`Termination::first_break`](crate::lab::Termination::first_break), the IDT), the answer is
//!   the sequentially linear path of that model up to the first bond reaching a strength
//!   ([`SequentiallyLinear`](crate::exec::SequentiallyLinear), the protocol read once by
//!   [`crate::exec::path_spec`]): wall contacts are unilateral and form when a gap
//!   reaches zero (candidates: balls within `displacement_limit + 2·R_max` of a wall; a seated
//!   contact with gap ≤ 1e-9·R is closed at the start).
//! - **Dynamic** ([`Method::Dynamic`](crate::cases::Method::Dynamic)): run the protocol in time (the
//!   semantics of [`Dem`](crate::exec::Dem): ramps, velocities, the stop criteria) with the case's densities
//!   ([`Problem::dem`]).
//!
//! The measurements need, for a box case, the final wall forces and every initial contact's forces
//! (and the first break, if a bond broke during the run); for an IDT case, the gauge curve up to
//! the first break and the first break.
//!
//! # Tolerances
//! Each quantity's [`Quantity::tolerance`] for the solver's method, with why:
//! [`crate::cases::tolerance`] for the box quantities (1e-6 static; `max(1e-3, 10·strain)`
//! dynamic, contact forces relative to the largest contact force), the IDT twin check's bounds for
//! a dynamic IDT (0.5 % stiffness, 1 % first break) and [`IDT_STATIC_REL`] for a static one.
//!
//! # Failures
//! A failing case's [`CaseReport`] names the case, each quantity, the expected value, the value
//! got, the relative error and the tolerance, where the expected value comes from and why the
//! tolerance is what it is.

mod case;
mod check;
mod dynamic;
mod solver;
mod strip_zoo;
pub mod zoo;

pub use self::case::{
    Case, EXTREMES, Expected, ExpectedContacts, Family, Geometry, HEAVY_BALLS, HEAVY_CONTRAST, IDT_CASE,
    IDT_STATIC_REL, Quantity, case, ids, suite,
};
pub use self::check::{CaseReport, Check, Report, assert_case, grade, run, run_case};
pub(crate) use self::dynamic::not_dynamic;
pub use self::dynamic::{
    DYNAMIC_CASES, DynamicReport, assert_dynamic_case, dynamic_case, dynamic_suite, grade_run, model_of,
    run_dynamic_case, run_hcpdem, run_hcpdem_model,
};
pub use self::solver::{ContactForce, DemOracle, FirstBreak, GaugePoint, Problem, Response, StaticOracle};
pub use self::strip_zoo::{StripDefect, StripMutant};
pub use crate::exec::{Executor, SolveError};

/// One `#[test]` per case of the conformance suite, for the solver `$solver` (an expression
/// evaluated afresh in each test, e.g. `MySolver` or `MySolver::new()`).
///
/// ```ignore
/// // tests/conformance.rs of another implementation
/// hcpdem::conformance_tests!(MySolver::new());
/// // an explicit code: the heavy cases (see `Case::heavy`) get extra attributes
/// hcpdem::conformance_tests!(MyDem::new(), heavy: #[ignore]);
/// ```
///
/// Each test is named after its case id (non-alphanumeric characters as `_`) and calls
/// [`conformance::assert_case`](crate::conformance::assert_case): a failure panics with the case's
/// report.
#[macro_export]
macro_rules! conformance_tests {
    ($solver:expr $(,)?) => {
        $crate::__conformance_cases!(emit ($solver) ());
    };
    ($solver:expr, heavy: $(#[$attr:meta])+ $(,)?) => {
        $crate::__conformance_cases!(emit ($solver) ($(#[$attr])+));
    };
}

/// The suite's case ids as test names, light and heavy (checked against [`ids`] and
/// [`Case::heavy`] by a unit test); `emit` writes the tests, `list` the two lists.
#[doc(hidden)]
#[macro_export]
macro_rules! __conformance_cases {
    ($mode:ident $($args:tt)*) => {
        $crate::__conformance_cases! { @with $mode ($($args)*)
            light: [
                scene_sec2_1_3_hcp_ks0_5x10 => "scene.sec2.1.3_hcp_ks0_5x10",
                scene_sec2_1_3_hcp_ks0_10x20 => "scene.sec2.1.3_hcp_ks0_10x20",
                scene_sec2_1_3_hcp_ks0_20x40 => "scene.sec2.1.3_hcp_ks0_20x40",
                scene_sec2_1_3_scc_ks0_5x10 => "scene.sec2.1.3_scc_ks0_5x10",
                scene_sec2_1_3_scc_ks0_10x20 => "scene.sec2.1.3_scc_ks0_10x20",
                scene_sec2_1_3_scc_ks0_20x40 => "scene.sec2.1.3_scc_ks0_20x40",
                scene_sec2_2_3_hcp_ks_eq_kn_5x10 => "scene.sec2.2.3_hcp_ks_eq_kn_5x10",
                scene_sec2_2_3_hcp_ks_eq_kn_10x20 => "scene.sec2.2.3_hcp_ks_eq_kn_10x20",
                scene_sec2_2_3_hcp_ks_eq_kn_20x40 => "scene.sec2.2.3_hcp_ks_eq_kn_20x40",
                spec_static_scc_box_5x10_ks0_kw100000_confined_compression => "spec.static.scc_box.5x10.ks0.kw100000.confined_compression",
                spec_static_scc_box_20x40_ks100000_kw100000_confined_compression => "spec.static.scc_box.20x40.ks100000.kw100000.confined_compression",
                spec_static_scc_box_20x40_ks0_kw1000_confined_tension => "spec.static.scc_box.20x40.ks0.kw1000.confined_tension",
                spec_static_regression_hcp_5x10_ks0_confined_compression => "spec.static.regression.hcp.5x10.ks0.confined_compression",
                spec_static_regression_hcp_20x40_ks100000_confined_compression => "spec.static.regression.hcp.20x40.ks100000.confined_compression",
                extreme_hcp_ks_eq_kn_radius_1e_6_5x10_tension => "extreme.hcp_ks_eq_kn_radius_1e-6_5x10_tension",
                extreme_hcp_ks_eq_kn_radius_1e3_5x10_tension => "extreme.hcp_ks_eq_kn_radius_1e3_5x10_tension",
                static_scc_ks0_10x20_thickness_0_063_tension => "static.scc_ks0_10x20_thickness_0.063_tension",
                static_scc_ks0_10x20_strain_1e_6_compression => "static.scc_ks0_10x20_strain_1e-6_compression",
                static_scc_ks0_10x20_strain_1e_2_tension => "static.scc_ks0_10x20_strain_1e-2_tension",
                static_hcp_ks_eq_kn_5x10_rotated_27deg_tension => "static.hcp_ks_eq_kn_5x10_rotated_27deg_tension",
                static_hcp_ks_eq_kn_parallelogram_6x8 => "static.hcp_ks_eq_kn_parallelogram_6x8",
                static_three_radii_hcp_6x8_per_pair_laws => "static.three_radii_hcp_6x8_per_pair_laws",
                static_unilateral_scc_ks0_10x10_tension => "static.unilateral_scc_ks0_10x10_tension",
                static_unilateral_hcp_ks_eq_kn_8x8_compression => "static.unilateral_hcp_ks_eq_kn_8x8_compression",
            ]
            heavy: [
                scene_sec2_1_3_hcp_ks0_40x80 => "scene.sec2.1.3_hcp_ks0_40x80",
                scene_sec2_1_3_hcp_ks0_60x120 => "scene.sec2.1.3_hcp_ks0_60x120",
                scene_sec2_1_3_scc_ks0_40x80 => "scene.sec2.1.3_scc_ks0_40x80",
                scene_sec2_1_3_scc_ks0_60x120 => "scene.sec2.1.3_scc_ks0_60x120",
                scene_sec2_2_3_hcp_ks_eq_kn_40x80 => "scene.sec2.2.3_hcp_ks_eq_kn_40x80",
                scene_sec2_2_3_hcp_ks_eq_kn_60x120 => "scene.sec2.2.3_hcp_ks_eq_kn_60x120",
                scene_sec2_3_3_bond_hcp_ks0_40x80 => "scene.sec2.3.3_bond_hcp_ks0_40x80",
                scene_sec2_3_3_bond_hcp_ks_eq_kn_40x80 => "scene.sec2.3.3_bond_hcp_ks_eq_kn_40x80",
                scene_sec2_3_3_bond_scc_ks0_40x80 => "scene.sec2.3.3_bond_scc_ks0_40x80",
                spec_static_scc_box_60x120_ks0_kw100000_confined_compression => "spec.static.scc_box.60x120.ks0.kw100000.confined_compression",
                spec_static_scc_box_7x3_ks50000_kw1e_09_confined_tension => "spec.static.scc_box.7x3.ks50000.kw1e+09.confined_tension",
                spec_static_scc_box_30x60_ks1e_12_kw1e_06_confined_compression => "spec.static.scc_box.30x60.ks1e+12.kw1e+06.confined_compression",
                spec_static_regression_hcp_60x120_ks0_confined_compression => "spec.static.regression.hcp.60x120.ks0.confined_compression",
                spec_static_regression_hcp_40x80_ks0_confined_tension => "spec.static.regression.hcp.40x80.ks0.confined_tension",
                spec_static_regression_hcp_40x80_ks100000_confined_tension => "spec.static.regression.hcp.40x80.ks100000.confined_tension",
                extreme_scc_bimaterial_kn_contrast_1e4_10x20 => "extreme.scc_bimaterial_kn_contrast_1e4_10x20",
                extreme_hcp_bimaterial_kn_contrast_1e4_10x20 => "extreme.hcp_bimaterial_kn_contrast_1e4_10x20",
                idt_ci_mix1_seed7 => "idt.ci_mix1_seed7",
            ]
        }
    };
    (@with emit (($solver:expr) $heavy:tt)
        light: [$($l:ident => $lid:literal),* $(,)?] heavy: [$($h:ident => $hid:literal),* $(,)?]) => {
        $(
            #[test]
            fn $l() {
                $crate::conformance::assert_case($solver, $lid);
            }
        )*
        $(
            $crate::__conformance_heavy!($heavy $h $hid $solver);
        )*
    };
    (@with list () light: [$($l:ident => $lid:literal),* $(,)?] heavy: [$($h:ident => $hid:literal),* $(,)?]) => {
        (vec![$((stringify!($l), $lid)),*], vec![$((stringify!($h), $hid)),*])
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __conformance_heavy {
    (($(#[$attr:meta])*) $name:ident $id:literal $solver:expr) => {
        #[test]
        $(#[$attr])*
        fn $name() {
            $crate::conformance::assert_case($solver, $id);
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The macro's lists are exactly the suite, each case in the list its weight says, and each
    /// test name is its id with non-alphanumeric characters as `_`.
    #[test]
    fn macro_lists_every_case_once_by_weight() {
        type Listed = Vec<(&'static str, &'static str)>;
        let (light, heavy): (Listed, Listed) = crate::__conformance_cases!(list);
        let mut listed: Vec<&str> = light.iter().chain(&heavy).map(|(_, id)| *id).collect();
        let ids = ids().unwrap();
        let mut want: Vec<&str> = ids.iter().map(String::as_str).collect();
        listed.sort_unstable();
        want.sort_unstable();
        assert_eq!(listed, want, "__conformance_cases! must list every case of conformance::ids()");
        for (name, id) in light.iter().chain(&heavy) {
            let expect: String = id.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
            assert_eq!(*name, expect);
        }
        for (_, id) in &heavy {
            assert!(case(id).unwrap().heavy(), "{id} is listed heavy but Case::heavy() is false");
        }
        for (_, id) in &light {
            assert!(!case(id).unwrap().heavy(), "{id} is listed light but Case::heavy() is true");
        }
    }
}
