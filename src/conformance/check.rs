//! Grading: a [`Response`] read into the case's quantities and compared with the expected values,
//! one [`Check`] per quantity; a failure names the case, the quantity, expected, got, the relative
//! error and the tolerance.

use std::fmt;
use std::time::Instant;

use super::case::{Case, Geometry, Quantity, case, ids};
use super::solver::Response;
use crate::cases::{Method, Scale, Tolerance};
use crate::exec::Executor;
use crate::lab;
use crate::model::Model;

/// The quantities read from a response (an `Err` says why one could not be read).
pub(super) struct Readings {
    /// One per expected scalar of the case, in its order.
    pub scalars: Vec<(Quantity, Result<f64, String>)>,
    /// Normal and shear forces of every initial contact, in the model's order.
    pub contacts: Result<(Vec<f64>, Vec<f64>), String>,
}

/// The gauge load `−Σ F_w·d` of `protocol`'s gauge walls, N.
fn gauge_load(case: &Case, method: Method, wall_force_n: &[[f64; 2]]) -> Result<f64, String> {
    let n = case.model.walls.len();
    if wall_force_n.len() != n {
        return Err(format!(
            "the response has {} wall forces for the model's {n} walls (Response::wall_force_n)",
            wall_force_n.len()
        ));
    }
    let g = &case.protocol(method).gauge;
    Ok(-g
        .walls
        .iter()
        .map(|&w| wall_force_n[w as usize][0] * g.direction[0] + wall_force_n[w as usize][1] * g.direction[1])
        .sum::<f64>())
}

/// The response's forces of the model's initial contacts, in the model's order.
fn aligned_contacts(model: &Model, r: &Response) -> Result<(Vec<f64>, Vec<f64>), String> {
    let n = model.contacts.len();
    let (mut fnn, mut fs, mut seen) = (vec![0.0; n], vec![0.0; n], vec![false; n]);
    for c in &r.contacts {
        let key = (c.i.min(c.j), c.i.max(c.j));
        if let Ok(k) = model.contacts.binary_search_by(|m| (m.i, m.j).cmp(&key)) {
            // reported as (j, i): the normal, and so the shear direction, is reversed
            let sign = if c.i <= c.j { 1.0 } else { -1.0 };
            (fnn[k], fs[k], seen[k]) = (c.fn_n, sign * c.fs_n, true);
        }
    }
    match seen.iter().position(|s| !s) {
        None => Ok((fnn, fs)),
        Some(k) => Err(format!(
            "the response has no force for {} of the model's {n} contacts (first: ({}, {})) (Response::contacts)",
            seen.iter().filter(|s| !**s).count(),
            model.contacts[k].i,
            model.contacts[k].j
        )),
    }
}

/// The gauge load at displacement `x` (linear between curve points).
fn load_at(r: &Response, x: f64) -> Result<f64, String> {
    for w in r.curve.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.displacement_m <= x && x <= b.displacement_m && b.displacement_m > a.displacement_m {
            let f = (x - a.displacement_m) / (b.displacement_m - a.displacement_m);
            return Ok(a.load_n + f * (b.load_n - a.load_n));
        }
    }
    let end = r.curve.last().map_or(0.0, |p| p.displacement_m);
    Err(format!(
        "the response's curve ({} points, up to δ = {end:e} m) does not reach δ½ = {x:e} m (Response::curve)",
        r.curve.len()
    ))
}

/// Read every quantity `case` expects from `r` (a solver of `method`).
fn read_for(case: &Case, method: Method, r: &Response) -> Readings {
    let contacts = aligned_contacts(&case.model, r);
    let scalars = case
        .expected
        .iter()
        .map(|e| {
            let got = match (case.geometry, e.quantity) {
                (Geometry::Box { width_m, strain, .. }, q) => {
                    let area = width_m * case.model.thickness_m;
                    let load = gauge_load(case, method, &r.wall_force_n);
                    match q {
                        Quantity::TopWallForce => load,
                        Quantity::ApparentModulus => load.map(|p| p / area / strain),
                        Quantity::FirstBreakStress => match r.first_break {
                            Some(b) => Ok(b.load_n / area),
                            None => contacts.clone().and_then(|(fnn, fs)| {
                                let stress = load? / area;
                                lab::first_break(&case.model, &fnn, &fs)
                                    .map(|(factor, _)| factor * stress)
                                    .ok_or_else(|| "no bond reaches a strength under the response's forces".into())
                            }),
                        },
                        other => Err(format!("{} is not a quantity of a box case", other.name())),
                    }
                }
                (Geometry::Idt { half_displacement_m }, Quantity::SecantStiffness) => {
                    load_at(r, half_displacement_m).map(|p| p / half_displacement_m)
                }
                (Geometry::Idt { .. }, Quantity::FirstBreakLoad) => r
                    .first_break
                    .map(|b| b.load_n)
                    .ok_or_else(|| "no bond broke (Response::first_break is None)".into()),
                (Geometry::Idt { .. }, other) => Err(format!("{} is not a quantity of an IDT case", other.name())),
            };
            (e.quantity, got)
        })
        .collect();
    Readings { scalars, contacts }
}

/// [`read_for`] with the static protocol's gauge (the same gauge as the dynamic one).
pub(super) fn read(case: &Case, r: &Response) -> Readings {
    read_for(case, Method::Static, r)
}

/// One graded quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// The quantity.
    pub quantity: Quantity,
    /// Expected value (for contact forces: at the worst contact).
    pub expected: f64,
    /// The solver's value (`None`: it could not be read from the response; see `detail`).
    pub got: Option<f64>,
    /// `(got − expected)/scale`, signed (for contact forces: the largest in magnitude).
    pub error: Option<f64>,
    /// The tolerance on `|error|`.
    pub tolerance: Tolerance,
    /// The value `tolerance.rel` multiplies: `|expected|`, or the largest expected contact force.
    pub scale: f64,
    /// Within tolerance.
    pub pass: bool,
    /// Where the expected value comes from.
    pub source: String,
    /// Anything else worth saying (the worst contact, why a value could not be read).
    pub detail: String,
}

/// Every check of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseReport {
    /// Case id.
    pub case: String,
    /// Case title.
    pub title: String,
    /// Solver name.
    pub solver: String,
    /// The tolerances' method.
    pub method: Method,
    /// The checks (empty when the solver failed).
    pub checks: Vec<Check>,
    /// The solver's error, if it returned one.
    pub solver_error: Option<String>,
    /// Wall-clock seconds of the solve (machine-dependent).
    pub seconds: f64,
}

impl CaseReport {
    /// The solver succeeded and every check passed.
    pub fn pass(&self) -> bool {
        self.solver_error.is_none() && !self.checks.is_empty() && self.checks.iter().all(|c| c.pass)
    }
}

fn scalar_check(q: Quantity, expected: f64, got: Result<f64, String>, tol: Tolerance, source: &str) -> Check {
    let scale = expected.abs();
    let (got, detail) = match got {
        Ok(v) => (Some(v), String::new()),
        Err(why) => (None, why),
    };
    let judged = got.map(|v| crate::grade::judge(expected, v, scale, tol.tolerance));
    let error = judged.map(|j| j.error);
    let pass = judged.is_some_and(|j| j.pass);
    let detail = if got.is_some_and(|v| !v.is_finite()) { "not a finite number".into() } else { detail };
    Check { quantity: q, expected, got, error, tolerance: tol, scale, pass, source: source.into(), detail }
}

fn contact_check(
    model: &Model,
    expected: &super::case::ExpectedContacts,
    got: Result<(Vec<f64>, Vec<f64>), String>,
    tol: Tolerance,
) -> Check {
    let largest = expected.fn_n.iter().chain(&expected.fs_n).fold(0.0f64, |m, f| m.max(f.abs()));
    let mut check = Check {
        quantity: Quantity::ContactForces,
        expected: 0.0,
        got: None,
        error: None,
        tolerance: tol,
        scale: largest,
        pass: false,
        source: expected.source.clone(),
        detail: String::new(),
    };
    let (fnn, fs) = match got {
        Ok(v) => v,
        Err(why) => {
            check.detail = why;
            return check;
        }
    };
    let mut worst: Option<(usize, bool, f64)> = None;
    let mut outside = 0;
    for k in 0..model.contacts.len() {
        for (shear, e, g) in [(false, expected.fn_n[k], fnn[k]), (true, expected.fs_n[k], fs[k])] {
            let err = if g.is_finite() { (g - e) / largest } else { f64::INFINITY };
            // the error relative to the largest force against the relative bound: `|g − e|/largest ≤ rel`
            if !crate::grade::within(err, tol.rel) {
                outside += 1;
            }
            if worst.is_none_or(|(_, _, w)| err.abs() > w.abs()) {
                worst = Some((k, shear, err));
            }
        }
    }
    if let Some((k, shear, err)) = worst {
        let c = model.contacts[k];
        let (e, g) = if shear { (expected.fs_n[k], fs[k]) } else { (expected.fn_n[k], fnn[k]) };
        (check.expected, check.got, check.error) = (e, Some(g), Some(err));
        check.detail = format!(
            "worst: contact ({}, {}) {}; {outside} of {} values outside the tolerance (scale: the largest expected \
             contact force, {largest:.4e} N)",
            c.i,
            c.j,
            if shear { "fs_n" } else { "fn_n" },
            2 * model.contacts.len()
        );
    }
    check.pass = outside == 0 && worst.is_some();
    check
}

/// Grade `response`, computed by a solver of `method`, against `case`.
pub fn grade(case: &Case, method: Method, response: &Response) -> Vec<Check> {
    let strain = case.strain();
    let r = read_for(case, method, response);
    let mut checks: Vec<Check> = case
        .expected
        .iter()
        .zip(r.scalars)
        .map(|(e, (q, got))| scalar_check(q, e.value, got, q.tolerance(method, strain), &e.source))
        .collect();
    if let Some(expected) = &case.contacts {
        let tol = Quantity::ContactForces.tolerance(method, strain);
        checks.push(contact_check(&case.model, expected, r.contacts, tol));
    }
    checks
}

/// Run `case` with `solver` ([`Executor::run_problem`]) and grade its measurements.
pub fn run_case(solver: &dyn Executor, case: &Case) -> CaseReport {
    let method = solver.method();
    let started = Instant::now();
    let outcome = solver.run_problem(&case.problem(method));
    let seconds = started.elapsed().as_secs_f64();
    let (checks, solver_error) = match outcome {
        Ok(m) => (grade(case, method, &Response::from(&m)), None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    CaseReport {
        case: case.id.clone(),
        title: case.title.clone(),
        solver: solver.name(),
        method,
        checks,
        solver_error,
        seconds,
    }
}

/// Build the case `id`, solve and grade it; panic with the [`CaseReport`] when it fails (print it
/// when it passes). What [`crate::conformance_tests!`] calls in each test.
pub fn assert_case(solver: impl Executor, id: &str) {
    let case = case(id).unwrap_or_else(|e| panic!("conformance: cannot build case {id}: {e}"));
    let report = run_case(&solver, &case);
    if !report.pass() {
        panic!("\n{report}");
    }
    println!("{report}");
}

/// The reports of a whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Solver name.
    pub solver: String,
    /// Its method.
    pub method: Method,
    /// One per case run.
    pub cases: Vec<CaseReport>,
    /// Case ids left out by the selection.
    pub not_run: Vec<String>,
}

impl Report {
    /// Every case run passed (and at least one ran).
    pub fn pass(&self) -> bool {
        !self.cases.is_empty() && self.cases.iter().all(CaseReport::pass)
    }
}

/// Run every case for which `select` is true (e.g. `|c| !c.heavy()`) and grade it.
pub fn run(solver: &dyn Executor, select: impl Fn(&Case) -> bool) -> crate::Result<Report> {
    let mut cases = Vec::new();
    let mut not_run = Vec::new();
    for id in ids()? {
        let c = case(&id)?;
        if select(&c) {
            cases.push(run_case(solver, &c));
        } else {
            not_run.push(id);
        }
    }
    Ok(Report { solver: solver.name(), method: solver.method(), cases, not_run })
}

fn scale_words(s: Scale) -> &'static str {
    match s {
        Scale::Value => "of |expected|",
        Scale::LargestContactForce => "of the largest contact force",
    }
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let got = self.got.map_or_else(|| "-".to_string(), |v| format!("{v:.9e}"));
        let err = self.error.map_or_else(|| "-".to_string(), |v| format!("{v:+.3e}"));
        write!(
            f,
            "{:<26} expected {:>16.9e}  got {got:>16}  relative error {err:>10}  tolerance {:.1e} {}  {}",
            self.quantity.name(),
            self.expected,
            self.tolerance.rel,
            scale_words(self.tolerance.scale),
            if self.pass { "pass" } else { "FAIL" }
        )?;
        if !self.detail.is_empty() {
            write!(f, "\n{:<28}{}", "", self.detail)?;
        }
        if let (Some(got), Some(error)) = (self.got, self.error)
            && let Some(digits) = crate::grade::boundary_digits(self.expected, got, error, self.tolerance.rel)
        {
            write!(f, "\n{:<28}{digits}", "")?;
        }
        Ok(())
    }
}

impl fmt::Display for CaseReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} case {} — {} ({}, {} tolerances, {:.3} s)",
            if self.pass() { "PASS" } else { "FAIL" },
            self.case,
            self.title,
            self.solver,
            self.method.name(),
            self.seconds
        )?;
        if let Some(e) = &self.solver_error {
            writeln!(f, "  the solver returned an error: {e}")?;
        }
        for c in &self.checks {
            writeln!(f, "  {c}")?;
        }
        for c in self.checks.iter().filter(|c| !c.pass) {
            writeln!(f, "  {}: expected value from {}", c.quantity.name(), c.source)?;
            writeln!(f, "  {}: why this tolerance: {}", c.quantity.name(), c.tolerance.why)?;
        }
        Ok(())
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "conformance of {} ({} tolerances)", self.solver, self.method.name())?;
        for c in &self.cases {
            let worst = c
                .checks
                .iter()
                .filter_map(|k| k.error.map(|e| (k, e.abs() / k.tolerance.rel)))
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let summary = match (&c.solver_error, worst) {
                (Some(e), _) => format!("solver error: {e}"),
                (None, Some((k, ratio))) => {
                    format!("worst {} |error|/tolerance = {ratio:.2e}", k.quantity.name())
                }
                (None, None) => "nothing could be read".into(),
            };
            writeln!(f, "{:<4} {:<62} {summary}", if c.pass() { "PASS" } else { "FAIL" }, c.case)?;
        }
        for c in self.cases.iter().filter(|c| !c.pass()) {
            write!(f, "\n{c}")?;
        }
        let largest = self
            .cases
            .iter()
            .flat_map(|c| c.checks.iter().filter_map(move |k| k.error.map(|e| (c, k, e.abs()))))
            .max_by(|a, b| a.2.total_cmp(&b.2));
        if let Some((c, k, e)) = largest {
            writeln!(f, "largest |relative error|: {e:.3e} ({} of {})", k.quantity.name(), c.case)?;
        }
        let failed = self.cases.iter().filter(|c| !c.pass()).count();
        write!(
            f,
            "{}: {} of {} cases passed",
            if self.pass() { "PASS" } else { "FAIL" },
            self.cases.len() - failed,
            self.cases.len()
        )?;
        if !self.not_run.is_empty() {
            write!(f, "; {} not run (left out by the selection): {}", self.not_run.len(), self.not_run.join(", "))?;
        }
        writeln!(f)
    }
}
