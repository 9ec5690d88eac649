//! The oracle's cases for implementations in any language: every spec scene, every model-based
//! vector of `spec/cases.json` and the generated static cases that catch common implementation
//! errors, exported as neutral JSON/CSV files (balls, contacts with their springs, strengths and
//! bond state, walls, the load, the expected values and their tolerances), and a grader for
//! another code's results. Formats: `spec/cases-export.md`.
//!
//! ```no_run
//! # fn main() -> hcpdem::Result<()> {
//! use hcpdem::cases;
//! cases::export(std::path::Path::new("cases"), &cases::suite()?)?;
//! let results = cases::read_results(&[std::path::Path::new("results.json")])?;
//! let grade = cases::grade(&results)?;
//! print!("{grade}");
//! assert_eq!(grade.verdict, cases::Overall::Pass);
//! # Ok(()) }
//! ```

mod dynamic;
mod dynamic_suite;
mod generated;
mod grade;
mod neutral;
mod results;
mod suite;

pub use self::dynamic::{
    ContactDetection, DYNAMIC_CASE_SCHEMA, DynamicBalls, DynamicBreak, DynamicCase, DynamicExpected, DynamicIndexEntry,
    DynamicProblem, DynamicRun, DynamicTolerance, DynamicWall, Estimator, GroupLaw, InitialVelocity, Motion,
    MotionKind, ReadOff, Record, Recorded, WallMotion, grade_dynamic,
};
pub use self::dynamic_suite::{
    BOX_CASE, BOX_REGRESSION_FILE, BOX_REL, BOX_SCENE, DYNAMIC_CASES, HEAVY_DYNAMIC_CASES, IDT_CASE, IDT_CURVE_REL,
    IDT_DISPLACEMENT_REL, IDT_PEAK_REL, IDT_PEAK_STEP, IDT_RECORD_EVERY, IDT_REGRESSION_FILE, IDT_STEPS,
    IDT_TO_PEAK_REL, SERIES_REL, box_problem, damped_wall_oscillator, disc_mass_kg, dynamic_case, dynamic_suite,
    idt_problem, leapfrog_angle, regression_csv, regression_csv_of,
};
pub use self::generated::{BoxSetup, Generated, UnbondedPattern, generated_cases, scene_setup};
pub use self::grade::{
    ContactSummary, DYNAMIC_CONTACT_REL, Grade, GradeOptions, GradedRow, MAX_CONTACT_ROWS, Method, Overall, Quantity,
    ResultRow, Results, STATIC_CONTACT_REL, STATIC_REL, Scale, Tolerance, Verdict, grade, grade_against,
    grade_against_with, grade_files, grade_neutral, grade_with, matches_pattern, tolerance,
};
pub use self::neutral::{
    CASE_SCHEMA, EXPORT_KIND, INDEX_SCHEMA, Index, IndexEntry, NeutralBalls, NeutralCase, NeutralContact,
    NeutralExpected, NeutralFirstBreak, NeutralLoad, NeutralTolerance, NeutralWall, NeutralWallContact, export,
    export_all, first_break_graded, oracle_solve,
};
pub use self::results::{CONTACT_CSV_HEADER, CSV_HEADER, RESULTS_MAX_BYTES, parse_results, read_capped, read_results};
pub use self::suite::{MODEL_SOURCES, Origin, SPEC_CASES_JSON, SPEC_SCENES, SuiteCase, find, scene_case_id, suite};
