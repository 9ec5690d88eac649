//! The fused force–integrate pass, written once over [`Lanes`].
//!
//! One sweep over the chunks in ball order. For chunk `c` (balls `8c..8c + 8`):
//! 1. every block `s` (slot-major, then lane): the contact law of each lane (PFC linear contact
//!    bond, [`crate::contact::update_linear_bond`]'s arithmetic exactly), the force on `i` added
//!    to a per-lane running sum started at zero, the force on `j` added to `j`'s accumulator;
//! 2. the chunk's balls are then complete — every contact `(i', k)` has `i' ≤ k`, so it sits in
//!    this chunk or an earlier one — and are integrated at once: net force = accumulator (wall
//!    forces, then the contacts where the ball is `j`, in block order) + the running sum, Cundall
//!    local damping, the staggered central-difference update. The accumulator is zeroed for the
//!    next step.
//!
//! The `j` side of a block is either one contiguous vector load (on a lattice, most blocks) or a
//! gather. A lane leaves the vector path only for an event: a bond that breaks goes through
//! `update_linear_bond` itself, in lane order, and is recorded; with energy tracking, slip work
//! is summed in lane order. Per-ball reductions (the largest speed, kinetic and damping energy,
//! the unbalanced force) are kept as 8 partial sums by lane position and combined in a fixed
//! order, so the result is the same on every path.

use super::layout::{Block, CHUNK, CONTIGUOUS, DISTINCT, Layout, UNIFORM};
use super::simd::{Lanes, Scalar};
use crate::contact::{BondCheck, ContactEvent, ContactLaw, ContactState, update_linear_bond};

/// The laws as structure of arrays (strengths infinite for a law without a bond, which is how
/// [`update_linear_bond`] treats a bonded contact of such a law).
#[derive(Debug, Clone, Default)]
pub(crate) struct LawTable {
    pub kn: Vec<f64>,
    pub ks: Vec<f64>,
    pub mu: Vec<f64>,
    pub tensile: Vec<f64>,
    pub shear: Vec<f64>,
}

impl LawTable {
    pub(crate) fn new(laws: &[ContactLaw]) -> Self {
        let mut t = LawTable::default();
        for law in laws {
            let (tensile, shear) = law.bond.map_or((f64::INFINITY, f64::INFINITY), |b| (b.tensile_n, b.shear_n));
            t.kn.push(law.kn_n_per_m);
            t.ks.push(law.ks_n_per_m);
            t.mu.push(law.friction);
            t.tensile.push(tensile);
            t.shear.push(shear);
        }
        t
    }
}

/// The ball arrays of one sweep (internal order, all of length `n`).
pub(crate) struct Balls<'a> {
    /// Positions `x_n` (read).
    pub x: &'a [f64],
    pub y: &'a [f64],
    /// Positions `x_{n+1}` (written).
    pub x_new: &'a mut [f64],
    pub y_new: &'a mut [f64],
    /// Velocities `v_{n−½}` in, `v_{n+½}` out.
    pub vx: &'a mut [f64],
    pub vy: &'a mut [f64],
    pub w: &'a mut [f64],
    /// Rotation, updated in place.
    pub th: &'a mut [f64],
    /// Force accumulators: wall forces in, zero out.
    pub fx: &'a mut [f64],
    pub fy: &'a mut [f64],
    pub mz: &'a mut [f64],
    pub r: &'a [f64],
    pub im: &'a [f64],
    pub ii: &'a [f64],
}

/// A bond broken during the sweep (internal ids).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawBreak {
    pub i: u32,
    pub j: u32,
    pub origin: u32,
    pub mode: BondCheck,
    pub fn_n: f64,
    pub fs_n: f64,
}

/// What left the vector path.
#[derive(Debug, Default)]
pub(crate) struct Events {
    pub tensile: u64,
    pub shear: u64,
    pub breaks: Vec<RawBreak>,
    pub slip_j: f64,
    pub break_j: f64,
    /// First contact (internal ids) with coincident or non-finite centres.
    pub bad: Option<(u32, u32)>,
}

/// Per-lane-position partial reductions.
#[derive(Debug, Default, Clone)]
pub(crate) struct Partials {
    pub vmax2: [f64; CHUNK],
    pub vsum2: [f64; CHUNK],
    pub kin: [f64; CHUNK],
    pub damp: [f64; CHUNK],
    pub unbalanced: [f64; CHUNK],
}

/// Fixed inputs of a sweep.
pub(crate) struct Params<'a> {
    pub dt: f64,
    pub alpha: f64,
    pub laws: &'a LawTable,
    pub full: &'a [ContactLaw],
}

/// Elastic energy released when the trial forces `(fn_t, fs_t)` become `(fn, fs)`, J (the
/// solver's bookkeeping of slip and break work).
#[inline]
pub(crate) fn released_j(law: &ContactLaw, fn_t: f64, fs_t: f64, fn_n: f64, fs_n: f64) -> f64 {
    let mut e = (fn_t * fn_t - fn_n * fn_n) / (2.0 * law.kn_n_per_m);
    if law.ks_n_per_m > 0.0 {
        e += (fs_t * fs_t - fs_n * fs_n) / (2.0 * law.ks_n_per_m);
    }
    e
}

/// Slip work of the lanes in `slip_bits`, in lane order (energy tracking only).
#[cold]
#[inline(never)]
fn slip_work(
    fn_t: &[f64; CHUNK],
    fs_t: &[f64; CHUNK],
    fs_n: &[f64; CHUNK],
    slip_bits: u32,
    laws: &[u32],
    full: &[ContactLaw],
    ev: &mut Events,
) {
    for (q, &law) in laws.iter().enumerate() {
        if slip_bits >> q & 1 != 0 {
            ev.slip_j += released_j(&full[law as usize], fn_t[q], fs_t[q], fn_t[q], fs_n[q]);
        }
    }
}

/// Cundall local damping: `F·(1 − α·sign(F·v))`.
#[inline(always)]
fn damped<L: Lanes>(l: L, f: L::V, v: L::V, alpha: L::V) -> L::V {
    let (zero, one) = (l.splat(0.0), l.splat(1.0));
    let pw = l.mul(f, v);
    let sign = l.select(l.gt(pw, zero), one, l.select(l.lt(pw, zero), l.splat(-1.0), zero));
    l.mul(f, l.sub(one, l.mul(alpha, sign)))
}

/// Everything one sweep reads and writes.
pub(crate) struct Pass<'a> {
    pub b: Balls<'a>,
    pub lay: &'a mut Layout,
    pub p: Params<'a>,
    pub ev: Events,
    pub sums: Partials,
}

/// The forces on a chunk's balls from its own contacts (the running sums, one value per ball).
#[derive(Clone, Copy)]
pub(crate) struct Own<L: Lanes> {
    x: L::Rows,
    y: L::Rows,
    m: L::Rows,
}

/// Sweep chunks `first..last`, all full (8 balls). The integration of a chunk runs after the
/// blocks of the next one: its balls are complete once its own blocks are done (no later block
/// touches them), and the lag lets the stores of the blocks that added to its accumulators retire
/// before they are read back (a vector load that partly overlaps a store still in flight cannot
/// be forwarded and waits for it). The order of every addition is unchanged.
#[inline(always)]
pub(crate) fn run<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, first: usize, last: usize) {
    for c in first..last {
        chunk::<L, TRACK>(l, pass, c, CHUNK);
    }
}

/// One chunk, blocks then balls (for the last, partial chunk: `live` < 8 with `L::W == 1`).
#[inline(always)]
pub(crate) fn chunk<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, c: usize, live: usize) {
    let own = blocks::<L, TRACK>(l, pass, c, live);
    integrate::<L, TRACK>(l, pass, c, live, &own);
}

/// The arrays the contact law reads and writes, as local slices of known lengths (one bounds
/// check per block, and no reloads of slice pointers after each store).
struct Cx<'a> {
    x: &'a [f64],
    y: &'a [f64],
    r: &'a [f64],
    vx: &'a [f64],
    vy: &'a [f64],
    w: &'a [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    mz: &'a mut [f64],
    j: &'a [u32],
    law: &'a [u32],
    origin: &'a [u32],
    fs_n: &'a mut [f64],
    metas: &'a mut [Block],
    laws: &'a LawTable,
    full: &'a [ContactLaw],
    dt: f64,
    ev: &'a mut Events,
}

/// A group's own balls (the `i` side): centre, velocity, spin, radius.
#[derive(Clone, Copy)]
struct Me<V> {
    x: V,
    y: V,
    vx: V,
    vy: V,
    w: V,
    r: V,
}

/// The running sums of the forces on a group's own balls.
#[derive(Clone, Copy)]
struct Sum<V> {
    x: V,
    y: V,
    m: V,
}

/// The blocks of chunk `c`: every contact `(i, j)` with `i` in the chunk.
#[inline(always)]
fn blocks<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, c: usize, live: usize) -> Own<L> {
    let Pass { b, lay, p, ev, .. } = pass;
    let w = L::W;
    debug_assert!(live == CHUNK || w == 1);
    let groups = if w == 1 { live } else { CHUNK / w };
    let wmask = (1u32 << w) - 1;
    let b0 = c * CHUNK;
    let n = b.x.len();
    let nl = lay.j.len();
    let (first, last) = (lay.chunk_blocks[c] as usize, lay.chunk_blocks[c + 1] as usize);
    let mut cx = Cx {
        x: &b.x[..n],
        y: &b.y[..n],
        r: &b.r[..n],
        vx: &b.vx[..n],
        vy: &b.vy[..n],
        w: &b.w[..n],
        fx: &mut b.fx[..n],
        fy: &mut b.fy[..n],
        mz: &mut b.mz[..n],
        j: &lay.j[..nl],
        law: &lay.law[..nl],
        origin: &lay.origin[..nl],
        fs_n: &mut lay.fs_n[..nl],
        metas: &mut lay.blocks[..],
        laws: p.laws,
        full: p.full,
        dt: p.dt,
        ev,
    };
    assert!(b0 + groups * w <= n);
    let zero = l.splat(0.0);
    // the chunk's own kinematics, loaded once
    let mut me = [Me { x: zero, y: zero, vx: zero, vy: zero, w: zero, r: zero }; CHUNK];
    for (g, m) in me.iter_mut().enumerate().take(groups) {
        let k = b0 + g * w;
        *m = Me {
            x: l.load(&cx.x[k..]),
            y: l.load(&cx.y[k..]),
            vx: l.load(&cx.vx[k..]),
            vy: l.load(&cx.vy[k..]),
            w: l.load(&cx.w[k..]),
            r: l.load(&cx.r[k..]),
        };
    }
    // running sums of the forces on the chunk's balls as `i`
    let mut sum = [Sum { x: zero, y: zero, m: zero }; CHUNK];
    // Software pipeline: the geometry of the next group (its square root and division) is issued
    // before the law and the forces of the current one, so the divider keeps working while the
    // current group's long dependent tail waits. The tails (every side effect) run in the
    // canonical order.
    let mut pending: Option<(usize, usize, Geom<L::V>)> = None;
    for blk in first..last {
        let meta = cx.metas[blk];
        assert!((blk + 1) * CHUNK <= nl && (meta.flags & CONTIGUOUS == 0 || meta.j0 as usize + CHUNK <= n));
        for g in 0..groups {
            let bit0 = g * w;
            if (meta.present as u32 >> bit0) & wmask == 0 {
                continue;
            }
            let geo = geometry::<L>(l, &cx, meta, blk, bit0, &me[g]);
            if let Some((pb, pg, pgeo)) = pending.take() {
                finish::<L, TRACK>(l, &mut cx, pb, pg, b0, &me[pg], &mut sum[pg], &pgeo);
            }
            pending = Some((blk, g, geo));
        }
    }
    if let Some((pb, pg, pgeo)) = pending {
        finish::<L, TRACK>(l, &mut cx, pb, pg, b0, &me[pg], &mut sum[pg], &pgeo);
    }
    let mut own = Own::<L> { x: l.rows(zero), y: l.rows(zero), m: l.rows(zero) };
    for (g, s) in sum.iter().enumerate().take(groups) {
        (own.x[g], own.y[g], own.m[g]) = (s.x, s.y, s.m);
    }
    own
}

/// A group whose lanes had an event, again lane by lane on the scalar path (the same operations
/// on the same operands, so the same bits as a lane of `L` would give), events included.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn redo<L: Lanes, const TRACK: bool>(
    l: L,
    cx: &mut Cx,
    meta: Block,
    blk: usize,
    bit0: usize,
    i0: usize,
    me: &Me<L::V>,
    sum: &mut Sum<L::V>,
) {
    let u = |v: L::V| l.unpack(v);
    let lanes = [u(me.x), u(me.y), u(me.vx), u(me.vy), u(me.w), u(me.r)];
    let mut sums = [u(sum.x), u(sum.y), u(sum.m)];
    redo_lanes::<TRACK>(cx, meta, blk, bit0, i0, L::W, &lanes, &mut sums);
    *sum = Sum { x: l.pack(&sums[0]), y: l.pack(&sums[1]), m: l.pack(&sums[2]) };
}

#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn redo_lanes<const TRACK: bool>(
    cx: &mut Cx,
    meta: Block,
    blk: usize,
    bit0: usize,
    i0: usize,
    w: usize,
    me: &[[f64; CHUNK]; 6],
    sums: &mut [[f64; CHUNK]; 3],
) {
    for q in 0..w {
        let m = Me { x: me[0][q], y: me[1][q], vx: me[2][q], vy: me[3][q], w: me[4][q], r: me[5][q] };
        let mut s = Sum { x: sums[0][q], y: sums[1][q], m: sums[2][q] };
        let geo = geometry::<Scalar>(Scalar, cx, meta, blk, bit0 + q, &m);
        let done = tail::<Scalar, TRACK>(Scalar, cx, meta, blk, bit0 + q, i0 + q, &m, &mut s, &geo);
        debug_assert!(done);
        (sums[0][q], sums[1][q], sums[2][q]) = (s.x, s.y, s.m);
    }
}

/// The geometry of a group's contacts at `x_n`: centre distance, unit normal (from `i` to `j`),
/// gap, shear increment `Δδ_s = [(v_j − v_i)·t − (R_i ω_i + R_j ω_j)]·dt`, and `R_j`.
#[derive(Clone, Copy)]
struct Geom<V> {
    d: V,
    nx: V,
    ny: V,
    gap: V,
    ds: V,
    rj: V,
}

/// Finish group `g` of block `blk` from its geometry; a group with an event is redone lane by
/// lane ([`redo`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn finish<L: Lanes, const TRACK: bool>(
    l: L,
    cx: &mut Cx,
    blk: usize,
    g: usize,
    b0: usize,
    me: &Me<L::V>,
    sum: &mut Sum<L::V>,
    geo: &Geom<L::V>,
) {
    let meta = cx.metas[blk];
    let bit0 = g * L::W;
    if !tail::<L, TRACK>(l, cx, meta, blk, bit0, b0 + bit0, me, sum, geo) {
        redo::<L, TRACK>(l, cx, meta, blk, bit0, b0 + bit0, me, sum);
    }
}

/// The geometry of the `L::W` lanes from bit `bit0` of block `blk` (no side effects).
#[inline(always)]
fn geometry<L: Lanes>(l: L, cx: &Cx, meta: Block, blk: usize, bit0: usize, me: &Me<L::V>) -> Geom<L::V> {
    let w = L::W;
    let lane0 = blk * CHUNK + bit0;
    let idx = &cx.j[lane0..lane0 + w];
    let jb = meta.j0 as usize + bit0;
    let (xj, yj, vxj, vyj, wj, rj) = if meta.flags & CONTIGUOUS != 0 {
        (
            l.load(&cx.x[jb..]),
            l.load(&cx.y[jb..]),
            l.load(&cx.vx[jb..]),
            l.load(&cx.vy[jb..]),
            l.load(&cx.w[jb..]),
            l.load(&cx.r[jb..]),
        )
    } else {
        // SAFETY: the layout holds only ids < n (checked when it is built) and every ball array
        // has length n (`Cx` is built so).
        unsafe {
            (
                l.gather(cx.x, idx),
                l.gather(cx.y, idx),
                l.gather(cx.vx, idx),
                l.gather(cx.vy, idx),
                l.gather(cx.w, idx),
                l.gather(cx.r, idx),
            )
        }
    };
    // the normal from i to j, the tangent turned 90° anticlockwise
    let dx = l.sub(xj, me.x);
    let dy = l.sub(yj, me.y);
    let d = l.sqrt(l.add(l.mul(dx, dx), l.mul(dy, dy)));
    let inv = l.div(l.splat(1.0), d);
    let nx = l.mul(dx, inv);
    let ny = l.mul(dy, inv);
    let (tx, ty) = (l.neg(ny), nx);
    let gap = l.sub(l.sub(d, me.r), rj);
    let ds = l.mul(
        l.sub(
            l.add(l.mul(l.sub(vxj, me.vx), tx), l.mul(l.sub(vyj, me.vy), ty)),
            l.add(l.mul(me.r, me.w), l.mul(rj, wj)),
        ),
        l.splat(cx.dt),
    );
    Geom { d, nx, ny, gap, ds, rj }
}

/// The contacts of one group of lanes (`L::W` lanes from bit `bit0` of block `blk`; their `i`
/// are balls `i0..i0 + L::W`), from their geometry. Returns false, having changed nothing, when
/// a lane of a vector path has an event (a bond breaks, or coincident centres): the caller then
/// runs the group lane by lane ([`redo`]), where the scalar path handles the event.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn tail<L: Lanes, const TRACK: bool>(
    l: L,
    cx: &mut Cx,
    meta: Block,
    blk: usize,
    bit0: usize,
    i0: usize,
    me: &Me<L::V>,
    sum: &mut Sum<L::V>,
    geo: &Geom<L::V>,
) -> bool {
    let w = L::W;
    let wmask = (1u32 << w) - 1;
    let zero = l.splat(0.0);
    let present_bits = (meta.present as u32 >> bit0) & wmask;
    let lane0 = blk * CHUNK + bit0;
    let idx = &cx.j[lane0..lane0 + w];
    let contiguous = meta.flags & CONTIGUOUS != 0;
    let jb = meta.j0 as usize + bit0;
    let Geom { d, nx, ny, gap, ds, rj } = *geo;
    let (tx, ty) = (l.neg(ny), nx);
    let (kn, ks, mu, tens, shear) = if meta.flags & UNIFORM != 0 {
        let q = meta.law as usize;
        let t = cx.laws;
        (l.splat(t.kn[q]), l.splat(t.ks[q]), l.splat(t.mu[q]), l.splat(t.tensile[q]), l.splat(t.shear[q]))
    } else {
        let q = &cx.law[lane0..lane0 + w];
        let t = cx.laws;
        // SAFETY: law indices are < the number of laws (the model's invariant; pads hold 0 or
        // the block's law).
        unsafe {
            (l.gather(&t.kn, q), l.gather(&t.ks, q), l.gather(&t.mu, q), l.gather(&t.tensile, q), l.gather(&t.shear, q))
        }
    };
    // the law (update_linear_bond, branch-free): trial forces, then the masks
    let fs0 = l.load(&cx.fs_n[lane0..]);
    let fn_t = l.mul(kn, gap);
    let fs_t = l.add(fs0, l.mul(ks, ds));
    let present = l.mask(present_bits);
    let bonded = l.mask((meta.bonded as u32 >> bit0) & wmask);
    let separated = l.andnot(bonded, l.gt(gap, zero));
    let active = l.andnot(separated, present);
    let cap = l.mul(mu, l.neg(fn_t));
    let slip = l.andnot(bonded, l.and(active, l.gt(l.abs(fs_t), cap)));
    let breaks = l.and(l.and(bonded, present), l.or(l.gt(fn_t, tens), l.gt(l.abs(fs_t), shear)));
    let bad = l.andnot(l.gt(d, zero), active);
    let mut f_n = l.select(active, fn_t, zero);
    let mut f_s = l.select(active, l.select(slip, l.copysign(cap, fs_t), fs_t), zero);
    let (break_bits, bad_bits) = (l.bits(breaks), l.bits(bad));
    if break_bits | bad_bits != 0 {
        if w > 1 {
            return false;
        }
        // one lane: the event itself (update_linear_bond, the break record)
        let (mut fn_n, mut fs_n) = (l.unpack(f_n)[0], l.unpack(f_s)[0]);
        let trial = [l.unpack(gap)[0], l.unpack(ds)[0], l.unpack(fs0)[0], l.unpack(fn_t)[0], l.unpack(fs_t)[0]];
        event::<TRACK>(cx, blk, bit0, lane0, i0, break_bits != 0, bad_bits != 0, trial, &mut fn_n, &mut fs_n);
        let (mut a, mut b) = ([0.0; CHUNK], [0.0; CHUNK]);
        (a[0], b[0]) = (fn_n, fs_n);
        f_n = l.pack(&a);
        f_s = l.pack(&b);
    }
    if TRACK {
        let slip_bits = l.bits(slip);
        if slip_bits != 0 {
            let (fnt_a, fst_a, fs_a) = (l.unpack(fn_t), l.unpack(fs_t), l.unpack(f_s));
            slip_work(&fnt_a, &fst_a, &fs_a, slip_bits, &cx.law[lane0..lane0 + w], cx.full, cx.ev);
        }
    }
    l.store(&mut cx.fs_n[lane0..], f_s);
    // force on i: F_n·n + F_s·t; on j the opposite; moments R_i·F_s and R_j·F_s
    let gx = l.select(active, l.add(l.mul(f_n, nx), l.mul(f_s, tx)), zero);
    let gy = l.select(active, l.add(l.mul(f_n, ny), l.mul(f_s, ty)), zero);
    sum.x = l.add(sum.x, gx);
    sum.y = l.add(sum.y, gy);
    sum.m = l.add(sum.m, l.mul(me.r, f_s));
    let mj = l.mul(rj, f_s);
    if contiguous {
        let (ox, oy, om) = (l.load(&cx.fx[jb..]), l.load(&cx.fy[jb..]), l.load(&cx.mz[jb..]));
        l.store(&mut cx.fx[jb..], l.sub(ox, gx));
        l.store(&mut cx.fy[jb..], l.sub(oy, gy));
        l.store(&mut cx.mz[jb..], l.add(om, mj));
    } else {
        let distinct = meta.flags & DISTINCT != 0;
        // SAFETY: as for the gathers above. `a − g` is `a + (−g)` exactly in IEEE.
        unsafe {
            l.scatter_add(cx.fx, idx, present_bits, l.neg(gx), distinct);
            l.scatter_add(cx.fy, idx, present_bits, l.neg(gy), distinct);
            l.scatter_add(cx.mz, idx, present_bits, mj, distinct);
        }
    }
    true
}

/// The event of one lane (at `lane`, ball `i`): a bond that breaks, through
/// [`update_linear_bond`] itself from the trial `[gap, Δδ_s, F_s(old), F_n(trial), F_s(trial)]`,
/// its record and energy; or coincident centres, recorded for the error after the sweep.
#[cold]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn event<const TRACK: bool>(
    cx: &mut Cx,
    blk: usize,
    bit: usize,
    lane: usize,
    i: usize,
    breaks: bool,
    bad: bool,
    trial: [f64; 5],
    fn_n: &mut f64,
    fs_n: &mut f64,
) {
    let [gap, ds, fs0, fn_t, fs_t] = trial;
    if bad && cx.ev.bad.is_none() {
        cx.ev.bad = Some((i as u32, cx.j[lane]));
    }
    if !breaks {
        return;
    }
    let law = &cx.full[cx.law[lane] as usize];
    let mut st = ContactState { fn_n: 0.0, fs_n: fs0, bonded: true };
    let mode = match update_linear_bond(law, &mut st, gap, ds) {
        ContactEvent::TensileBreak => {
            cx.ev.tensile += 1;
            BondCheck::TensileBreak
        }
        ContactEvent::ShearBreak => {
            cx.ev.shear += 1;
            BondCheck::ShearBreak
        }
        // the masks and the law agree (the same operations on the same operands)
        _ => unreachable!("a lane flagged as breaking did not break"),
    };
    if TRACK {
        cx.ev.break_j += released_j(law, fn_t, fs_t, st.fn_n, st.fs_n);
    }
    (*fn_n, *fs_n) = (st.fn_n, st.fs_n);
    cx.metas[blk].bonded &= !(1u8 << bit);
    cx.ev.breaks.push(RawBreak { i: i as u32, j: cx.j[lane], origin: cx.origin[lane], mode, fn_n: fn_t, fs_n: fs_t });
}

/// The balls of chunk `c`, complete: local damping and the staggered update.
#[inline(always)]
fn integrate<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, c: usize, live: usize, own: &Own<L>) {
    let Pass { b, p, sums, .. } = pass;
    let w = L::W;
    let groups = if w == 1 { live } else { CHUNK / w };
    let b0 = c * CHUNK;
    let zero = l.splat(0.0);
    let dt = l.splat(p.dt);
    let (sx, sy, sm) = (&own.x, &own.y, &own.m);
    let (one, half) = (l.splat(1.0), l.splat(0.5));
    let alpha = l.splat(p.alpha);
    let half_dt = l.splat(0.5 * p.dt);
    for g in 0..groups {
        let k = b0 + g * w;
        let f_x = l.add(l.load(&b.fx[k..]), sx[g]);
        let f_y = l.add(l.load(&b.fy[k..]), sy[g]);
        let f_m = l.add(l.load(&b.mz[k..]), sm[g]);
        l.store(&mut b.fx[k..], zero);
        l.store(&mut b.fy[k..], zero);
        l.store(&mut b.mz[k..], zero);
        let (v_x, v_y, v_w) = (l.load(&b.vx[k..]), l.load(&b.vy[k..]), l.load(&b.w[k..]));
        let (i_m, i_i) = (l.load(&b.im[k..]), l.load(&b.ii[k..]));
        let (gx, gy, gm) = (damped(l, f_x, v_x, alpha), damped(l, f_y, v_y, alpha), damped(l, f_m, v_w, alpha));
        let ux = l.add(v_x, l.mul(l.mul(gx, i_m), dt));
        let uy = l.add(v_y, l.mul(l.mul(gy, i_m), dt));
        let uw = l.add(v_w, l.mul(l.mul(gm, i_i), dt));
        let at = g * w;
        if TRACK {
            let (m, inertia) = (l.div(one, i_m), l.div(one, i_i));
            let e = l.mul(half, l.add(l.mul(m, l.add(l.mul(v_x, ux), l.mul(v_y, uy))), l.mul(l.mul(inertia, v_w), uw)));
            let old = l.load(&sums.kin[at..]);
            l.store(&mut sums.kin[at..], l.add(old, e));
            let dd = l.mul(
                half_dt,
                l.add(
                    l.add(l.mul(l.sub(gx, f_x), l.add(v_x, ux)), l.mul(l.sub(gy, f_y), l.add(v_y, uy))),
                    l.mul(l.sub(gm, f_m), l.add(v_w, uw)),
                ),
            );
            let old = l.load(&sums.damp[at..]);
            l.store(&mut sums.damp[at..], l.sub(old, dd));
        }
        l.store(&mut b.vx[k..], ux);
        l.store(&mut b.vy[k..], uy);
        l.store(&mut b.w[k..], uw);
        l.store(&mut b.x_new[k..], l.add(l.load(&b.x[k..]), l.mul(ux, dt)));
        l.store(&mut b.y_new[k..], l.add(l.load(&b.y[k..]), l.mul(uy, dt)));
        let old = l.load(&b.th[k..]);
        l.store(&mut b.th[k..], l.add(old, l.mul(uw, dt)));
        let v2 = l.add(l.mul(ux, ux), l.mul(uy, uy));
        let old = l.load(&sums.vmax2[at..]);
        l.store(&mut sums.vmax2[at..], l.max(old, v2));
        let old = l.load(&sums.vsum2[at..]);
        l.store(&mut sums.vsum2[at..], l.add(old, l.add(v2, l.mul(uw, uw))));
        let unb = l.sqrt(l.add(l.mul(f_x, f_x), l.mul(f_y, f_y)));
        let old = l.load(&sums.unbalanced[at..]);
        l.store(&mut sums.unbalanced[at..], l.add(old, unb));
    }
}
