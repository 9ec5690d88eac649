//! Grading another code's results against the oracle: the results format (JSON or CSV), the
//! tolerance of each quantity and why, and a per-case table in which unknown cases, unknown
//! quantities, duplicates and missing required quantities are failures, never skipped.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use serde::{Deserialize, Serialize};

use super::neutral::NeutralCase;
use super::suite::{SuiteCase, suite};
use crate::error::{Error, Result};
use crate::lab::TWIN_TOLERANCE;

/// What kind of solver produced the results: it decides the tolerances.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// A static (linear, small-strain) solve of the same model: tight tolerances. The default.
    Static,
    /// An explicit dynamic (DEM) code run to equilibrium, geometrically nonlinear (hcpdem's DEM,
    /// LAMMPS, PFC, YADE …): looser tolerances.
    Dynamic,
}

impl Method {
    /// Name as in results files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Static => "static",
            Method::Dynamic => "dynamic",
        }
    }
}

/// A graded quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Quantity {
    /// `apparent_modulus_pa`: top-wall stress / strain, Pa.
    ApparentModulus,
    /// `top_wall_force_n`: force of the balls on the moving wall against its motion, N.
    TopWallForce,
    /// `first_break_stress_pa`: stress at the first bond break under linear scaling, Pa.
    FirstBreakStress,
    /// `contact.<i>.<j>.fn_n`: normal force of contact `(i, j)`, N, tension positive.
    ContactNormal {
        /// Lower ball id.
        i: u32,
        /// Higher ball id.
        j: u32,
    },
    /// `contact.<i>.<j>.fs_n`: shear force of contact `(i, j)`, N.
    ContactShear {
        /// Lower ball id.
        i: u32,
        /// Higher ball id.
        j: u32,
    },
}

impl Quantity {
    /// The name used in results files.
    pub fn name(&self) -> String {
        match self {
            Quantity::ApparentModulus => "apparent_modulus_pa".into(),
            Quantity::TopWallForce => "top_wall_force_n".into(),
            Quantity::FirstBreakStress => "first_break_stress_pa".into(),
            Quantity::ContactNormal { i, j } => format!("contact.{i}.{j}.fn_n"),
            Quantity::ContactShear { i, j } => format!("contact.{i}.{j}.fs_n"),
        }
    }

    /// Parse a name; `None` when it is not a quantity of the format.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "apparent_modulus_pa" => return Some(Quantity::ApparentModulus),
            "top_wall_force_n" => return Some(Quantity::TopWallForce),
            "first_break_stress_pa" => return Some(Quantity::FirstBreakStress),
            _ => {}
        }
        let mut parts = name.split('.');
        let (Some("contact"), Some(i), Some(j), Some(kind), None) =
            (parts.next(), parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return None;
        };
        let (i, j) = (i.parse().ok()?, j.parse().ok()?);
        match kind {
            "fn_n" => Some(Quantity::ContactNormal { i, j }),
            "fs_n" => Some(Quantity::ContactShear { i, j }),
            _ => None,
        }
    }

    /// A per-contact force.
    pub fn is_contact(&self) -> bool {
        matches!(self, Quantity::ContactNormal { .. } | Quantity::ContactShear { .. })
    }
}

pub use crate::grade::Scale;

/// The stated tolerance of a graded quantity ([`crate::grade::Stated`]: the bound, what it is
/// relative to, why), under the name this module has always given it.
pub type Tolerance = crate::grade::Stated;

/// Static solvers, scalar quantities.
pub const STATIC_REL: f64 = 1e-6;
/// Static solvers, contact forces (relative to the largest contact force).
pub const STATIC_CONTACT_REL: f64 = 1e-6;
/// Dynamic codes, contact forces (relative to the largest contact force).
pub const DYNAMIC_CONTACT_REL: f64 = 1e-2;

const WHY_STATIC: &str = "a static solve of the same linear model differs from the oracle by rounding and \
    solver tolerance only: an independent pure-Python banded Cholesky (scripts/neutral_solve.py) agrees to \
    ≤ 7.6e-15 on the generated static.* cases, and to 2.0e-12 and 2.8e-9 on the two with a wall/ball stiffness \
    contrast of 1e4 and 1e6 (measured on all 37 static cases, spec/cases-export.md); 1e-6 leaves room for an \
    iterative solve and is far below what a modelling error moves (a missing wall spring: 7e-2; ball j's rotation \
    mis-signed in the shear term: 1.3e-1; R_i and R_j swapped: 8.4e-3)";
const WHY_STATIC_CONTACT: &str = "a static solve of the same linear model differs from the oracle by rounding and \
    solver tolerance only (the independent pure-Python solver of spec/cases-export.md: ≤ 8.9e-9 of the largest \
    contact force on all 37 static cases, the worst at a wall/ball stiffness contrast of 1e6); graded relative to \
    the largest contact force of the case because a force that is zero in exact arithmetic (an unstrained \
    horizontal bond) cannot be graded relative to itself; a modelling error moves single contact forces by \
    1.7e-1 (R_i and R_j swapped) to 1 (unbonded contacts carrying tension) of that scale";
const WHY_DYNAMIC: &str = "an explicit code is geometrically nonlinear (O(strain) = 1e-4 at the spec strain), \
    stops at a finite unbalanced-force ratio, and LAMMPS's BPM shear angle has an acos precision floor \
    (~Ks·r·1.5e-8 spurious shear); max(1e-3, 10·strain) is the bound hcpdem's own DEM twin meets \
    (lab::TWIN_TOLERANCE), and a modelling error moves these quantities by more";
const WHY_DYNAMIC_CONTACT: &str = "relative to the largest contact force: a single contact at equilibrium carries \
    the dynamic code's residual unbalanced force and its geometric nonlinearity undiluted (no sum over a wall), \
    so the bound is ten times the scalar one (measured: LAMMPS bpm/rotational ≤ 4.8e-4 on the spec scenes)";

/// The tolerance of `quantity` for results of `method` at nominal `strain`.
pub fn tolerance(quantity: &Quantity, method: Method, strain: f64) -> Tolerance {
    match (method, quantity.is_contact()) {
        (Method::Static, false) => Tolerance::relative(STATIC_REL, Scale::Value, WHY_STATIC),
        (Method::Static, true) => {
            Tolerance::relative(STATIC_CONTACT_REL, Scale::LargestContactForce, WHY_STATIC_CONTACT)
        }
        (Method::Dynamic, false) => Tolerance::relative(TWIN_TOLERANCE.max(10.0 * strain), Scale::Value, WHY_DYNAMIC),
        (Method::Dynamic, true) => Tolerance::relative(
            DYNAMIC_CONTACT_REL.max(100.0 * strain),
            Scale::LargestContactForce,
            WHY_DYNAMIC_CONTACT,
        ),
    }
}

/// One row of a results file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// Case id.
    pub case: String,
    /// Quantity name.
    pub quantity: String,
    /// Value in the quantity's unit (NaN when the file held something that is not a number).
    pub value: f64,
}

/// A parsed results file.
#[derive(Debug, Clone, PartialEq)]
pub struct Results {
    /// The solver kind (default [`Method::Static`]).
    pub method: Method,
    /// The rows, in file order.
    pub rows: Vec<ResultRow>,
}

/// How one graded row came out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Within tolerance.
    Pass,
    /// Outside tolerance, or not a finite number.
    Fail,
    /// A required quantity of a case the file reports is absent.
    Missing,
    /// The case id or the quantity is not part of the suite.
    Unknown,
    /// The same case and quantity appear twice.
    Duplicate,
}

/// One line of the grade table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GradedRow {
    /// Case id.
    pub case: String,
    /// Quantity name.
    pub quantity: String,
    /// The oracle's value.
    pub expected: Option<f64>,
    /// The results file's value.
    pub got: Option<f64>,
    /// `(got − expected)/scale` (signed).
    pub error: Option<f64>,
    /// The tolerance on `|error|`.
    pub tolerance: Option<f64>,
    /// Verdict.
    pub verdict: Verdict,
    /// Explanation for anything but a pass.
    #[serde(skip_serializing_if = "String::is_empty")]
    pub note: String,
}

/// Contact forces of one case, summarised.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactSummary {
    /// Case id.
    pub case: String,
    /// Contact force values graded.
    pub graded: usize,
    /// Values outside tolerance.
    pub failed: usize,
    /// The largest `|error|` and the quantity where it occurred.
    pub worst: Option<(String, f64)>,
    /// The tolerance (relative to the largest contact force).
    pub tolerance: f64,
    /// The largest expected contact force of the case, N.
    pub largest_contact_force_n: f64,
}

/// The outcome of grading a results file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grade {
    /// The method the tolerances are for.
    pub method: Method,
    /// Scalar quantities (and every failing contact force, up to [`MAX_CONTACT_ROWS`] per case).
    pub rows: Vec<GradedRow>,
    /// Contact forces per case.
    pub contacts: Vec<ContactSummary>,
    /// Cases of the suite that the file does not report (not graded).
    pub not_run: Vec<String>,
    /// Whether every row passed (and there was at least one). Says nothing about the cases the
    /// file leaves out: see [`Grade::complete`] and [`Grade::verdict`].
    pub pass: bool,
    /// The cases the file was required to report: every case of the suite, or the selection of
    /// [`GradeOptions::cases`].
    pub required_cases: Vec<String>,
    /// Required cases the file does not report.
    pub missing_cases: Vec<String>,
    /// Whether every required case is reported.
    pub complete: bool,
    /// [`GradeOptions::allow_incomplete`]: an incomplete file may still pass.
    pub allow_incomplete: bool,
    /// The overall verdict.
    pub verdict: Overall,
}

/// The overall verdict of a grading (`hcpdem check --results` exits with [`Overall::exit_status`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Overall {
    /// Every row passed and every required case is reported (or `allow_incomplete`).
    Pass,
    /// A row failed, is missing, unknown or duplicated (or the file has no row at all).
    Fail,
    /// Every row passed, but required cases are absent.
    Incomplete,
}

impl Overall {
    /// The exit status of `hcpdem check --results`: 0, 1 (a failure) or 4 (incomplete).
    pub fn exit_status(self) -> u8 {
        match self {
            Overall::Pass => 0,
            Overall::Fail => 1,
            Overall::Incomplete => 4,
        }
    }
}

/// What a grading requires.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GradeOptions {
    /// The cases the file must report: ids or patterns with `*` (any run of characters), e.g.
    /// `scene.*` or `static.*_5x10*`; `None`: every case of the suite. A pattern that matches no
    /// case is an error. Cases outside the selection that the file reports are graded all the same
    /// (a selection never hides a failure).
    pub cases: Option<Vec<String>>,
    /// An incomplete file passes when every row it gives passes (a subset on purpose).
    pub allow_incomplete: bool,
}

/// Failing contact-force rows listed per case (the rest are counted).
pub const MAX_CONTACT_ROWS: usize = 10;

/// Grade `results` against the oracle: every case of the suite the file names is solved by the
/// static oracle and every row compared; every case of the suite is required.
pub fn grade(results: &Results) -> Result<Grade> {
    grade_with(results, &GradeOptions::default())
}

/// [`grade`] with a selection of required cases. The suite is every static case and every
/// dynamic case (spec/cases-dynamic.md); by default a `static` results file is required to report
/// every static case, a `dynamic` one every case (a static solver cannot run the dynamic cases; an
/// explicit code runs both). `--cases` selects from all of them.
pub fn grade_with(results: &Results, options: &GradeOptions) -> Result<Grade> {
    let cases = suite()?;
    let static_ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    let reported: BTreeSet<&str> = results.rows.iter().map(|r| r.case.as_str()).collect();
    let mut neutral = BTreeMap::new();
    for c in cases.iter().filter(|c| reported.contains(c.id.as_str())) {
        neutral.insert(c.id.as_str(), NeutralCase::of(c)?.0);
    }
    let suite = Suite { static_ids: &static_ids, dynamic_ids: &super::dynamic_suite::DYNAMIC_CASES };
    grade_prepared(results, &suite, &|id| neutral.get(id), options)
}

/// Grade the results files `paths` (read and merged by [`super::read_results`]) against the
/// oracle with `options` ([`grade_with`]): the library entry point of `hcpdem grade` (and of its
/// alias `hcpdem check --results`). The outcome's [`Grade::verdict`] says pass, fail or
/// incomplete ([`Overall::exit_status`]); an `Err` is a file that could not be read or a bad
/// selection.
pub fn grade_files(paths: &[&std::path::Path], options: &GradeOptions) -> Result<Grade> {
    grade_with(&super::read_results(paths)?, options)
}

/// [`grade`] against a given list of cases.
pub fn grade_against(results: &Results, cases: &[SuiteCase]) -> Result<Grade> {
    grade_against_with(results, cases, &GradeOptions::default())
}

/// [`grade_with`] against a given list of cases.
pub fn grade_against_with(results: &Results, cases: &[SuiteCase], options: &GradeOptions) -> Result<Grade> {
    let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    let reported: BTreeSet<&str> = results.rows.iter().map(|r| r.case.as_str()).collect();
    let mut neutral = BTreeMap::new();
    for c in cases.iter().filter(|c| reported.contains(c.id.as_str())) {
        neutral.insert(c.id.as_str(), NeutralCase::of(c)?.0);
    }
    grade_prepared(results, &Suite { static_ids: &ids, dynamic_ids: &[] }, &|id| neutral.get(id), options)
}

/// Grade against neutral cases already built (e.g. read from an export, or built once for many
/// gradings): the suite is exactly `cases`.
pub fn grade_neutral(results: &Results, cases: &[NeutralCase], options: &GradeOptions) -> Result<Grade> {
    let ids: Vec<&str> = cases.iter().map(|c| c.id.as_str()).collect();
    grade_prepared(
        results,
        &Suite { static_ids: &ids, dynamic_ids: &[] },
        &|id| cases.iter().find(|c| c.id == id),
        options,
    )
}

/// The case ids a grading knows: static (neutral) cases and dynamic cases.
struct Suite<'a> {
    static_ids: &'a [&'a str],
    dynamic_ids: &'a [&'a str],
}

/// Whether `id` matches `pattern` (`*` matches any run of characters, everything else itself).
pub fn matches_pattern(pattern: &str, id: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if parts.len() == 1 {
        return id == pattern;
    }
    if !id.starts_with(first) || id.len() < first.len() + last.len() || !id.ends_with(last) {
        return false;
    }
    let mut rest = &id[first.len()..id.len() - last.len()];
    for middle in &parts[1..parts.len() - 1] {
        match rest.find(middle) {
            Some(at) => rest = &rest[at + middle.len()..],
            None => return false,
        }
    }
    true
}

/// The required cases: the selection of `--cases` among every id, or by default the static cases,
/// and the dynamic ones too for a `dynamic` results file.
fn selected<'a>(suite: &Suite<'a>, method: Method, options: &GradeOptions) -> Result<Vec<&'a str>> {
    let ids: Vec<&'a str> = suite.static_ids.iter().chain(suite.dynamic_ids).copied().collect();
    let Some(patterns) = &options.cases else {
        return Ok(match method {
            Method::Static => suite.static_ids.to_vec(),
            Method::Dynamic => ids,
        });
    };
    if patterns.is_empty() {
        return Err(Error::Invalid("--cases: give at least one case id or pattern".into()));
    }
    for p in patterns {
        if !ids.iter().any(|id| matches_pattern(p, id)) {
            return Err(Error::Invalid(format!(
                "--cases: `{p}` matches no case of the suite (`hcpdem cases export` writes index.json with every id)"
            )));
        }
    }
    Ok(ids.iter().copied().filter(|id| patterns.iter().any(|p| matches_pattern(p, id))).collect())
}

fn grade_prepared<'c>(
    results: &Results,
    suite: &Suite<'_>,
    neutral: &dyn Fn(&str) -> Option<&'c NeutralCase>,
    options: &GradeOptions,
) -> Result<Grade> {
    let required = selected(suite, results.method, options)?;
    let mut by_case: BTreeMap<&str, Vec<&ResultRow>> = BTreeMap::new();
    let mut order: Vec<&str> = Vec::new();
    for r in &results.rows {
        let list = by_case.entry(&r.case).or_default();
        if list.is_empty() {
            order.push(&r.case);
        }
        list.push(r);
    }
    let mut rows = Vec::new();
    let mut contacts = Vec::new();
    for id in &order {
        let given = &by_case[id];
        if suite.dynamic_ids.contains(id)
            && let Some(dynamic) = super::dynamic_suite::find_dynamic(id)?
        {
            rows.extend(super::dynamic::grade_dynamic(&dynamic, given));
            continue;
        }
        let Some(case) = neutral(id) else {
            for r in given {
                rows.push(unknown(r, format!("no case `{id}` in the suite (see index.json of `hcpdem cases export`)")));
            }
            continue;
        };
        let (case_rows, summary) = grade_case(case, given, results.method);
        rows.extend(case_rows);
        contacts.extend(summary);
    }
    let not_run: Vec<String> = suite
        .static_ids
        .iter()
        .chain(suite.dynamic_ids)
        .filter(|id| !by_case.contains_key(*id))
        .map(|id| id.to_string())
        .collect();
    let missing_cases: Vec<String> =
        required.iter().filter(|id| !by_case.contains_key(*id)).map(|id| id.to_string()).collect();
    let pass = !results.rows.is_empty()
        && rows.iter().all(|r| r.verdict == Verdict::Pass)
        && contacts.iter().all(|c| c.failed == 0);
    let complete = missing_cases.is_empty();
    let verdict = match (pass, complete || options.allow_incomplete) {
        (false, _) => Overall::Fail,
        (true, true) => Overall::Pass,
        (true, false) => Overall::Incomplete,
    };
    Ok(Grade {
        method: results.method,
        rows,
        contacts,
        not_run,
        pass,
        required_cases: required.iter().map(|s| s.to_string()).collect(),
        missing_cases,
        complete,
        allow_incomplete: options.allow_incomplete,
        verdict,
    })
}

fn unknown(r: &ResultRow, note: String) -> GradedRow {
    GradedRow {
        case: r.case.clone(),
        quantity: r.quantity.clone(),
        expected: None,
        got: Some(r.value),
        error: None,
        tolerance: None,
        verdict: Verdict::Unknown,
        note,
    }
}

fn grade_case(case: &NeutralCase, given: &[&ResultRow], method: Method) -> (Vec<GradedRow>, Option<ContactSummary>) {
    let e = &case.expected;
    let largest = e.contact_fn_n.iter().chain(&e.contact_fs_n).fold(0.0f64, |m, f| m.max(f.abs()));
    let contact_index: BTreeMap<(u32, u32), usize> =
        case.contacts.iter().enumerate().map(|(k, c)| ((c.i, c.j), k)).collect();
    let strain = case.load.strain;
    let mut rows = Vec::new();
    let mut seen: BTreeMap<&str, ()> = BTreeMap::new();
    let contact_tol = tolerance(&Quantity::ContactNormal { i: 0, j: 0 }, method, strain).rel;
    let mut summary = ContactSummary {
        case: case.id.clone(),
        graded: 0,
        failed: 0,
        worst: None,
        tolerance: contact_tol,
        largest_contact_force_n: largest,
    };
    let mut listed_failures = 0;
    for r in given {
        if seen.insert(&r.quantity, ()).is_some() {
            let mut row = unknown(r, "this case and quantity appear more than once in the file".into());
            row.verdict = Verdict::Duplicate;
            rows.push(row);
            continue;
        }
        let Some(q) = Quantity::parse(&r.quantity) else {
            rows.push(unknown(r, format!("`{}` is not a quantity of the results format", r.quantity)));
            continue;
        };
        let expected = match q {
            Quantity::ApparentModulus => Some(e.apparent_modulus_pa),
            Quantity::TopWallForce => Some(e.top_wall_force_n),
            Quantity::FirstBreakStress => e.first_break_stress_pa,
            Quantity::ContactNormal { i, j } => contact_index.get(&(i, j)).map(|&k| e.contact_fn_n[k]),
            Quantity::ContactShear { i, j } => contact_index.get(&(i, j)).map(|&k| e.contact_fs_n[k]),
        };
        let Some(expected) = expected else {
            let why = if q.is_contact() {
                "the case has no such contact (ids are 0-based, i < j)"
            } else {
                "the case has no such quantity (no bond can break under this load)"
            };
            rows.push(unknown(r, why.into()));
            continue;
        };
        let tol = tolerance(&q, method, strain);
        let scale = match tol.scale {
            Scale::Value => expected.abs(),
            Scale::LargestContactForce => largest,
        };
        let judged = crate::grade::judge(expected, r.value, scale, tol.tolerance);
        let (error, ok) = (judged.error, judged.pass);
        let boundary = crate::grade::boundary_digits(expected, r.value, error, tol.rel);
        let note = if !r.value.is_finite() {
            "not a finite number".to_string()
        } else if ok {
            boundary.unwrap_or_default()
        } else {
            let head =
                format!("|error| {:.3e} > tolerance {:.1e} (relative to {})", error.abs(), tol.rel, tol.scale.name());
            match boundary {
                Some(b) => format!("{head}; {b}"),
                None => head,
            }
        };
        let row = GradedRow {
            case: case.id.clone(),
            quantity: r.quantity.clone(),
            expected: Some(expected),
            got: Some(r.value),
            error: Some(error),
            tolerance: Some(tol.rel),
            verdict: if ok { Verdict::Pass } else { Verdict::Fail },
            note,
        };
        if q.is_contact() {
            summary.graded += 1;
            let magnitude = if error.is_finite() { error.abs() } else { f64::INFINITY };
            if summary.worst.as_ref().is_none_or(|(_, w)| magnitude > *w) {
                summary.worst = Some((r.quantity.clone(), magnitude));
            }
            if !ok {
                summary.failed += 1;
                if listed_failures < MAX_CONTACT_ROWS {
                    listed_failures += 1;
                    rows.push(row);
                }
            }
        } else {
            rows.push(row);
        }
    }
    for name in &case.required {
        if !seen.contains_key(name.as_str()) {
            rows.push(GradedRow {
                case: case.id.clone(),
                quantity: name.clone(),
                expected: None,
                got: None,
                error: None,
                tolerance: None,
                verdict: Verdict::Missing,
                note: "required for this case but absent from the results".into(),
            });
        }
    }
    (rows, (summary.graded > 0).then_some(summary))
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "-".to_string(), f)
}

impl fmt::Display for Grade {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(out, "method: {} (tolerances for {} solvers)", self.method.name(), self.method.name())?;
        writeln!(
            out,
            "{:<60} {:<30} {:>15} {:>15} {:>10} {:>8}  verdict",
            "case", "quantity", "expected", "got", "error", "tol"
        )?;
        for r in &self.rows {
            let verdict = match r.verdict {
                Verdict::Pass => "PASS",
                Verdict::Fail => "FAIL",
                Verdict::Missing => "MISSING",
                Verdict::Unknown => "UNKNOWN",
                Verdict::Duplicate => "DUPLICATE",
            };
            writeln!(
                out,
                "{:<60} {:<30} {:>15} {:>15} {:>10} {:>8}  {verdict}{}",
                r.case,
                r.quantity,
                opt(r.expected, |x| format!("{x:.9e}")),
                opt(r.got, |x| format!("{x:.9e}")),
                opt(r.error, |x| format!("{x:+.2e}")),
                opt(r.tolerance, |x| format!("{x:.0e}")),
                if r.note.is_empty() { String::new() } else { format!(" — {}", r.note) }
            )?;
        }
        for c in &self.contacts {
            let (q, w) = c.worst.clone().unwrap_or_default();
            writeln!(
                out,
                "{:<60} contact forces: {} graded, {} outside tolerance; worst |error| {:.2e} at {} \
                 (tolerance {:.0e} of the largest contact force, {:.4e} N)  {}",
                c.case,
                c.graded,
                c.failed,
                w,
                q,
                c.tolerance,
                c.largest_contact_force_n,
                if c.failed == 0 { "PASS" } else { "FAIL" }
            )?;
        }
        let failed = self.rows.iter().filter(|r| r.verdict != Verdict::Pass).count()
            + self.contacts.iter().map(|c| c.failed.saturating_sub(MAX_CONTACT_ROWS)).sum::<usize>();
        let passed = self.rows.iter().filter(|r| r.verdict == Verdict::Pass).count();
        let outside = self.not_run.len() - self.missing_cases.len();
        if !self.missing_cases.is_empty() {
            writeln!(
                out,
                "{} of the {} required cases are not in the results{}:",
                self.missing_cases.len(),
                self.required_cases.len(),
                if outside == 0 { "" } else { " (the selection of --cases)" }
            )?;
            for id in &self.missing_cases {
                writeln!(out, "  not in the results: {id}")?;
            }
        }
        let verdict = match self.verdict {
            Overall::Pass => "PASS",
            Overall::Fail => "FAIL",
            Overall::Incomplete => "INCOMPLETE",
        };
        write!(out, "{verdict}: {passed} scalar rows passed, {failed} rows failed, missing or unknown")?;
        let reported = self.required_cases.len() - self.missing_cases.len();
        write!(out, "; {reported} of {} required cases reported", self.required_cases.len())?;
        if outside > 0 {
            write!(out, " ({outside} cases outside the selection not reported)")?;
        }
        match self.verdict {
            Overall::Incomplete => writeln!(
                out,
                " — exit status 4: an incomplete file fails unless --allow-incomplete (or --cases naming the subset) \
                 says the subset is intended"
            ),
            Overall::Pass if !self.complete => writeln!(out, " — incomplete, accepted by --allow-incomplete"),
            _ => writeln!(out),
        }
    }
}
