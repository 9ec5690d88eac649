//! Transcendental functions that give the same bits on every machine.
//!
//! `f64::sin`, `cos`, `atan2`, `powf`, `ln`, … call the platform's C maths library (glibc, musl,
//! Apple's libm, the MSVC runtime), and those differ in the last bit for some arguments: a result
//! that goes through them is reproducible only on the same platform. Every function here is the
//! pure-Rust port of musl's (FreeBSD msun) implementation in the [`libm`] crate, which uses only
//! IEEE-754 `+ − × ÷` and `sqrt` (correctly rounded everywhere), so it returns the same bits on
//! any machine with binary64 arithmetic (every Rust tier-1 target; not the x87-only `i586`
//! targets). Use these wherever a transcendental function enters a state, a digest or a pinned
//! output. (`sqrt`, `abs`, `floor`, `ceil`, `round`, `mul_add` and `to_radians` are exact or
//! correctly rounded by IEEE-754 and need no replacement.)

/// `sin x`.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// `cos x`.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)`, the same bits as [`sin`] and [`cos`] called apart.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `tan x`.
#[inline]
pub fn tan(x: f64) -> f64 {
    libm::tan(x)
}

/// `asin x`, radians in `[−π/2, π/2]`.
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// `atan2(y, x)`, radians in `[−π, π]`.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

/// `exp x`.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// Base-10 logarithm.
#[inline]
pub fn log10(x: f64) -> f64 {
    libm::log10(x)
}

/// Base-2 logarithm.
#[inline]
pub fn log2(x: f64) -> f64 {
    libm::log2(x)
}

/// `x^y` for a real exponent.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// `√(x² + y²)` without undue overflow or underflow.
#[inline]
pub fn hypot(x: f64, y: f64) -> f64 {
    libm::hypot(x, y)
}

/// `x^n` for an integer exponent by binary powering, in a fixed order of multiplications (the
/// algorithm of LLVM's `__powidf2`, which `f64::powi` may or may not call: its rounding sequence
/// is unspecified). `x^0 = 1`; a negative `n` gives `1 / x^|n|`.
pub fn powi(x: f64, n: i32) -> f64 {
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut r = 1.0;
    loop {
        if e & 1 == 1 {
            r *= base;
        }
        e >>= 1;
        if e == 0 {
            break;
        }
        base *= base;
    }
    if n < 0 { 1.0 / r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bit patterns of musl's results, checked against values known to full precision: the
    /// functions agree with the exact value to within 1 ulp and are stable to the bit (a change of
    /// implementation would move these digests).
    #[test]
    fn values_match_known_constants() {
        let close = |a: f64, b: f64| (a - b).abs() <= 2.0 * f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
        assert!(close(sin(1.0), 0.841_470_984_807_896_5));
        assert!(close(cos(1.0), 0.540_302_305_868_139_8));
        assert_eq!(sin_cos(0.7), (sin(0.7), cos(0.7)));
        assert!(close(atan2(1.0, 1.0), std::f64::consts::FRAC_PI_4));
        assert!(close(exp(1.0), std::f64::consts::E));
        assert!(close(ln(std::f64::consts::E), 1.0));
        assert!(close(log10(1e-12), -12.0));
        assert!(close(powf(2.0, 0.5), std::f64::consts::SQRT_2));
        assert!(close(hypot(3e200, 4e200), 5e200));
        assert!(close(tan(std::f64::consts::FRAC_PI_4), 1.0));
        assert!(close(log2(8.0), 3.0));
    }

    #[test]
    fn powi_is_exact_where_it_can_be_and_handles_signs() {
        assert_eq!(powi(3.0, 0), 1.0);
        assert_eq!(powi(3.0, 5), 243.0);
        assert_eq!(powi(2.0, -3), 0.125);
        assert_eq!(powi(-2.0, 3), -8.0);
        assert_eq!(powi(2.0, i32::MIN), 0.0);
        // the fixed multiplication order: x⁴ = (x²)², x⁵ = x·(x²)², x³ = x·x²
        let x = 1.036_311_2_f64;
        assert_eq!(powi(x, 4).to_bits(), ((x * x) * (x * x)).to_bits());
        assert_eq!(powi(x, 5).to_bits(), (x * ((x * x) * (x * x))).to_bits());
        assert_eq!(powi(x, 3).to_bits(), (x * (x * x)).to_bits());
    }

    /// A digest of many arguments, pinned: the same bits on every IEEE-754 machine. (A change of
    /// the `libm` crate's algorithms would show here first; review, then update the constant.)
    #[test]
    fn digest_of_a_sweep_is_pinned() {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |v: f64| {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for k in 0..2000 {
            let x = -40.0 + 0.04 * k as f64;
            let (s, c) = sin_cos(x);
            eat(s);
            eat(c);
            eat(atan2(x, 1.0 + 0.5 * x));
            eat(powf(1.0 + 0.001 * k as f64, -2.0 + 0.01 * x));
            eat(log10(1e-3 + 0.01 * k as f64));
        }
        assert_eq!(format!("{h:016x}"), PINNED_SWEEP);
    }

    const PINNED_SWEEP: &str = "16ac1563dece4113";

    /// How often the platform's libm differs from these functions (prints counts out of 200,000
    /// arguments; run with `cargo test --release --lib portable -- --ignored --nocapture`).
    #[test]
    #[ignore]
    fn print_differences_from_the_platform_libm() {
        let mut d = [0u32; 5];
        for k in 0..200000 {
            let x = -40.0 + 0.0004 * k as f64;
            d[0] += (sin(x) != x.sin()) as u32;
            d[1] += (cos(x) != x.cos()) as u32;
            d[2] += (atan2(x, 1.0 + 0.5 * x) != x.atan2(1.0 + 0.5 * x)) as u32;
            d[3] += (powf(1.0 + 0.00001 * k as f64, -2.0 + 0.01 * x)
                != (1.0 + 0.00001 * k as f64).powf(-2.0 + 0.01 * x)) as u32;
            d[4] += (log10(1e-3 + 0.0001 * k as f64) != (1e-3 + 0.0001 * k as f64).log10()) as u32;
        }
        println!("differ of 200000: sin cos atan2 powf log10 = {d:?}");
    }
}
