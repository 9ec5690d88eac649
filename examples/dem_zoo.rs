//! The dynamic zoo: a small explicit DEM written from `spec/cases-dynamic.md` alone — it reads
//! hcpdem's case types ([`DynamicProblem`]) and calls nothing of hcpdem's dynamics or contact code —
//! that passes every dynamic case, and [`Defect`]s that make it wrong in one documented way each.
//! Every defect must be killed by the suite (some case fails); the two [`Convention`]s are
//! legitimate variants of the law that the cases are designed not to distinguish, and must pass.
//!
//! ```sh
//! cargo test --release --example dem_zoo -- --nocapture   # the cases as #[test]s and the kill table
//! cargo run --release --example dem_zoo                    # the kill table
//! ```

use hcpdem::cases::{
    DynamicBreak, DynamicProblem, DynamicRun, Method, MotionKind, Recorded, WallMotion, dynamic_suite,
};
use hcpdem::conformance::{self, SolveError};
use hcpdem::contact::BondCheck;
use hcpdem::exec::{Executor, Measurements, Observer, Protocol};
use hcpdem::model::Model;

/// One wrong implementation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Defect {
    /// The shear force is stored as a global vector, incremented along the current tangent and
    /// applied as its projection on it — never rotated with the contact.
    ShearNotRotated,
    /// Local damping on the force vector: the factor `1 − α·sgn(F⃗·v⃗)` of the translation applied to
    /// both components (the moment keeps its own).
    DampingOnVector,
    /// Viscous damping `−c·v` with `c = 2α·√(m·Σk)` (`Σk` the stiffness of the ball's springs) in
    /// place of local damping.
    ViscousDamping,
    /// A sphere's rotational inertia `0.4·m·R²`.
    SphereInertia,
    /// A sphere's mass `4/3·π·R³·ρ` (inertia `½·m·R²` of that mass).
    SphereMass,
    /// The thickness ignored: `m = ρ·π·R²` (per metre).
    IgnoreThickness,
    /// The Coulomb cap on the total force: `|F_s| ≤ μ·√(F_n² + F_s²)`.
    FrictionCapOnTotalForce,
    /// Coulomb slip applied to bonded contacts too (a bond caps its shear at `μ·max(−F_n, 0)`).
    FrictionOnBonded,
    /// A combined break rule `F_n/T_f + |F_s|/S_f > 1` in place of PFC's separate tests.
    CombinedBreakRule,
    /// Velocity Verlet: the initial velocity is `v_0` (a half kick in the first step) and the
    /// damping sign reads the full-step velocity `v_{n−½} + ½·dt·F/m`.
    VelocityVerlet,
    /// Explicit Euler: positions advance with the old velocity, `x_{n+1} = x_n + dt·v_{n−½}`.
    ExplicitEuler,
    /// In the step of a break the trial forces are still applied (zeroed from the next step).
    BreakStepAppliesTrialForce,
    /// Slip caps the applied shear force but the spring keeps the trial value.
    SlipDoesNotCapStoredSpring,
    /// A shear break drops both forces even in compression (no friction kept).
    ShearBreakDropsCompression,
    /// The wall spring counted as two springs in series (`k_w/2`).
    HalfWallStiffness,
}

impl Defect {
    /// Every defect.
    pub const ALL: [Defect; 15] = [
        Defect::ShearNotRotated,
        Defect::DampingOnVector,
        Defect::ViscousDamping,
        Defect::SphereInertia,
        Defect::SphereMass,
        Defect::IgnoreThickness,
        Defect::FrictionCapOnTotalForce,
        Defect::FrictionOnBonded,
        Defect::CombinedBreakRule,
        Defect::VelocityVerlet,
        Defect::ExplicitEuler,
        Defect::BreakStepAppliesTrialForce,
        Defect::SlipDoesNotCapStoredSpring,
        Defect::ShearBreakDropsCompression,
        Defect::HalfWallStiffness,
    ];

    /// Short name (the kill table's first column).
    pub fn name(self) -> &'static str {
        match self {
            Defect::ShearNotRotated => "shear_not_rotated",
            Defect::DampingOnVector => "damping_on_vector",
            Defect::ViscousDamping => "viscous_damping",
            Defect::SphereInertia => "sphere_inertia",
            Defect::SphereMass => "sphere_mass",
            Defect::IgnoreThickness => "ignore_thickness",
            Defect::FrictionCapOnTotalForce => "friction_cap_total_force",
            Defect::FrictionOnBonded => "friction_on_bonded",
            Defect::CombinedBreakRule => "combined_break_rule",
            Defect::VelocityVerlet => "velocity_verlet",
            Defect::ExplicitEuler => "explicit_euler",
            Defect::BreakStepAppliesTrialForce => "break_step_applies_trial_force",
            Defect::SlipDoesNotCapStoredSpring => "slip_keeps_trial_spring",
            Defect::ShearBreakDropsCompression => "shear_break_drops_compression",
            Defect::HalfWallStiffness => "half_wall_stiffness",
        }
    }
}

/// Legitimate variants of the law that the cases must not tell apart from the specified one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// PFC's lever arms to the contact point in the middle of the gap, `R + g/2`, for the shear
    /// increment and the moments (hcpdem and the spec use the radii `R`): the cases keep
    /// `|g|/R ≤ 3e-8` wherever balls turn, so it moves nothing beyond rounding.
    PfcContactPoint,
}

/// What the zoo DEM computes: the specification, one defect, or a convention variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// `spec/cases-dynamic.md`.
    Correct,
    /// Wrong in one way.
    Wrong(Defect),
    /// A legitimate variant.
    Convention(Convention),
}

/// The zoo DEM.
#[derive(Debug, Clone, Copy)]
pub struct ZooDem {
    /// Which implementation.
    pub variant: Variant,
}

impl ZooDem {
    /// The DEM of `variant`.
    pub fn new(variant: Variant) -> Self {
        ZooDem { variant }
    }
    fn has(&self, d: Defect) -> bool {
        self.variant == Variant::Wrong(d)
    }
}

impl Executor for ZooDem {
    fn name(&self) -> String {
        match self.variant {
            Variant::Correct => "zoo DEM".into(),
            Variant::Wrong(d) => format!("zoo DEM with defect {}", d.name()),
            Variant::Convention(c) => format!("zoo DEM with convention {c:?}"),
        }
    }
    fn method(&self) -> Method {
        Method::Dynamic
    }
    fn run(&self, _: &Model, _: &Protocol, _: &mut dyn Observer) -> hcpdem::Result<Measurements> {
        Err(hcpdem::Error::Invalid("the zoo DEM runs only the dynamic cases".into()))
    }
    fn run_dynamic(&self, p: &DynamicProblem) -> Result<DynamicRun, SolveError> {
        // the IDT case's features (spec/cases-dynamic.md Sec. 9) are not implemented here: refuse
        // rather than run something else
        let velocity = p.walls.iter().any(|w| matches!(w.motion, Some(WallMotion::Velocity { .. })));
        if p.contact_detection.is_some() || velocity || p.walls.iter().any(|w| w.segment_m.is_some()) {
            return Err(
                "the zoo DEM has no contact detection, segment walls or velocity drive (the heavy IDT case)".into()
            );
        }
        Ok(ZooDem::run(self, p))
    }
}

/// One ball–ball contact's state.
#[derive(Debug, Clone, Copy)]
struct Link {
    i: usize,
    j: usize,
    kn: f64,
    ks: f64,
    mu: f64,
    tensile: f64,
    shear: f64,
    bonded: bool,
    /// Shear force along the current tangent, N.
    fs: f64,
    /// The defect [`Defect::ShearNotRotated`]'s global shear vector, N.
    fs_vec: [f64; 2],
    /// Forces after the law of the last step.
    applied: (f64, f64),
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn sgn(v: f64) -> f64 {
    ((v > 0.0) as i32 - (v < 0.0) as i32) as f64
}

impl ZooDem {
    /// Run the problem (the step of `spec/cases-dynamic.md` Sec. "The scheme").
    fn run(&self, p: &DynamicProblem) -> DynamicRun {
        let nb = p.balls.x_m.len();
        let dt = p.dt_s;
        let alpha = p.local_damping;
        let thickness = if self.has(Defect::IgnoreThickness) { 1.0 } else { p.thickness_m };
        let radius = &p.balls.radius_m;
        let mass: Vec<f64> = (0..nb)
            .map(|k| {
                let (r, rho) = (radius[k], p.balls.density_kg_per_m3[k]);
                if self.has(Defect::SphereMass) {
                    4.0 / 3.0 * std::f64::consts::PI * r * r * r * rho
                } else {
                    rho * std::f64::consts::PI * r * r * thickness
                }
            })
            .collect();
        let inertia: Vec<f64> = (0..nb)
            .map(|k| if self.has(Defect::SphereInertia) { 0.4 } else { 0.5 } * mass[k] * radius[k] * radius[k])
            .collect();
        let (mut x, mut y) = (p.balls.x_m.clone(), p.balls.y_m.clone());
        let (x0, y0) = (x.clone(), y.clone());
        let mut th = vec![0.0; nb];
        let (mut vx, mut vy, mut w) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
        let mut first_kick_half = vec![false; nb];
        for v in &p.initial_velocities {
            let k = v.ball as usize;
            (vx[k], vy[k], w[k]) = (v.velocity_m_per_s[0], v.velocity_m_per_s[1], v.omega_rad_per_s);
        }
        if self.has(Defect::VelocityVerlet) {
            first_kick_half.iter_mut().for_each(|f| *f = true);
        }
        let mut links: Vec<Link> = p
            .contacts
            .iter()
            .map(|c| Link {
                i: c.i as usize,
                j: c.j as usize,
                kn: c.kn_n_per_m,
                ks: c.ks_n_per_m,
                mu: c.friction,
                tensile: c.tensile_strength_n.unwrap_or(f64::INFINITY),
                shear: c.shear_strength_n.unwrap_or(f64::INFINITY),
                bonded: c.bonded,
                fs: 0.0,
                fs_vec: [0.0; 2],
                applied: (0.0, 0.0),
            })
            .collect();
        let wall_k = |k: f64| if self.has(Defect::HalfWallStiffness) { 0.5 * k } else { k };
        // Σk per ball, for the viscous defect's damping constant
        let mut stiffness = vec![0.0; nb];
        let mut rot_stiffness = vec![0.0; nb];
        for l in &links {
            for (b, r) in [(l.i, radius[l.i]), (l.j, radius[l.j])] {
                stiffness[b] += l.kn.max(l.ks);
                rot_stiffness[b] += l.ks * r * r;
            }
        }
        for wc in &p.wall_contacts {
            stiffness[wc.ball as usize] += p.walls[wc.wall as usize].kn_n_per_m;
        }
        let mut run = DynamicRun::default();
        for r in &p.records {
            run.series.insert(r.name.clone(), Vec::new());
        }
        let mut starts: Vec<Option<(u64, [f64; 2])>> = vec![None; nb];
        for n in 0..p.steps {
            // walls in step n
            let wall_point: Vec<[f64; 2]> = p
                .walls
                .iter()
                .map(|wl| match wl.motion {
                    Some(WallMotion::Ramp { displacement_m: d, ramp_steps }) => {
                        let k = (n + 1).min(ramp_steps) as f64;
                        let f = 0.5 * (1.0 - (std::f64::consts::PI * k / ramp_steps as f64).cos());
                        [wl.point_m[0] + d[0] * f, wl.point_m[1] + d[1] * f]
                    }
                    // refused in run_dynamic
                    Some(WallMotion::Velocity { .. }) | None => wl.point_m,
                })
                .collect();
            // prescribed velocities of step n
            let prescribed: Vec<Option<([f64; 2], f64)>> = (0..nb)
                .map(|k| {
                    let m = p.motions.iter().find(|m| m.ball as usize == k && m.from_step <= n && n < m.to_step)?;
                    let start = match starts[k] {
                        Some((from, s)) if from == m.from_step => s,
                        _ => {
                            starts[k] = Some((m.from_step, [x[k], y[k]]));
                            [x[k], y[k]]
                        }
                    };
                    Some(velocities(&m.kind, n, m.from_step, start, dt))
                })
                .collect();
            for r in &p.records {
                if r.steps.binary_search(&n).is_err() {
                    continue;
                }
                let v = match r.what {
                    Recorded::BallX { ball } => x[ball as usize],
                    Recorded::BallY { ball } => y[ball as usize],
                    Recorded::BallRotation { ball } => th[ball as usize],
                    _ => continue,
                };
                if let Some(s) = run.series.get_mut(&r.name) {
                    s.push(v);
                }
            }
            let (mut fx, mut fy, mut mz) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
            // walls: bilateral springs k_w·gap along the inward normal
            let mut wall_force = vec![[0.0; 2]; p.walls.len()];
            let mut wall_fn = vec![0.0; p.wall_contacts.len()];
            for (c, wc) in p.wall_contacts.iter().enumerate() {
                let (wi, k) = (wc.wall as usize, wc.ball as usize);
                let wl = &p.walls[wi];
                let m = wl.normal;
                let gap = (x[k] - wall_point[wi][0]) * m[0] + (y[k] - wall_point[wi][1]) * m[1] - radius[k];
                let f = wall_k(wl.kn_n_per_m) * gap;
                wall_fn[c] = f;
                fx[k] -= f * m[0];
                fy[k] -= f * m[1];
                wall_force[wi][0] += f * m[0];
                wall_force[wi][1] += f * m[1];
            }
            let mut breaks = Vec::new();
            for l in links.iter_mut() {
                let (i, j) = (l.i, l.j);
                let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
                let d = (dx * dx + dy * dy).sqrt();
                let nrm = [dx / d, dy / d];
                let t = [-nrm[1], nrm[0]];
                let gap = d - radius[i] - radius[j];
                let (ai, aj) = match self.variant {
                    Variant::Convention(Convention::PfcContactPoint) => (radius[i] + 0.5 * gap, radius[j] + 0.5 * gap),
                    _ => (radius[i], radius[j]),
                };
                let ds = (dot([vx[j] - vx[i], vy[j] - vy[i]], t) - (ai * w[i] + aj * w[j])) * dt;
                if !l.bonded && gap > 0.0 {
                    l.fs = 0.0;
                    l.fs_vec = [0.0; 2];
                    l.applied = (0.0, 0.0);
                    continue;
                }
                let fnn = l.kn * gap;
                let trial = if self.has(Defect::ShearNotRotated) {
                    l.fs_vec = [l.fs_vec[0] + l.ks * ds * t[0], l.fs_vec[1] + l.ks * ds * t[1]];
                    dot(l.fs_vec, t)
                } else {
                    l.fs + l.ks * ds
                };
                let (mut f_n, mut f_s) = (fnn, trial);
                let mut stored = trial;
                let cap_of = |fnn: f64, fs: f64| {
                    if self.has(Defect::FrictionCapOnTotalForce) {
                        l.mu * (fnn * fnn + fs * fs).sqrt()
                    } else {
                        l.mu * -fnn
                    }
                };
                if l.bonded {
                    let broken = if self.has(Defect::CombinedBreakRule) {
                        (fnn.max(0.0) / l.tensile + trial.abs() / l.shear > 1.0).then(|| {
                            if fnn / l.tensile >= trial.abs() / l.shear {
                                BondCheck::TensileBreak
                            } else {
                                BondCheck::ShearBreak
                            }
                        })
                    } else if fnn > l.tensile {
                        Some(BondCheck::TensileBreak)
                    } else if trial.abs() > l.shear {
                        Some(BondCheck::ShearBreak)
                    } else {
                        None
                    };
                    if let Some(mode) = broken {
                        l.bonded = false;
                        breaks.push(DynamicBreak { i: i as u32, j: j as u32, step: n, mode });
                        let keep =
                            mode == BondCheck::ShearBreak && fnn < 0.0 && !self.has(Defect::ShearBreakDropsCompression);
                        if keep {
                            let cap = cap_of(fnn, trial);
                            if trial.abs() > cap {
                                f_s = cap.copysign(trial);
                            }
                        } else {
                            (f_n, f_s) = (0.0, 0.0);
                        }
                        stored = f_s;
                        if self.has(Defect::BreakStepAppliesTrialForce) {
                            (f_n, f_s) = (fnn, trial);
                        }
                    } else if self.has(Defect::FrictionOnBonded) {
                        let cap = l.mu * (-fnn).max(0.0);
                        if trial.abs() > cap {
                            f_s = cap.copysign(trial);
                            stored = f_s;
                        }
                    }
                } else {
                    let cap = cap_of(fnn, trial);
                    if trial.abs() > cap {
                        f_s = cap.copysign(trial);
                        stored = if self.has(Defect::SlipDoesNotCapStoredSpring) { trial } else { f_s };
                    }
                }
                l.fs = stored;
                if self.has(Defect::ShearNotRotated) && stored != trial {
                    // the vector keeps its direction, scaled to the stored value
                    let s = if trial != 0.0 { stored / trial } else { 0.0 };
                    l.fs_vec = [l.fs_vec[0] * s, l.fs_vec[1] * s];
                }
                l.applied = (f_n, f_s);
                // on i: F_n·n + F_s·t, on j the opposite; moments R·F_s on both
                let g = [f_n * nrm[0] + f_s * t[0], f_n * nrm[1] + f_s * t[1]];
                fx[i] += g[0];
                fy[i] += g[1];
                fx[j] -= g[0];
                fy[j] -= g[1];
                mz[i] += ai * f_s;
                mz[j] += aj * f_s;
            }
            // integrate
            for k in 0..nb {
                if let Some((v, om)) = prescribed[k] {
                    (vx[k], vy[k], w[k]) = (v[0], v[1], om);
                    x[k] += dt * v[0];
                    y[k] += dt * v[1];
                    th[k] += dt * om;
                } else {
                    let kick = if first_kick_half[k] && n == 0 { 0.5 * dt } else { dt };
                    let sign_v = |f: f64, v: f64, inv: f64| {
                        if self.has(Defect::VelocityVerlet) { v + 0.5 * dt * f * inv } else { v }
                    };
                    let (gx, gy, gm) = if self.has(Defect::ViscousDamping) {
                        let c = 2.0 * alpha * (mass[k] * stiffness[k]).sqrt();
                        let cr = 2.0 * alpha * (inertia[k] * rot_stiffness[k]).sqrt();
                        (fx[k] - c * vx[k], fy[k] - c * vy[k], mz[k] - cr * w[k])
                    } else if self.has(Defect::DampingOnVector) {
                        let s = sgn(fx[k] * vx[k] + fy[k] * vy[k]);
                        (
                            fx[k] * (1.0 - alpha * s),
                            fy[k] * (1.0 - alpha * s),
                            mz[k] * (1.0 - alpha * sgn(mz[k] * w[k])),
                        )
                    } else {
                        let (im, ii) = (1.0 / mass[k], 1.0 / inertia[k]);
                        (
                            fx[k] * (1.0 - alpha * sgn(fx[k] * sign_v(fx[k], vx[k], im))),
                            fy[k] * (1.0 - alpha * sgn(fy[k] * sign_v(fy[k], vy[k], im))),
                            mz[k] * (1.0 - alpha * sgn(mz[k] * sign_v(mz[k], w[k], ii))),
                        )
                    };
                    let (ox, oy, ow) = (vx[k], vy[k], w[k]);
                    vx[k] += kick * gx / mass[k];
                    vy[k] += kick * gy / mass[k];
                    w[k] += kick * gm / inertia[k];
                    let (ux, uy, uw) =
                        if self.has(Defect::ExplicitEuler) { (ox, oy, ow) } else { (vx[k], vy[k], w[k]) };
                    x[k] += dt * ux;
                    y[k] += dt * uy;
                    th[k] += dt * uw;
                }
                for f in p.fixed.iter().filter(|f| f.ball as usize == k) {
                    if f.x {
                        (vx[k], x[k]) = (0.0, x0[k]);
                    }
                    if f.y {
                        (vy[k], y[k]) = (0.0, y0[k]);
                    }
                    if f.rotation {
                        (w[k], th[k]) = (0.0, 0.0);
                    }
                }
            }
            for r in &p.records {
                if r.steps.binary_search(&n).is_err() {
                    continue;
                }
                let link = |i: u32, j: u32| links.iter().find(|l| l.i == i as usize && l.j == j as usize);
                let v = match r.what {
                    Recorded::ContactFn { i, j } => link(i, j).map_or(0.0, |l| l.applied.0),
                    Recorded::ContactFs { i, j } => link(i, j).map_or(0.0, |l| l.applied.1),
                    Recorded::WallContactFn { wall, ball } => p
                        .wall_contacts
                        .iter()
                        .position(|c| c.wall == wall && c.ball == ball)
                        .map_or(0.0, |c| wall_fn[c]),
                    Recorded::WallLoad { wall, direction: d } => -dot(wall_force[wall as usize], d),
                    _ => continue,
                };
                if let Some(s) = run.series.get_mut(&r.name) {
                    s.push(v);
                }
            }
            run.breaks.extend(breaks);
        }
        run
    }
}

/// `(v_{n+½}, ω_{n+½})` of a prescribed motion (spec Sec. "Prescribed motions").
fn velocities(kind: &MotionKind, n: u64, from: u64, start: [f64; 2], dt: f64) -> ([f64; 2], f64) {
    match *kind {
        MotionKind::Translate { velocity_m_per_s, omega_rad_per_s } => (velocity_m_per_s, omega_rad_per_s),
        MotionKind::RotateAbout { centre_m: c, omega_rad_per_s: om } => {
            let at = |k: u64| {
                let a = om * dt * (k - from) as f64;
                let (s, co) = (a.sin(), a.cos());
                let r = [start[0] - c[0], start[1] - c[1]];
                [c[0] + co * r[0] - s * r[1], c[1] + s * r[0] + co * r[1]]
            };
            let (a, b) = (at(n), at(n + 1));
            ([(b[0] - a[0]) / dt, (b[1] - a[1]) / dt], om)
        }
    }
}

/// One row of the kill table: a variant and, per case it fails, the worst `|error|/tolerance`.
#[derive(Debug, Clone)]
pub struct KillRow {
    /// The variant.
    pub variant: Variant,
    /// `(case id, worst |error|/tolerance)` of every case it fails, in suite order.
    pub killed_by: Vec<(String, f64)>,
    /// The largest `|error|/tolerance` over the cases it passes (how close it came).
    pub closest_pass: f64,
}

/// Run every dynamic case with `variant`.
pub fn kill_row(variant: Variant) -> KillRow {
    let solver = ZooDem::new(variant);
    let mut row = KillRow { variant, killed_by: Vec::new(), closest_pass: 0.0 };
    // the heavy IDT case needs what this DEM does not implement; its strip variants are below
    for case in dynamic_suite().expect("the dynamic suite builds").into_iter().filter(|c| !c.heavy) {
        let report = conformance::run_dynamic_case(&solver, &case);
        if report.pass() {
            row.closest_pass = row.closest_pass.max(report.worst_ratio());
        } else {
            row.killed_by.push((case.id.clone(), report.worst_ratio()));
        }
    }
    row
}

/// The kill table: every defect and convention, the cases that kill it.
pub fn kill_table() -> Vec<KillRow> {
    let mut rows: Vec<KillRow> = Defect::ALL.iter().map(|&d| kill_row(Variant::Wrong(d))).collect();
    rows.push(kill_row(Variant::Convention(Convention::PfcContactPoint)));
    rows
}

/// The table as text (one line per variant).
pub fn format_table(rows: &[KillRow]) -> String {
    let mut s = format!("{:<32} {:>6}  killed by (case: worst |error|/tolerance)\n", "dynamic variant", "killed");
    for r in rows {
        let name = match r.variant {
            Variant::Wrong(d) => d.name().to_string(),
            Variant::Convention(c) => format!("(convention) {c:?}"),
            Variant::Correct => "correct".into(),
        };
        let list: Vec<String> = r
            .killed_by
            .iter()
            .map(|(c, e)| {
                let c = c.trim_start_matches("dyn.");
                if e.is_finite() { format!("{c}: {e:.1e}") } else { format!("{c}: unreadable") }
            })
            .collect();
        let verdict = if r.killed_by.is_empty() { "no" } else { "yes" };
        s.push_str(&format!(
            "{name:<32} {verdict:>6}  {}\n",
            if list.is_empty() { format!("— (passes all; closest {:.1e})", r.closest_pass) } else { list.join(", ") }
        ));
    }
    s.push_str("unreadable: a value of the run is not finite, or a read-off cannot be computed from it (e.g. no oscillation to time)\n");
    s
}

/// The strip variants of hcpdem's DEM (`conformance::StripMutant`) on the IDT case, the one case
/// with segment walls (a CI-size run each, ≈ 6 CPU-s): one line per variant, as the table.
pub fn strip_kills() -> String {
    let case = hcpdem::cases::dynamic_case(hcpdem::cases::IDT_CASE).expect("the IDT case builds");
    let mut s = String::new();
    for d in conformance::StripDefect::ALL {
        let report = conformance::run_dynamic_case(&conformance::StripMutant(d), &case);
        let worst = report.worst_ratio();
        let what = if worst.is_finite() { format!("{worst:.1e}") } else { "unreadable".into() };
        let verdict = if report.pass() { "no" } else { "yes" };
        s.push_str(&format!(
            "{:<32} {verdict:>6}  idt_ci_mix1_seed7_regression: {what}\n",
            format!("(hcpdem DEM) {}", d.name())
        ));
    }
    s
}

fn main() {
    let rows = kill_table();
    print!("{}", format_table(&rows));
    print!("{}", strip_kills());
}

#[cfg(test)]
mod tests {
    use super::*;

    // the heavy IDT case is refused by this DEM (no contact detection or segment walls)
    hcpdem::dynamic_conformance_tests!(ZooDem::new(Variant::Correct), heavy: #[ignore]);

    /// The correct zoo DEM's worst |error|/tolerance on every case (printed with --nocapture).
    #[test]
    fn correct_zoo_errors() {
        let solver = ZooDem::new(Variant::Correct);
        for case in dynamic_suite().unwrap().into_iter().filter(|c| !c.heavy) {
            let report = conformance::run_dynamic_case(&solver, &case);
            for r in &report.rows {
                eprintln!(
                    "{:<45} {:<28} error {:>10}",
                    case.id,
                    r.quantity,
                    r.error.map_or("-".into(), |e| format!("{e:+.2e}"))
                );
            }
            assert!(report.pass(), "{report}");
        }
    }

    /// Every defect is killed by at least one case; every convention passes every case.
    #[test]
    fn every_defect_is_killed() {
        let rows = kill_table();
        let table = format_table(&rows);
        println!("{table}");
        for r in &rows {
            match r.variant {
                Variant::Wrong(d) => assert!(!r.killed_by.is_empty(), "defect {} survives:\n{table}", d.name()),
                _ => assert!(r.killed_by.is_empty(), "{:?} must pass every case:\n{table}", r.variant),
            }
        }
    }
}

/// Why the box case is undamped: with local damping two conforming codes (hcpdem and this one,
/// which sum forces in another order) drift apart on the box far beyond rounding — from rest, and
/// even when every degree of freedom starts with a non-zero velocity — while undamped they agree to
/// rounding. Returns the largest relative difference of the top-wall load, `(from rest, with a
/// velocity field)`, for `alpha`.
pub fn box_drift(alpha: f64) -> (f64, f64) {
    let mut out = [0.0; 2];
    for (k, field) in [false, true].into_iter().enumerate() {
        let mut p = hcpdem::cases::box_problem().expect("box");
        p.local_damping = alpha;
        if field {
            p.initial_velocities = (0..p.balls.x_m.len())
                .map(|b| {
                    let q = b as f64;
                    hcpdem::cases::InitialVelocity {
                        ball: b as u32,
                        velocity_m_per_s: [1e-4 * (1.3 * q + 0.4).cos(), 1e-4 * (2.1 * q + 0.7).sin()],
                        omega_rad_per_s: 1e-2 * (0.7 * q + 1.1).cos(),
                    }
                })
                .collect();
        }
        let a = conformance::run_hcpdem(&p).expect("hcpdem");
        let b = ZooDem::new(Variant::Correct).run(&p);
        let (x, y) = (&a.series["top_load_n"], &b.series["top_load_n"]);
        let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        out[k] = x.iter().zip(y).map(|(u, v)| (u - v).abs() / scale).fold(0.0, f64::max);
    }
    (out[0], out[1])
}

#[cfg(test)]
mod box_damping {
    use super::*;

    #[test]
    fn damped_box_drifts_undamped_box_does_not() {
        let (rest, field) = box_drift(0.7);
        let (rest0, field0) = box_drift(0.0);
        eprintln!(
            "box top-wall load, hcpdem vs zoo, largest difference / peak: α = 0.7: {rest:.2e} from rest, {field:.2e} \
             with a velocity field; α = 0: {rest0:.2e}, {field0:.2e}"
        );
        assert!(rest > 1e-5 && field > 1e-5, "damped: {rest:e} {field:e}");
        assert!(rest0 < 1e-8 && field0 < 1e-8, "undamped: {rest0:e} {field0:e}");
    }
}
