//! The dynamic cases and their closed forms (derivations: `spec/cases-dynamic.md`). Every expected
//! value here is computed from a formula of the specified scheme — never by hcpdem's DEM — except
//! the box case, a regression of hcpdem's DEM stored in `spec/dynamic/`.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use super::dynamic::{
    DYNAMIC_CASE_SCHEMA, DynamicBalls, DynamicBreak, DynamicCase, DynamicExpected, DynamicProblem, DynamicTolerance,
    DynamicWall, Estimator, Motion, MotionKind, ReadOff, Record, Recorded,
};
use super::neutral::{NeutralContact, NeutralWallContact};
use crate::contact::BondCheck;
use crate::error::{Error, Result};
use crate::model::BallFix;

/// The dynamic cases' ids, in suite order.
pub const DYNAMIC_CASES: [&str; 10] = [
    "dyn.normal_period_pair",
    "dyn.normal_period_wall",
    "dyn.rotation_period",
    "dyn.tension_break",
    "dyn.shear_break_under_tension",
    "dyn.shear_break_in_compression_then_slip",
    "dyn.objectivity_rigid_rotation",
    "dyn.local_damping_2d",
    BOX_CASE,
    IDT_CASE,
];

/// The heavy dynamic cases ([`DynamicCase::heavy`]): long runs for an explicit code.
pub const HEAVY_DYNAMIC_CASES: [&str; 1] = [IDT_CASE];

/// The regression case: the CI-size box of a spec scene run in time by hcpdem's DEM.
pub const BOX_CASE: &str = "dyn.box_hcp_ks_eq_kn_5x10_regression";

/// The spec scene of [`BOX_CASE`].
pub const BOX_SCENE: &str = "sec2.2.3_hcp_ks_eq_kn_5x10";

/// Where [`BOX_CASE`]'s expected series are stored (`series,step,value`, shortest round-trip
/// decimals), written by hcpdem's DEM: `HCPDEM_BLESS=1 cargo test --release --test lib
/// dynamic_cases::box_regression` rewrites it (review it like a golden file).
pub const BOX_REGRESSION_FILE: &str = "spec/dynamic/box_hcp_ks_eq_kn_5x10.csv";

const BOX_REGRESSION_CSV: &str = include_str!("../../spec/dynamic/box_hcp_ks_eq_kn_5x10.csv");

/// Series samples (closed forms evaluated in f64): `|got − expected| ≤ SERIES_REL · scale`.
pub const SERIES_REL: f64 = 1e-6;

const WHY_SERIES: &str = "the scheme, the law and the protocol are fully specified, so a conforming code \
    reproduces the closed form up to rounding (sums in another order, another libm's sin/cos): hcpdem's DEM and \
    the independent DEM of examples/dem_zoo.rs stay within 3e-9 of the scale on every series (measured, \
    spec/cases-dynamic.md; the largest is the rounding of absolute positions of 1 cm against a 1 µm motion); 1e-6 \
    leaves room for that and is far below what a modelling error moves (every wrong variant of the zoo moves what \
    kills it by at least 1e4 times its tolerance, or leaves a read-off that cannot be computed)";

/// The thickness of every closed-form case, m (≠ 1 m and ≠ 4R/3, so that a code that ignores the
/// thickness or takes a sphere's mass is off).
const THICKNESS_M: f64 = 0.05;

/// The leapfrog's phase advance per step of an undamped oscillator of circular frequency `ω`:
/// `x_{n+1} − 2x_n + x_{n−1} = −(ω·dt)²·x_n` has the solutions `cos(θn)`, `sin(θn)` with
/// `cos θ = 1 − (ω·dt)²/2`, i.e. `θ = 2·asin(ω·dt/2)`.
pub fn leapfrog_angle(omega_rad_per_s: f64, dt_s: f64) -> f64 {
    2.0 * (0.5 * omega_rad_per_s * dt_s).asin()
}

/// Every dynamic case.
pub fn dynamic_suite() -> Result<Vec<DynamicCase>> {
    DYNAMIC_CASES.iter().map(|id| dynamic_case(id)).collect()
}

/// The dynamic case `id`.
pub fn dynamic_case(id: &str) -> Result<DynamicCase> {
    match id {
        "dyn.normal_period_pair" => Ok(normal_period_pair()),
        "dyn.normal_period_wall" => Ok(normal_period_wall()),
        "dyn.rotation_period" => Ok(rotation_period()),
        "dyn.tension_break" => Ok(tension_break()),
        "dyn.shear_break_under_tension" => Ok(shear_break_under_tension()),
        "dyn.shear_break_in_compression_then_slip" => Ok(shear_break_in_compression_then_slip()),
        "dyn.objectivity_rigid_rotation" => Ok(objectivity_rigid_rotation()),
        "dyn.local_damping_2d" => Ok(local_damping_2d()),
        BOX_CASE => box_regression(),
        IDT_CASE => idt_regression(),
        _ => Err(Error::Invalid(format!("no dynamic case `{id}` (the dynamic cases: {})", DYNAMIC_CASES.join(", ")))),
    }
}

/// The dynamic case `id`, or `None` when `id` is not a dynamic case (the hook of
/// [`super::grade_against`]).
pub fn find_dynamic(id: &str) -> Result<Option<DynamicCase>> {
    if DYNAMIC_CASES.contains(&id) { dynamic_case(id).map(Some) } else { Ok(None) }
}

/// A disc's mass `ρ·π·R²·t`, kg.
pub fn disc_mass_kg(density_kg_per_m3: f64, radius_m: f64, thickness_m: f64) -> f64 {
    density_kg_per_m3 * PI * radius_m * radius_m * thickness_m
}

fn balls(list: &[([f64; 2], f64, f64)], thickness_m: f64) -> DynamicBalls {
    let mass: Vec<f64> = list.iter().map(|&(_, r, rho)| disc_mass_kg(rho, r, thickness_m)).collect();
    DynamicBalls {
        x_m: list.iter().map(|b| b.0[0]).collect(),
        y_m: list.iter().map(|b| b.0[1]).collect(),
        radius_m: list.iter().map(|b| b.1).collect(),
        density_kg_per_m3: list.iter().map(|b| b.2).collect(),
        inertia_kg_m2: mass.iter().zip(list).map(|(m, b)| 0.5 * m * b.1 * b.1).collect(),
        mass_kg: mass,
    }
}

#[allow(clippy::too_many_arguments)]
fn contact(
    i: u32,
    j: u32,
    kn: f64,
    ks: f64,
    friction: f64,
    bonded: bool,
    strengths: Option<(f64, f64)>,
) -> NeutralContact {
    NeutralContact {
        i,
        j,
        kn_n_per_m: kn,
        ks_n_per_m: ks,
        friction,
        bonded,
        tensile_strength_n: strengths.map(|s| s.0),
        shear_strength_n: strengths.map(|s| s.1),
    }
}

fn fix(ball: u32, x: bool, y: bool, rotation: bool) -> BallFix {
    BallFix { ball, x, y, rotation }
}

fn hold(ball: u32, from_step: u64, to_step: u64, omega_rad_per_s: f64) -> Motion {
    Motion { ball, from_step, to_step, kind: MotionKind::Translate { velocity_m_per_s: [0.0, 0.0], omega_rad_per_s } }
}

fn every(steps: u64, interval: u64, extra: &[u64]) -> Vec<u64> {
    let mut s: Vec<u64> = (0..steps).filter(|n| n % interval == 0).chain(extra.iter().copied()).collect();
    s.sort_unstable();
    s.dedup();
    s
}

/// A case under construction.
struct Draft {
    id: &'static str,
    title: &'static str,
    catches: &'static str,
    problem: DynamicProblem,
    read_offs: Vec<ReadOff>,
    series: BTreeMap<String, Vec<f64>>,
    values: BTreeMap<String, f64>,
    breaks: Vec<DynamicBreak>,
    information: BTreeMap<String, f64>,
    source: BTreeMap<String, String>,
    tolerances: Vec<DynamicTolerance>,
    heavy: bool,
}

impl Draft {
    fn new(id: &'static str, title: &'static str, catches: &'static str, problem: DynamicProblem) -> Self {
        Draft {
            id,
            title,
            catches,
            problem,
            read_offs: Vec::new(),
            series: BTreeMap::new(),
            values: BTreeMap::new(),
            breaks: Vec::new(),
            information: BTreeMap::new(),
            source: BTreeMap::new(),
            tolerances: Vec::new(),
            heavy: false,
        }
    }

    /// A series: its record, its expected values `value(step)` and its tolerance (scale `scale`).
    #[allow(clippy::too_many_arguments)]
    fn series(
        &mut self,
        name: &str,
        what: Recorded,
        steps: Vec<u64>,
        value: impl Fn(u64) -> f64,
        scale: f64,
        scale_is: &str,
        source: &str,
    ) {
        self.series.insert(name.into(), steps.iter().map(|&n| value(n)).collect());
        self.problem.records.push(Record { name: name.into(), what, steps });
        self.source.insert(name.into(), source.into());
        self.tolerances.push(DynamicTolerance {
            quantity: name.into(),
            tolerance: SERIES_REL,
            scale,
            scale_is: scale_is.into(),
            why: WHY_SERIES.into(),
        });
    }

    /// A read-off, its expected value and tolerance.
    #[allow(clippy::too_many_arguments)]
    fn read_off(
        &mut self,
        quantity: &str,
        estimator: Estimator,
        expected: f64,
        tolerance: f64,
        scale: f64,
        scale_is: &str,
        why: &str,
        source: &str,
    ) {
        self.read_offs.push(ReadOff { quantity: quantity.into(), estimator });
        self.values.insert(quantity.into(), expected);
        self.source.insert(quantity.into(), source.into());
        self.tolerances.push(DynamicTolerance {
            quantity: quantity.into(),
            tolerance,
            scale,
            scale_is: scale_is.into(),
            why: why.into(),
        });
    }

    fn finish(self) -> DynamicCase {
        let mut required: Vec<String> = self.read_offs.iter().map(|r| r.quantity.clone()).collect();
        required.extend(self.problem.records.iter().map(|r| format!("{}@*", r.name)));
        DynamicCase {
            schema: DYNAMIC_CASE_SCHEMA.into(),
            id: self.id.into(),
            title: self.title.into(),
            catches: self.catches.into(),
            problem: self.problem,
            read_offs: self.read_offs,
            required,
            expected: DynamicExpected {
                series: self.series,
                read_offs: self.values,
                breaks: self.breaks,
                information: self.information,
                source: self.source,
            },
            tolerances: self.tolerances,
            heavy: self.heavy,
        }
    }
}

fn problem(
    thickness_m: f64,
    balls: DynamicBalls,
    contacts: Vec<NeutralContact>,
    dt_s: f64,
    steps: u64,
) -> DynamicProblem {
    DynamicProblem {
        thickness_m,
        balls,
        contacts,
        walls: Vec::new(),
        wall_contacts: Vec::new(),
        fixed: Vec::new(),
        initial_velocities: Vec::new(),
        motions: Vec::new(),
        dt_s,
        steps,
        local_damping: 0.0,
        records: Vec::new(),
        contact_detection: None,
    }
}

const WHY_PERIOD: &str = "the estimator (linear interpolation of zero crossings) applied to the exact discrete \
    solution differs from 2π·dt/θ by at most 4e-6 of it (measured by a unit test on every period case); 1e-4 is far below the \
    difference to the continuous period 2π/ω, (ω·dt)²/24 ≈ 1.7e-3 here, so a code with another integrator \
    (one that reproduces the continuous period) fails, as does a wrong mass (a sphere's, or ignoring the \
    thickness: factors of 2 and more)";

/// Sec. 1 of spec/cases-dynamic.md: two free bonded balls of different radii pulled apart by
/// `g₀` and released from rest.
fn normal_period_pair() -> DynamicCase {
    let (r0, r1, rho, t) = (0.01, 0.015, 2500.0, THICKNESS_M);
    let (kn, g0, dt, steps) = (1e6, 2e-6, 3.3e-5, 320);
    let b = balls(&[([0.0, 0.0], r0, rho), ([r0 + r1 + g0, 0.0], r1, rho)], t);
    let (m0, m1) = (b.mass_kg[0], b.mass_kg[1]);
    let p = problem(t, b, vec![contact(0, 1, kn, 5e5, 0.5, true, None)], dt, steps);
    let mut d = Draft::new(
        "dyn.normal_period_pair",
        "two free bonded discs of radii 10 and 15 mm, released from a 2 µm stretch: the normal period",
        "the integrator (leapfrog with velocities at half steps, started from v_{−½} = 0), disc masses ρπR²t \
         (not a sphere's, not ignoring t) and the reduced mass of a pair (Sec. 1)",
        p,
    );
    let omega = (kn * (1.0 / m0 + 1.0 / m1)).sqrt();
    let theta = leapfrog_angle(omega, dt);
    let amplitude = kn * g0;
    let src = "closed form: F_n(n) = k_n·g₀·cos(θ(n + ½))/cos(θ/2), θ = 2·asin(ω·dt/2), ω² = k_n(1/m₀ + 1/m₁)";
    d.series(
        "fn_n",
        Recorded::ContactFn { i: 0, j: 1 },
        (0..steps).collect(),
        |n| amplitude * (theta * (n as f64 + 0.5)).cos() / (0.5 * theta).cos(),
        amplitude,
        "k_n·g₀ (the initial force)",
        src,
    );
    d.read_off(
        "period_s",
        Estimator::Period { series: "fn_n".into(), from_step: 0 },
        2.0 * PI * dt / theta,
        1e-4,
        2.0 * PI * dt / theta,
        "the expected value",
        WHY_PERIOD,
        "closed form: the discrete period 2π·dt/θ",
    );
    d.information.insert("continuous_period_s".into(), 2.0 * PI / omega);
    d.finish()
}

/// Sec. 1: one disc bonded to an inclined wall (normal (0.6, 0.8)), released from a 1.5 µm gap.
fn normal_period_wall() -> DynamicCase {
    let (r, rho, t) = (0.012, 2000.0, THICKNESS_M);
    let (kw, g0, dt, steps) = (2e6, 1.5e-6, 3e-5, 320);
    let normal = [0.6, 0.8];
    let centre = [(r + g0) * normal[0], (r + g0) * normal[1]];
    let b = balls(&[(centre, r, rho)], t);
    let m = b.mass_kg[0];
    let mut p = problem(t, b, Vec::new(), dt, steps);
    p.walls.push(DynamicWall {
        name: "inclined".into(),
        point_m: [0.0, 0.0],
        normal,
        kn_n_per_m: kw,
        motion: None,
        segment_m: None,
    });
    p.wall_contacts.push(NeutralWallContact { wall: 0, ball: 0, bilateral: true });
    let mut d = Draft::new(
        "dyn.normal_period_wall",
        "a disc on a bilateral spring to an inclined wall, released from a 1.5 µm gap: the normal period",
        "the wall spring (k_w, not k_w/2 or 2k_w), a wall that is not axis-aligned, the disc mass and the \
         integrator (Sec. 1)",
        p,
    );
    let theta = leapfrog_angle((kw / m).sqrt(), dt);
    let amplitude = kw * g0;
    d.series(
        "wall_fn_n",
        Recorded::WallContactFn { wall: 0, ball: 0 },
        (0..steps).collect(),
        |n| amplitude * (theta * (n as f64 + 0.5)).cos() / (0.5 * theta).cos(),
        amplitude,
        "k_w·g₀ (the initial force)",
        "closed form: f(n) = k_w·g₀·cos(θ(n + ½))/cos(θ/2), θ = 2·asin(ω·dt/2), ω² = k_w/m",
    );
    d.read_off(
        "period_s",
        Estimator::Period { series: "wall_fn_n".into(), from_step: 0 },
        2.0 * PI * dt / theta,
        1e-4,
        2.0 * PI * dt / theta,
        "the expected value",
        WHY_PERIOD,
        "closed form: the discrete period 2π·dt/θ",
    );
    d.information.insert("continuous_period_s".into(), 2.0 * PI * (m / kw).sqrt());
    d.finish()
}

/// Sec. 2: a disc held in translation, bonded to a fixed disc by a shear spring, spun up at a
/// prescribed rate for 10 steps and then free to rotate.
fn rotation_period() -> DynamicCase {
    let (r, rho, t) = (0.01, 2500.0, THICKNESS_M);
    let (ks, omega1, n1, dt, steps) = (4e5, 100.0, 10u64, 4.4e-5, 330u64);
    let b = balls(&[([0.0, 0.0], r, rho), ([2.0 * r, 0.0], r, rho)], t);
    let inertia = b.inertia_kg_m2[1];
    let mut p = problem(t, b, vec![contact(0, 1, 1e6, ks, 0.5, true, None)], dt, steps);
    p.fixed = vec![fix(0, true, true, true), fix(1, true, true, false)];
    p.motions.push(hold(1, 0, n1, omega1));
    let mut d = Draft::new(
        "dyn.rotation_period",
        "a disc bonded by a shear spring to a fixed disc, spun up and released: the rotational period",
        "the disc's rotational inertia ½mR² (a sphere's 0.4mR² shortens the period by 10.6 %), the moment R·F_s, \
         the incremental shear with the velocities of the step before (Sec. 2)",
        p,
    );
    let w = (ks * r * r / inertia).sqrt();
    let th = leapfrog_angle(w, dt);
    let a0 = n1 as f64 * omega1 * dt;
    let b0 = (a0 * th.cos() - (n1 - 1) as f64 * omega1 * dt) / th.sin();
    let rotation = move |n: u64| {
        if n <= n1 {
            n as f64 * omega1 * dt
        } else {
            let m = (n - n1) as f64;
            a0 * (th * m).cos() + b0 * (th * m).sin()
        }
    };
    let amplitude = (a0 * a0 + b0 * b0).sqrt();
    let src = "closed form: θ_n = n·ω₁·dt (n ≤ 10), then A·cos(θ_d(n − 10)) + B·sin(θ_d(n − 10)) with A = 10·ω₁·dt, \
               B = (A·cos θ_d − 9·ω₁·dt)/sin θ_d, θ_d = 2·asin(ω_r·dt/2), ω_r² = k_s·R²/I; F_s(n) = −k_s·R·θ_n";
    d.series(
        "rotation_rad",
        Recorded::BallRotation { ball: 1 },
        (0..steps).collect(),
        rotation,
        amplitude,
        "the amplitude √(A² + B²) of the free rotation",
        src,
    );
    d.series(
        "fs_n",
        Recorded::ContactFs { i: 0, j: 1 },
        (0..steps).collect(),
        move |n| -ks * r * rotation(n),
        ks * r * amplitude,
        "k_s·R·√(A² + B²)",
        src,
    );
    d.read_off(
        "period_s",
        Estimator::Period { series: "fs_n".into(), from_step: n1 },
        2.0 * PI * dt / th,
        1e-4,
        2.0 * PI * dt / th,
        "the expected value",
        "as the normal period's (the continuous period differs by (ω_r·dt)²/24 ≈ 1.6e-3); a sphere's inertia \
         0.4mR² shortens the period by 1 − √0.8 = 10.6 %",
        "closed form: the discrete period 2π·dt/θ_d",
    );
    d.information.insert("continuous_period_s".into(), 2.0 * PI / w);
    d.finish()
}

const WHY_BREAK_TIME: &str = "the break is detected in the force pass of one step, so a conforming code finds \
    the same step; half a step of tolerance absorbs nothing else (the strength is crossed at least 1e-3 of a \
    step away from a step boundary, so rounding cannot move it)";

/// Sec. 3: a free disc pulled by a disc moving away at a prescribed velocity until the bond breaks
/// in tension.
fn tension_break() -> DynamicCase {
    let (r, rho, t) = (0.01, 2500.0, THICKNESS_M);
    let (kn, tf, v, dt, steps) = (1e6, 1.5, 0.0095, 4e-6, 120u64);
    let b = balls(&[([0.0, 0.0], r, rho), ([2.0 * r, 0.0], r, rho)], t);
    let m0 = b.mass_kg[0];
    let mut p = problem(t, b, vec![contact(0, 1, kn, 5e5, 0.5, true, Some((tf, 1e3)))], dt, steps);
    p.motions.push(Motion {
        ball: 1,
        from_step: 0,
        to_step: steps,
        kind: MotionKind::Translate { velocity_m_per_s: [v, 0.0], omega_rad_per_s: 0.0 },
    });
    let mut d = Draft::new(
        "dyn.tension_break",
        "a free disc pulled through its bond by a disc moving away at 9.5 mm/s: the tensile break",
        "the tensile test F_n > T_f in the force pass, the forces of the breaking step set to zero (a code that \
         still applies them sends the free disc off 4 % faster), the total-form normal force (Sec. 3)",
        p,
    );
    let th = leapfrog_angle((kn / m0).sqrt(), dt);
    // y_n = v·dt·(n − sin(θn)/sin θ): the free disc's displacement; F(n) = k_n·v·dt·sin(θn)/sin θ
    let y = move |n: f64| v * dt * (n - (th * n).sin() / th.sin());
    let force = move |n: u64| kn * v * dt * (th * n as f64).sin() / th.sin();
    let nb = (0..steps).find(|&n| force(n) > tf).unwrap_or(steps);
    let step_after = y(nb as f64) - y(nb as f64 - 1.0);
    let x0 = move |n: u64| if n <= nb { y(n as f64) } else { y(nb as f64) + (n - nb) as f64 * step_after };
    d.breaks.push(DynamicBreak { i: 0, j: 1, step: nb, mode: BondCheck::TensileBreak });
    let src = "closed form: F_n(n) = k_n·v·dt·sin(θn)/sin θ until the first n with F_n > T_f (then 0), θ = \
               2·asin(ω·dt/2), ω² = k_n/m₀; x₀(n) = v·dt·(n − sin(θn)/sin θ) up to the break, then at its last velocity";
    d.series(
        "fn_n",
        Recorded::ContactFn { i: 0, j: 1 },
        (0..steps).collect(),
        move |n| if n < nb { force(n) } else { 0.0 },
        tf,
        "T_f",
        src,
    );
    d.series(
        "x0_m",
        Recorded::BallX { ball: 0 },
        (0..steps).collect(),
        x0,
        x0(steps - 1),
        "the free disc's final displacement",
        src,
    );
    d.read_off(
        "tensile_break_time_s",
        Estimator::BreakTime { mode: BondCheck::TensileBreak },
        nb as f64 * dt,
        0.5,
        dt,
        "dt (the tolerance is half a step)",
        WHY_BREAK_TIME,
        "closed form: the first step n with k_n·v·dt·sin(θn)/sin θ > T_f",
    );
    let omega = (kn / m0).sqrt();
    d.information.insert("continuous_break_time_s".into(), (tf * omega / (kn * v)).asin() / omega);
    d.finish()
}

/// The piecewise-linear shear force of a bonded contact between a fixed disc and a disc held in
/// translation that turns at the prescribed rates `omega(n)` (`ω_{n+½}`), and its breaks: the
/// PFC law along the prescribed kinematics (`δ_s` grows by `−R·ω_{n−½}·dt` per step, the normal
/// force is constant). Returns `(F_s(n), F_n(n), break)` for `n = 0 … steps − 1`.
#[allow(clippy::too_many_arguments)]
fn spun_contact(
    steps: u64,
    kn_gap: f64,
    ks_r_dt: f64,
    omega: impl Fn(u64) -> f64,
    friction: f64,
    strengths: (f64, f64),
) -> (Vec<f64>, Vec<f64>, Option<DynamicBreak>) {
    let (mut fs, mut bonded, mut brk) = (0.0f64, true, None);
    let (mut out_s, mut out_n) = (Vec::new(), Vec::new());
    for n in 0..steps {
        let w_prev = if n == 0 { 0.0 } else { omega(n - 1) };
        let mut fnn = kn_gap;
        let separated = !bonded && fnn > 0.0;
        let trial = fs - ks_r_dt * w_prev;
        fs = trial;
        if separated {
            (fnn, fs) = (0.0, 0.0);
        } else if bonded && fnn > strengths.0 {
            (bonded, fnn, fs) = (false, 0.0, 0.0);
            brk = Some(DynamicBreak { i: 0, j: 1, step: n, mode: BondCheck::TensileBreak });
        } else if bonded && trial.abs() > strengths.1 {
            bonded = false;
            brk = Some(DynamicBreak { i: 0, j: 1, step: n, mode: BondCheck::ShearBreak });
            if fnn < 0.0 {
                fs = trial.signum() * trial.abs().min(friction * -fnn);
            } else {
                (fnn, fs) = (0.0, 0.0);
            }
        } else if !bonded {
            fs = trial.signum() * trial.abs().min(friction * -fnn);
        }
        out_s.push(fs);
        out_n.push(fnn);
    }
    (out_s, out_n, brk)
}

/// Sec. 4: a bond under a constant tension 0.6·T_f sheared by a prescribed spin until it breaks.
fn shear_break_under_tension() -> DynamicCase {
    let (r, rho, t) = (0.01, 1e8, THICKNESS_M);
    let (kn, ks, tf, sf, omega1, dt, steps) = (1e9, 1e8, 1.0, 1.002, 4e-5, 1e-4, 300u64);
    let g0 = 0.6 * tf / kn;
    let b = balls(&[([0.0, 0.0], r, rho), ([2.0 * r + g0, 0.0], r, rho)], t);
    // the normal force as any code computes it from the given centres: k_n·(x₁ − x₀ − 2R)
    let kn_gap = kn * (b.x_m[1] - b.x_m[0] - 2.0 * r);
    let mut p = problem(t, b, vec![contact(0, 1, kn, ks, 0.5, true, Some((tf, sf)))], dt, steps);
    p.fixed.push(fix(0, true, true, true));
    p.motions.push(hold(1, 0, steps, omega1));
    let mut d = Draft::new(
        "dyn.shear_break_under_tension",
        "a bond held at 0.6·T_f of tension and sheared by a prescribed spin: PFC's separate shear test",
        "PFC's separate tests (F_n > T_f, then |F_s| > S_f): a combined criterion breaks the bond 50 steps \
         (quadratic) to 150 steps (linear) early; forces dropped after a break in tension (Sec. 4)",
        p,
    );
    let (fs, fnn, brk) = spun_contact(steps, kn_gap, ks * r * dt, |_| omega1, 0.5, (tf, sf));
    let brk = brk.expect("the spin reaches S_f within the run");
    d.breaks.push(brk);
    let src = "closed form: F_n = k_n·g₀ = 0.6·T_f and F_s(n) = −n·k_s·R·ω₁·dt until |F_s| > S_f at step n_b = 251 \
               (S_f/(k_s·R·ω₁·dt) = 250.5); both 0 from the break on (tension: the forces drop; then unbonded with an \
               open gap)";
    d.series("fn_n", Recorded::ContactFn { i: 0, j: 1 }, (0..steps).collect(), |n| fnn[n as usize], sf, "S_f", src);
    d.series("fs_n", Recorded::ContactFs { i: 0, j: 1 }, (0..steps).collect(), |n| fs[n as usize], sf, "S_f", src);
    d.read_off(
        "shear_break_time_s",
        Estimator::BreakTime { mode: BondCheck::ShearBreak },
        brk.step as f64 * dt,
        0.5,
        dt,
        "dt (the tolerance is half a step)",
        WHY_BREAK_TIME,
        "closed form: n_b = ⌊S_f/(k_s·R·ω₁·dt)⌋ + 1 = 251",
    );
    d.information.insert("linear_combined_rule_break_step".into(), (0.4 * sf / (ks * r * omega1 * dt)).floor() + 1.0);
    d.information
        .insert("quadratic_combined_rule_break_step".into(), (0.8 * sf / (ks * r * omega1 * dt)).floor() + 1.0);
    d.finish()
}

/// Sec. 5: a bond in compression sheared by a prescribed spin: a shear break that keeps the
/// contact, Coulomb slip at μ·|F_n|, then the spin reversed: elastic unloading and slip the other
/// way.
fn shear_break_in_compression_then_slip() -> DynamicCase {
    let (r, rho, t) = (0.01, 1e8, THICKNESS_M);
    let (kn, ks, mu, tf, sf, omega1, dt) = (1e10, 1e8, 0.3, 10.0, 1.002, 4e-5, 1e-4);
    let (turn, steps) = (300u64, 700u64);
    let g0 = -2.0 / kn;
    let b = balls(&[([0.0, 0.0], r, rho), ([2.0 * r + g0, 0.0], r, rho)], t);
    let kn_gap = kn * (b.x_m[1] - b.x_m[0] - 2.0 * r);
    let mut p = problem(t, b, vec![contact(0, 1, kn, ks, mu, true, Some((tf, sf)))], dt, steps);
    p.fixed.push(fix(0, true, true, true));
    p.motions.push(hold(1, 0, turn, omega1));
    p.motions.push(hold(1, turn, steps, -omega1));
    let mut d = Draft::new(
        "dyn.shear_break_in_compression_then_slip",
        "a bond in 2 N of compression sheared by a spin, which reverses: shear break, slip at μ·|F_n|, unloading",
        "after a shear break in compression PFC keeps the forces with |F_s| capped at μ·|F_n| (a code that drops \
         them rebuilds F_s over 150 steps); the Coulomb cap μ·|F_n| (not μ·|F|, not applied to a bond); the \
         stored shear force is the capped one (a code that caps only the applied force lags 49 steps after the \
         reversal) (Sec. 5)",
        p,
    );
    let (fs, fnn, brk) =
        spun_contact(steps, kn_gap, ks * r * dt, |n| if n < turn { omega1 } else { -omega1 }, mu, (tf, sf));
    let brk = brk.expect("the spin reaches S_f within the run");
    d.breaks.push(brk);
    let src = "closed form: F_n = k_n·g₀ = −2 N; F_s(n) = −0.004·n N up to n = 250, −μ·|F_n| = −0.6 N from the shear \
               break at n = 251 (slip) to n = 300, −0.6 + 0.004·(n − 300) N (elastic unloading) up to +0.6 N at \
               n = 600, then +0.6 N (slip)";
    d.series(
        "fn_n",
        Recorded::ContactFn { i: 0, j: 1 },
        (0..steps).collect(),
        |n| fnn[n as usize],
        2.0,
        "|F_n| = 2 N",
        src,
    );
    d.series("fs_n", Recorded::ContactFs { i: 0, j: 1 }, (0..steps).collect(), |n| fs[n as usize], sf, "S_f", src);
    d.read_off(
        "shear_break_time_s",
        Estimator::BreakTime { mode: BondCheck::ShearBreak },
        brk.step as f64 * dt,
        0.5,
        dt,
        "dt (the tolerance is half a step)",
        WHY_BREAK_TIME,
        "closed form: n_b = ⌊S_f/(k_s·R·ω₁·dt)⌋ + 1 = 251",
    );
    d.read_off(
        "slip_force_n",
        Estimator::MaxAbs { series: "fs_n".into(), from_step: brk.step },
        mu * -kn_gap,
        1e-6,
        mu * -kn_gap,
        "the expected value",
        "the capped force is μ·|F_n| to rounding; a cap on the total force μ·√(F_n² + F_s²) is 4.4 % higher",
        "closed form: μ·|F_n| = 0.3 × 2 N",
    );
    d.finish()
}

/// Sec. 6: a bond pre-stressed in shear (by a prescribed spin, gap 0, so F_n = 0) carried through a
/// 90° rigid rotation of the pair and held.
fn objectivity_rigid_rotation() -> DynamicCase {
    let (r, rho, t) = (0.01, 2500.0, THICKNESS_M);
    let (kn, ks, omega1, dt) = (1e6, 5e5, 0.4, 1e-5);
    let (n1, n2, n3) = (100u64, 10_000u64, 100u64);
    let steps = n1 + n2 + n3;
    let big_omega = 0.5 * PI / (n2 as f64 * dt);
    let centre = [r, 0.0];
    let b = balls(&[([0.0, 0.0], r, rho), ([2.0 * r, 0.0], r, rho)], t);
    let mut p = problem(t, b, vec![contact(0, 1, kn, ks, 0.5, true, None)], dt, steps);
    p.motions.push(hold(0, 0, n1, 0.0));
    p.motions.push(hold(1, 0, n1, omega1));
    for ball in [0, 1] {
        p.motions.push(Motion {
            ball,
            from_step: n1,
            to_step: n1 + n2,
            kind: MotionKind::RotateAbout { centre_m: centre, omega_rad_per_s: big_omega },
        });
        p.motions.push(hold(ball, n1 + n2, steps, 0.0));
    }
    let mut d = Draft::new(
        "dyn.objectivity_rigid_rotation",
        "a bond pre-stressed to 2 N of shear (gap 0) carried through a 90° rigid rotation: the forces stay",
        "the shear force held in the rotating contact frame (a shear spring stored as a fixed vector and not \
         rotated with the contact loses its tangential part: F_s → 0 and a spurious normal force); the \
         chord-velocity increment of a prescribed rotation (Sec. 6)",
        p,
    );
    let phi = big_omega * dt;
    let d0 = 2.0 * r;
    let fs0 = -ks * r * omega1 * dt * n1 as f64;
    let increment = ks * (d0 * phi.sin() - 2.0 * r * phi);
    let fs = move |n: u64| {
        if n <= n1 { -ks * r * omega1 * dt * n as f64 } else { fs0 + (n - n1).min(n2) as f64 * increment }
    };
    let steps_rec = every(steps, 50, &[n1, n1 + n2, steps - 1]);
    let src = "closed form: F_s(n) = −n·k_s·R·ω₁·dt up to n = 100 (−2 N); then each step of the rotation adds \
               k_s·(d·sin φ − (R₀ + R₁)·φ) with φ = Ω·dt, d = 2R (the chord velocities' tangential part against the \
               spin); F_n = 0";
    d.series(
        "fs_n",
        Recorded::ContactFs { i: 0, j: 1 },
        steps_rec.clone(),
        fs,
        fs0.abs(),
        "|F_s| after the spin-up (2 N)",
        src,
    );
    d.series(
        "fn_n",
        Recorded::ContactFn { i: 0, j: 1 },
        steps_rec.clone(),
        |_| 0.0,
        fs0.abs(),
        "|F_s| after the spin-up (2 N)",
        src,
    );
    let position = move |n: u64, which: usize| {
        let k = n.clamp(n1, n1 + n2) - n1;
        let a = big_omega * dt * k as f64;
        let (c, s) = (a.cos(), a.sin());
        let rel = [r, 0.0];
        [centre[0] + c * rel[0] - s * rel[1], centre[1] + s * rel[0] + c * rel[1]][which]
    };
    let psrc = "closed form: X(n) = c + Rot(Ω·dt·(n − 100))·(x₁ − c) during the rotation, c = (R, 0)";
    d.series("x1_m", Recorded::BallX { ball: 1 }, steps_rec.clone(), move |n| position(n, 0), r, "R", psrc);
    d.series("y1_m", Recorded::BallY { ball: 1 }, steps_rec, move |n| position(n, 1), r, "R", psrc);
    let change = n2 as f64 * increment / fs0;
    d.read_off(
        "shear_force_change",
        Estimator::RelativeChange { series: "fs_n".into(), from_step: n1, to_step: steps - 1 },
        change,
        1e-4,
        1.0,
        "1 (the change is relative to the pre-stress)",
        "objectivity: a frame rotation of 90° changes the pre-stress by the incremental scheme's chord error \
         only (the expected value, 3.2e-5); 1e-4 also admits an objective code with another update (a total-form \
         shear), while a shear spring not rotated with the contact changes it by −1",
        "closed form: N₂·k_s·(d·sin φ − 2R·φ)/F_s(100)",
    );
    d.finish()
}

/// The specified scheme on one degree of freedom: a disc of mass `m` on a wall spring `k` released
/// from gap `u0` at rest, with local damping `alpha`; returns `u_n` (the gap) for `n < steps`.
/// `v_{n+½} = v_{n−½} + dt·F·(1 − α·sgn(F·v_{n−½}))/m`, `F = −k·u_n`, `u_{n+1} = u_n + dt·v_{n+½}`.
pub fn damped_wall_oscillator(m: f64, k: f64, u0: f64, alpha: f64, dt: f64, steps: u64) -> Vec<f64> {
    let (mut u, mut v) = (u0, 0.0f64);
    let mut out = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        out.push(u);
        let f = -k * u;
        let p = f * v;
        let sign = ((p > 0.0) as i32 - (p < 0.0) as i32) as f64;
        v += dt * (f * (1.0 - alpha * sign)) / m;
        u += dt * v;
    }
    out
}

/// Sec. 7: a disc on two bilateral wall springs of different stiffness (left and bottom),
/// released from a diagonal offset with local damping α = 0.3.
fn local_damping_2d() -> DynamicCase {
    let (r, rho, t) = (0.01, 2500.0, THICKNESS_M);
    let (kx, ky, gx, gy, alpha, dt, steps) = (1e6, 3e6, 2e-6, 1e-6, 0.3, 2e-6, 4000u64);
    let b = balls(&[([r + gx, r + gy], r, rho)], t);
    let m = b.mass_kg[0];
    let mut p = problem(t, b, Vec::new(), dt, steps);
    p.local_damping = alpha;
    p.walls.push(DynamicWall {
        name: "left".into(),
        point_m: [0.0, 0.0],
        normal: [1.0, 0.0],
        kn_n_per_m: kx,
        motion: None,
        segment_m: None,
    });
    p.walls.push(DynamicWall {
        name: "bottom".into(),
        point_m: [0.0, 0.0],
        normal: [0.0, 1.0],
        kn_n_per_m: ky,
        motion: None,
        segment_m: None,
    });
    p.wall_contacts = vec![
        NeutralWallContact { wall: 0, ball: 0, bilateral: true },
        NeutralWallContact { wall: 1, ball: 0, bilateral: true },
    ];
    let mut d = Draft::new(
        "dyn.local_damping_2d",
        "a disc on two wall springs (x: 1e6, y: 3e6 N/m) released from (2, 1) µm with local damping α = 0.3",
        "Cundall local damping per degree of freedom, F·(1 − α·sgn(F·v_{n−½})): damping on the force vector \
         (sgn(F·v) of the vectors) couples x and y; viscous damping decays differently; the half-cycle ratio \
         √((1 − α)/(1 + α)) (Sec. 7)",
        p,
    );
    let ux = damped_wall_oscillator(m, kx, gx, alpha, dt, steps);
    let uy = damped_wall_oscillator(m, ky, gy, alpha, dt, steps);
    let rec = every(steps, 2, &[]);
    let src = "the specified scheme on each degree of freedom separately (the walls' forces are exactly linear and \
               decoupled): v_{n+½} = v_{n−½} + dt·F(1 − α·sgn(F·v_{n−½}))/m, F = −k·(x_n − R), x_{n+1} = x_n + dt·v_{n+½}";
    d.series(
        "x_m",
        Recorded::BallX { ball: 0 },
        rec.clone(),
        |n| r + ux[n as usize],
        gx,
        "the initial offset g_x",
        src,
    );
    d.series("y_m", Recorded::BallY { ball: 0 }, rec, |n| r + uy[n as usize], gy, "the initial offset g_y", src);
    let ratio = ((1.0 - alpha) / (1.0 + alpha)).sqrt();
    let why = "the continuous closed form; the discrete scheme switches the damping sign at steps, not at the exact \
               turning points and zero crossings, which moves the ratio by O((ω·dt)²): 6e-5 here (measured by a \
               unit test); viscous damping of ratio α decays by 0.37 per half-cycle, damping on the vector \
               couples the two directions";
    for (name, series) in [("amplitude_ratio_x", "x_m"), ("amplitude_ratio_y", "y_m")] {
        d.read_off(
            name,
            Estimator::AmplitudeRatio { series: series.into(), offset: r, half_cycles: 10 },
            ratio,
            1e-3,
            ratio,
            "the expected value",
            why,
            "closed form: √((1 − α)/(1 + α)) per half-cycle of a linear oscillator under local damping",
        );
    }
    d.finish()
}

/// The problem of [`BOX_CASE`]: the model of the spec scene [`BOX_SCENE`] (HCP 5 × 10, R = 1 cm,
/// t = 1 m, k_n = k_s = 1e5 N/m, bilateral wall springs 1e5 N/m), ρ = 2650 kg/m³, no damping
/// (α = 0: with local damping two conforming codes that sum forces in another order drift apart by
/// 4.6e-4 of the top-wall load within 2000 steps — the sign of `F·v` at near-zero velocities
/// amplifies rounding — so a damped transient cannot be graded sharply; measured,
/// spec/cases-dynamic.md Sec. 8), dt = 0.5 ms (0.76 of hcpdem's guaranteed-stable step), the top wall ramped down by
/// `strain·H` over 400 steps (half-cosine) and held for 1600.
pub fn box_problem() -> Result<DynamicProblem> {
    let text = super::SPEC_SCENES
        .iter()
        .find(|(stem, _)| *stem == BOX_SCENE)
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::Invalid(format!("no spec scene {BOX_SCENE}")))?;
    let scene = crate::scene::Scene::from_toml(text)?;
    let test = crate::lab::BoxTest::from_scene(&scene);
    let (lattice, model) = test.build()?;
    let (rho, ramp, steps, dt) = (2650.0, 400u64, 2000u64, 5e-4);
    let n = model.balls.len();
    let b = &model.balls;
    let list: Vec<([f64; 2], f64, f64)> = (0..n).map(|k| ([b.x_m[k], b.y_m[k]], b.radius_m[k], rho)).collect();
    let contacts = model
        .contacts
        .iter()
        .map(|c| {
            let law = &model.laws[c.law as usize];
            contact(
                c.i,
                c.j,
                law.kn_n_per_m,
                law.ks_n_per_m,
                law.friction,
                c.bonded,
                law.bond.map(|b| (b.tensile_n, b.shear_n)),
            )
        })
        .collect();
    let mut p = problem(model.thickness_m, balls(&list, model.thickness_m), contacts, dt, steps);
    let top = model.wall_index("top").unwrap_or(1);
    p.walls = model
        .walls
        .iter()
        .enumerate()
        .map(|(k, w)| DynamicWall {
            name: w.name.clone(),
            point_m: w.point_m,
            normal: w.normal,
            kn_n_per_m: w.kn_n_per_m,
            motion: (k == top).then_some(super::dynamic::WallMotion::Ramp {
                displacement_m: [0.0, -scene.load.strain * lattice.height_m],
                ramp_steps: ramp,
            }),
            segment_m: None,
        })
        .collect();
    p.wall_contacts = model
        .wall_contacts
        .iter()
        .map(|w| NeutralWallContact { wall: w.wall, ball: w.ball, bilateral: w.bilateral })
        .collect();
    let rec = every(steps, 10, &[steps - 1]);
    let c = model.contacts[40];
    p.records = vec![
        Record {
            name: "top_load_n".into(),
            what: Recorded::WallLoad { wall: top as u32, direction: [0.0, -1.0] },
            steps: rec.clone(),
        },
        Record { name: "fn_n".into(), what: Recorded::ContactFn { i: c.i, j: c.j }, steps: rec.clone() },
        Record { name: "fs_n".into(), what: Recorded::ContactFs { i: c.i, j: c.j }, steps: rec },
    ];
    Ok(p)
}

/// [`BOX_CASE`]'s expected series as the text of [`BOX_REGRESSION_FILE`].
pub fn regression_csv(run: &super::DynamicRun) -> String {
    let mut out = String::from("series,step,value\n");
    if let Ok(p) = box_problem() {
        for r in &p.records {
            for (n, v) in r.steps.iter().zip(run.series.get(&r.name).into_iter().flatten()) {
                out.push_str(&format!("{},{n},{v:e}\n", r.name));
            }
        }
    }
    out
}

/// [`BOX_CASE`]'s tolerance, relative to each series' largest value.
pub const BOX_REL: f64 = 1e-4;

const WHY_REGRESSION: &str = "a regression of hcpdem's DEM, not an independent answer. The problem is fully \
    specified: the independent DEM of examples/dem_zoo.rs reproduces hcpdem's series to 4e-10 of the scale \
    (measured, rounding amplified by 2000 undamped steps); 1e-4 admits PFC's lever arms to the contact point \
    R + g/2 in place of the radii (a legitimate convention whose effect is of the order of the strain, 1e-4: \
    9.3e-6 measured here) and still fails a sphere's inertia (8e-3), a wall spring k_w/2 (0.27) or Coulomb slip \
    on bonds (0.14)";

fn box_regression() -> Result<DynamicCase> {
    let p = box_problem()?;
    let mut series: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (k, line) in BOX_REGRESSION_CSV.lines().enumerate().skip(1) {
        let bad = || Error::Invalid(format!("{BOX_REGRESSION_FILE}: line {}: `{line}`", k + 1));
        let mut f = line.split(',');
        let (Some(name), Some(_), Some(v), None) = (f.next(), f.next(), f.next(), f.next()) else { return Err(bad()) };
        series.entry(name.to_string()).or_default().push(v.parse().map_err(|_| bad())?);
    }
    for r in &p.records {
        if series.get(&r.name).map(Vec::len) != Some(r.steps.len()) {
            return Err(Error::Invalid(format!(
                "{BOX_REGRESSION_FILE}: series `{}` does not have one value per recorded step ({}); regenerate it with \
                 HCPDEM_BLESS=1 cargo test --release --test lib dynamic_cases::box_regression",
                r.name,
                r.steps.len()
            )));
        }
    }
    let peak = |name: &str| series[name].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let (top_peak, contact_peak) = (peak("top_load_n"), peak("fn_n"));
    let mut d = Draft::new(
        BOX_CASE,
        "the spec scene HCP 5 × 10 (k_s = k_n) loaded in time: the top-wall load and one contact's forces",
        "everything at once on a real lattice — walls and their ramp, 121 bonds with shear and rotation, local          damping — against hcpdem's own DEM (a regression, Sec. 8)",
        p,
    );
    let src = format!("regression: hcpdem's DEM ({BOX_REGRESSION_FILE})");
    for (name, scale, scale_is) in [
        ("top_load_n", top_peak, "the largest top-wall load"),
        ("fn_n", contact_peak, "the contact's largest |F_n|"),
        ("fs_n", contact_peak, "the contact's largest |F_n|"),
    ] {
        d.problem.records.iter().find(|r| r.name == name).ok_or_else(|| Error::Invalid(name.into()))?;
        d.series.insert(name.into(), series[name].clone());
        d.source.insert(name.into(), src.clone());
        d.tolerances.push(DynamicTolerance {
            quantity: name.into(),
            tolerance: BOX_REL,
            scale,
            scale_is: scale_is.into(),
            why: WHY_REGRESSION.into(),
        });
    }
    d.read_offs.push(ReadOff {
        quantity: "peak_top_load_n".into(),
        estimator: Estimator::MaxAbs { series: "top_load_n".into(), from_step: 0 },
    });
    d.values.insert("peak_top_load_n".into(), top_peak);
    d.source.insert("peak_top_load_n".into(), src);
    d.tolerances.push(DynamicTolerance {
        quantity: "peak_top_load_n".into(),
        tolerance: BOX_REL,
        scale: top_peak,
        scale_is: "the expected value".into(),
        why: WHY_REGRESSION.into(),
    });
    Ok(d.finish())
}

/// The CI-size IDT as a dynamic case (`spec/cases-dynamic.md` Sec. 9): a regression of hcpdem's DEM
/// graded with a tolerance band.
pub const IDT_CASE: &str = "dyn.idt_ci_mix1_seed7_regression";

/// The IDT scene of [`IDT_CASE`] (the CI golden's scene, `golden/idt/ci_mix1_seed7.csv`).
const IDT_SCENE_TOML: &str = include_str!("../../spec/scenes/idt/idt_ci_mix1_seed7.toml");

/// Where [`IDT_CASE`]'s expected series are stored, written by hcpdem's DEM: `HCPDEM_BLESS=1
/// cargo test --release --test lib dynamic_cases::idt_case` rewrites it (review it like a golden
/// file).
pub const IDT_REGRESSION_FILE: &str = "spec/dynamic/idt_ci_mix1_seed7.csv";

const IDT_REGRESSION_CSV: &str = include_str!("../../spec/dynamic/idt_ci_mix1_seed7.csv");

/// Steps of [`IDT_CASE`]: past the CI golden run's post-peak stop (199,128 steps, the load 0.27 of
/// its peak).
pub const IDT_STEPS: u64 = 200_000;

/// [`IDT_CASE`]'s sample interval, steps (9 µm of strip travel).
pub const IDT_RECORD_EVERY: u64 = 500;

/// [`IDT_CASE`]'s band on the whole load curves (`top_load_n`, `bottom_load_n`), relative to the
/// expected peak load: twice the largest spread of hcpdem's own curves under five rounding-level
/// changes of the problem (0.112, the bottom strip's post-peak load; `spec/cases-dynamic.md` Sec. 9).
pub const IDT_CURVE_REL: f64 = 0.2;

/// The step of the expected peak of `top_load_n` (checked against the regression file): the end of
/// the series `top_load_to_peak_n`.
pub const IDT_PEAK_STEP: u64 = 188_000;

/// [`IDT_CASE`]'s band on the top load up to the peak (`top_load_to_peak_n`), relative to the
/// expected peak: twice the largest measured spread there (3.02e-2; Sec. 9).
pub const IDT_TO_PEAK_REL: f64 = 0.06;

/// [`IDT_CASE`]'s band on the peak load, relative to it: 2.5 times the largest measured spread
/// (6.04e-3; Sec. 9).
pub const IDT_PEAK_REL: f64 = 0.015;

/// [`IDT_CASE`]'s tolerance on the strip displacement, relative to its final value (it is
/// prescribed: rounding only; one step early or late is 5e-6 of it).
pub const IDT_DISPLACEMENT_REL: f64 = 1e-9;

/// The problem of [`IDT_CASE`], built once per process (the specimen takes a CPU-second).
pub fn idt_problem() -> Result<DynamicProblem> {
    static PROBLEM: std::sync::OnceLock<std::result::Result<DynamicProblem, String>> = std::sync::OnceLock::new();
    PROBLEM.get_or_init(|| build_idt_problem().map_err(|e| e.to_string())).clone().map_err(Error::Invalid)
}

/// [`idt_problem`], built: the specimen and strips of the CI scene (`lab::IdtTest::setup`), its
/// densities, damping and time step, the top strip driven down at the scene's rate.
fn build_idt_problem() -> Result<DynamicProblem> {
    let scene = crate::scene::IdtScene::from_toml(IDT_SCENE_TOML)?;
    let test = crate::lab::IdtTest::from_scene(&scene)?;
    let setup = test.setup(|_| {})?;
    let model = &setup.model;
    let b = &model.balls;
    let density = |k: usize| {
        let name = &model.group_names[b.group[k] as usize];
        setup.dem.density_by_group_kg_per_m3.get(name).copied().unwrap_or(setup.dem.density_kg_per_m3)
    };
    let list: Vec<([f64; 2], f64, f64)> =
        (0..b.len()).map(|k| ([b.x_m[k], b.y_m[k]], b.radius_m[k], density(k))).collect();
    let ng = model.group_names.len();
    let law_of = |c: &crate::model::BallContact| model.laws[c.law as usize];
    let mut contacts = Vec::with_capacity(model.contacts.len());
    for c in &model.contacts {
        let law = law_of(c);
        let group_law =
            model.laws[model.group_laws[b.group[c.i as usize] as usize * ng + b.group[c.j as usize] as usize] as usize];
        if (law.kn_n_per_m, law.ks_n_per_m, law.friction)
            != (group_law.kn_n_per_m, group_law.ks_n_per_m, group_law.friction)
        {
            // the format gives a listed contact its own law for the whole run; hcpdem re-detects a
            // broken contact that opened beyond its search skin with the law of its groups
            return Err(Error::Invalid(format!(
                "{IDT_CASE}: contact ({}, {}) has another law than its groups' (the case would not be hcpdem's run)",
                c.i, c.j
            )));
        }
        contacts.push(contact(
            c.i,
            c.j,
            law.kn_n_per_m,
            law.ks_n_per_m,
            law.friction,
            c.bonded,
            law.bond.map(|s| (s.tensile_n, s.shear_n)),
        ));
    }
    let mut laws = Vec::new();
    for a in 0..ng {
        for g in a..ng {
            let l = model.laws[model.group_laws[a * ng + g] as usize];
            laws.push(super::dynamic::GroupLaw {
                groups: [a as u32, g as u32],
                kn_n_per_m: l.kn_n_per_m,
                ks_n_per_m: l.ks_n_per_m,
                friction: l.friction,
            });
        }
    }
    let mut p = problem(model.thickness_m, balls(&list, model.thickness_m), contacts, setup.dt_s, IDT_STEPS);
    p.local_damping = setup.dem.local_damping;
    p.contact_detection = Some(super::dynamic::ContactDetection {
        ball_groups: b.group.clone(),
        group_names: model.group_names.clone(),
        laws,
    });
    let v = test.rate_m_per_s();
    for (k, w) in model.walls.iter().enumerate() {
        if w.friction != 0.0 || w.segment_m.is_none() {
            return Err(Error::Invalid(format!("{IDT_CASE}: wall {} is not a frictionless segment", w.name)));
        }
        let top = setup.top_walls.contains(&(k as u32));
        p.walls.push(DynamicWall {
            name: w.name.clone(),
            point_m: w.point_m,
            normal: w.normal,
            kn_n_per_m: w.kn_n_per_m,
            motion: top.then_some(super::dynamic::WallMotion::Velocity { velocity_m_per_s: [0.0, -v] }),
            segment_m: w.segment_m,
        });
    }
    let range = |walls: &[u32]| -> Result<(u32, u32)> {
        let first = *walls.first().ok_or_else(|| Error::Invalid(format!("{IDT_CASE}: a strip without walls")))?;
        if walls.iter().enumerate().any(|(k, &w)| w != first + k as u32) {
            return Err(Error::Invalid(format!("{IDT_CASE}: a strip's walls are not consecutive")));
        }
        Ok((first, walls.len() as u32))
    };
    let ((top0, top_n), (bottom0, bottom_n)) = (range(&setup.top_walls)?, range(&setup.bottom_walls)?);
    if !(model.wall_contacts.is_empty() && model.fixed.is_empty()) {
        return Err(Error::Invalid(format!("{IDT_CASE}: the IDT model has listed wall contacts or supports")));
    }
    let rec = every(IDT_STEPS, IDT_RECORD_EVERY, &[IDT_STEPS - 1]);
    p.records = vec![
        Record {
            name: "top_load_n".into(),
            what: Recorded::WallsLoad { first_wall: top0, wall_count: top_n, direction: [0.0, -1.0] },
            steps: rec.clone(),
        },
        Record {
            name: "top_load_to_peak_n".into(),
            what: Recorded::WallsLoad { first_wall: top0, wall_count: top_n, direction: [0.0, -1.0] },
            steps: rec.iter().copied().filter(|&n| n <= IDT_PEAK_STEP).collect(),
        },
        Record {
            name: "bottom_load_n".into(),
            what: Recorded::WallsLoad { first_wall: bottom0, wall_count: bottom_n, direction: [0.0, 1.0] },
            steps: rec.clone(),
        },
        Record {
            name: "strip_displacement_m".into(),
            what: Recorded::WallDisplacement { wall: top0, direction: [0.0, -1.0] },
            steps: rec,
        },
    ];
    p.validate()?;
    Ok(p)
}

/// The text of a regression file of `p` (`series,step,value`, shortest round-trip decimals) from
/// the run `run`.
pub fn regression_csv_of(p: &DynamicProblem, run: &super::DynamicRun) -> String {
    let mut out = String::from("series,step,value\n");
    for r in &p.records {
        for (n, v) in r.steps.iter().zip(run.series.get(&r.name).into_iter().flatten()) {
            out.push_str(&format!("{},{n},{v:e}\n", r.name));
        }
    }
    out
}

/// The series of a regression file `text` (`file`: its name) of problem `p`, with `bless`: the
/// command that rewrites it.
fn regression_series(p: &DynamicProblem, text: &str, file: &str, bless: &str) -> Result<BTreeMap<String, Vec<f64>>> {
    let mut series: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let bad = || Error::Invalid(format!("{file}: line {}: `{line}`", k + 1));
        let mut f = line.split(',');
        let (Some(name), Some(_), Some(v), None) = (f.next(), f.next(), f.next(), f.next()) else { return Err(bad()) };
        series.entry(name.to_string()).or_default().push(v.parse().map_err(|_| bad())?);
    }
    for r in &p.records {
        if series.get(&r.name).map(Vec::len) != Some(r.steps.len()) {
            return Err(Error::Invalid(format!(
                "{file}: series `{}` does not have one value per recorded step ({}); regenerate it with {bless}",
                r.name,
                r.steps.len()
            )));
        }
    }
    Ok(series)
}

const WHY_IDT_LOAD: &str = "a regression of hcpdem's DEM, graded with a band: the run is damped (α = 0.7) \
    and breaks bonds, and a damped transient is rounding-sensitive (Sec. 8), so two conforming codes that sum \
    forces in another order do not agree to rounding. The band is set from the measured spread of hcpdem's own \
    curve under rounding-level perturbations of the same problem (a mirror image, translations, ±1 ulp of the \
    centres: spec/cases-dynamic.md Sec. 9), with a margin, and is far below what frictional, tension-carrying or \
    infinite strips move";

fn idt_regression() -> Result<DynamicCase> {
    static CASE: std::sync::OnceLock<std::result::Result<DynamicCase, String>> = std::sync::OnceLock::new();
    CASE.get_or_init(|| build_idt_regression().map_err(|e| e.to_string())).clone().map_err(Error::Invalid)
}

fn build_idt_regression() -> Result<DynamicCase> {
    let p = idt_problem()?;
    let bless = "HCPDEM_BLESS=1 cargo test --release --test lib dynamic_cases::idt_case";
    let series = regression_series(&p, IDT_REGRESSION_CSV, IDT_REGRESSION_FILE, bless)?;
    let peak = series["top_load_n"].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let top = &series["top_load_n"];
    let at = p.records[0].steps.get(top.iter().position(|&v| v.abs() == peak).unwrap_or(0)).copied();
    if at != Some(IDT_PEAK_STEP) {
        return Err(Error::Invalid(format!(
            "{IDT_REGRESSION_FILE}: the peak of top_load_n is at step {at:?}, not IDT_PEAK_STEP = {IDT_PEAK_STEP} (the \
             end of top_load_to_peak_n): set it to the new peak's step"
        )));
    }
    let travel = series["strip_displacement_m"].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut d = Draft::new(
        IDT_CASE,
        "the CI-size IDT (Mix 1, seed 7, R = 1.5 mm, 912 balls): the strips' load against the strip's travel, and \
         the peak load",
        "segment walls (concave loading strips as polylines), compression-only frictionless strip contacts, ball–ball \
         contact detection with per-group laws, broken bonds as frictional no-tension contacts, a velocity-driven \
         strip and local damping α = 0.7 on a real specimen, against hcpdem's own DEM with a measured tolerance band \
         (a regression, Sec. 9)",
        p,
    );
    d.heavy = true;
    let src = format!("regression: hcpdem's DEM ({IDT_REGRESSION_FILE})");
    for (name, tolerance, scale, scale_is, why) in [
        ("top_load_n", IDT_CURVE_REL, peak, "the expected peak of top_load_n", WHY_IDT_LOAD),
        ("top_load_to_peak_n", IDT_TO_PEAK_REL, peak, "the expected peak of top_load_n", WHY_IDT_LOAD),
        ("bottom_load_n", IDT_CURVE_REL, peak, "the expected peak of top_load_n", WHY_IDT_LOAD),
        (
            "strip_displacement_m",
            IDT_DISPLACEMENT_REL,
            travel,
            "the strip's largest displacement",
            "prescribed (n·dt·v accumulated): rounding only; a strip one step early or late is 5e-6 off",
        ),
    ] {
        d.series.insert(name.into(), series[name].clone());
        d.source.insert(name.into(), src.clone());
        d.tolerances.push(DynamicTolerance {
            quantity: name.into(),
            tolerance,
            scale,
            scale_is: scale_is.into(),
            why: why.into(),
        });
    }
    d.read_offs.push(ReadOff {
        quantity: "peak_top_load_n".into(),
        estimator: Estimator::MaxAbs { series: "top_load_n".into(), from_step: 0 },
    });
    d.values.insert("peak_top_load_n".into(), peak);
    d.source.insert("peak_top_load_n".into(), src);
    d.tolerances.push(DynamicTolerance {
        quantity: "peak_top_load_n".into(),
        tolerance: IDT_PEAK_REL,
        scale: peak,
        scale_is: "the expected value".into(),
        why: WHY_IDT_LOAD.into(),
    });
    Ok(d.finish())
}

#[cfg(test)]
mod tests {
    use super::super::dynamic::DynamicRun;
    use super::*;

    /// The exact expected run of a case (its expected series and breaks).
    fn expected_run(c: &DynamicCase) -> DynamicRun {
        DynamicRun { series: c.expected.series.clone(), breaks: c.expected.breaks.clone() }
    }

    /// Every read-off of the closed-form series is its closed form within a tenth of its tolerance:
    /// the estimators are not what the tolerance is for.
    #[test]
    fn estimators_on_the_closed_forms_meet_the_closed_forms() {
        for c in dynamic_suite().unwrap() {
            for (q, got) in c.read_offs_of(&expected_run(&c)) {
                let got = got.unwrap_or_else(|e| panic!("{} {q}: {e}", c.id));
                let want = c.expected.read_offs[&q];
                let t = c.tolerance(&q).unwrap();
                let err = (got - want).abs() / t.scale;
                eprintln!("{} {q}: estimator {got:.12e}, closed form {want:.12e}, |error|/scale {err:.2e}", c.id);
                assert!(err <= 0.1 * t.tolerance, "{} {q}: {got} vs {want} ({err:.2e} of the scale)", c.id);
            }
        }
    }

    /// The pair's closed form is the leapfrog recurrence: F(n+1) − 2F(n) + F(n−1) = −(ω·dt)²·F(n).
    #[test]
    fn pair_series_satisfies_the_leapfrog_recurrence() {
        let c = dynamic_case("dyn.normal_period_pair").unwrap();
        let f = &c.expected.series["fn_n"];
        let b = &c.problem.balls;
        let w2 = 1e6 * (1.0 / b.mass_kg[0] + 1.0 / b.mass_kg[1]) * c.problem.dt_s.powi(2);
        for n in 1..f.len() - 1 {
            let r = f[n + 1] - 2.0 * f[n] + f[n - 1] + w2 * f[n];
            assert!(r.abs() < 1e-12 * f[0], "step {n}: residual {r}");
        }
        // started from rest: the step before the start equals the start (v_{−½} = 0)
        let before = f[0] * (1.0 - w2) - (f[1] - f[0]);
        assert!((before - f[0]).abs() < 1e-12 * f[0]);
    }

    /// The break steps are not at a rounding distance from the strength.
    #[test]
    fn break_steps_have_margins() {
        let c = dynamic_case("dyn.tension_break").unwrap();
        let f = &c.expected.series["fn_n"];
        let nb = c.expected.breaks[0].step as usize;
        let (kn, v, dt) = (1e6, 0.0095, c.problem.dt_s);
        let th = leapfrog_angle((kn / c.problem.balls.mass_kg[0]).sqrt(), dt);
        let trial = kn * v * dt * (th * nb as f64).sin() / th.sin();
        assert!(f[nb - 1] < 1.5 * (1.0 - 1e-3) && trial > 1.5 * (1.0 + 1e-3), "{} {trial}", f[nb - 1]);
        assert_eq!(nb, 46);
        for id in ["dyn.shear_break_under_tension", "dyn.shear_break_in_compression_then_slip"] {
            let c = dynamic_case(id).unwrap();
            assert_eq!(c.expected.breaks[0].step, 251, "{id}");
            assert_eq!(c.expected.breaks[0].mode, BondCheck::ShearBreak, "{id}");
        }
    }

    /// The slip case's piecewise closed form, at the steps the spec names.
    #[test]
    fn slip_case_is_the_piecewise_closed_form() {
        let c = dynamic_case("dyn.shear_break_in_compression_then_slip").unwrap();
        let fs = &c.expected.series["fs_n"];
        // the centres are decimal numbers, so k_n·gap is −2 N to 1e-8 (the representation of x₁)
        let close = |a: f64, b: f64| (a - b).abs() < 1e-7;
        assert!(
            close(fs[250], -1.0) && close(fs[251], -0.6) && close(fs[300], -0.6),
            "{} {} {}",
            fs[250],
            fs[251],
            fs[300]
        );
        assert!(close(fs[301], -0.596) && close(fs[450], 0.0) && close(fs[600], 0.6) && close(fs[699], 0.6));
        assert!(c.expected.series["fn_n"].iter().all(|&f| close(f, -2.0)));
    }

    /// The damping case: the discrete decay is the continuous √((1 − α)/(1 + α)) to O((ω·dt)²).
    #[test]
    fn damped_oscillator_decays_by_the_closed_form_ratio() {
        let ratio = (0.7f64 / 1.3).sqrt();
        for w in [0.005, 0.0175, 0.05] {
            // m = k = 1, so ω = 1 and dt = ω·dt
            let u = damped_wall_oscillator(1.0, 1.0, 1.0, 0.3, w, (2.0 * PI / w * 7.0) as u64);
            let got = super::super::dynamic::amplitude_ratio(&u, 0.0, 10).unwrap();
            let dev = got / ratio - 1.0;
            eprintln!("ω·dt = {w}: ratio {got:.8}, closed form {ratio:.8}, relative deviation {dev:.2e}");
            assert!(dev.abs() < 0.3 * w * w, "ω·dt = {w}: {dev:.2e}");
        }
    }
}
