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
//! gather. The whole law runs in the lanes — intact bonds, breaks (tension, shear with the
//! friction cap in compression), unbonded contacts (separation, Coulomb slip) — as masks over the
//! same IEEE operations [`crate::contact::update_linear_bond`] performs; only the bookkeeping of
//! an event leaves the vector path, out of line and in lane order: the break record (and its
//! released energy), and with energy tracking the slip work. Per-ball reductions (the largest
//! speed, kinetic and damping energy, the unbalanced force) are kept as 8 partial sums by lane
//! position and combined in a fixed order, so the result is the same on every path.

use super::layout::{Block, CHUNK, CONTIGUOUS, DISTINCT, Layout, UNIFORM};
use super::simd::Lanes;
use crate::contact::{BondCheck, ContactLaw};

/// The laws as structure of arrays (strengths infinite for a law without a bond, which is how
/// [`crate::contact::update_linear_bond`] treats a bonded contact of such a law), for the gathers
/// of blocks with mixed laws, and as [`LawRows`] for blocks of one law.
#[derive(Debug, Clone, Default)]
pub(crate) struct LawTable {
    pub kn: Vec<f64>,
    pub ks: Vec<f64>,
    pub mu: Vec<f64>,
    pub tensile: Vec<f64>,
    pub shear: Vec<f64>,
    pub rows: Vec<LawRows>,
    /// Per law `[k_n, k_s, tensile, shear]`: one record per lane for [`Lanes::gather4`].
    pub quads: Vec<[f64; 4]>,
}

/// One law with each parameter repeated in 8 lanes: a block of one law reads its parameters as
/// plain vector loads (memory operands of the arithmetic) from one base address, instead of five
/// broadcasts from five arrays.
#[derive(Debug, Clone, Copy, Default)]
#[repr(C, align(64))]
pub(crate) struct LawRows {
    pub kn: [f64; CHUNK],
    pub ks: [f64; CHUNK],
    pub mu: [f64; CHUNK],
    pub tensile: [f64; CHUNK],
    pub shear: [f64; CHUNK],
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
            t.quads.push([law.kn_n_per_m, law.ks_n_per_m, tensile, shear]);
            t.rows.push(LawRows {
                kn: [law.kn_n_per_m; CHUNK],
                ks: [law.ks_n_per_m; CHUNK],
                mu: [law.friction; CHUNK],
                tensile: [tensile; CHUNK],
                shear: [shear; CHUNK],
            });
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
    /// A contact had coincident or non-finite centres (found again after the sweep, in order).
    pub bad: bool,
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
/// solver's bookkeeping of break work).
#[inline]
pub(crate) fn released_j(law: &ContactLaw, fn_t: f64, fs_t: f64, fn_n: f64, fs_n: f64) -> f64 {
    let mut e = (fn_t * fn_t - fn_n * fn_n) / (2.0 * law.kn_n_per_m);
    if law.ks_n_per_m > 0.0 {
        e += (fs_t * fs_t - fs_n * fs_n) / (2.0 * law.ks_n_per_m);
    }
    e
}

/// Slip work of the lanes in `slip_bits`, in lane order (energy tracking only): the work of the
/// capped force over the slip, `|F_s|·|F_s,trial − F_s|/k_s` — consistent with the trapezoidal
/// wall work (the released-energy form over-counts `k_s·Δ²/2` per sliding step); the wall
/// contacts' slip is counted the same way.
#[cold]
#[inline(never)]
fn slip_work(
    fs_t: &[f64; CHUNK],
    fs_n: &[f64; CHUNK],
    slip_bits: u32,
    laws: &[u32],
    full: &[ContactLaw],
    ev: &mut Events,
) {
    for (q, &law) in laws.iter().enumerate() {
        if slip_bits >> q & 1 != 0 {
            ev.slip_j += fs_n[q].abs() * (fs_t[q] - fs_n[q]).abs() / full[law as usize].ks_n_per_m;
        }
    }
}

/// Cundall local damping `F·(1 − α·sign(F·v))` in lanes: the same bits as
/// [`crate::dynamics::local_damping`] (the one damping function of the crate; the test below
/// holds them together), with the three factors `1 − α·s` for `s = 1, −1, 0` computed once
/// (`1 − α·1`, `1 − α·(−1)` and `1 − α·0` are exactly `1 − α`, `1 + α` and 1).
#[inline(always)]
fn damped<L: Lanes>(l: L, f: L::V, v: L::V, k: &Consts<L::V>) -> L::V {
    let pw = l.mul(f, v);
    l.mul(f, l.select(l.gt(pw, k.zero), k.damp_pos, l.select(l.lt(pw, k.zero), k.damp_neg, k.one)))
}

/// Everything one sweep reads and writes.
pub(crate) struct Pass<'a> {
    pub b: Balls<'a>,
    pub lay: &'a mut Layout,
    pub p: Params<'a>,
    pub ev: Events,
    pub sums: Partials,
}

/// Constants of a sweep, splatted once.
#[derive(Clone, Copy)]
struct Consts<V> {
    zero: V,
    one: V,
    half: V,
    dt: V,
    half_dt: V,
    damp_pos: V,
    damp_neg: V,
}

/// The arrays of one sweep as local slices of known lengths (one bounds check per block, and no
/// reloads of slice pointers after each store).
struct Cx<'a> {
    x: &'a [f64],
    y: &'a [f64],
    x_new: &'a mut [f64],
    y_new: &'a mut [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    w: &'a mut [f64],
    th: &'a mut [f64],
    fx: &'a mut [f64],
    fy: &'a mut [f64],
    mz: &'a mut [f64],
    r: &'a [f64],
    im: &'a [f64],
    ii: &'a [f64],
    chunk_blocks: &'a [u32],
    j: &'a [u32],
    law: &'a [u32],
    origin: &'a [u32],
    fs_n: &'a mut [f64],
    metas: &'a mut [Block],
    laws: &'a LawTable,
    full: &'a [ContactLaw],
    dt: f64,
    ev: &'a mut Events,
    sums: &'a mut Partials,
}

impl<'a> Cx<'a> {
    fn new(pass: &'a mut Pass) -> Self {
        let Pass { b, lay, p, ev, sums } = pass;
        let n = b.x.len();
        let nl = lay.j.len();
        let t = p.laws;
        let nlaws = lay.laws;
        assert!(
            [t.kn.len(), t.ks.len(), t.mu.len(), t.tensile.len(), t.shear.len(), t.rows.len(), t.quads.len()]
                .iter()
                .all(|&m| m >= nlaws)
        );
        assert!(lay.chunk_blocks.last().is_none_or(|&b| b as usize == lay.blocks.len()));
        Cx {
            x: &b.x[..n],
            y: &b.y[..n],
            x_new: &mut b.x_new[..n],
            y_new: &mut b.y_new[..n],
            vx: &mut b.vx[..n],
            vy: &mut b.vy[..n],
            w: &mut b.w[..n],
            th: &mut b.th[..n],
            fx: &mut b.fx[..n],
            fy: &mut b.fy[..n],
            mz: &mut b.mz[..n],
            r: &b.r[..n],
            im: &b.im[..n],
            ii: &b.ii[..n],
            chunk_blocks: &lay.chunk_blocks,
            j: &lay.j[..nl],
            law: &lay.law[..nl],
            origin: &lay.origin[..nl],
            fs_n: &mut lay.fs_n[..nl],
            metas: &mut lay.blocks[..],
            laws: p.laws,
            full: p.full,
            dt: p.dt,
            ev,
            sums,
        }
    }
}

/// One group's own balls (the `i` side): centre, velocity, radius, and `R·ω`.
#[derive(Clone, Copy)]
struct Me<V> {
    x: V,
    y: V,
    vx: V,
    vy: V,
    r: V,
    rw: V,
}

impl<V: Copy> Me<V> {
    /// Balls `i..i + W`, from the ball arrays (L1-resident: the chunk's blocks reuse them).
    ///
    /// # Safety
    /// `i + W ≤ n`.
    #[inline(always)]
    unsafe fn load<L: Lanes<V = V>>(l: L, cx: &Cx, i: usize) -> Self {
        // SAFETY: the caller guarantees `i + W ≤ n`; every ball array has length n.
        unsafe {
            let r = l.load_at(cx.r, i);
            Me {
                x: l.load_at(cx.x, i),
                y: l.load_at(cx.y, i),
                vx: l.load_at(cx.vx, i),
                vy: l.load_at(cx.vy, i),
                r,
                rw: l.mul(r, l.load_at(cx.w, i)),
            }
        }
    }
}

/// The running sums of the forces on a chunk's balls as `i`, one value per ball.
#[derive(Clone, Copy)]
struct Sums<L: Lanes> {
    x: L::Rows,
    y: L::Rows,
    m: L::Rows,
}

/// The `j` side of a group: centre, velocity, spin, radius.
#[derive(Clone, Copy)]
struct Other<V> {
    x: V,
    y: V,
    vx: V,
    vy: V,
    w: V,
    r: V,
}

impl<V: Copy> Other<V> {
    /// Balls `jb..jb + W` (a contiguous block).
    ///
    /// # Safety
    /// `jb + W ≤ n`.
    #[inline(always)]
    unsafe fn load<L: Lanes<V = V>>(l: L, cx: &Cx, jb: usize) -> Self {
        // SAFETY: the caller guarantees `jb + W ≤ n`; every ball array has length n.
        unsafe {
            Other {
                x: l.load_at(cx.x, jb),
                y: l.load_at(cx.y, jb),
                vx: l.load_at(cx.vx, jb),
                vy: l.load_at(cx.vy, jb),
                w: l.load_at(cx.w, jb),
                r: l.load_at(cx.r, jb),
            }
        }
    }

    /// Balls `idx[0..W]`.
    ///
    /// # Safety
    /// `idx.len() ≥ W` and every `idx[l] < n`.
    #[inline(always)]
    unsafe fn gather<L: Lanes<V = V>>(l: L, cx: &Cx, idx: &[u32]) -> Self {
        // SAFETY: the caller guarantees the indices are in bounds of every ball array.
        unsafe {
            let i = l.indices(idx);
            Other {
                x: l.gather_at(cx.x, i),
                y: l.gather_at(cx.y, i),
                vx: l.gather_at(cx.vx, i),
                vy: l.gather_at(cx.vy, i),
                w: l.gather_at(cx.w, i),
                r: l.gather_at(cx.r, i),
            }
        }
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

/// Sweep chunks `first..last`; the last one has `live_last` balls (8 unless `L::W == 1`).
///
/// Per chunk: every block (slot-major), every group of `L::W` lanes of it — the geometry, then
/// the law and the forces — and then the chunk's balls are integrated: they are complete (a
/// contact `(i', k)` has `i' ≤ k`, so it sits in this chunk or an earlier one). Most blocks of a
/// bonded specimen are *plain*: all 8 lanes intact bonds that neither break nor meet coincident
/// centres. Those take [`plain_block`], the same IEEE operations as [`tail`] with the masks that
/// are known to be all-true or all-false left out;
/// any other block (or a plain one in which a lane breaks or is bad) takes [`tail`], which
/// computes the whole law from the same geometry — so which of the two ran changes no bit. The
/// out-of-order core overlaps one group's square root and division with the previous group's
/// tail (an explicit software pipeline that carried a chunk's state across chunk boundaries
/// cost more in copies than it saved; measured in docs/performance.md).
#[inline(always)]
pub(crate) fn run<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, first: usize, last: usize, live_last: usize) {
    debug_assert!(live_last == CHUNK || L::W == 1);
    let alpha = pass.p.alpha;
    let mut cx = Cx::new(pass);
    let k = Consts {
        zero: l.splat(0.0),
        one: l.splat(1.0),
        half: l.splat(0.5),
        dt: l.splat(cx.dt),
        half_dt: l.splat(0.5 * cx.dt),
        damp_pos: l.splat(1.0 - alpha),
        damp_neg: l.splat(1.0 + alpha),
    };
    let mut c = first;
    while c < last {
        if (c + 1 < last || live_last == CHUNK) && lattice_chunk(&cx, c) {
            lattice::<L, TRACK>(l, &mut cx, c, &k);
            c += 1;
            continue;
        }
        // the run of chunks up to the next lattice chunk, out of line
        let mut end = c + 1;
        while end < last && !((end + 1 < last || live_last == CHUNK) && lattice_chunk(&cx, end)) {
            end += 1;
        }
        l.outline(Chunks::<L, TRACK> { l, cx: &mut cx, chunks: (c, end), last, live_last, k: &k });
        c = end;
    }
}

/// Is chunk `c` (a full one) a lattice's: every block plain, contiguous, of one law?
#[inline(always)]
fn lattice_chunk(cx: &Cx, c: usize) -> bool {
    let (fb, lb) = (cx.chunk_blocks[c] as usize, cx.chunk_blocks[c + 1] as usize);
    let n = cx.x.len();
    (c + 1) * CHUNK <= n
        && cx.metas.get(fb..lb).is_some_and(|m| m.iter().all(|m| lattice_plain(m) && m.j0 as usize + CHUNK <= n))
}

/// A lattice chunk `c` (see [`lattice_chunk`]), inline: its plain blocks, then its balls.
#[inline(always)]
fn lattice<L: Lanes, const TRACK: bool>(l: L, cx: &mut Cx, c: usize, k: &Consts<L::V>) {
    let b0 = c * CHUNK;
    let zeros = l.rows(k.zero);
    let mut sums = Sums::<L> { x: zeros, y: zeros, m: zeros };
    let (fb, lb) = (cx.chunk_blocks[c] as usize, cx.chunk_blocks[c + 1] as usize);
    assert!(fb <= lb && lb <= cx.metas.len() && lb * CHUNK <= cx.j.len() && b0 + CHUNK <= cx.x.len());
    prefetch_ahead(cx, c, fb, lb);
    for blk in fb..lb {
        // SAFETY: `blk < lb ≤ blocks`, asserted above.
        let meta = unsafe { *cx.metas.get_unchecked(blk) };
        // SAFETY: `b0 + 8 ≤ n` (asserted above), `j0 + 8 ≤ n` (`lattice_chunk`), the block's lanes
        // `< lb·8 ≤ lanes`.
        if !unsafe { plain_block::<L, true, true, false>(l, cx, meta, blk, b0, &mut sums, k) } {
            // a lane breaks or is bad
            l.outline(Blocks::<L, TRACK> {
                l,
                cx: &mut *cx,
                c,
                live: CHUNK,
                blocks: (blk, blk + 1),
                sums: &mut sums,
                k,
            });
        }
    }
    integrate::<L, TRACK>(l, cx, c, CHUNK, &sums, k);
}

/// Chunks `chunks.0..chunks.1` (of a sweep that ends at `last`, whose last chunk has `live_last`
/// balls) out of line ([`Lanes::outline`]): a run of chunks with any block but a lattice's plain
/// one — on a specimen of several phases, nearly all of them — kept out of the lattice's hot loop
/// and its registers, one call for the run.
struct Chunks<'a, 'b, L: Lanes, const TRACK: bool> {
    l: L,
    cx: &'a mut Cx<'b>,
    chunks: (usize, usize),
    last: usize,
    live_last: usize,
    k: &'a Consts<L::V>,
}

impl<L: Lanes, const TRACK: bool> pulp::NullaryFnOnce for Chunks<'_, '_, L, TRACK> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        let Chunks { l, cx, chunks, last, live_last, k } = self;
        for c in chunks.0..chunks.1 {
            let live = if c + 1 == last { live_last } else { CHUNK };
            let zeros = l.rows(k.zero);
            let mut sums = Sums::<L> { x: zeros, y: zeros, m: zeros };
            let (fb, lb) = (cx.chunk_blocks[c] as usize, cx.chunk_blocks[c + 1] as usize);
            prefetch_ahead(cx, c, fb, lb);
            Blocks::<L, TRACK> { l, cx: &mut *cx, c, live, blocks: (fb, lb), sums: &mut sums, k }.call();
            integrate::<L, TRACK>(l, cx, c, live, &sums, k);
        }
    }
}

/// Chunks ahead that [`prefetch_ahead`] asks the caches for (4 and 8 measured alike on the
/// 2-core EPYC, 16 worse: docs/performance.md).
const PREFETCH_CHUNKS: usize = 4;

/// Ask the caches for the lines the pass will touch first [`PREFETCH_CHUNKS`] chunks ahead: the
/// arrays only a chunk's own balls read or write (rotation, inverse mass and inertia, the new
/// positions), the shear forces of its lanes, and the `j` side of its last block (on a lattice
/// the row above, the leading edge of every array the contacts read). A hint: it never faults and
/// changes no value. About 16 streams advance at once, more than the hardware prefetchers follow
/// well on the 2-core EPYC: at 100k–300k balls the pass ran 17–38% faster with it (median of 9,
/// load ≈ 9).
#[inline(always)]
fn prefetch_ahead(cx: &Cx, c: usize, fb: usize, lb: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let fetch = |a: &[f64], at: usize| {
            // SAFETY: `_mm_prefetch` only hints: it reads nothing and never faults, so an address
            // past the end of the array (`wrapping_add`, no dereference) is harmless.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(a.as_ptr().wrapping_add(at) as *const i8) }
        };
        let i = c * CHUNK + PREFETCH_CHUNKS * CHUNK;
        for a in [cx.th as &[f64], cx.im, cx.ii, cx.x_new, cx.y_new] {
            fetch(a, i);
        }
        fetch(cx.fs_n, (lb + PREFETCH_CHUNKS * (lb - fb)) * CHUNK);
        if let Some(meta) = lb.checked_sub(1).filter(|&b| b >= fb).and_then(|b| cx.metas.get(b))
            && meta.flags & CONTIGUOUS != 0
        {
            let j = meta.j0 as usize + PREFETCH_CHUNKS * CHUNK;
            for a in [cx.x, cx.y, cx.r, cx.vx as &[f64], cx.vy, cx.w, cx.fx, cx.fy, cx.mz] {
                fetch(a, j);
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (cx, c, fb, lb);
}

/// A plain block of a lattice: every lane present and an intact bond, `j` contiguous, one law.
#[inline(always)]
fn lattice_plain(m: &Block) -> bool {
    m.present == 0xff && m.bonded == 0xff && m.flags & (CONTIGUOUS | UNIFORM) == CONTIGUOUS | UNIFORM
}

/// Blocks `blocks.0..blocks.1` of chunk `c` (its first `live` balls): a plain block — every
/// present lane an intact bond — by [`plain_block`] (contiguous or gathered `j` side, one law or
/// each lane's, with pads or not), any other (or a plain one in which a lane breaks) lane group by
/// lane group: the geometry and [`tail`]. Runs inline in [`Chunks`], or out of line
/// ([`Lanes::outline`]) for a lattice block with an event.
struct Blocks<'a, 'b, L: Lanes, const TRACK: bool> {
    l: L,
    cx: &'a mut Cx<'b>,
    c: usize,
    live: usize,
    blocks: (usize, usize),
    sums: &'a mut Sums<L>,
    k: &'a Consts<L::V>,
}

impl<L: Lanes, const TRACK: bool> pulp::NullaryFnOnce for Blocks<'_, '_, L, TRACK> {
    type Output = ();
    #[inline(always)]
    fn call(self) {
        let Blocks { l, cx, c, live, blocks, sums, k } = self;
        let (groups, n, b0) = (live.div_ceil(L::W), cx.x.len(), c * CHUNK);
        assert!(blocks.0 <= blocks.1 && blocks.1 <= cx.metas.len() && blocks.1 * CHUNK <= cx.j.len());
        assert!(b0 + groups * L::W <= n);
        for blk in blocks.0..blocks.1 {
            // SAFETY: `blk < blocks ≤ metas`, asserted above.
            let meta = unsafe { *cx.metas.get_unchecked(blk) };
            let contiguous = meta.flags & CONTIGUOUS != 0;
            assert!(!contiguous || meta.j0 as usize + CHUNK <= n);
            // every present lane bonded, in a full chunk (pads only in gathered blocks)
            if meta.bonded == meta.present && live == CHUNK {
                // SAFETY: asserted above: a full chunk, the block's lanes `≤ lanes`, `j0 + 8 ≤ n`
                // if contiguous.
                let done = unsafe {
                    match (contiguous, meta.flags & UNIFORM != 0, meta.present != 0xff) {
                        (true, true, _) => plain_block::<L, true, true, false>(l, cx, meta, blk, b0, sums, k),
                        (true, false, _) => plain_block::<L, true, false, false>(l, cx, meta, blk, b0, sums, k),
                        (false, true, false) => plain_block::<L, false, true, false>(l, cx, meta, blk, b0, sums, k),
                        (false, false, false) => plain_block::<L, false, false, false>(l, cx, meta, blk, b0, sums, k),
                        (false, true, true) => plain_block::<L, false, true, true>(l, cx, meta, blk, b0, sums, k),
                        (false, false, true) => plain_block::<L, false, false, true>(l, cx, meta, blk, b0, sums, k),
                    }
                };
                if done {
                    continue;
                }
            }
            for g in 0..groups {
                let bit0 = g * L::W;
                if (meta.present as u32 >> bit0) & ((1u32 << L::W) - 1) == 0 {
                    continue;
                }
                let lane0 = blk * CHUNK + bit0;
                // SAFETY (every access below): asserted above — `b0 + groups·W ≤ n`, the block's
                // lanes `≤ lanes`, and for a contiguous block `j0 + 8 ≤ n`; the layout holds only
                // ids < n (checked when it is built); every ball array has length n.
                let me = unsafe { Me::load(l, cx, b0 + bit0) };
                let other = if contiguous {
                    unsafe { Other::load(l, cx, meta.j0 as usize + bit0) }
                } else {
                    unsafe { Other::gather(l, cx, cx.j.get_unchecked(lane0..lane0 + L::W)) }
                };
                let geo = geometry::<L>(l, &me, &other, k);
                let mut s = (sums.x[g], sums.y[g], sums.m[g]);
                tail::<L, TRACK>(l, cx, meta, blk, bit0, b0 + bit0, &me, &mut s, &geo, k);
                (sums.x[g], sums.y[g], sums.m[g]) = s;
            }
        }
    }
}

/// The geometry of a group from its two sides (no side effects).
#[inline(always)]
fn geometry<L: Lanes>(l: L, me: &Me<L::V>, o: &Other<L::V>, k: &Consts<L::V>) -> Geom<L::V> {
    // the normal from i to j, the tangent turned 90° anticlockwise
    let dx = l.sub(o.x, me.x);
    let dy = l.sub(o.y, me.y);
    let d = l.sqrt(l.add(l.mul(dx, dx), l.mul(dy, dy)));
    let inv = l.div(k.one, d);
    let nx = l.mul(dx, inv);
    let ny = l.mul(dy, inv);
    let (tx, ty) = (l.neg(ny), nx);
    let gap = l.sub(l.sub(d, me.r), o.r);
    let ds = l.mul(
        l.sub(l.add(l.mul(l.sub(o.vx, me.vx), tx), l.mul(l.sub(o.vy, me.vy), ty)), l.add(me.rw, l.mul(o.r, o.w))),
        k.dt,
    );
    Geom { d, nx, ny, gap, ds, rj: o.r }
}

/// A plain block (see [`run`]): balls `b0..b0 + 8`, every present lane an intact bond. The
/// operations of [`tail`] for that case — present and bonded lanes are active and do not slip:
/// `F_n = k_n·gap`, `F_s ← F_s + k_s·Δδ_s` — and the same sums, group by group. The `j` side is one
/// vector load when contiguous, else gathered, and its forces scattered lane by lane in lane
/// order, as [`tail`] does; the law is one row when the block has one, else each lane's record
/// ([`Lanes::gather4`]). With `PADS` (a gathered block whose present lanes are not all 8) the pads
/// get [`tail`]'s zeros: no event, a zero shear force, `+0` added to the sums, nothing scattered,
/// and a group without a present lane is skipped as [`tail`]'s caller skips it. The const
/// parameters are the block's flags. Returns false, having changed nothing, when a lane's bond
/// breaks or its centres coincide (or are not finite): the caller then runs [`tail`] on each group.
///
/// # Safety
/// `b0 + 8 ≤ n`, `(blk + 1)·8 ≤ lanes`, and `j0 + 8 ≤ n` if the block is contiguous.
#[inline(always)]
unsafe fn plain_block<L: Lanes, const CONTIGUOUS_J: bool, const ONE_LAW: bool, const PADS: bool>(
    l: L,
    cx: &mut Cx,
    meta: Block,
    blk: usize,
    b0: usize,
    sums: &mut Sums<L>,
    k: &Consts<L::V>,
) -> bool {
    let j0 = meta.j0 as usize;
    let lane0 = blk * CHUNK;
    debug_assert_eq!((CONTIGUOUS_J, ONE_LAW), (meta.flags & CONTIGUOUS != 0, meta.flags & UNIFORM != 0));
    debug_assert!(PADS == (meta.present != 0xff) && !(PADS && CONTIGUOUS_J) && meta.bonded == meta.present);
    let wmask = (1u32 << L::W) - 1;
    let bits = |g: usize| (meta.present as u32 >> (g * L::W)) & wmask;
    // SAFETY (every access below): every law index is below the number of laws (checked when the
    // layout is built, and `Cx::new` checks that the table has them all; pads hold 0 or the
    // block's law); the ranges by the caller's guarantee; the layout holds only ids < n (a pad
    // its own ball).
    let law = unsafe { cx.laws.rows.get_unchecked(meta.law as usize) };
    let z = l.rows(k.zero);
    let (mut f_n, mut f_s, mut nx, mut ny, mut rj) = (z, z, z, z, z);
    let mut event = l.lt(k.zero, k.zero);
    for g in 0..CHUNK / L::W {
        if PADS && bits(g) == 0 {
            continue;
        }
        let at = g * L::W;
        let (other, [kn, ks, tens, shear]) = unsafe {
            let other = if CONTIGUOUS_J {
                Other::load(l, cx, j0 + at)
            } else {
                Other::gather(l, cx, cx.j.get_unchecked(lane0 + at..lane0 + at + L::W))
            };
            let laws = if ONE_LAW {
                [l.load(&law.kn), l.load(&law.ks), l.load(&law.tensile), l.load(&law.shear)]
            } else {
                l.gather4(&cx.laws.quads, l.indices(cx.law.get_unchecked(lane0 + at..lane0 + at + L::W)))
            };
            (other, laws)
        };
        let geo = geometry::<L>(l, &unsafe { Me::load(l, cx, b0 + at) }, &other, k);
        let fs0 = unsafe { l.load_at(cx.fs_n, lane0 + at) };
        let fn_t = l.mul(kn, geo.gap);
        let fs_t = l.add(fs0, l.mul(ks, geo.ds));
        // `tail`'s breaks (bonded, present: F_n > T or |F_s| > S) and bad lanes (active: ¬(d > 0))
        let ev = l.or(l.or(l.gt(fn_t, tens), l.gt(l.abs(fs_t), shear)), l.ngt(geo.d, k.zero));
        event = l.or(event, if PADS { l.and(ev, l.mask(bits(g))) } else { ev });
        (f_n[g], f_s[g], nx[g], ny[g], rj[g]) = (fn_t, fs_t, geo.nx, geo.ny, geo.rj);
    }
    if l.bits(event) != 0 {
        return false;
    }
    let distinct = meta.flags & DISTINCT != 0;
    for g in 0..CHUNK / L::W {
        if PADS && bits(g) == 0 {
            continue;
        }
        let at = g * L::W;
        let present = l.mask(bits(g));
        // `tail`'s zeros in the pads (`select(active, …, 0)`)
        let keep = |v: L::V| if PADS { l.select(present, v, k.zero) } else { v };
        let (fn_t, fs_t) = (keep(f_n[g]), keep(f_s[g]));
        let (tx, ty) = (l.neg(ny[g]), nx[g]);
        let gx = keep(l.add(l.mul(fn_t, nx[g]), l.mul(fs_t, tx)));
        let gy = keep(l.add(l.mul(fn_t, ny[g]), l.mul(fs_t, ty)));
        let mj = l.mul(rj[g], fs_t);
        unsafe {
            l.store_at(cx.fs_n, lane0 + at, fs_t);
            sums.x[g] = l.add(sums.x[g], gx);
            sums.y[g] = l.add(sums.y[g], gy);
            sums.m[g] = l.add(sums.m[g], l.mul(l.load_at(cx.r, b0 + at), fs_t));
            if CONTIGUOUS_J {
                let jb = j0 + at;
                let (ox, oy, om) = (l.load_at(cx.fx, jb), l.load_at(cx.fy, jb), l.load_at(cx.mz, jb));
                l.store_at(cx.fx, jb, l.sub(ox, gx));
                l.store_at(cx.fy, jb, l.sub(oy, gy));
                l.store_at(cx.mz, jb, l.add(om, mj));
            } else {
                // `a − g` is `a + (−g)` exactly in IEEE, as in `tail`
                let i = l.indices(cx.j.get_unchecked(lane0 + at..lane0 + at + L::W));
                let set = if PADS { bits(g) } else { wmask };
                l.scatter_add(cx.fx, i, set, l.neg(gx), distinct);
                l.scatter_add(cx.fy, i, set, l.neg(gy), distinct);
                l.scatter_add(cx.mz, i, set, mj, distinct);
            }
        }
    }
    true
}

/// The contacts of one group of lanes (`L::W` lanes from bit `bit0` of block `blk`; their `i`
/// are balls `i0..i0 + L::W`), from their geometry: the law (PFC linear contact bond, the
/// arithmetic of [`crate::contact::update_linear_bond`] branch-free), the shear force stored,
/// the force on `i` added to the running sums `s`, the force on `j` to `j`'s accumulator.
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
    s: &mut (L::V, L::V, L::V),
    geo: &Geom<L::V>,
    k: &Consts<L::V>,
) {
    let w = L::W;
    let wmask = (1u32 << w) - 1;
    let zero = k.zero;
    let present_bits = (meta.present as u32 >> bit0) & wmask;
    let lane0 = blk * CHUNK + bit0;
    // SAFETY (every unchecked access below): as in `chunk`.
    let idx = unsafe { cx.j.get_unchecked(lane0..lane0 + w) };
    let contiguous = meta.flags & CONTIGUOUS != 0;
    let jb = meta.j0 as usize + bit0;
    let Geom { d, nx, ny, gap, ds, rj } = *geo;
    let (tx, ty) = (l.neg(ny), nx);
    let (kn, ks, mu, tens, shear) = if meta.flags & UNIFORM != 0 {
        // SAFETY: every law index is below the number of laws (checked when the layout is built,
        // and `Cx::new` checks that the table has them all).
        let law = unsafe { cx.laws.rows.get_unchecked(meta.law as usize) };
        (l.load(&law.kn), l.load(&law.ks), l.load(&law.mu), l.load(&law.tensile), l.load(&law.shear))
    } else {
        // SAFETY: law indices are < the number of laws (the model's invariant; pads hold 0 or
        // the block's law).
        unsafe {
            let q = l.indices(cx.law.get_unchecked(lane0..lane0 + w));
            let [kn, ks, tens, shear] = l.gather4(&cx.laws.quads, q);
            (kn, ks, l.gather_at(&cx.laws.mu, q), tens, shear)
        }
    };
    // trial forces, then the masks
    let fs0 = unsafe { l.load_at(cx.fs_n, lane0) };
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
    cx.ev.bad |= l.bits(bad) != 0;
    let break_bits = l.bits(breaks);
    if break_bits != 0 {
        // a bond that breaks (update_linear_bond's outcome, lane by lane the same operations):
        // in tension first, both forces zero; else in shear, the forces kept in compression with
        // |F_s| capped at μ·|F_n|, both zero otherwise
        let tensile = l.and(breaks, l.gt(fn_t, tens));
        let sheared = l.andnot(tensile, breaks);
        let compressed = l.lt(fn_t, zero);
        let dropped = l.or(tensile, l.andnot(compressed, sheared));
        let capped = l.select(l.gt(l.abs(fs_t), cap), l.copysign(cap, fs_t), fs_t);
        f_n = l.select(dropped, zero, f_n);
        f_s = l.select(dropped, zero, l.select(l.and(sheared, compressed), capped, f_s));
        cx.metas[blk].bonded &= !((break_bits << bit0) as u8);
        let lanes = [l.unpack(fn_t), l.unpack(fs_t), l.unpack(f_n), l.unpack(f_s)];
        record_breaks::<TRACK>(cx, lane0, i0, w, break_bits, l.bits(tensile), &lanes);
    }
    if TRACK {
        let slip_bits = l.bits(slip);
        if slip_bits != 0 {
            let (fst_a, fs_a) = (l.unpack(fs_t), l.unpack(f_s));
            slip_work(&fst_a, &fs_a, slip_bits, &cx.law[lane0..lane0 + w], cx.full, cx.ev);
        }
    }
    unsafe { l.store_at(cx.fs_n, lane0, f_s) };
    // force on i: F_n·n + F_s·t; on j the opposite; moments R_i·F_s and R_j·F_s
    let gx = l.select(active, l.add(l.mul(f_n, nx), l.mul(f_s, tx)), zero);
    let gy = l.select(active, l.add(l.mul(f_n, ny), l.mul(f_s, ty)), zero);
    s.0 = l.add(s.0, gx);
    s.1 = l.add(s.1, gy);
    s.2 = l.add(s.2, l.mul(me.r, f_s));
    let mj = l.mul(rj, f_s);
    if contiguous {
        unsafe {
            let (ox, oy, om) = (l.load_at(cx.fx, jb), l.load_at(cx.fy, jb), l.load_at(cx.mz, jb));
            l.store_at(cx.fx, jb, l.sub(ox, gx));
            l.store_at(cx.fy, jb, l.sub(oy, gy));
            l.store_at(cx.mz, jb, l.add(om, mj));
        }
    } else {
        let distinct = meta.flags & DISTINCT != 0;
        // SAFETY: as for the gathers above. `a − g` is `a + (−g)` exactly in IEEE.
        unsafe {
            let i = l.indices(idx);
            l.scatter_add(cx.fx, i, present_bits, l.neg(gx), distinct);
            l.scatter_add(cx.fy, i, present_bits, l.neg(gy), distinct);
            l.scatter_add(cx.mz, i, present_bits, mj, distinct);
        }
    }
}

/// The records of the bonds that broke in a group (lanes in `break_bits`, in tension those in
/// `tensile_bits`; `lanes` = trial `F_n`, trial `F_s`, and the forces after the break), in lane
/// order; the released energy when tracked. Out of line: the vector path has resolved the forces
/// already.
#[cold]
#[inline(never)]
fn record_breaks<const TRACK: bool>(
    cx: &mut Cx,
    lane0: usize,
    i0: usize,
    w: usize,
    break_bits: u32,
    tensile_bits: u32,
    lanes: &[[f64; CHUNK]; 4],
) {
    let [fn_t, fs_t, fn_n, fs_n] = lanes;
    for q in (0..w).filter(|q| break_bits >> q & 1 != 0) {
        let lane = lane0 + q;
        let mode = if tensile_bits >> q & 1 != 0 {
            cx.ev.tensile += 1;
            BondCheck::TensileBreak
        } else {
            cx.ev.shear += 1;
            BondCheck::ShearBreak
        };
        if TRACK {
            cx.ev.break_j += released_j(&cx.full[cx.law[lane] as usize], fn_t[q], fs_t[q], fn_n[q], fs_n[q]);
        }
        cx.ev.breaks.push(RawBreak {
            i: (i0 + q) as u32,
            j: cx.j[lane],
            origin: cx.origin[lane],
            mode,
            fn_n: fn_t[q],
            fs_n: fs_t[q],
        });
    }
}

/// The balls of chunk `c` (the first `live`), complete: net force = accumulator (wall forces,
/// then the contacts where the ball is `j`) + the running sums of its own contacts; local damping
/// and the staggered update; the accumulators zeroed for the next step.
#[inline(always)]
fn integrate<L: Lanes, const TRACK: bool>(l: L, cx: &mut Cx, c: usize, live: usize, own: &Sums<L>, k: &Consts<L::V>) {
    let w = L::W;
    let groups = live.div_ceil(w);
    let b0 = c * CHUNK;
    assert!(b0 + groups * w <= cx.x.len());
    for g in 0..groups {
        let at = g * w;
        let i = b0 + at;
        // SAFETY (every `_at` access): `i + W ≤ b0 + groups·W ≤ n`, asserted above; every ball
        // array has length n.
        unsafe {
            let f_x = l.add(l.load_at(cx.fx, i), own.x[g]);
            let f_y = l.add(l.load_at(cx.fy, i), own.y[g]);
            let f_m = l.add(l.load_at(cx.mz, i), own.m[g]);
            l.store_at(cx.fx, i, k.zero);
            l.store_at(cx.fy, i, k.zero);
            l.store_at(cx.mz, i, k.zero);
            let (v_x, v_y, v_w) = (l.load_at(cx.vx, i), l.load_at(cx.vy, i), l.load_at(cx.w, i));
            let (i_m, i_i) = (l.load_at(cx.im, i), l.load_at(cx.ii, i));
            let (gx, gy, gm) = (damped(l, f_x, v_x, k), damped(l, f_y, v_y, k), damped(l, f_m, v_w, k));
            let ux = l.add(v_x, l.mul(l.mul(gx, i_m), k.dt));
            let uy = l.add(v_y, l.mul(l.mul(gy, i_m), k.dt));
            let uw = l.add(v_w, l.mul(l.mul(gm, i_i), k.dt));
            let sums = &mut *cx.sums;
            if TRACK {
                let (m, inertia) = (l.div(k.one, i_m), l.div(k.one, i_i));
                let e = l.mul(
                    k.half,
                    l.add(l.mul(m, l.add(l.mul(v_x, ux), l.mul(v_y, uy))), l.mul(l.mul(inertia, v_w), uw)),
                );
                let old = l.load(&sums.kin[at..]);
                l.store(&mut sums.kin[at..], l.add(old, e));
                let dd = l.mul(
                    k.half_dt,
                    l.add(
                        l.add(l.mul(l.sub(gx, f_x), l.add(v_x, ux)), l.mul(l.sub(gy, f_y), l.add(v_y, uy))),
                        l.mul(l.sub(gm, f_m), l.add(v_w, uw)),
                    ),
                );
                let old = l.load(&sums.damp[at..]);
                l.store(&mut sums.damp[at..], l.sub(old, dd));
            }
            l.store_at(cx.vx, i, ux);
            l.store_at(cx.vy, i, uy);
            l.store_at(cx.w, i, uw);
            l.store_at(cx.x_new, i, l.add(l.load_at(cx.x, i), l.mul(ux, k.dt)));
            l.store_at(cx.y_new, i, l.add(l.load_at(cx.y, i), l.mul(uy, k.dt)));
            let old = l.load_at(cx.th, i);
            l.store_at(cx.th, i, l.add(old, l.mul(uw, k.dt)));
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
}

#[cfg(test)]
mod tests {
    use super::super::simd::{Lanes, Scalar};
    use super::*;

    /// The lane damping of every available path against [`crate::dynamics::local_damping`] on
    /// forces and velocities of every sign (zeros of both signs, a NaN, an infinity): the same
    /// bits, for a few damping coefficients.
    fn damping_as_local_damping<L: Lanes>(l: L) {
        let vals = [0.0, -0.0, 2.5, -2.5, 1e-300, -7.0, f64::INFINITY, f64::NAN];
        for alpha in [0.0, 0.25, 0.7, 0.8] {
            let k = Consts {
                zero: l.splat(0.0),
                one: l.splat(1.0),
                half: l.splat(0.5),
                dt: l.splat(1.0),
                half_dt: l.splat(0.5),
                damp_pos: l.splat(1.0 - alpha),
                damp_neg: l.splat(1.0 + alpha),
            };
            for (a, &fv) in vals.iter().enumerate() {
                let (mut f, mut v) = ([0.0; 8], [0.0; 8]);
                for q in 0..L::W {
                    f[q] = fv;
                    v[q] = vals[(a + q) % vals.len()];
                }
                let got = l.unpack(damped(l, l.pack(&f), l.pack(&v), &k));
                for q in 0..L::W {
                    let want = crate::dynamics::local_damping(f[q], v[q], alpha);
                    assert_eq!(got[q].to_bits(), want.to_bits(), "F = {}, v = {}, α = {alpha}", f[q], v[q]);
                }
            }
        }
    }

    #[test]
    fn lane_damping_is_local_damping() {
        damping_as_local_damping(Scalar);
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            v3.vectorize(|| damping_as_local_damping(super::super::simd::Avx2(v3)));
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v4) = pulp::x86::V4::try_new() {
            v4.vectorize(|| damping_as_local_damping(super::super::simd::Avx512(v4)));
        }
    }
}
