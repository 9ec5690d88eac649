/* Machine ceilings for the DEM kernel's roofline (issue 18.4), one core, run by scripts/roofline.sh.
 *
 * Prints, each the best of REPEATS passes of a few ms timed in this thread's CPU time
 * (CLOCK_THREAD_CPUTIME_ID: on a shared machine a pass is only ever slowed down, by a descheduling
 * that CPU time misses or by a neighbour's cache and memory traffic that it does not):
 *   clock_ghz        a chain of dependent 64-bit integer adds (1 cycle each on x86-64 cores):
 *                    the core's clock while this program runs
 *   peak_avx2_gflops independent AVX2 (4 × f64) multiplies and adds, half each, no FMA (the
 *                    kernel multiplies and adds separately: its results must be the same bits on
 *                    every path), 6 + 6 chains so the 3-cycle latency never binds: the ceiling of
 *                    the kernel's arithmetic on the 4-lane path
 *   peak_scalar_gflops the same in scalar f64 (the scalar path's ceiling)
 *   sqrt_div_avx2_per_ns  independent AVX2 sqrt + div pairs (4 lanes each) per ns: each contact
 *                    of the kernel takes one sqrt and one div (its normal); they share one
 *                    divider unit on most cores
 *   triad_gbs_<size> STREAM triad a[k] = b[k] + s·c[k] over three arrays of <size> in total,
 *                    counting 32 bytes per element (the write-allocate read of a included), as
 *                    `hcpdem bench-dem` counts it
 *
 * Build: gcc -O2 -mavx2 -mno-fma -ffp-contract=off roofline.c -o roofline
 */
#include <immintrin.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define REPEATS 21

static double now_s(void) {
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static double clock_ghz(void) {
    const long n = 20000000;
    double best = 1e30;
    for (int r = 0; r < REPEATS; r++) {
        uint64_t x = r;
        double t0 = now_s();
        for (long k = 0; k < n; k++) {
            __asm__ volatile("add $1, %0" : "+r"(x));
        }
        double t = now_s() - t0;
        __asm__ volatile("" ::"r"(x));
        if (t < best) best = t;
    }
    return n / best / 1e9;
}

static double peak_avx2(void) {
    const long n = 5000000;
    double best = 1e30;
    for (int r = 0; r < REPEATS; r++) {
        __m256d a0 = _mm256_set1_pd(1.0), a1 = a0, a2 = a0, a3 = a0, a4 = a0, a5 = a0;
        __m256d m0 = _mm256_set1_pd(1.0), m1 = m0, m2 = m0, m3 = m0, m4 = m0, m5 = m0;
        __m256d s = _mm256_set1_pd(1e-9), f = _mm256_set1_pd(1.0 + 1e-12);
        double t0 = now_s();
        for (long k = 0; k < n; k++) {
            a0 = _mm256_add_pd(a0, s); m0 = _mm256_mul_pd(m0, f);
            a1 = _mm256_add_pd(a1, s); m1 = _mm256_mul_pd(m1, f);
            a2 = _mm256_add_pd(a2, s); m2 = _mm256_mul_pd(m2, f);
            a3 = _mm256_add_pd(a3, s); m3 = _mm256_mul_pd(m3, f);
            a4 = _mm256_add_pd(a4, s); m4 = _mm256_mul_pd(m4, f);
            a5 = _mm256_add_pd(a5, s); m5 = _mm256_mul_pd(m5, f);
            __asm__ volatile("" : "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5));
            __asm__ volatile("" : "+x"(m0), "+x"(m1), "+x"(m2), "+x"(m3), "+x"(m4), "+x"(m5));
        }
        double t = now_s() - t0;
        __m256d z = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(a0, a1), _mm256_add_pd(a2, a3)),
                                  _mm256_add_pd(_mm256_add_pd(a4, a5), _mm256_add_pd(m0, m5)));
        z = _mm256_add_pd(z, _mm256_add_pd(_mm256_add_pd(m1, m2), _mm256_add_pd(m3, m4)));
        __asm__ volatile("" ::"x"(z));
        if (t < best) best = t;
    }
    return n * 12.0 * 4.0 / best / 1e9;
}

static double peak_scalar(void) {
    const long n = 5000000;
    double best = 1e30;
    for (int r = 0; r < REPEATS; r++) {
        double a0 = 1, a1 = 1, a2 = 1, a3 = 1, a4 = 1, a5 = 1;
        double m0 = 1, m1 = 1, m2 = 1, m3 = 1, m4 = 1, m5 = 1;
        double s = 1e-9, f = 1.0 + 1e-12;
        double t0 = now_s();
        for (long k = 0; k < n; k++) {
            a0 += s; m0 *= f; a1 += s; m1 *= f; a2 += s; m2 *= f;
            a3 += s; m3 *= f; a4 += s; m4 *= f; a5 += s; m5 *= f;
            __asm__ volatile("" : "+x"(a0), "+x"(a1), "+x"(a2), "+x"(a3), "+x"(a4), "+x"(a5));
            __asm__ volatile("" : "+x"(m0), "+x"(m1), "+x"(m2), "+x"(m3), "+x"(m4), "+x"(m5));
        }
        double t = now_s() - t0;
        double z = a0 + a1 + a2 + a3 + a4 + a5 + m0 + m1 + m2 + m3 + m4 + m5;
        __asm__ volatile("" ::"x"(z));
        if (t < best) best = t;
    }
    return n * 12.0 / best / 1e9;
}

static double sqrt_div_avx2(void) {
    const long n = 1000000;
    double best = 1e30;
    for (int r = 0; r < REPEATS; r++) {
        __m256d q0 = _mm256_set1_pd(2.0), q1 = q0, q2 = q0, q3 = q0;
        __m256d d0 = _mm256_set1_pd(3.0), d1 = d0, d2 = d0, d3 = d0;
        __m256d one = _mm256_set1_pd(1.0);
        double t0 = now_s();
        for (long k = 0; k < n; k++) {
            /* independent of the previous iteration: only throughput counts */
            __m256d x0 = _mm256_sqrt_pd(q0), x1 = _mm256_sqrt_pd(q1), x2 = _mm256_sqrt_pd(q2), x3 = _mm256_sqrt_pd(q3);
            __m256d y0 = _mm256_div_pd(one, d0), y1 = _mm256_div_pd(one, d1), y2 = _mm256_div_pd(one, d2), y3 = _mm256_div_pd(one, d3);
            __asm__ volatile("" ::"x"(x0), "x"(x1), "x"(x2), "x"(x3));
            __asm__ volatile("" ::"x"(y0), "x"(y1), "x"(y2), "x"(y3));
            __asm__ volatile("" : "+x"(q0), "+x"(q1), "+x"(q2), "+x"(q3), "+x"(d0), "+x"(d1), "+x"(d2), "+x"(d3));
        }
        double t = now_s() - t0;
        if (t < best) best = t;
    }
    /* vectors of (sqrt, div) pairs per ns, times 4 lanes: contacts' normals per ns */
    return n * 4.0 * 4.0 / best / 1e9;
}

static double triad(size_t total_bytes) {
    size_t n = total_bytes / 24;
    double *a = aligned_alloc(64, n * 8 + 64), *b = aligned_alloc(64, n * 8 + 64), *c = aligned_alloc(64, n * 8 + 64);
    for (size_t k = 0; k < n; k++) { a[k] = 0; b[k] = 1; c[k] = 2; }
    /* passes of about 20 MB, a few ms each */
    int inner = (int)(2e7 / (double)total_bytes) + 1;
    double best = 1e30;
    for (int r = 0; r < REPEATS; r++) {
        double s = 1.0 + r * 1e-3;
        double t0 = now_s();
        for (int p = 0; p < inner; p++) {
            for (size_t k = 0; k < n; k++) a[k] = b[k] + s * c[k];
            __asm__ volatile("" ::"r"(a) : "memory");
        }
        double t = (now_s() - t0) / inner;
        if (t < best) best = t;
    }
    free(a); free(b); free(c);
    return 32.0 * n / best / 1e9;
}

int main(void) {
    printf("clock_ghz %.3f\n", clock_ghz());
    printf("peak_avx2_gflops %.2f\n", peak_avx2());
    printf("peak_scalar_gflops %.2f\n", peak_scalar());
    printf("sqrt_div_avx2_per_ns %.3f\n", sqrt_div_avx2());
    size_t sizes[] = {384 << 10, 12 << 20, 24 << 20, 96 << 20};
    const char *names[] = {"384KiB", "12MiB", "24MiB", "96MiB"};
    for (int k = 0; k < 4; k++) printf("triad_gbs_%s %.2f\n", names[k], triad(sizes[k]));
    return 0;
}
