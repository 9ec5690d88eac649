//! The dynamic cases in the conformance suite (`spec/cases-dynamic.md`): an explicit code runs a
//! [`DynamicProblem`] through [`Executor::run_dynamic`] and returns a [`DynamicRun`] (every recorded
//! series and the bond breaks); [`run_dynamic_case`] grades it — every series sample and every
//! read-off — with the same rows as `hcpdem check --results`.
//!
//! ```
//! use hcpdem::conformance::{self, DemOracle};
//!
//! let case = conformance::dynamic_case("dyn.tension_break")?;
//! let report = conformance::run_dynamic_case(&DemOracle, &case);
//! assert!(report.pass(), "{report}");
//! # Ok::<(), hcpdem::Error>(())
//! ```
//!
//! [`dynamic_conformance_tests!`](crate::dynamic_conformance_tests) writes one `#[test]` per
//! dynamic case; `examples/dem_zoo.rs` is an independent explicit DEM written from
//! `spec/cases-dynamic.md` that passes them, and its wrong variants that fail.

use std::collections::BTreeMap;
use std::fmt;
use std::time::Instant;

use crate::cases::{
    self, DynamicBreak, DynamicCase, DynamicProblem, DynamicRun, GradedRow, Recorded, ResultRow, Verdict, WallMotion,
};
use crate::contact::{BondStrength, ContactLaw};
use crate::dynamics::{DemParams, Simulation};
use crate::error::{Error, Result};
use crate::exec::Executor;
use crate::lab::ramp_fraction;
use crate::model::{BallContact, Balls, Model, Wall, WallContact};

pub use crate::cases::{DYNAMIC_CASES, dynamic_case, dynamic_suite};

/// hcpdem's model of a dynamic problem: one group per distinct density (named `density_<k>`),
/// one law per distinct contact law, the walls as infinite frictionless lines.
///
/// With [`contact_detection`](DynamicProblem::contact_detection) the groups are its groups (one
/// density each: an error otherwise), and the laws of contacts that form are its group laws.
pub fn model_of(p: &DynamicProblem) -> Result<Model> {
    p.validate()?;
    let b = &p.balls;
    let mut densities: Vec<f64> = Vec::new();
    let group: Vec<u32> = match &p.contact_detection {
        Some(d) => {
            densities = vec![f64::NAN; d.group_names.len()];
            for (k, &g) in d.ball_groups.iter().enumerate() {
                let rho = b.density_kg_per_m3[k];
                if densities[g as usize].is_nan() {
                    densities[g as usize] = rho;
                } else if densities[g as usize] != rho {
                    return Err(Error::Invalid(format!(
                        "dynamic problem: ball {k} of group {g} has density_kg_per_m3 {rho}, another ball of the group {} \
                         (hcpdem's model has one density per group of contact_detection.ball_groups)",
                        densities[g as usize]
                    )));
                }
            }
            d.ball_groups.clone()
        }
        None => b
            .density_kg_per_m3
            .iter()
            .map(|&rho| {
                densities.iter().position(|&d| d == rho).unwrap_or_else(|| {
                    densities.push(rho);
                    densities.len() - 1
                }) as u32
            })
            .collect(),
    };
    let ng = densities.len();
    let mut laws: Vec<ContactLaw> = Vec::new();
    let mut contacts = Vec::new();
    for c in &p.contacts {
        let bond = match (c.tensile_strength_n, c.shear_strength_n) {
            (Some(tensile_n), Some(shear_n)) => Some(BondStrength { tensile_n, shear_n }),
            _ => None,
        };
        let law = ContactLaw { kn_n_per_m: c.kn_n_per_m, ks_n_per_m: c.ks_n_per_m, friction: c.friction, bond };
        let k = laws.iter().position(|l| *l == law).unwrap_or_else(|| {
            laws.push(law);
            laws.len() - 1
        });
        contacts.push(BallContact { i: c.i, j: c.j, law: k as u32, bonded: c.bonded });
    }
    if laws.is_empty() {
        // the kernel needs a law table; no contact uses this one (and none forms: the balls of a
        // contact-free case never touch)
        laws.push(ContactLaw { kn_n_per_m: 1.0, ks_n_per_m: 0.0, friction: 0.0, bond: None });
    }
    let mut group_laws = vec![0u32; ng * ng];
    for c in contacts.iter().rev() {
        let (gi, gj) = (group[c.i as usize] as usize, group[c.j as usize] as usize);
        (group_laws[gi * ng + gj], group_laws[gj * ng + gi]) = (c.law, c.law);
    }
    if let Some(d) = &p.contact_detection {
        for l in &d.laws {
            let law =
                ContactLaw { kn_n_per_m: l.kn_n_per_m, ks_n_per_m: l.ks_n_per_m, friction: l.friction, bond: None };
            let k = laws.iter().position(|m| *m == law).unwrap_or_else(|| {
                laws.push(law);
                laws.len() - 1
            }) as u32;
            let (a, b) = (l.groups[0] as usize, l.groups[1] as usize);
            (group_laws[a * ng + b], group_laws[b * ng + a]) = (k, k);
        }
    }
    let mut wall_contacts: Vec<WallContact> =
        p.wall_contacts.iter().map(|w| WallContact { wall: w.wall, ball: w.ball, bilateral: w.bilateral }).collect();
    wall_contacts.sort_unstable();
    Ok(Model {
        thickness_m: p.thickness_m,
        balls: Balls { x_m: b.x_m.clone(), y_m: b.y_m.clone(), radius_m: b.radius_m.clone(), group },
        group_names: match &p.contact_detection {
            Some(d) => d.group_names.clone(),
            None => (0..ng).map(|k| format!("density_{k}")).collect(),
        },
        laws,
        group_laws,
        contacts,
        walls: p
            .walls
            .iter()
            .map(|w| Wall {
                name: w.name.clone(),
                point_m: w.point_m,
                normal: w.normal,
                kn_n_per_m: w.kn_n_per_m,
                segment_m: w.segment_m,
                ks_n_per_m: 0.0,
                friction: 0.0,
            })
            .collect(),
        wall_contacts,
        fixed: p.fixed.clone(),
    })
}

/// Run `p` with hcpdem's explicit DEM ([`Simulation`]): the case's densities, damping and time
/// step; the initial velocities set before the first step, the prescribed motions through
/// [`Simulation::prescribe_motion`], the wall ramps through [`Simulation::set_wall_displacement`];
/// positions recorded before each step, forces after it.
pub fn run_hcpdem(p: &DynamicProblem) -> Result<DynamicRun> {
    run_hcpdem_model(p, &model_of(p)?)
}

/// [`run_hcpdem`] on a `model` of `p` (its [`model_of`], possibly edited: the wrong variants of
/// [`super::StripMutant`]). Velocity-driven walls move by [`Simulation::set_wall_velocity`].
pub fn run_hcpdem_model(p: &DynamicProblem, model: &Model) -> Result<DynamicRun> {
    let mut densities = BTreeMap::new();
    for (k, name) in model.group_names.iter().enumerate() {
        let ball = model.balls.group.iter().position(|&g| g as usize == k).unwrap_or(0);
        densities.insert(name.clone(), p.balls.density_kg_per_m3[ball]);
    }
    let params = DemParams {
        density_by_group_kg_per_m3: densities,
        local_damping: p.local_damping,
        dt_s: Some(p.dt_s),
        track_energy: false,
        ..DemParams::default()
    };
    let mut sim = Simulation::new(model, &params)?;
    for (w, wall) in p.walls.iter().enumerate() {
        if let Some(WallMotion::Velocity { velocity_m_per_s }) = wall.motion {
            sim.set_wall_velocity(w, velocity_m_per_s)?;
        }
    }
    for v in &p.initial_velocities {
        sim.set_velocity(v.ball as usize, v.velocity_m_per_s, v.omega_rad_per_s);
    }
    let mut run = DynamicRun::default();
    let mut cursor = vec![0usize; p.records.len()];
    for r in &p.records {
        run.series.insert(r.name.clone(), Vec::with_capacity(r.steps.len()));
    }
    let moving: Vec<u32> = {
        let mut b: Vec<u32> = p.motions.iter().map(|m| m.ball).collect();
        b.sort_unstable();
        b.dedup();
        b
    };
    let mut starts: BTreeMap<(u32, u64), [f64; 2]> = BTreeMap::new();
    for n in 0..p.steps {
        for (w, wall) in p.walls.iter().enumerate() {
            if let Some(WallMotion::Ramp { displacement_m: d, ramp_steps }) = wall.motion {
                let f = ramp_fraction(n + 1, ramp_steps);
                sim.set_wall_displacement(w, [d[0] * f, d[1] * f])?;
            }
        }
        for &ball in &moving {
            let prescribed = p.motion_at(ball, n).map(|m| {
                let start = *starts.entry((ball, m.from_step)).or_insert_with(|| sim.position_m(ball as usize));
                m.kind.velocities(n, m.from_step, start, p.dt_s)
            });
            sim.prescribe_motion(ball as usize, prescribed)?;
        }
        record(p, &sim, n, &mut cursor, &mut run, true);
        sim.step()?;
        record(p, &sim, n, &mut cursor, &mut run, false);
        for b in sim.take_breaks() {
            run.breaks.push(DynamicBreak { i: b.i, j: b.j, step: b.step, mode: b.mode });
        }
    }
    Ok(run)
}

/// Record the series due at step `n`: positions `before` the step, forces after it.
fn record(p: &DynamicProblem, sim: &Simulation, n: u64, cursor: &mut [usize], run: &mut DynamicRun, before: bool) {
    // the contact list only when a contact force is due (collecting it every step of the IDT case
    // would cost more than the step)
    let due = p.records.iter().enumerate().any(|(k, r)| {
        r.steps.get(cursor[k]) == Some(&n) && matches!(r.what, Recorded::ContactFn { .. } | Recorded::ContactFs { .. })
    });
    let contacts = if before || !due { Vec::new() } else { sim.contacts() };
    for (k, r) in p.records.iter().enumerate() {
        if r.steps.get(cursor[k]) != Some(&n) {
            continue;
        }
        let position = matches!(
            r.what,
            Recorded::BallX { .. }
                | Recorded::BallY { .. }
                | Recorded::BallRotation { .. }
                | Recorded::WallDisplacement { .. }
        );
        if position != before {
            continue;
        }
        let contact = |i: u32, j: u32| contacts.iter().find(|c| c.i == i && c.j == j).map(|c| c.state);
        let value = match r.what {
            Recorded::ContactFn { i, j } => contact(i, j).map_or(0.0, |s| s.fn_n),
            Recorded::ContactFs { i, j } => contact(i, j).map_or(0.0, |s| s.fs_n),
            Recorded::WallContactFn { wall, ball } => {
                let q = sim.solver_ball(ball);
                sim.wall_links().iter().find(|l| l.wall == wall && l.ball == q).map_or(0.0, |l| l.fn_n)
            }
            Recorded::BallX { ball } => sim.position_m(ball as usize)[0],
            Recorded::BallY { ball } => sim.position_m(ball as usize)[1],
            Recorded::BallRotation { ball } => sim.rotation_rad(ball as usize),
            Recorded::WallLoad { wall, direction: d } => {
                let f = sim.walls()[wall as usize].force_n;
                -(f[0] * d[0] + f[1] * d[1])
            }
            Recorded::WallsLoad { first_wall, wall_count, direction: d } => {
                let walls = &sim.walls()[first_wall as usize..(first_wall + wall_count) as usize];
                -walls.iter().map(|w| w.force_n[0] * d[0] + w.force_n[1] * d[1]).sum::<f64>()
            }
            Recorded::WallDisplacement { wall, direction: d } => {
                let w = &sim.walls()[wall as usize];
                (w.point_m[0] - w.initial_point_m[0]) * d[0] + (w.point_m[1] - w.initial_point_m[1]) * d[1]
            }
        };
        if let Some(s) = run.series.get_mut(&r.name) {
            s.push(value);
        }
        cursor[k] += 1;
    }
}

/// The graded rows of one dynamic case.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicReport {
    /// Case id.
    pub case: String,
    /// Case title.
    pub title: String,
    /// Solver name.
    pub solver: String,
    /// Every graded row (read-offs, one summary per series, failing samples, missing quantities).
    pub rows: Vec<GradedRow>,
    /// The solver's error, if it returned one.
    pub solver_error: Option<String>,
    /// Wall-clock seconds of the run (machine-dependent).
    pub seconds: f64,
}

impl DynamicReport {
    /// The solver succeeded and every row passed.
    pub fn pass(&self) -> bool {
        self.solver_error.is_none() && !self.rows.is_empty() && self.rows.iter().all(|r| r.verdict == Verdict::Pass)
    }

    /// The largest `|error|/tolerance` of the graded rows (∞ when something could not be graded).
    pub fn worst_ratio(&self) -> f64 {
        if self.solver_error.is_some() {
            return f64::INFINITY;
        }
        self.rows
            .iter()
            .map(|r| match (r.error, r.tolerance, r.verdict) {
                (_, _, Verdict::Missing | Verdict::Unknown | Verdict::Duplicate) => f64::INFINITY,
                (Some(e), Some(t), _) if e.is_finite() && t > 0.0 => e.abs() / t,
                _ => f64::INFINITY,
            })
            .fold(0.0, f64::max)
    }
}

/// Grade `run` (a solver's answer to `case`): the rows of [`cases::grade_dynamic`].
pub fn grade_run(case: &DynamicCase, run: &DynamicRun) -> Vec<GradedRow> {
    let rows: Vec<ResultRow> = case.rows_of(run);
    let refs: Vec<&ResultRow> = rows.iter().collect();
    cases::grade_dynamic(case, &refs)
}

/// Run `case` with `solver` ([`Executor::run_dynamic`]) and grade it.
pub fn run_dynamic_case(solver: &dyn Executor, case: &DynamicCase) -> DynamicReport {
    let started = Instant::now();
    let outcome = solver.run_dynamic(&case.problem);
    let seconds = started.elapsed().as_secs_f64();
    let (rows, solver_error) = match outcome {
        Ok(run) => (grade_run(case, &run), None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    DynamicReport {
        case: case.id.clone(),
        title: case.title.clone(),
        solver: solver.name(),
        rows,
        solver_error,
        seconds,
    }
}

/// Build the dynamic case `id`, run and grade it; panic with the report when it fails (print it
/// when it passes). What [`crate::dynamic_conformance_tests!`] calls in each test.
pub fn assert_dynamic_case(solver: impl Executor, id: &str) {
    let case = dynamic_case(id).unwrap_or_else(|e| panic!("conformance: cannot build dynamic case {id}: {e}"));
    let report = run_dynamic_case(&solver, &case);
    if !report.pass() {
        panic!("\n{report}");
    }
    println!("{report}");
}

impl fmt::Display for DynamicReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} dynamic case {} — {} ({}, {:.3} s)",
            if self.pass() { "PASS" } else { "FAIL" },
            self.case,
            self.title,
            self.solver,
            self.seconds
        )?;
        if let Some(e) = &self.solver_error {
            writeln!(f, "  the solver returned an error: {e}")?;
        }
        for r in &self.rows {
            let num = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |x| format!("{x:.9e}"));
            writeln!(
                f,
                "  {:<28} expected {:>16}  got {:>16}  error {:>10}  tolerance {:>7}  {:?}{}",
                r.quantity,
                num(r.expected),
                num(r.got),
                r.error.map_or_else(|| "-".to_string(), |e| format!("{e:+.2e}")),
                r.tolerance.map_or_else(|| "-".to_string(), |t| format!("{t:.0e}")),
                r.verdict,
                if r.note.is_empty() { String::new() } else { format!(" — {}", r.note) }
            )?;
        }
        Ok(())
    }
}

/// The error a dynamic problem gives a solver that cannot run it.
pub(crate) fn not_dynamic(name: &str) -> Error {
    Error::Invalid(format!(
        "{name} does not run dynamic cases (implement hcpdem::conformance::Executor::run_dynamic, spec/cases-dynamic.md)"
    ))
}

/// One `#[test]` per dynamic case (`spec/cases-dynamic.md`) for the explicit solver `$solver` (an
/// expression evaluated afresh in each test), which implements
/// [`Executor::run_dynamic`](crate::conformance::Executor::run_dynamic).
///
/// ```ignore
/// // tests/conformance.rs of another explicit code, next to `hcpdem::conformance_tests!(MyDem::new());`
/// hcpdem::dynamic_conformance_tests!(MyDem::new());
/// // the heavy cases (`DynamicCase::heavy`: the CI-size IDT, some 2e8 ball-steps) get extra attributes
/// hcpdem::dynamic_conformance_tests!(MyDem::new(), heavy: #[ignore]);
/// ```
///
/// Each test is named `dyn_<case>` (non-alphanumeric characters as `_`) and calls
/// [`conformance::assert_dynamic_case`](crate::conformance::assert_dynamic_case).
#[macro_export]
macro_rules! dynamic_conformance_tests {
    ($solver:expr $(,)?) => {
        $crate::__dynamic_conformance_cases!(emit ($solver) ());
    };
    ($solver:expr, heavy: $(#[$attr:meta])+ $(,)?) => {
        $crate::__dynamic_conformance_cases!(emit ($solver) ($(#[$attr])+));
    };
}

/// The dynamic case ids as test names, light and heavy (checked against [`DYNAMIC_CASES`] and
/// `DynamicCase::heavy` by a unit test).
#[doc(hidden)]
#[macro_export]
macro_rules! __dynamic_conformance_cases {
    ($mode:ident $($args:tt)*) => {
        $crate::__dynamic_conformance_cases! { @with $mode ($($args)*)
            light: [
                dyn_normal_period_pair => "dyn.normal_period_pair",
                dyn_normal_period_wall => "dyn.normal_period_wall",
                dyn_rotation_period => "dyn.rotation_period",
                dyn_tension_break => "dyn.tension_break",
                dyn_shear_break_under_tension => "dyn.shear_break_under_tension",
                dyn_shear_break_in_compression_then_slip => "dyn.shear_break_in_compression_then_slip",
                dyn_objectivity_rigid_rotation => "dyn.objectivity_rigid_rotation",
                dyn_local_damping_2d => "dyn.local_damping_2d",
                dyn_box_hcp_ks_eq_kn_5x10_regression => "dyn.box_hcp_ks_eq_kn_5x10_regression",
            ]
            heavy: [
                dyn_idt_ci_mix1_seed7_regression => "dyn.idt_ci_mix1_seed7_regression",
            ]
        }
    };
    (@with emit (($solver:expr) $heavy:tt)
        light: [$($l:ident => $lid:literal),* $(,)?] heavy: [$($h:ident => $hid:literal),* $(,)?]) => {
        $(
            #[test]
            fn $l() {
                $crate::conformance::assert_dynamic_case($solver, $lid);
            }
        )*
        $(
            $crate::__dynamic_conformance_heavy!($heavy $h $hid $solver);
        )*
    };
    (@with list () light: [$($l:ident => $lid:literal),* $(,)?] heavy: [$($h:ident => $hid:literal),* $(,)?]) => {
        (vec![$((stringify!($l), $lid)),*], vec![$((stringify!($h), $hid)),*])
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __dynamic_conformance_heavy {
    (($(#[$attr:meta])*) $name:ident $id:literal $solver:expr) => {
        #[test]
        $(#[$attr])*
        fn $name() {
            $crate::conformance::assert_dynamic_case($solver, $id);
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macro_lists_every_dynamic_case_once() {
        type Listed = Vec<(&'static str, &'static str)>;
        let (light, heavy): (Listed, Listed) = crate::__dynamic_conformance_cases!(list);
        let ids: Vec<&str> = light.iter().chain(&heavy).map(|(_, id)| *id).collect();
        assert_eq!(ids, DYNAMIC_CASES.to_vec());
        assert_eq!(heavy.iter().map(|(_, id)| *id).collect::<Vec<_>>(), crate::cases::HEAVY_DYNAMIC_CASES.to_vec());
        for (name, id) in light.into_iter().chain(heavy) {
            let expect: String = id.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect();
            assert_eq!(name, expect);
        }
    }
}
