//! Dynamic cases (`spec/cases-dynamic.md`): tiny models run in time under a prescribed protocol —
//! time step, local damping, prescribed ball motions, supports, walls — with answers that follow
//! from closed forms (the period of a normal or a rotational contact, a bond break at a computable
//! step, Coulomb slip at `μ·|F_n|`, a shear spring carried through a 90° rigid rotation, local
//! damping's decay per half-cycle), and the CI-size box as a regression of hcpdem's own DEM.
//!
//! A case is a [`DynamicProblem`] (everything a solver reads) and its answers: recorded series
//! (one value per recorded step) and scalar read-offs computed from them by documented
//! [`Estimator`]s. A results file gives each series sample as quantity `<series>@<step>` and each
//! read-off by name; [`grade_dynamic`] grades them (`hcpdem check --results` routes a dynamic case
//! id here). The cases themselves are built in `dynamic_suite`.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::grade::{GradedRow, ResultRow, Verdict};
use super::neutral::{NeutralContact, NeutralWallContact};
use crate::contact::BondCheck;
use crate::error::{Error, Result};
use crate::model::BallFix;

/// Schema tag of a dynamic case file.
pub const DYNAMIC_CASE_SCHEMA: &str = "hcpdem-dynamic-case/1";

/// Balls as columns (index = ball id, 0-based). A ball is a disc of the case's thickness: mass
/// `m = ρ·π·R²·t`, rotational inertia `I = ½·m·R²` (given too, so a code can check its own).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicBalls {
    /// Centre x at the start, m.
    pub x_m: Vec<f64>,
    /// Centre y at the start, m.
    pub y_m: Vec<f64>,
    /// Radius, m.
    pub radius_m: Vec<f64>,
    /// Density ρ, kg/m³.
    pub density_kg_per_m3: Vec<f64>,
    /// `ρ·π·R²·t`, kg (derived; information).
    pub mass_kg: Vec<f64>,
    /// `½·m·R²`, kg·m² (derived; information).
    pub inertia_kg_m2: Vec<f64>,
}

/// How a wall moves (none: it stays where it is).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum WallMotion {
    /// In step `n` the wall's point is `point_m + displacement_m·F(n + 1)` with the half-cosine
    /// ramp `F(k) = (1 − cos(π·k/ramp_steps))/2` for `k < ramp_steps`, 1 from `ramp_steps` on.
    Ramp {
        /// Final displacement, m.
        displacement_m: [f64; 2],
        /// Ramp length, steps (≥ 1).
        ramp_steps: u64,
    },
    /// A constant velocity: in step `n` the wall's point is `p_n`, with `p_0 = point_m` and
    /// `p_{n+1} = p_n + dt·velocity_m_per_s` (accumulated step by step, in that order: the IDT's
    /// loading strip).
    Velocity {
        /// m/s.
        velocity_m_per_s: [f64; 2],
    },
}

/// A rigid, frictionless, infinite straight wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicWall {
    /// Name.
    pub name: String,
    /// A point of the wall line at the start, m.
    pub point_m: [f64; 2],
    /// Unit normal pointing into the domain.
    pub normal: [f64; 2],
    /// Wall–ball normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// How it moves (`null`: it does not).
    pub motion: Option<WallMotion>,
    /// A finite segment `[a, b]` of the wall line at the start, m (absent: an infinite line). It
    /// moves with the wall's point. A segment wall is a **detected, compression-only, frictionless**
    /// wall: every ball is in contact with it whenever its gap is negative, the gap being the
    /// distance from the ball's centre to the closest point `c` of the closed segment minus the
    /// radius, the contact normal `(x − c)/|x − c|` (from the wall towards the ball). Listed
    /// [`DynamicProblem::wall_contacts`] never name a segment wall.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segment_m: Option<[[f64; 2]; 2]>,
}

/// The law of a ball–ball contact that forms during the run, for one pair of groups.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroupLaw {
    /// The two groups, `groups[0] ≤ groups[1]`.
    pub groups: [u32; 2],
    /// Normal stiffness, N/m.
    pub kn_n_per_m: f64,
    /// Shear stiffness, N/m.
    pub ks_n_per_m: f64,
    /// Coulomb friction μ.
    pub friction: f64,
}

/// Ball–ball contact detection (absent: the balls touch no other ball than their listed
/// contacts). Every pair `(i, j)` that is not a listed contact is an **unbonded** contact from
/// step 0 on, with the law of its groups: it carries no force while its gap `g = d − R_i − R_j`
/// is positive (its stored shear force 0), and Coulomb slip when `g ≤ 0` — the step-2 rules of an
/// unbonded contact, so a contact that forms starts from `F_s = k_s·Δδ_s` of its first closed
/// step. (An explicit code only has to find the pairs with `g ≤ 0`: the others contribute nothing.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactDetection {
    /// Each ball's group (index into `group_names`).
    pub ball_groups: Vec<u32>,
    /// Group names (information).
    pub group_names: Vec<String>,
    /// One law per unordered pair of groups.
    pub laws: Vec<GroupLaw>,
}

impl ContactDetection {
    /// Check against `balls` balls: one group per ball, every group named, one law per unordered
    /// pair of groups (`groups[0] ≤ groups[1]`), finite stiffnesses > 0 and friction ≥ 0.
    pub fn validate(&self, balls: usize) -> Result<()> {
        let bad = |what: String| Err(Error::Invalid(format!("dynamic problem: contact_detection.{what}")));
        let ng = self.group_names.len() as u32;
        if self.ball_groups.len() != balls || self.ball_groups.iter().any(|&g| g >= ng) {
            return bad(format!("ball_groups: one group < {ng} (group_names) per ball ({balls} balls) required"));
        }
        for a in 0..ng {
            for b in a..ng {
                let count = self.laws.iter().filter(|l| l.groups == [a, b]).count();
                if count != 1 {
                    return bad(format!("laws: groups [{a}, {b}] have {count} laws, exactly 1 required"));
                }
            }
        }
        if let Some(l) = self.laws.iter().find(|l| {
            l.groups[0] > l.groups[1]
                || l.groups[1] >= ng
                || !(l.kn_n_per_m.is_finite() && l.kn_n_per_m > 0.0)
                || !(l.ks_n_per_m.is_finite() && l.ks_n_per_m >= 0.0)
                || !(l.friction.is_finite() && l.friction >= 0.0)
        }) {
            return bad(format!(
                "laws: groups {:?}: need groups[0] ≤ groups[1] < {ng}, kn_n_per_m > 0, ks_n_per_m ≥ 0, friction ≥ 0",
                l.groups
            ));
        }
        Ok(())
    }

    /// The law of a contact between balls `i` and `j`.
    pub fn law(&self, i: u32, j: u32) -> Option<&GroupLaw> {
        let (a, b) = (self.ball_groups.get(i as usize)?, self.ball_groups.get(j as usize)?);
        let key = [*a.min(b), *a.max(b)];
        self.laws.iter().find(|l| l.groups == key)
    }
}

/// The velocity `v_{−½}` of a ball at the start (every other ball starts at rest).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InitialVelocity {
    /// Ball id.
    pub ball: u32,
    /// `v_{−½}`, m/s.
    pub velocity_m_per_s: [f64; 2],
    /// `ω_{−½}`, rad/s (anticlockwise positive).
    pub omega_rad_per_s: f64,
}

/// A prescribed motion of one ball over the steps `from_step ≤ n < to_step`: its `v_{n+½}` and
/// `ω_{n+½}` are set, not integrated from its forces.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// Ball id.
    pub ball: u32,
    /// First step of the segment.
    pub from_step: u64,
    /// One past its last step.
    pub to_step: u64,
    /// What the velocities are.
    pub kind: MotionKind,
}

/// The velocities of a prescribed motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MotionKind {
    /// `v_{n+½} = velocity_m_per_s`, `ω_{n+½} = omega_rad_per_s`.
    Translate {
        /// m/s.
        velocity_m_per_s: [f64; 2],
        /// rad/s.
        omega_rad_per_s: f64,
    },
    /// A rigid rotation about `centre_m` at `Ω = omega_rad_per_s`: with `a = from_step` and
    /// `x_a` the ball's centre at the start of step `a`, `X(k) = c + Rot(Ω·dt·(k − a))·(x_a − c)`,
    /// `v_{n+½} = (X(n + 1) − X(n))/dt` and `ω_{n+½} = Ω`.
    RotateAbout {
        /// Centre `c`, m.
        centre_m: [f64; 2],
        /// `Ω`, rad/s.
        omega_rad_per_s: f64,
    },
}

/// A recorded quantity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Recorded {
    /// The normal force of contact `(i, j)` after the law of step `n`, N, tension positive (0 once
    /// broken and open, 0 in the step of a tensile break).
    ContactFn {
        /// Lower ball id.
        i: u32,
        /// Higher ball id.
        j: u32,
    },
    /// The shear force of contact `(i, j)` after the law of step `n`, N, along `t = (−n_y, n_x)`.
    ContactFs {
        /// Lower ball id.
        i: u32,
        /// Higher ball id.
        j: u32,
    },
    /// The normal force `k_w·gap` of the contact of `ball` with `wall` in step `n`, N, tension
    /// positive.
    WallContactFn {
        /// Wall index.
        wall: u32,
        /// Ball id.
        ball: u32,
    },
    /// The centre x of `ball` at which step `n`'s forces are evaluated (`x_n`), m.
    BallX {
        /// Ball id.
        ball: u32,
    },
    /// The centre y `y_n`, m.
    BallY {
        /// Ball id.
        ball: u32,
    },
    /// The accumulated rotation `θ_n`, rad.
    BallRotation {
        /// Ball id.
        ball: u32,
    },
    /// The load on `wall` in step `n`: `−F_w·d`, N, with `F_w` the force the balls exert on the
    /// wall (the sum over its contacts of `k_w·gap·m`, `m` its normal) and `d` the unit direction
    /// `direction` (positive when the specimen resists a wall moving along `d`).
    WallLoad {
        /// Wall index.
        wall: u32,
        /// Unit direction.
        direction: [f64; 2],
    },
    /// The load on the walls `first_wall … first_wall + wall_count − 1` in step `n` (a loading
    /// strip made of segment walls): `−Σ F_w·d`, N, as [`Recorded::WallLoad`].
    WallsLoad {
        /// First wall index.
        first_wall: u32,
        /// Number of walls (≥ 1).
        wall_count: u32,
        /// Unit direction.
        direction: [f64; 2],
    },
    /// The displacement of `wall` at which step `n`'s forces are evaluated: `(p_n − p_0)·d`, m.
    WallDisplacement {
        /// Wall index.
        wall: u32,
        /// Unit direction.
        direction: [f64; 2],
    },
}

/// A series to record: `what` at each of `steps` (ascending, `< steps` of the problem).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Series name (results quantities `<name>@<step>`).
    pub name: String,
    /// What is recorded.
    pub what: Recorded,
    /// The steps `n` at which it is recorded.
    pub steps: Vec<u64>,
}

/// Everything a solver reads: the model, the protocol and what to record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicProblem {
    /// Out-of-plane thickness `t`, m.
    pub thickness_m: f64,
    /// Balls.
    pub balls: DynamicBalls,
    /// Ball–ball contacts present at the start, sorted by `(i, j)` (no other pair comes into
    /// contact in these cases).
    pub contacts: Vec<NeutralContact>,
    /// Walls.
    pub walls: Vec<DynamicWall>,
    /// Ball–wall contacts (every one bilateral: a spring that carries tension).
    pub wall_contacts: Vec<NeutralWallContact>,
    /// Supports: degrees of freedom held at their initial values for the whole run.
    pub fixed: Vec<BallFix>,
    /// Initial velocities `v_{−½}` (others: at rest).
    pub initial_velocities: Vec<InitialVelocity>,
    /// Prescribed motions.
    pub motions: Vec<Motion>,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps run: `n = 0 … steps − 1`.
    pub steps: u64,
    /// Local (Cundall) damping coefficient α.
    pub local_damping: f64,
    /// What to record.
    pub records: Vec<Record>,
    /// Ball–ball contact detection (absent: none; see [`ContactDetection`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact_detection: Option<ContactDetection>,
}

/// How a scalar read-off is computed from the recorded series (and breaks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Estimator {
    /// The mean spacing of the upward zero crossings of `series` at steps `≥ from_step`: between
    /// consecutive samples `(n_a, s_a)`, `(n_b, s_b)` with `s_a < 0 ≤ s_b` the crossing is at
    /// `t = (n_a + (n_b − n_a)·(−s_a)/(s_b − s_a))·dt`; the value is `(t_last − t_first)/(count − 1)`, s.
    Period {
        /// Series name.
        series: String,
        /// First step considered.
        from_step: u64,
    },
    /// The step `n·dt` (s) of the first bond break of `mode` (`−1` when none happened).
    BreakTime {
        /// `tensile_break` or `shear_break`.
        mode: BondCheck,
    },
    /// `max |s|` over the samples of `series` at steps `≥ from_step`.
    MaxAbs {
        /// Series name.
        series: String,
        /// First step considered.
        from_step: u64,
    },
    /// The decay per half-cycle of `u = s − offset`: the samples are split into runs of one sign
    /// (`u ≥ 0` counts as positive), `E_k = max |u|` over run `k`, and the value is
    /// `(E_half_cycles/E_0)^(1/half_cycles)` (runs `0 … half_cycles` must be complete).
    AmplitudeRatio {
        /// Series name.
        series: String,
        /// The value `u` oscillates about.
        offset: f64,
        /// Half-cycles averaged over.
        half_cycles: u32,
    },
    /// `s(to_step)/s(from_step) − 1` (both recorded steps).
    RelativeChange {
        /// Series name.
        series: String,
        /// Reference step.
        from_step: u64,
        /// Later step.
        to_step: u64,
    },
}

/// A scalar quantity read off the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReadOff {
    /// Quantity name in results files.
    pub quantity: String,
    /// How it is computed.
    pub estimator: Estimator,
}

/// A bond break.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DynamicBreak {
    /// Lower ball id.
    pub i: u32,
    /// Higher ball id.
    pub j: u32,
    /// Step `n` whose force pass broke it.
    pub step: u64,
    /// `tensile_break` or `shear_break`.
    pub mode: BondCheck,
}

/// The answers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicExpected {
    /// Each recorded series, one value per recorded step.
    pub series: BTreeMap<String, Vec<f64>>,
    /// Each read-off.
    pub read_offs: BTreeMap<String, f64>,
    /// The bond breaks, in order (information; graded through the break-time read-offs).
    pub breaks: Vec<DynamicBreak>,
    /// Closed-form values that are not graded but explain the graded ones (e.g. the continuous
    /// period next to the discrete one).
    pub information: BTreeMap<String, f64>,
    /// Where each expected value comes from.
    pub source: BTreeMap<String, String>,
}

/// A tolerance as a dynamic case file states it: pass when `|got − expected| ≤ tolerance · scale`
/// (judged as [`crate::grade::Tolerance::relative`]`(tolerance)` of `scale` by
/// [`crate::grade::judge`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicTolerance {
    /// A series name (every sample) or a read-off name.
    pub quantity: String,
    /// Dimensionless bound.
    pub tolerance: f64,
    /// What it multiplies, in the quantity's unit.
    pub scale: f64,
    /// What the scale is.
    pub scale_is: String,
    /// Why the bound is what it is.
    pub why: String,
}

/// A dynamic case: the problem, its answers and their tolerances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicCase {
    /// [`DYNAMIC_CASE_SCHEMA`].
    pub schema: String,
    /// Case id (`dyn.…`).
    pub id: String,
    /// Human title.
    pub title: String,
    /// What a wrong implementation it catches does (and the section of `spec/cases-dynamic.md`).
    pub catches: String,
    /// The problem.
    pub problem: DynamicProblem,
    /// The read-offs.
    pub read_offs: Vec<ReadOff>,
    /// Quantities a results file must give: every read-off and, as `<series>@*`, every sample of
    /// every series.
    pub required: Vec<String>,
    /// The answers.
    pub expected: DynamicExpected,
    /// One per series and read-off.
    pub tolerances: Vec<DynamicTolerance>,
    /// Runs long for an explicit code (a conformance test may be `#[ignore]`d).
    pub heavy: bool,
}

/// One simulated run: every series and the breaks (what a solver returns for a case).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DynamicRun {
    /// Series name → one value per recorded step of that record.
    pub series: BTreeMap<String, Vec<f64>>,
    /// Bond breaks in the order they happened.
    pub breaks: Vec<DynamicBreak>,
}

impl DynamicProblem {
    /// Check the problem; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: String| Err(Error::Invalid(format!("dynamic problem: {what}")));
        let b = &self.balls;
        let n = b.x_m.len();
        if [b.y_m.len(), b.radius_m.len(), b.density_kg_per_m3.len()].iter().any(|&l| l != n) || n == 0 {
            return bad(format!(
                "balls.x_m, y_m, radius_m, density_kg_per_m3 must have one equal length ≥ 1 ({n} x_m)"
            ));
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.thickness_m) || !positive(self.dt_s) || self.steps == 0 {
            return bad(format!(
                "thickness_m = {}, dt_s = {}, steps = {}: all must be > 0",
                self.thickness_m, self.dt_s, self.steps
            ));
        }
        if !(0.0..1.0).contains(&self.local_damping) {
            return bad(format!("local_damping = {}: allowed 0 ≤ α < 1", self.local_damping));
        }
        for k in 0..n {
            if !positive(b.radius_m[k])
                || !positive(b.density_kg_per_m3[k])
                || !b.x_m[k].is_finite()
                || !b.y_m[k].is_finite()
            {
                return bad(format!("balls[{k}]: finite centre, radius_m > 0 and density_kg_per_m3 > 0 required"));
            }
        }
        if self.contacts.windows(2).any(|w| (w[0].i, w[0].j) >= (w[1].i, w[1].j))
            || self.contacts.iter().any(|c| c.i >= c.j || c.j as usize >= n)
        {
            return bad(format!("contacts must be sorted by (i, j), i < j < {n}, without repeats"));
        }
        let ball_ok = |k: u32| (k as usize) < n;
        if let Some(w) = self.wall_contacts.iter().find(|w| w.wall as usize >= self.walls.len() || !ball_ok(w.ball)) {
            return bad(format!("wall_contacts: (wall {}, ball {}) is out of range", w.wall, w.ball));
        }
        if let Some(w) = self.wall_contacts.iter().find(|w| self.walls[w.wall as usize].segment_m.is_some()) {
            return bad(format!(
                "wall_contacts: (wall {}, ball {}): wall {} is a segment wall (segment_m), whose contacts are detected, \
                 not listed",
                w.wall, w.ball, w.wall
            ));
        }
        for (k, w) in self.walls.iter().enumerate() {
            if let Some([a, b]) = w.segment_m
                && (!a.iter().chain(&b).all(|v| v.is_finite()) || a == b)
            {
                return bad(format!("walls[{k}].segment_m: two distinct finite end points required"));
            }
            if let Some(WallMotion::Velocity { velocity_m_per_s: v }) = w.motion
                && !v.iter().all(|c| c.is_finite())
            {
                return bad(format!("walls[{k}].motion.velocity_m_per_s: finite components required"));
            }
        }
        if let Some(d) = &self.contact_detection {
            d.validate(n)?;
        }
        for r in &self.records {
            let nw = self.walls.len() as u64;
            let ok = match r.what {
                Recorded::WallsLoad { first_wall, wall_count, .. } => {
                    wall_count >= 1 && first_wall as u64 + wall_count as u64 <= nw
                }
                Recorded::WallDisplacement { wall, .. } => (wall as u64) < nw,
                _ => true,
            };
            if !ok {
                return bad(format!("records `{}`: the walls it names do not exist ({nw} walls)", r.name));
            }
        }
        if let Some(f) = self.fixed.iter().find(|f| !ball_ok(f.ball)) {
            return bad(format!("fixed: ball {} does not exist", f.ball));
        }
        if let Some(v) = self.initial_velocities.iter().find(|v| !ball_ok(v.ball)) {
            return bad(format!("initial_velocities: ball {} does not exist", v.ball));
        }
        for (k, m) in self.motions.iter().enumerate() {
            if !ball_ok(m.ball) || m.from_step >= m.to_step || m.to_step > self.steps {
                return bad(format!(
                    "motions[{k}]: ball {} steps {}..{}: need an existing ball and from_step < to_step ≤ steps",
                    m.ball, m.from_step, m.to_step
                ));
            }
            let overlap = self.motions[..k]
                .iter()
                .any(|o| o.ball == m.ball && o.from_step < m.to_step && m.from_step < o.to_step);
            if overlap {
                return bad(format!("motions[{k}]: overlaps another motion of ball {}", m.ball));
            }
        }
        for r in &self.records {
            if r.steps.windows(2).any(|w| w[0] >= w[1]) || r.steps.last().is_some_and(|&s| s >= self.steps) {
                return bad(format!("records `{}`: steps must be ascending and < steps", r.name));
            }
        }
        Ok(())
    }

    /// The prescribed motion of `ball` in step `n`, if any.
    pub fn motion_at(&self, ball: u32, n: u64) -> Option<&Motion> {
        self.motions.iter().find(|m| m.ball == ball && m.from_step <= n && n < m.to_step)
    }
}

impl MotionKind {
    /// `(v_{n+½}, ω_{n+½})` in step `n` of a segment that started at step `from_step` with the
    /// ball at `start_m` (the formulas of [`MotionKind`]).
    pub fn velocities(&self, n: u64, from_step: u64, start_m: [f64; 2], dt_s: f64) -> ([f64; 2], f64) {
        match *self {
            MotionKind::Translate { velocity_m_per_s, omega_rad_per_s } => (velocity_m_per_s, omega_rad_per_s),
            MotionKind::RotateAbout { centre_m: c, omega_rad_per_s: w } => {
                let at = |k: u64| {
                    let (s, co) = (w * dt_s * (k - from_step) as f64).sin_cos();
                    let r = [start_m[0] - c[0], start_m[1] - c[1]];
                    [c[0] + co * r[0] - s * r[1], c[1] + s * r[0] + co * r[1]]
                };
                let (a, b) = (at(n), at(n + 1));
                ([(b[0] - a[0]) / dt_s, (b[1] - a[1]) / dt_s], w)
            }
        }
    }
}

impl DynamicCase {
    /// The record called `name`.
    pub fn record(&self, name: &str) -> Option<&Record> {
        self.problem.records.iter().find(|r| r.name == name)
    }

    /// The tolerance of `quantity` (a series or read-off name).
    pub fn tolerance(&self, quantity: &str) -> Option<&DynamicTolerance> {
        self.tolerances.iter().find(|t| t.quantity == quantity)
    }

    /// The read-offs of `run`, in [`DynamicCase::read_offs`] order (an `Err` says why one cannot be
    /// computed).
    pub fn read_offs_of(&self, run: &DynamicRun) -> Vec<(String, std::result::Result<f64, String>)> {
        self.read_offs.iter().map(|r| (r.quantity.clone(), self.estimate(&r.estimator, run))).collect()
    }

    fn samples<'a>(&'a self, run: &'a DynamicRun, series: &str) -> std::result::Result<(&'a [u64], &'a [f64]), String> {
        let rec = self.record(series).ok_or_else(|| format!("the case has no series `{series}`"))?;
        let values = run.series.get(series).ok_or_else(|| format!("the run has no series `{series}`"))?;
        if values.len() != rec.steps.len() {
            return Err(format!(
                "series `{series}` has {} values for {} recorded steps",
                values.len(),
                rec.steps.len()
            ));
        }
        Ok((&rec.steps, values))
    }

    /// Apply `estimator` to `run`.
    pub fn estimate(&self, estimator: &Estimator, run: &DynamicRun) -> std::result::Result<f64, String> {
        let dt = self.problem.dt_s;
        match estimator {
            Estimator::Period { series, from_step } => {
                let (steps, s) = self.samples(run, series)?;
                period(steps, s, *from_step, dt)
            }
            Estimator::BreakTime { mode } => {
                Ok(run.breaks.iter().find(|b| b.mode == *mode).map_or(-1.0, |b| b.step as f64 * dt))
            }
            Estimator::MaxAbs { series, from_step } => {
                let (steps, s) = self.samples(run, series)?;
                let it = steps.iter().zip(s).filter(|(n, _)| **n >= *from_step).map(|(_, v)| v.abs());
                it.reduce(f64::max).ok_or_else(|| format!("series `{series}` has no sample at step ≥ {from_step}"))
            }
            Estimator::AmplitudeRatio { series, offset, half_cycles } => {
                let (_, s) = self.samples(run, series)?;
                amplitude_ratio(s, *offset, *half_cycles)
            }
            Estimator::RelativeChange { series, from_step, to_step } => {
                let (steps, s) = self.samples(run, series)?;
                let at = |n: u64| {
                    steps
                        .iter()
                        .position(|&k| k == n)
                        .map(|p| s[p])
                        .ok_or_else(|| format!("series `{series}` is not recorded at step {n}"))
                };
                Ok(at(*to_step)? / at(*from_step)? - 1.0)
            }
        }
    }

    /// The results rows of `run` (every series sample and every read-off), as a results file
    /// gives them.
    pub fn rows_of(&self, run: &DynamicRun) -> Vec<ResultRow> {
        let mut rows = Vec::new();
        for rec in &self.problem.records {
            if let Some(values) = run.series.get(&rec.name) {
                for (n, v) in rec.steps.iter().zip(values) {
                    rows.push(ResultRow { case: self.id.clone(), quantity: format!("{}@{n}", rec.name), value: *v });
                }
            }
        }
        for (q, v) in self.read_offs_of(run) {
            rows.push(ResultRow { case: self.id.clone(), quantity: q, value: v.unwrap_or(f64::NAN) });
        }
        rows
    }

    /// Read a dynamic case file (`case.json`).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Invalid(format!("cannot read {}: {e}", path.display())))?;
        let case: DynamicCase = serde_json::from_str(&text)
            .map_err(|e| Error::Invalid(format!("{}: not a dynamic case: {e}", path.display())))?;
        if case.schema != DYNAMIC_CASE_SCHEMA {
            return Err(Error::Invalid(format!(
                "{}: schema `{}`, expected `{DYNAMIC_CASE_SCHEMA}`",
                path.display(),
                case.schema
            )));
        }
        Ok(case)
    }
}

/// [`Estimator::Period`] on samples `(steps, s)`.
fn period(steps: &[u64], s: &[f64], from_step: u64, dt: f64) -> std::result::Result<f64, String> {
    let mut crossings = Vec::new();
    for k in 1..s.len() {
        let (na, nb, sa, sb) = (steps[k - 1], steps[k], s[k - 1], s[k]);
        if na >= from_step && sa < 0.0 && sb >= 0.0 {
            crossings.push((na as f64 + (nb - na) as f64 * (-sa) / (sb - sa)) * dt);
        }
    }
    match (crossings.first(), crossings.last()) {
        (Some(a), Some(b)) if crossings.len() >= 2 => Ok((b - a) / (crossings.len() - 1) as f64),
        _ => Err(format!("{} upward zero crossings after step {from_step} (need ≥ 2)", crossings.len())),
    }
}

/// [`Estimator::AmplitudeRatio`] on the values `s`.
pub(crate) fn amplitude_ratio(s: &[f64], offset: f64, half_cycles: u32) -> std::result::Result<f64, String> {
    let mut extremes: Vec<f64> = Vec::new();
    let mut sign: Option<bool> = None;
    let mut extreme = 0.0f64;
    for &v in s {
        let u = v - offset;
        let positive = u >= 0.0;
        match sign {
            Some(p) if p != positive => {
                extremes.push(extreme);
                extreme = u.abs();
            }
            _ => extreme = extreme.max(u.abs()),
        }
        sign = Some(positive);
    }
    let m = half_cycles as usize;
    if half_cycles == 0 || extremes.len() <= m {
        return Err(format!("{} complete half-cycles, need {}", extremes.len(), m + 1));
    }
    Ok((extremes[m] / extremes[0]).powf(1.0 / m as f64))
}

/// Parse `<series>@<step>`.
fn parse_sample(quantity: &str) -> Option<(&str, u64)> {
    let (name, step) = quantity.rsplit_once('@')?;
    Some((name, step.parse().ok()?))
}

/// Grade the rows `given` of a results file (all of case `case`): every sample of every series
/// and every read-off against the expected values. One row per read-off; per series one summary
/// row (quantity `<series>@*`: the worst sample, how many were graded and outside) and every
/// failing sample (up to [`super::MAX_CONTACT_ROWS`]); unknown, duplicated and missing quantities
/// are rows of their own.
pub fn grade_dynamic(case: &DynamicCase, given: &[&ResultRow]) -> Vec<GradedRow> {
    let row = |quantity: &str, verdict: Verdict, note: String| GradedRow {
        case: case.id.clone(),
        quantity: quantity.to_string(),
        expected: None,
        got: None,
        error: None,
        tolerance: None,
        verdict,
        note,
    };
    let mut out = Vec::new();
    let mut seen: BTreeMap<&str, f64> = BTreeMap::new();
    // per series: (step → value given)
    let mut samples: BTreeMap<&str, BTreeMap<u64, f64>> = BTreeMap::new();
    for r in given {
        if seen.insert(&r.quantity, r.value).is_some() {
            let mut dup = row(&r.quantity, Verdict::Duplicate, "this case and quantity appear more than once".into());
            dup.got = Some(r.value);
            out.push(dup);
            continue;
        }
        if let Some((name, step)) = parse_sample(&r.quantity)
            && let Some(rec) = case.record(name)
        {
            if rec.steps.binary_search(&step).is_ok() {
                samples.entry(rec.name.as_str()).or_default().insert(step, r.value);
                continue;
            }
            let mut bad = row(
                &r.quantity,
                Verdict::Unknown,
                format!("series `{name}` is not recorded at step {step} (see records[].steps of the case)"),
            );
            bad.got = Some(r.value);
            out.push(bad);
            continue;
        }
        if !case.read_offs.iter().any(|q| q.quantity == r.quantity) {
            let mut bad = row(
                &r.quantity,
                Verdict::Unknown,
                format!(
                    "`{}` is neither a read-off of this case ({}) nor a sample `<series>@<step>` of its series ({})",
                    r.quantity,
                    case.read_offs.iter().map(|q| q.quantity.as_str()).collect::<Vec<_>>().join(", "),
                    case.problem.records.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", ")
                ),
            );
            bad.got = Some(r.value);
            out.push(bad);
        }
    }
    for q in &case.read_offs {
        let Some(&got) = seen.get(q.quantity.as_str()) else {
            out.push(row(&q.quantity, Verdict::Missing, "required for this case but absent from the results".into()));
            continue;
        };
        let expected = case.expected.read_offs.get(&q.quantity).copied().unwrap_or(f64::NAN);
        out.push(graded(case, &q.quantity, expected, got, &q.quantity));
    }
    for rec in &case.problem.records {
        let given = samples.get(rec.name.as_str());
        let expected = &case.expected.series[&rec.name];
        let missing: Vec<u64> =
            rec.steps.iter().copied().filter(|n| given.is_none_or(|g| !g.contains_key(n))).collect();
        let name = format!("{}@*", rec.name);
        if !missing.is_empty() {
            let first: Vec<String> = missing.iter().take(5).map(|n| n.to_string()).collect();
            out.push(row(
                &name,
                Verdict::Missing,
                format!(
                    "{} of the {} samples of series `{}` are absent (first at steps {})",
                    missing.len(),
                    rec.steps.len(),
                    rec.name,
                    first.join(", ")
                ),
            ));
            continue;
        }
        let Some(given) = given else { continue };
        let mut failing = Vec::new();
        let mut worst: Option<GradedRow> = None;
        for (k, n) in rec.steps.iter().enumerate() {
            let quantity = format!("{}@{n}", rec.name);
            let g = graded(case, &quantity, expected[k], given[n], &rec.name);
            if g.verdict != Verdict::Pass {
                failing.push(g.clone());
            }
            let magnitude =
                |r: &GradedRow| r.error.map_or(f64::INFINITY, |e| if e.is_nan() { f64::INFINITY } else { e.abs() });
            if worst.as_ref().is_none_or(|w| magnitude(&g) > magnitude(w)) {
                worst = Some(g);
            }
        }
        if let Some(mut w) = worst {
            w.note = format!(
                "series `{}`: {} samples graded, {} outside tolerance; worst at {}{}",
                rec.name,
                rec.steps.len(),
                failing.len(),
                w.quantity,
                if w.note.is_empty() { String::new() } else { format!(" ({})", w.note) }
            );
            w.quantity = name;
            w.verdict = if failing.is_empty() { Verdict::Pass } else { Verdict::Fail };
            out.push(w);
        }
        out.extend(failing.into_iter().take(super::MAX_CONTACT_ROWS));
    }
    out
}

/// One graded value: `|got − expected| ≤ tolerance·scale` with the tolerance of `tol_of` (a series
/// or read-off name); the row's `error` is `(got − expected)/scale`.
fn graded(case: &DynamicCase, quantity: &str, expected: f64, got: f64, tol_of: &str) -> GradedRow {
    let (tolerance, scale) = case.tolerance(tol_of).map_or((0.0, f64::NAN), |t| (t.tolerance, t.scale));
    let judged = crate::grade::judge(expected, got, scale, crate::grade::Tolerance::relative(tolerance));
    let (error, ok) = (judged.error, judged.pass);
    let note = if !got.is_finite() {
        "not a finite number".to_string()
    } else if ok {
        String::new()
    } else {
        let what = case.tolerance(tol_of).map_or("?", |t| t.scale_is.as_str());
        format!("|error| {:.3e} > tolerance {tolerance:.1e} (relative to {what}, {scale:.6e})", error.abs())
    };
    GradedRow {
        case: case.id.clone(),
        quantity: quantity.to_string(),
        expected: Some(expected),
        got: Some(got),
        error: Some(error),
        tolerance: Some(tolerance),
        verdict: if ok { Verdict::Pass } else { Verdict::Fail },
        note,
    }
}

/// One entry of the `dynamic_cases` list of `index.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DynamicIndexEntry {
    /// Case id.
    pub id: String,
    /// Title.
    pub title: String,
    /// Directory of the case, relative to the index.
    pub dir: String,
    /// [`DYNAMIC_CASE_SCHEMA`].
    pub schema: String,
    /// Balls.
    pub balls: usize,
    /// Ball–ball contacts.
    pub contacts: usize,
    /// Steps of the run.
    pub steps: u64,
    /// Read-offs and series (`<series>@*`) a results file must give.
    pub required: Vec<String>,
    /// What it catches.
    pub catches: String,
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    Error::Invalid(format!("{}: {e}", path.display()))
}

/// Write the dynamic case `case` into the directory `dir` (created): `case.json` and
/// `expected_series.csv`. Returns its `index.json` entry. Called by [`super::export_all`], which
/// writes every case into one atomic output set.
pub(crate) fn write_dynamic_case(dir: &Path, case: &DynamicCase) -> Result<DynamicIndexEntry> {
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    let json = serde_json::to_string(case).map_err(|e| Error::Invalid(format!("serialising {}: {e}", case.id)))?;
    crate::fsio::write_file(&dir.join("case.json"), json.as_bytes())?;
    let mut csv = String::from("series,step,value\n");
    for rec in &case.problem.records {
        for (n, v) in rec.steps.iter().zip(&case.expected.series[&rec.name]) {
            csv.push_str(&format!("{},{n},{v:e}\n", rec.name));
        }
    }
    crate::fsio::write_file(&dir.join("expected_series.csv"), csv.as_bytes())?;
    Ok(DynamicIndexEntry {
        id: case.id.clone(),
        title: case.title.clone(),
        dir: case.id.clone(),
        schema: DYNAMIC_CASE_SCHEMA.into(),
        balls: case.problem.balls.x_m.len(),
        contacts: case.problem.contacts.len(),
        steps: case.problem.steps,
        required: case.required.clone(),
        catches: case.catches.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_of_a_sampled_cosine() {
        // cos(2π n/20): period 20 steps, linear interpolation exact at the symmetric crossings
        let steps: Vec<u64> = (0..200).collect();
        let s: Vec<f64> =
            steps.iter().map(|&n| (2.0 * std::f64::consts::PI * (n as f64 + 0.25) / 20.0).cos()).collect();
        let p = period(&steps, &s, 0, 0.5).unwrap();
        assert!((p - 10.0).abs() < 1e-9, "{p}");
        assert!(period(&steps[..10], &s[..10], 0, 1.0).is_err());
    }

    #[test]
    fn amplitude_ratio_of_a_geometric_decay() {
        // alternating extremes 1, −r, r², … with r = 0.6 (three samples per half-cycle)
        let mut s = Vec::new();
        for k in 0..8 {
            let e = 0.6f64.powi(k) * if k % 2 == 0 { 1.0 } else { -1.0 };
            s.extend([0.5 * e, e, 0.5 * e]);
        }
        let r = amplitude_ratio(&s, 0.0, 5).unwrap();
        assert!((r - 0.6).abs() < 1e-12, "{r}");
        assert!(amplitude_ratio(&s, 0.0, 7).is_err(), "the last run is not complete");
    }

    #[test]
    fn sample_names_parse() {
        assert_eq!(parse_sample("fs_n@120"), Some(("fs_n", 120)));
        assert_eq!(parse_sample("fs_n@x"), None);
        assert_eq!(parse_sample("period_s"), None);
    }
}
