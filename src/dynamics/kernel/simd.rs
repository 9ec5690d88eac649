//! The lanes the kernel computes in: one small trait, [`Lanes`], with three implementations —
//! [`Scalar`] (one lane, plain `f64`), [`Avx2`] (four lanes) and [`Avx512`] (eight lanes). The
//! force pass is written once, generically over `Lanes`, so every path runs the same sequence of
//! IEEE operations on every lane: add, subtract, multiply, divide and square root (correctly
//! rounded everywhere, never fused into a multiply–add), sign-bit operations and ordered
//! comparisons. That is what makes the results bit-identical across paths; the order of the
//! additions that combine lanes is fixed by the caller, never by the lane width.
//!
//! Why this wrapper and not `pulp`'s portable `Simd` trait alone: the kernel needs indexed gathers
//! and a masked scatter, which the portable trait does not offer. The x86 implementations use
//! `pulp`'s feature tokens ([`pulp::x86::V3`], [`pulp::x86::V4`]): runtime detection, the
//! `#[target_feature]` trampoline ([`pulp::x86::V3::vectorize`]) and safe wrappers of the arithmetic
//! intrinsics. Only the memory operations need `unsafe`; each states its bounds argument.

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::*;

/// Lanes of `f64` with the operations of the force pass. Masks have one lane per value lane;
/// [`Lanes::bits`] turns one into an integer with bit `l` for lane `l`.
pub(crate) trait Lanes: Copy {
    /// Lanes per vector (1, 4 or 8).
    const W: usize;
    /// `W` values.
    type V: Copy;
    /// `W` booleans.
    type M: Copy;
    /// `8 / W` vectors: one value per ball of a chunk.
    type Rows: Copy + core::ops::Index<usize, Output = Self::V> + core::ops::IndexMut<usize>;
    /// Every row `v`.
    fn rows(self, v: Self::V) -> Self::Rows;
    /// Every lane `x`.
    fn splat(self, x: f64) -> Self::V;
    /// `s[0..W]`.
    fn load(self, s: &[f64]) -> Self::V;
    /// `s[0..W] = v`.
    fn store(self, s: &mut [f64], v: Self::V);
    /// `s[at..at + W]`, unchecked.
    ///
    /// # Safety
    /// `at + W ≤ s.len()`.
    #[inline(always)]
    unsafe fn load_at(self, s: &[f64], at: usize) -> Self::V {
        debug_assert!(at + Self::W <= s.len());
        // SAFETY: the caller guarantees the range is in bounds.
        self.load(unsafe { s.get_unchecked(at..at + Self::W) })
    }
    /// `s[at..at + W] = v`, unchecked.
    ///
    /// # Safety
    /// `at + W ≤ s.len()`.
    #[inline(always)]
    unsafe fn store_at(self, s: &mut [f64], at: usize, v: Self::V) {
        debug_assert!(at + Self::W <= s.len());
        // SAFETY: the caller guarantees the range is in bounds.
        self.store(unsafe { s.get_unchecked_mut(at..at + Self::W) }, v)
    }
    /// `W` indices, loaded once for several gathers.
    type Idx: Copy;
    /// `idx[0..W]`.
    ///
    /// # Safety
    /// `idx.len() ≥ W`.
    unsafe fn indices(self, idx: &[u32]) -> Self::Idx;
    /// Lane `l` = `s[i[l]]`.
    ///
    /// # Safety
    /// `i[l] < s.len()` for every `l < W`.
    unsafe fn gather_at(self, s: &[f64], i: Self::Idx) -> Self::V;
    /// Field `f` of record `i[l]` in lane `l` of vector `f`: four fields of records of four
    /// (the law parameters of lanes with different laws).
    ///
    /// # Safety
    /// `i[l] < rows.len()` for every `l < W`.
    unsafe fn gather4(self, rows: &[[f64; 4]], i: Self::Idx) -> [Self::V; 4];
    /// `s[i[l]] += v[l]` for the lanes set in `bits`, in lane order (when `distinct`, the set
    /// lanes' indices are pairwise different and any order gives the same result).
    ///
    /// # Safety
    /// `i[l] < s.len()` for every lane set in `bits`.
    unsafe fn scatter_add(self, s: &mut [f64], i: Self::Idx, bits: u32, v: Self::V, distinct: bool);
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a − b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a · b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a / b`.
    fn div(self, a: Self::V, b: Self::V) -> Self::V;
    /// `√a`.
    fn sqrt(self, a: Self::V) -> Self::V;
    /// `max(a, b)` (either operand when one is NaN: used only where a NaN is an error anyway).
    fn max(self, a: Self::V, b: Self::V) -> Self::V;
    /// `−a` (the sign bit flipped, as Rust's unary minus).
    fn neg(self, a: Self::V) -> Self::V;
    /// `|a|` (the sign bit cleared, as [`f64::abs`]).
    fn abs(self, a: Self::V) -> Self::V;
    /// The magnitude of `mag` with the sign of `sign` (as [`f64::copysign`]).
    fn copysign(self, mag: Self::V, sign: Self::V) -> Self::V;
    /// `a > b` (false when either is NaN).
    fn gt(self, a: Self::V, b: Self::V) -> Self::M;
    /// `a < b` (false when either is NaN).
    fn lt(self, a: Self::V, b: Self::V) -> Self::M;
    /// `¬(a > b)` (true when either is NaN).
    fn ngt(self, a: Self::V, b: Self::V) -> Self::M;
    /// `a ∧ b`.
    fn and(self, a: Self::M, b: Self::M) -> Self::M;
    /// `a ∨ b`.
    fn or(self, a: Self::M, b: Self::M) -> Self::M;
    /// `¬a ∧ b`.
    fn andnot(self, a: Self::M, b: Self::M) -> Self::M;
    /// Lane-wise `if m { a } else { b }`.
    fn select(self, m: Self::M, a: Self::V, b: Self::V) -> Self::V;
    /// Bit `l` set when lane `l` is true.
    fn bits(self, m: Self::M) -> u32;
    /// The mask whose lane `l` is bit `l` of `bits`.
    fn mask(self, bits: u32) -> Self::M;
    /// The lanes, in lane order (entries past `W` are zero).
    fn unpack(self, v: Self::V) -> [f64; 8];
    /// A vector from its lanes (entries past `W` ignored).
    #[allow(dead_code)] // the force pass only unpacks; the tests of the lanes pack
    fn pack(self, a: &[f64; 8]) -> Self::V;
    /// Run `job` out of line, compiled with this path's target features: a rarely taken path kept
    /// out of the hot loop's registers.
    fn outline<J: pulp::NullaryFnOnce>(self, job: J) -> J::Output;
}

/// One lane of plain `f64` (the portable path).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Scalar;

impl Lanes for Scalar {
    const W: usize = 1;
    type V = f64;
    type M = bool;
    type Rows = [f64; 8];
    #[inline(always)]
    fn rows(self, v: f64) -> [f64; 8] {
        [v; 8]
    }
    #[inline(always)]
    fn splat(self, x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn load(self, s: &[f64]) -> f64 {
        s[0]
    }
    #[inline(always)]
    fn store(self, s: &mut [f64], v: f64) {
        s[0] = v;
    }
    type Idx = usize;
    #[inline(always)]
    unsafe fn indices(self, idx: &[u32]) -> usize {
        // SAFETY: the caller guarantees `idx.len() ≥ 1`.
        unsafe { *idx.get_unchecked(0) as usize }
    }
    #[inline(always)]
    unsafe fn gather_at(self, s: &[f64], i: usize) -> f64 {
        // SAFETY: the caller guarantees `i < s.len()`.
        unsafe { *s.get_unchecked(i) }
    }
    #[inline(always)]
    unsafe fn scatter_add(self, s: &mut [f64], i: usize, bits: u32, v: f64, distinct: bool) {
        let _ = distinct;
        if bits & 1 != 0 {
            // SAFETY: the caller guarantees `i < s.len()` when the lane is set.
            unsafe { *s.get_unchecked_mut(i) += v };
        }
    }
    #[inline(always)]
    unsafe fn gather4(self, rows: &[[f64; 4]], i: usize) -> [f64; 4] {
        // SAFETY: the caller guarantees `i < rows.len()`.
        unsafe { *rows.get_unchecked(i) }
    }
    #[inline(always)]
    fn add(self, a: f64, b: f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn sub(self, a: f64, b: f64) -> f64 {
        a - b
    }
    #[inline(always)]
    fn mul(self, a: f64, b: f64) -> f64 {
        a * b
    }
    #[inline(always)]
    fn div(self, a: f64, b: f64) -> f64 {
        a / b
    }
    #[inline(always)]
    fn sqrt(self, a: f64) -> f64 {
        a.sqrt()
    }
    #[inline(always)]
    fn max(self, a: f64, b: f64) -> f64 {
        a.max(b)
    }
    #[inline(always)]
    fn neg(self, a: f64) -> f64 {
        -a
    }
    #[inline(always)]
    fn abs(self, a: f64) -> f64 {
        a.abs()
    }
    #[inline(always)]
    fn copysign(self, mag: f64, sign: f64) -> f64 {
        mag.copysign(sign)
    }
    #[inline(always)]
    fn gt(self, a: f64, b: f64) -> bool {
        a > b
    }
    #[inline(always)]
    fn lt(self, a: f64, b: f64) -> bool {
        a < b
    }
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // the NaN case is the point
    fn ngt(self, a: f64, b: f64) -> bool {
        !(a > b)
    }
    #[inline(always)]
    fn and(self, a: bool, b: bool) -> bool {
        a & b
    }
    #[inline(always)]
    fn or(self, a: bool, b: bool) -> bool {
        a | b
    }
    #[inline(always)]
    fn andnot(self, a: bool, b: bool) -> bool {
        !a & b
    }
    #[inline(always)]
    fn select(self, m: bool, a: f64, b: f64) -> f64 {
        if m { a } else { b }
    }
    #[inline(always)]
    fn bits(self, m: bool) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn mask(self, bits: u32) -> bool {
        bits & 1 != 0
    }
    #[inline(always)]
    fn unpack(self, v: f64) -> [f64; 8] {
        let mut a = [0.0; 8];
        a[0] = v;
        a
    }
    #[inline(always)]
    fn pack(self, a: &[f64; 8]) -> f64 {
        a[0]
    }
    #[inline(always)]
    fn outline<J: pulp::NullaryFnOnce>(self, job: J) -> J::Output {
        #[inline(never)]
        #[cold]
        fn imp<J: pulp::NullaryFnOnce>(job: J) -> J::Output {
            job.call()
        }
        imp(job)
    }
}

/// Four lanes of AVX2 (`pulp`'s x86-64-v3 token: AVX, AVX2, FMA present — FMA is never used).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(pub pulp::x86::V3);

#[cfg(target_arch = "x86_64")]
impl Lanes for Avx2 {
    const W: usize = 4;
    type V = __m256d;
    type M = __m256d;
    type Rows = [__m256d; 2];
    #[inline(always)]
    fn rows(self, v: __m256d) -> [__m256d; 2] {
        [v; 2]
    }
    #[inline(always)]
    fn splat(self, x: f64) -> __m256d {
        self.0.avx._mm256_set1_pd(x)
    }
    #[inline(always)]
    fn load(self, s: &[f64]) -> __m256d {
        let s = &s[..4];
        // SAFETY: `s` has four elements.
        unsafe { self.0.avx._mm256_loadu_pd(s.as_ptr()) }
    }
    #[inline(always)]
    fn store(self, s: &mut [f64], v: __m256d) {
        let s = &mut s[..4];
        // SAFETY: `s` has four elements.
        unsafe { self.0.avx._mm256_storeu_pd(s.as_mut_ptr(), v) }
    }
    /// Four indices in general registers: on Zen 3 `vgatherdpd` costs about 9 cycles per vector
    /// (microcoded), four scalar loads and an insert about 4 (docs/performance.md).
    type Idx = [usize; 4];
    #[inline(always)]
    unsafe fn indices(self, idx: &[u32]) -> [usize; 4] {
        // SAFETY: the caller guarantees four indices.
        unsafe {
            [
                *idx.get_unchecked(0) as usize,
                *idx.get_unchecked(1) as usize,
                *idx.get_unchecked(2) as usize,
                *idx.get_unchecked(3) as usize,
            ]
        }
    }
    #[inline(always)]
    unsafe fn gather_at(self, s: &[f64], i: [usize; 4]) -> __m256d {
        let (sse2, avx) = (self.0.sse2, self.0.avx);
        let p = s.as_ptr();
        // SAFETY: the caller guarantees every index is in bounds of `s`.
        unsafe {
            let lo = sse2._mm_loadh_pd(sse2._mm_load_sd(p.add(i[0])), p.add(i[1]));
            let hi = sse2._mm_loadh_pd(sse2._mm_load_sd(p.add(i[2])), p.add(i[3]));
            avx._mm256_insertf128_pd::<1>(avx._mm256_castpd128_pd256(lo), hi)
        }
    }
    /// Lane by lane in lane order, the lanes taken from the register (not through memory).
    #[inline(always)]
    unsafe fn scatter_add(self, s: &mut [f64], i: [usize; 4], bits: u32, v: __m256d, distinct: bool) {
        let _ = distinct;
        let (sse2, avx) = (self.0.sse2, self.0.avx);
        let (lo, hi) = (avx._mm256_castpd256_pd128(v), avx._mm256_extractf128_pd::<1>(v));
        let lanes = [
            sse2._mm_cvtsd_f64(lo),
            sse2._mm_cvtsd_f64(sse2._mm_unpackhi_pd(lo, lo)),
            sse2._mm_cvtsd_f64(hi),
            sse2._mm_cvtsd_f64(sse2._mm_unpackhi_pd(hi, hi)),
        ];
        for (l, &value) in lanes.iter().enumerate() {
            if bits >> l & 1 != 0 {
                // SAFETY: the caller guarantees `i[l] < s.len()` for set lanes.
                unsafe { *s.get_unchecked_mut(i[l]) += value };
            }
        }
    }
    #[inline(always)]
    unsafe fn gather4(self, rows: &[[f64; 4]], i: [usize; 4]) -> [__m256d; 4] {
        let avx = self.0.avx;
        let p = rows.as_ptr() as *const f64;
        // SAFETY: the caller guarantees every index is in bounds of `rows`; a record is 4 f64.
        let (r0, r1, r2, r3) = unsafe {
            (
                avx._mm256_loadu_pd(p.add(4 * i[0])),
                avx._mm256_loadu_pd(p.add(4 * i[1])),
                avx._mm256_loadu_pd(p.add(4 * i[2])),
                avx._mm256_loadu_pd(p.add(4 * i[3])),
            )
        };
        // the 4×4 transpose: records in lanes → fields in lanes
        let (t0, t1) = (avx._mm256_unpacklo_pd(r0, r1), avx._mm256_unpackhi_pd(r0, r1));
        let (t2, t3) = (avx._mm256_unpacklo_pd(r2, r3), avx._mm256_unpackhi_pd(r2, r3));
        [
            avx._mm256_permute2f128_pd::<0x20>(t0, t2),
            avx._mm256_permute2f128_pd::<0x20>(t1, t3),
            avx._mm256_permute2f128_pd::<0x31>(t0, t2),
            avx._mm256_permute2f128_pd::<0x31>(t1, t3),
        ]
    }
    #[inline(always)]
    fn add(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_add_pd(a, b)
    }
    #[inline(always)]
    fn sub(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_sub_pd(a, b)
    }
    #[inline(always)]
    fn mul(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_mul_pd(a, b)
    }
    #[inline(always)]
    fn div(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_div_pd(a, b)
    }
    #[inline(always)]
    fn sqrt(self, a: __m256d) -> __m256d {
        self.0.avx._mm256_sqrt_pd(a)
    }
    #[inline(always)]
    fn max(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_max_pd(a, b)
    }
    #[inline(always)]
    fn neg(self, a: __m256d) -> __m256d {
        self.0.avx._mm256_xor_pd(a, self.splat(-0.0))
    }
    #[inline(always)]
    fn abs(self, a: __m256d) -> __m256d {
        self.0.avx._mm256_andnot_pd(self.splat(-0.0), a)
    }
    #[inline(always)]
    fn copysign(self, mag: __m256d, sign: __m256d) -> __m256d {
        let s = self.splat(-0.0);
        self.0.avx._mm256_or_pd(self.0.avx._mm256_andnot_pd(s, mag), self.0.avx._mm256_and_pd(s, sign))
    }
    #[inline(always)]
    fn gt(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_GT_OQ>(a, b)
    }
    #[inline(always)]
    fn lt(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_LT_OQ>(a, b)
    }
    #[inline(always)]
    fn ngt(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_cmp_pd::<_CMP_NGT_UQ>(a, b)
    }
    #[inline(always)]
    fn and(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_and_pd(a, b)
    }
    #[inline(always)]
    fn or(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_or_pd(a, b)
    }
    #[inline(always)]
    fn andnot(self, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_andnot_pd(a, b)
    }
    #[inline(always)]
    fn select(self, m: __m256d, a: __m256d, b: __m256d) -> __m256d {
        self.0.avx._mm256_blendv_pd(b, a, m)
    }
    #[inline(always)]
    fn bits(self, m: __m256d) -> u32 {
        self.0.avx._mm256_movemask_pd(m) as u32
    }
    #[inline(always)]
    fn mask(self, bits: u32) -> __m256d {
        let lane = self.0.avx._mm256_setr_epi64x(1, 2, 4, 8);
        let b = self.0.avx._mm256_set1_epi64x(bits as i64);
        let m = self.0.avx2._mm256_cmpeq_epi64(self.0.avx2._mm256_and_si256(b, lane), lane);
        self.0.avx._mm256_castsi256_pd(m)
    }
    #[inline(always)]
    fn unpack(self, v: __m256d) -> [f64; 8] {
        let mut a = [0.0; 8];
        self.store(&mut a[..4], v);
        a
    }
    #[inline(always)]
    fn pack(self, a: &[f64; 8]) -> __m256d {
        self.load(&a[..4])
    }
    #[inline(always)]
    fn outline<J: pulp::NullaryFnOnce>(self, job: J) -> J::Output {
        /// # Safety
        /// The CPU has `pulp::x86::V3`'s features.
        #[target_feature(enable = "sse,sse2,fxsr,sse3,ssse3,sse4.1,sse4.2,popcnt,avx,avx2,bmi1,bmi2,fma,lzcnt")]
        #[inline(never)]
        #[cold]
        unsafe fn imp<J: pulp::NullaryFnOnce>(job: J) -> J::Output {
            job.call()
        }
        // SAFETY: the token `self.0` exists only on a CPU with the V3 features.
        unsafe { imp(job) }
    }
}

/// Eight lanes of AVX-512 (`pulp`'s x86-64-v4 token: F, BW, CD, DQ, VL).
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx512(pub pulp::x86::V4);

#[cfg(target_arch = "x86_64")]
impl Lanes for Avx512 {
    const W: usize = 8;
    type V = __m512d;
    type M = __mmask8;
    type Rows = [__m512d; 1];
    #[inline(always)]
    fn rows(self, v: __m512d) -> [__m512d; 1] {
        [v]
    }
    #[inline(always)]
    fn splat(self, x: f64) -> __m512d {
        self.0.avx512f._mm512_set1_pd(x)
    }
    #[inline(always)]
    fn load(self, s: &[f64]) -> __m512d {
        let s = &s[..8];
        // SAFETY: `s` has eight elements.
        unsafe { self.0.avx512f._mm512_loadu_pd(s.as_ptr()) }
    }
    #[inline(always)]
    fn store(self, s: &mut [f64], v: __m512d) {
        let s = &mut s[..8];
        // SAFETY: `s` has eight elements.
        unsafe { self.0.avx512f._mm512_storeu_pd(s.as_mut_ptr(), v) }
    }
    type Idx = __m256i;
    #[inline(always)]
    unsafe fn indices(self, idx: &[u32]) -> __m256i {
        // SAFETY: the caller guarantees eight indices.
        unsafe { self.0.avx._mm256_loadu_si256(idx.as_ptr() as *const __m256i) }
    }
    #[inline(always)]
    unsafe fn gather_at(self, s: &[f64], i: __m256i) -> __m512d {
        // SAFETY: the caller guarantees eight indices, each in bounds of `s`.
        unsafe { self.0.avx512f._mm512_i32gather_pd::<8>(i, s.as_ptr()) }
    }
    #[inline(always)]
    unsafe fn gather4(self, rows: &[[f64; 4]], i: __m256i) -> [__m512d; 4] {
        // record k's field f is element 4k + f
        let i4 = self.0.avx2._mm256_slli_epi32::<2>(i);
        let p = rows.as_ptr() as *const f64;
        let f = self.0.avx512f;
        // SAFETY: the caller guarantees every index is in bounds of `rows`, so 4k + f < 4·len.
        unsafe {
            [
                f._mm512_i32gather_pd::<8>(i4, p),
                f._mm512_i32gather_pd::<8>(i4, p.add(1)),
                f._mm512_i32gather_pd::<8>(i4, p.add(2)),
                f._mm512_i32gather_pd::<8>(i4, p.add(3)),
            ]
        }
    }
    #[inline(always)]
    unsafe fn scatter_add(self, s: &mut [f64], i: __m256i, bits: u32, v: __m512d, distinct: bool) {
        if !distinct {
            let a = self.unpack(v);
            let mut idx = [0u32; 8];
            // SAFETY: `idx` has eight u32.
            unsafe { self.0.avx._mm256_storeu_si256(idx.as_mut_ptr() as *mut __m256i, i) };
            for (l, &value) in a.iter().enumerate() {
                if bits >> l & 1 != 0 {
                    // SAFETY: the caller guarantees `i[l] < s.len()` for set lanes.
                    unsafe { *s.get_unchecked_mut(idx[l] as usize) += value };
                }
            }
            return;
        }
        // SAFETY: the set lanes' indices are in bounds and pairwise distinct, so the
        // gather–add–scatter of those lanes equals the lane-by-lane update.
        unsafe {
            let k = bits as __mmask8;
            let old = self.0.avx512f._mm512_mask_i32gather_pd::<8>(self.splat(0.0), k, i, s.as_ptr());
            let new = self.add(old, v);
            self.0.avx512f._mm512_mask_i32scatter_pd::<8>(s.as_mut_ptr(), k, i, new);
        }
    }
    #[inline(always)]
    fn add(self, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_add_pd(a, b)
    }
    #[inline(always)]
    fn sub(self, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_sub_pd(a, b)
    }
    #[inline(always)]
    fn mul(self, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_mul_pd(a, b)
    }
    #[inline(always)]
    fn div(self, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_div_pd(a, b)
    }
    #[inline(always)]
    fn sqrt(self, a: __m512d) -> __m512d {
        self.0.avx512f._mm512_sqrt_pd(a)
    }
    #[inline(always)]
    fn max(self, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_max_pd(a, b)
    }
    #[inline(always)]
    fn neg(self, a: __m512d) -> __m512d {
        self.0.avx512dq._mm512_xor_pd(a, self.splat(-0.0))
    }
    #[inline(always)]
    fn abs(self, a: __m512d) -> __m512d {
        self.0.avx512f._mm512_abs_pd(a)
    }
    #[inline(always)]
    fn copysign(self, mag: __m512d, sign: __m512d) -> __m512d {
        let s = self.splat(-0.0);
        self.0.avx512dq._mm512_or_pd(self.0.avx512dq._mm512_andnot_pd(s, mag), self.0.avx512dq._mm512_and_pd(s, sign))
    }
    #[inline(always)]
    fn gt(self, a: __m512d, b: __m512d) -> __mmask8 {
        self.0.avx512f._mm512_cmp_pd_mask::<_CMP_GT_OQ>(a, b)
    }
    #[inline(always)]
    fn lt(self, a: __m512d, b: __m512d) -> __mmask8 {
        self.0.avx512f._mm512_cmp_pd_mask::<_CMP_LT_OQ>(a, b)
    }
    #[inline(always)]
    fn ngt(self, a: __m512d, b: __m512d) -> __mmask8 {
        self.0.avx512f._mm512_cmp_pd_mask::<_CMP_NGT_UQ>(a, b)
    }
    #[inline(always)]
    fn and(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        a & b
    }
    #[inline(always)]
    fn or(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        a | b
    }
    #[inline(always)]
    fn andnot(self, a: __mmask8, b: __mmask8) -> __mmask8 {
        !a & b
    }
    #[inline(always)]
    fn select(self, m: __mmask8, a: __m512d, b: __m512d) -> __m512d {
        self.0.avx512f._mm512_mask_blend_pd(m, b, a)
    }
    #[inline(always)]
    fn bits(self, m: __mmask8) -> u32 {
        m as u32
    }
    #[inline(always)]
    fn mask(self, bits: u32) -> __mmask8 {
        bits as __mmask8
    }
    #[inline(always)]
    fn unpack(self, v: __m512d) -> [f64; 8] {
        let mut a = [0.0; 8];
        self.store(&mut a, v);
        a
    }
    #[inline(always)]
    fn pack(self, a: &[f64; 8]) -> __m512d {
        self.load(a)
    }
    #[inline(always)]
    fn outline<J: pulp::NullaryFnOnce>(self, job: J) -> J::Output {
        // the job runs inline: `pulp`'s V4 feature set in a `#[target_feature]` list of our own
        // would have to follow pulp's; AVX-512 cores have the registers for the general path
        job.call()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every operation of every available path against the scalar one on awkward values
    /// (signed zeros, infinities, NaN, subnormals): the same bits lane by lane.
    fn same_bits_as_scalar<L: Lanes>(l: L) {
        let vals = [
            0.0,
            -0.0,
            1.0,
            -1.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
            -2.2250738585072014e-308,
            1e300,
            3.0,
            0.1,
            -7.25,
            2.0f64.sqrt(),
            1e-3,
            -0.0,
        ];
        let s = Scalar;
        let pick = |off: usize| {
            let mut a = [0.0; 8];
            for (k, x) in a.iter_mut().enumerate().take(L::W) {
                *x = vals[(off + 3 * k) % vals.len()];
            }
            a
        };
        for off in 0..vals.len() {
            let (a, b) = (pick(off), pick(off + 5));
            let (va, vb) = (l.pack(&a), l.pack(&b));
            let m = l.gt(va, vb);
            let results = [
                l.unpack(l.add(va, vb)),
                l.unpack(l.sub(va, vb)),
                l.unpack(l.mul(va, vb)),
                l.unpack(l.div(va, vb)),
                l.unpack(l.sqrt(va)),
                l.unpack(l.neg(va)),
                l.unpack(l.abs(va)),
                l.unpack(l.copysign(va, vb)),
                l.unpack(l.select(m, va, vb)),
                l.unpack(l.select(l.lt(va, vb), va, vb)),
            ];
            for k in 0..L::W {
                let (x, y) = (a[k], b[k]);
                let want = [
                    s.add(x, y),
                    s.sub(x, y),
                    s.mul(x, y),
                    s.div(x, y),
                    s.sqrt(x),
                    s.neg(x),
                    s.abs(x),
                    s.copysign(x, y),
                    s.select(x > y, x, y),
                    s.select(x < y, x, y),
                ];
                for (op, (r, w)) in results.iter().zip(want).enumerate() {
                    assert_eq!(r[k].to_bits(), w.to_bits(), "op {op} lane {k}: {x:e}, {y:e}");
                }
                assert_eq!(l.bits(m) >> k & 1 != 0, x > y);
                let not_greater = x.partial_cmp(&y) != Some(std::cmp::Ordering::Greater);
                assert_eq!(l.bits(l.ngt(va, vb)) >> k & 1 != 0, not_greater, "ngt lane {k}: {x:e}, {y:e}");
            }
            let bits = 0b1011_0110u32 & ((1 << L::W) - 1);
            assert_eq!(l.bits(l.mask(bits)), bits);
        }
    }

    #[test]
    fn scalar_lanes_are_plain_f64() {
        same_bits_as_scalar(Scalar);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_match_scalar() {
        if let Some(v3) = pulp::x86::V3::try_new() {
            v3.vectorize(|| same_bits_as_scalar(Avx2(v3)));
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_lanes_match_scalar() {
        if let Some(v4) = pulp::x86::V4::try_new() {
            v4.vectorize(|| same_bits_as_scalar(Avx512(v4)));
        }
    }

    /// Gathers read, and the masked scatter updates, exactly the indexed elements.
    fn gather_and_scatter<L: Lanes>(l: L) {
        let src: Vec<f64> = (0..20).map(|k| k as f64 * 1.5).collect();
        let idx = [3u32, 17, 0, 9, 11, 4, 19, 6];
        let bits = 0b1101_1011u32 & ((1 << L::W) - 1);
        let mut dst = vec![0.0; 20];
        // SAFETY: eight indices, all < 20.
        let g = l.unpack(unsafe { l.gather_at(&src, l.indices(&idx)) });
        unsafe { l.scatter_add(&mut dst, l.indices(&idx), bits, l.pack(&g), true) };
        for k in 0..L::W {
            let i = idx[k] as usize;
            assert_eq!(g[k], src[i]);
            assert_eq!(dst[i], if bits >> k & 1 != 0 { src[i] } else { 0.0 });
        }
    }

    /// `gather4` transposes records into fields, lane by lane.
    fn gather4_transposes<L: Lanes>(l: L) {
        let rows: Vec<[f64; 4]> = (0..20).map(|k| [k as f64, 100.0 + k as f64, -(k as f64), 0.5 * k as f64]).collect();
        let idx = [3u32, 17, 0, 9, 11, 4, 19, 6];
        // SAFETY: eight indices, all < 20.
        let got = unsafe { l.gather4(&rows, l.indices(&idx)) }.map(|v| l.unpack(v));
        for (f, field) in got.iter().enumerate() {
            for (q, &i) in idx.iter().enumerate().take(L::W) {
                assert_eq!(field[q].to_bits(), rows[i as usize][f].to_bits(), "field {f} lane {q}");
            }
        }
    }

    #[test]
    fn gather4_gives_each_lane_its_record() {
        gather4_transposes(Scalar);
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            v3.vectorize(|| gather4_transposes(Avx2(v3)));
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v4) = pulp::x86::V4::try_new() {
            v4.vectorize(|| gather4_transposes(Avx512(v4)));
        }
    }

    #[test]
    fn gathers_and_scatters_follow_the_indices() {
        gather_and_scatter(Scalar);
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            v3.vectorize(|| gather_and_scatter(Avx2(v3)));
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v4) = pulp::x86::V4::try_new() {
            v4.vectorize(|| gather_and_scatter(Avx512(v4)));
        }
    }
}
