//! The DEM kernel (issue 10): the compact contact layout ([`layout`]), the lanes ([`simd`]) and
//! the fused force–integrate pass ([`sweep`]), with the SIMD path chosen at run time.
//!
//! **The law it runs** is the scalar ball–ball contact-bond law of [`crate::contact::ball_ball`](mod@crate::contact::ball_ball)
//! ([`crate::contact::update_linear_bond`]), vectorised: the same operations lane by lane, checked
//! against the scalar function by `tests/kernel.rs`.
//!
//! **Same bits on every path.** The pass is one generic function instantiated for 1, 4 and 8
//! lanes. Each lane runs the same IEEE operations (no fused multiply–add, no approximate
//! reciprocal); every sum that combines lanes or contacts runs in an order fixed by the layout
//! (8-lane blocks whatever the vector width, slot-major; 8 partial sums by lane position), so
//! scalar, AVX2 and AVX-512 give bit-identical states. The test `tests/kernel.rs` runs every path
//! the machine supports on the same scenes and compares the digests.

pub(crate) mod layout;
pub(crate) mod simd;
pub(crate) mod sweep;

use serde::{Deserialize, Serialize};

use self::layout::{CHUNK, Layout};
use self::simd::{Lanes, Scalar};
use self::sweep::{Balls, Events, LawTable, Params, Partials, Pass};
use super::state::{Bodies, State};
use crate::contact::ContactLaw;
use crate::error::{Error, Result};

/// A code path of the force pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SimdPath {
    /// One lane of `f64` (any CPU).
    Scalar,
    /// Four lanes (x86-64 with AVX2).
    Avx2,
    /// Eight lanes (x86-64 with AVX-512 F, BW, CD, DQ, VL).
    Avx512,
}

impl SimdPath {
    /// Every path, narrowest first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Scalar, SimdPath::Avx2, SimdPath::Avx512];

    /// Lower-case name (`scalar`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Scalar => "scalar",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// Parse a name of [`SimdPath::name`]; the error lists the allowed values.
    pub fn parse(name: &str) -> Result<Self> {
        SimdPath::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| Error::Invalid(format!("SIMD path '{name}': expected one of scalar, avx2, avx512")))
    }

    /// Can this CPU run the path?
    pub fn is_supported(self) -> bool {
        match self {
            SimdPath::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => pulp::x86::V3::is_available(),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => pulp::x86::V4::is_available(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this CPU supports, narrowest first.
    pub fn supported() -> Vec<SimdPath> {
        SimdPath::ALL.into_iter().filter(|p| p.is_supported()).collect()
    }

    /// The widest supported path (the default).
    pub fn detect() -> Self {
        *SimdPath::supported().last().unwrap_or(&SimdPath::Scalar)
    }
}

/// Memory figures of a solver (bytes; resident sizes and the traffic of one step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MemoryFigures {
    /// Resident bytes of the per-ball arrays, per ball.
    pub bytes_per_ball: f64,
    /// Resident bytes of the contact layout, per contact (pads included).
    pub bytes_per_contact: f64,
    /// Lanes allocated per contact (1 = no pads).
    pub lanes_per_contact: f64,
    /// Bytes the force–integrate pass reads and writes per ball-step, counting each array
    /// element once per step (the `j` side of a contact and the scattered forces are re-read
    /// from cache) and the write-allocate read of the arrays that are only written.
    pub bytes_moved_per_ball_step: f64,
}

/// What a sweep reports besides the updated arrays.
pub(crate) struct SweepOut {
    pub events: Events,
    /// The first contact (internal ids, in the order of the pass) with coincident or non-finite
    /// centres.
    pub bad: Option<(u32, u32)>,
    pub vmax2: f64,
    pub vsum2: f64,
    pub kinetic_j: f64,
    pub damping_j: f64,
    pub unbalanced_n: f64,
}

/// The kernel's state: the contact layout, the law table, the path, and the positions of the
/// last force evaluation (the normal forces are recomputed from them when asked).
#[derive(Debug, Clone)]
pub(crate) struct Kernel {
    pub layout: Layout,
    pub laws: LawTable,
    pub path: SimdPath,
    /// Positions `x_n` of the last force evaluation (the sweep writes `x_{n+1}` here, then the
    /// buffers are swapped).
    pub x_prev: Vec<f64>,
    pub y_prev: Vec<f64>,
    /// Forces were evaluated at least once (before that, every contact force is zero).
    pub evaluated: bool,
    /// Σ |net force| over balls at the last evaluation, N.
    pub unbalanced_sum_n: f64,
}

impl Kernel {
    pub(crate) fn new(laws: &[ContactLaw], n: usize, path: Option<SimdPath>) -> Self {
        Kernel {
            layout: Layout::default(),
            laws: LawTable::new(laws),
            path: path.unwrap_or_else(SimdPath::detect),
            x_prev: vec![0.0; n],
            y_prev: vec![0.0; n],
            evaluated: false,
            unbalanced_sum_n: 0.0,
        }
    }

    /// One fused force–integrate pass over every ball (see [`sweep`]). The force accumulators of
    /// `state` hold the wall forces on entry and are zero on exit; positions move to `x_{n+1}`.
    pub(crate) fn sweep<const TRACK: bool>(
        &mut self,
        state: &mut State,
        bodies: &Bodies,
        full: &[ContactLaw],
        dt: f64,
        alpha: f64,
    ) -> SweepOut {
        let n = bodies.len();
        assert!(self.layout.n == n && self.x_prev.len() == n && state.x_m.len() == n);
        let s = state;
        let balls = Balls {
            x: &s.x_m[..n],
            y: &s.y_m[..n],
            x_new: &mut self.x_prev[..n],
            y_new: &mut self.y_prev[..n],
            vx: &mut s.vx_m_per_s[..n],
            vy: &mut s.vy_m_per_s[..n],
            w: &mut s.omega_rad_per_s[..n],
            th: &mut s.rotation_rad[..n],
            fx: &mut s.fx_n[..n],
            fy: &mut s.fy_n[..n],
            mz: &mut s.moment_n_m[..n],
            r: &bodies.radius_m[..n],
            im: &bodies.inv_mass[..n],
            ii: &bodies.inv_inertia[..n],
        };
        let p = Params { dt, alpha, laws: &self.laws, full };
        let mut pass = Pass { b: balls, lay: &mut self.layout, p, ev: Events::default(), sums: Partials::default() };
        let full_chunks = n / CHUNK;
        dispatch::<TRACK>(self.path, &mut pass, full_chunks);
        if !n.is_multiple_of(CHUNK) {
            sweep::run::<Scalar, TRACK>(Scalar, &mut pass, full_chunks, full_chunks + 1, n % CHUNK);
        }
        let Pass { ev, sums, .. } = pass;
        std::mem::swap(&mut s.x_m, &mut self.x_prev);
        std::mem::swap(&mut s.y_m, &mut self.y_prev);
        self.evaluated = true;
        let sum = |a: &[f64; CHUNK]| a.iter().fold(0.0, |acc, &v| acc + v);
        let bad = if ev.bad { self.first_bad_contact(bodies) } else { None };
        let out = SweepOut {
            events: ev,
            bad,
            vmax2: sums.vmax2.iter().fold(0.0f64, |a, &b| a.max(b)),
            vsum2: sum(&sums.vsum2),
            kinetic_j: sum(&sums.kin),
            damping_j: sum(&sums.damp),
            unbalanced_n: sum(&sums.unbalanced),
        };
        self.unbalanced_sum_n = out.unbalanced_n;
        out
    }

    /// After a sweep that met coincident or non-finite centres: the first such contact in the
    /// order of the pass (chunk, block, lane), from the positions it was evaluated at.
    fn first_bad_contact(&self, bodies: &Bodies) -> Option<(u32, u32)> {
        let (x, y, r) = (&self.x_prev, &self.y_prev, &bodies.radius_m);
        let lay = &self.layout;
        for c in 0..lay.chunk_blocks.len().saturating_sub(1) {
            for blk in lay.chunk_blocks[c] as usize..lay.chunk_blocks[c + 1] as usize {
                for l in 0..CHUNK {
                    let lane = blk * CHUNK + l;
                    if lay.blocks[blk].present >> l & 1 == 0 {
                        continue;
                    }
                    let (i, j) = (c * CHUNK + l, lay.j[lane] as usize);
                    let (dx, dy) = (x[j] - x[i], y[j] - y[i]);
                    let d = (dx * dx + dy * dy).sqrt();
                    let separated = !lay.bonded(lane) && d - r[i] - r[j] > 0.0;
                    #[allow(clippy::neg_cmp_op_on_partial_ord)]
                    if !separated && !(d > 0.0) {
                        return Some((i as u32, j as u32));
                    }
                }
            }
        }
        None
    }

    /// Resident and per-step bytes of the kernel's arrays for `n` balls.
    pub(crate) fn memory(&self, bodies: &Bodies, state: &State) -> MemoryFigures {
        let n = bodies.len().max(1) as f64;
        let f = std::mem::size_of::<f64>();
        // State: 9 arrays; Bodies: 5 f64 arrays and the group; the previous positions
        let ball_bytes = (9 + 5 + 2) * f * state.x_m.len() + 4 * bodies.group.len();
        let c = self.layout.count.max(1) as f64;
        // per ball and step: x, y read; x_{n+1}, y_{n+1} written (with write-allocate);
        // v, ω, θ read and written; R, 1/m, 1/I read; the 3 force accumulators read and written
        let per_ball = (2 + 2 * 2 + 4 * 2 + 3 + 3 * 2) * f;
        MemoryFigures {
            bytes_per_ball: ball_bytes as f64 / n,
            bytes_per_contact: self.layout.bytes() as f64 / c,
            lanes_per_contact: self.layout.lanes() as f64 / c,
            bytes_moved_per_ball_step: per_ball as f64 + self.layout.bytes_per_step() as f64 / n,
        }
    }
}

/// Run the full chunks on `path`.
fn dispatch<const TRACK: bool>(path: SimdPath, pass: &mut Pass, full_chunks: usize) {
    match path {
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => {
            if let Some(v4) = pulp::x86::V4::try_new() {
                return avx512::<TRACK>(v4, pass, full_chunks);
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => {
            if let Some(v3) = pulp::x86::V3::try_new() {
                return avx2::<TRACK>(v3, pass, full_chunks);
            }
        }
        _ => {}
    }
    scalar::<TRACK>(pass, full_chunks)
}

#[inline(never)]
fn scalar<const TRACK: bool>(pass: &mut Pass, full_chunks: usize) {
    sweep::run::<Scalar, TRACK>(Scalar, pass, 0, full_chunks, CHUNK);
}

/// A sweep of the full chunks as a `pulp` job: `call` is inlined into `pulp`'s
/// `#[target_feature]` trampoline, and with it the whole generic pass (a closure is not: its body
/// would be compiled without the features, every intrinsic an out-of-line call).
#[cfg(target_arch = "x86_64")]
struct Job<'a, 'b, L, const TRACK: bool> {
    lanes: L,
    pass: &'a mut Pass<'b>,
    full_chunks: usize,
}

#[cfg(target_arch = "x86_64")]
impl<L: Lanes, const TRACK: bool> pulp::NullaryFnOnce for Job<'_, '_, L, TRACK> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        sweep::run::<L, TRACK>(self.lanes, self.pass, 0, self.full_chunks, CHUNK);
    }
}

#[cfg(target_arch = "x86_64")]
#[inline(never)]
fn avx2<const TRACK: bool>(v3: pulp::x86::V3, pass: &mut Pass, full_chunks: usize) {
    v3.vectorize(Job::<_, TRACK> { lanes: simd::Avx2(v3), pass, full_chunks });
}

#[cfg(target_arch = "x86_64")]
#[inline(never)]
fn avx512<const TRACK: bool>(v4: pulp::x86::V4, pass: &mut Pass, full_chunks: usize) {
    v4.vectorize(Job::<_, TRACK> { lanes: simd::Avx512(v4), pass, full_chunks });
}
