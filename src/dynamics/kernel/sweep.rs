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

use super::layout::{CHUNK, CONTIGUOUS, DISTINCT, Layout, UNIFORM};
use super::simd::Lanes;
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

/// Sweep chunks `first..last`, all full (8 balls).
#[inline(always)]
pub(crate) fn run<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, first: usize, last: usize) {
    for c in first..last {
        chunk::<L, TRACK>(l, pass, c, CHUNK);
    }
}

/// One chunk: its blocks, then its balls. `live` < 8 only for the last chunk, with `L::W == 1`.
#[inline(always)]
pub(crate) fn chunk<L: Lanes, const TRACK: bool>(l: L, pass: &mut Pass, c: usize, live: usize) {
    let Pass { b, lay, p, ev, sums } = pass;
    let w = L::W;
    debug_assert!(live == CHUNK || w == 1);
    let groups = if w == 1 { live } else { CHUNK / w };
    let wmask = (1u32 << w) - 1;
    let b0 = c * CHUNK;
    let zero = l.splat(0.0);
    let dt = l.splat(p.dt);
    // the chunk's own kinematics, loaded once
    let mut xi = [zero; CHUNK];
    let mut yi = [zero; CHUNK];
    let mut vxi = [zero; CHUNK];
    let mut vyi = [zero; CHUNK];
    let mut wi = [zero; CHUNK];
    let mut ri = [zero; CHUNK];
    for g in 0..groups {
        let k = b0 + g * w;
        xi[g] = l.load(&b.x[k..]);
        yi[g] = l.load(&b.y[k..]);
        vxi[g] = l.load(&b.vx[k..]);
        vyi[g] = l.load(&b.vy[k..]);
        wi[g] = l.load(&b.w[k..]);
        ri[g] = l.load(&b.r[k..]);
    }
    // running sums of the forces on the chunk's balls as `i`
    let mut sx = [zero; CHUNK];
    let mut sy = [zero; CHUNK];
    let mut sm = [zero; CHUNK];
    let (first, last) = (lay.chunk_blocks[c] as usize, lay.chunk_blocks[c + 1] as usize);
    for blk in first..last {
        let meta = lay.blocks[blk];
        for g in 0..groups {
            let present_bits = (meta.present as u32 >> (g * w)) & wmask;
            if present_bits == 0 {
                continue;
            }
            let lane0 = blk * CHUNK + g * w;
            let idx = &lay.j[lane0..lane0 + w];
            let contiguous = meta.flags & CONTIGUOUS != 0;
            let jb = meta.j0 as usize + g * w;
            let (xj, yj, vxj, vyj, wj, rj) = if contiguous {
                (
                    l.load(&b.x[jb..]),
                    l.load(&b.y[jb..]),
                    l.load(&b.vx[jb..]),
                    l.load(&b.vy[jb..]),
                    l.load(&b.w[jb..]),
                    l.load(&b.r[jb..]),
                )
            } else {
                // SAFETY: the layout holds only ids < n (checked when it is built) and every ball
                // array has length n (checked by the caller).
                unsafe {
                    (
                        l.gather(b.x, idx),
                        l.gather(b.y, idx),
                        l.gather(b.vx, idx),
                        l.gather(b.vy, idx),
                        l.gather(b.w, idx),
                        l.gather(b.r, idx),
                    )
                }
            };
            let (kn, ks, mu, tens, shear) = if meta.flags & UNIFORM != 0 {
                let q = meta.law as usize;
                (
                    l.splat(p.laws.kn[q]),
                    l.splat(p.laws.ks[q]),
                    l.splat(p.laws.mu[q]),
                    l.splat(p.laws.tensile[q]),
                    l.splat(p.laws.shear[q]),
                )
            } else {
                let q = &lay.law[lane0..lane0 + w];
                // SAFETY: law indices are < the number of laws (the model's invariant, and pads
                // hold 0 or the block's law).
                unsafe {
                    (
                        l.gather(&p.laws.kn, q),
                        l.gather(&p.laws.ks, q),
                        l.gather(&p.laws.mu, q),
                        l.gather(&p.laws.tensile, q),
                        l.gather(&p.laws.shear, q),
                    )
                }
            };
            // geometry (the normal from i to j, the tangent turned 90° anticlockwise)
            let dx = l.sub(xj, xi[g]);
            let dy = l.sub(yj, yi[g]);
            let d = l.sqrt(l.add(l.mul(dx, dx), l.mul(dy, dy)));
            let inv = l.div(l.splat(1.0), d);
            let nx = l.mul(dx, inv);
            let ny = l.mul(dy, inv);
            let tx = l.neg(ny);
            let ty = nx;
            let gap = l.sub(l.sub(d, ri[g]), rj);
            // Δδ_s = [(v_j − v_i)·t − (R_i ω_i + R_j ω_j)]·dt
            let ds = l.mul(
                l.sub(
                    l.add(l.mul(l.sub(vxj, vxi[g]), tx), l.mul(l.sub(vyj, vyi[g]), ty)),
                    l.add(l.mul(ri[g], wi[g]), l.mul(rj, wj)),
                ),
                dt,
            );
            // the law (update_linear_bond, branch-free): trial forces, then the masks
            let fs0 = l.load(&lay.fs_n[lane0..]);
            let fn_t = l.mul(kn, gap);
            let fs_t = l.add(fs0, l.mul(ks, ds));
            let present = l.mask(present_bits);
            let bonded = l.mask((meta.bonded as u32 >> (g * w)) & wmask);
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
                let (gap_a, ds_a, fs0_a) = (l.unpack(gap), l.unpack(ds), l.unpack(fs0));
                let (fnt_a, fst_a) = (l.unpack(fn_t), l.unpack(fs_t));
                let (mut fn_a, mut fs_a) = (l.unpack(f_n), l.unpack(f_s));
                for q in 0..w {
                    let lane = lane0 + q;
                    let i = (b0 + g * w + q) as u32;
                    if bad_bits >> q & 1 != 0 && ev.bad.is_none() {
                        ev.bad = Some((i, lay.j[lane]));
                    }
                    if break_bits >> q & 1 == 0 {
                        continue;
                    }
                    let law = &p.full[lay.law[lane] as usize];
                    let mut st = ContactState { fn_n: 0.0, fs_n: fs0_a[q], bonded: true };
                    let event = update_linear_bond(law, &mut st, gap_a[q], ds_a[q]);
                    let mode = match event {
                        ContactEvent::TensileBreak => {
                            ev.tensile += 1;
                            BondCheck::TensileBreak
                        }
                        ContactEvent::ShearBreak => {
                            ev.shear += 1;
                            BondCheck::ShearBreak
                        }
                        // the masks and the law agree (same operations on the same operands)
                        _ => unreachable!("a lane flagged as breaking did not break"),
                    };
                    if TRACK {
                        ev.break_j += released_j(law, fnt_a[q], fst_a[q], st.fn_n, st.fs_n);
                    }
                    (fn_a[q], fs_a[q]) = (st.fn_n, st.fs_n);
                    lay.blocks[blk].bonded &= !(1u8 << (g * w + q));
                    ev.breaks.push(RawBreak {
                        i,
                        j: lay.j[lane],
                        origin: lay.origin[lane],
                        mode,
                        fn_n: fnt_a[q],
                        fs_n: fst_a[q],
                    });
                }
                f_n = l.pack(&fn_a);
                f_s = l.pack(&fs_a);
            }
            if TRACK {
                let slip_bits = l.bits(slip);
                if slip_bits != 0 {
                    let (fnt_a, fst_a, fs_a) = (l.unpack(fn_t), l.unpack(fs_t), l.unpack(f_s));
                    for q in 0..w {
                        if slip_bits >> q & 1 != 0 {
                            let law = &p.full[lay.law[lane0 + q] as usize];
                            ev.slip_j += released_j(law, fnt_a[q], fst_a[q], fnt_a[q], fs_a[q]);
                        }
                    }
                }
            }
            l.store(&mut lay.fs_n[lane0..], f_s);
            // force on i: F_n·n + F_s·t; on j the opposite; moments R_i·F_s and R_j·F_s
            let gx = l.select(active, l.add(l.mul(f_n, nx), l.mul(f_s, tx)), zero);
            let gy = l.select(active, l.add(l.mul(f_n, ny), l.mul(f_s, ty)), zero);
            sx[g] = l.add(sx[g], gx);
            sy[g] = l.add(sy[g], gy);
            sm[g] = l.add(sm[g], l.mul(ri[g], f_s));
            let mj = l.mul(rj, f_s);
            if contiguous {
                let (ox, oy, om) = (l.load(&b.fx[jb..]), l.load(&b.fy[jb..]), l.load(&b.mz[jb..]));
                l.store(&mut b.fx[jb..], l.sub(ox, gx));
                l.store(&mut b.fy[jb..], l.sub(oy, gy));
                l.store(&mut b.mz[jb..], l.add(om, mj));
            } else {
                let distinct = meta.flags & DISTINCT != 0;
                // SAFETY: as for the gathers above. `a − g` is `a + (−g)` exactly in IEEE.
                unsafe {
                    l.scatter_add(b.fx, idx, present_bits, l.neg(gx), distinct);
                    l.scatter_add(b.fy, idx, present_bits, l.neg(gy), distinct);
                    l.scatter_add(b.mz, idx, present_bits, mj, distinct);
                }
            }
        }
    }
    // the chunk's balls are complete: local damping and the staggered update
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
        let (v_x, v_y, v_w) = (vxi[g], vyi[g], wi[g]);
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
        l.store(&mut b.x_new[k..], l.add(xi[g], l.mul(ux, dt)));
        l.store(&mut b.y_new[k..], l.add(yi[g], l.mul(uy, dt)));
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
