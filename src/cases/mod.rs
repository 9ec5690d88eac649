//! The oracle's cases for implementations in any language: every spec scene and every model-based
//! vector of `spec/cases.json` exported as neutral JSON/CSV files (balls, contacts with their
//! springs, strengths and bond state, walls, the load, the expected values and their tolerances),
//! and a grader for another code's results. Formats: `spec/cases-export.md`.
//!
//! ```no_run
//! # fn main() -> hcpdem::Result<()> {
//! use hcpdem::cases;
//! cases::export(std::path::Path::new("cases"), &cases::suite()?)?;
//! let results = cases::parse_results(&std::fs::read_to_string("results.json").unwrap())?;
//! let grade = cases::grade(&results)?;
//! print!("{grade}");
//! assert!(grade.pass);
//! # Ok(()) }
//! ```

mod dynamic;
mod dynamic_suite;
mod grade;
mod neutral;
mod suite;

pub use self::dynamic::{
    DYNAMIC_CASE_SCHEMA, DynamicBalls, DynamicBreak, DynamicCase, DynamicExpected, DynamicIndexEntry, DynamicProblem,
    DynamicRun, DynamicTolerance, DynamicWall, Estimator, InitialVelocity, Motion, MotionKind, ReadOff, Record,
    Recorded, WallMotion, export_dynamic, grade_dynamic,
};
pub use self::dynamic_suite::{
    BOX_CASE, BOX_REGRESSION_FILE, BOX_REL, BOX_SCENE, DYNAMIC_CASES, SERIES_REL, box_problem, damped_wall_oscillator,
    disc_mass_kg, dynamic_case, dynamic_suite, leapfrog_angle, regression_csv,
};
pub use self::grade::{
    ContactSummary, DYNAMIC_CONTACT_REL, Grade, GradedRow, MAX_CONTACT_ROWS, Method, Quantity, ResultRow, Results,
    STATIC_CONTACT_REL, STATIC_REL, Scale, Tolerance, Verdict, grade, grade_against, parse_results, tolerance,
};
pub use self::neutral::{
    CASE_SCHEMA, INDEX_SCHEMA, Index, IndexEntry, NeutralBalls, NeutralCase, NeutralContact, NeutralExpected,
    NeutralFirstBreak, NeutralLoad, NeutralTolerance, NeutralWall, NeutralWallContact, export, first_break_graded,
};
pub use self::suite::{MODEL_SOURCES, Origin, SPEC_CASES_JSON, SPEC_SCENES, SuiteCase, find, scene_case_id, suite};
