//! What a number's decimal text says about its precision: the value, and the largest amount by
//! which the value it was rounded from can differ from it (its *rounding bound*).
//!
//! The rules (the module doc of [`crate::golden`] says why):
//! - A column (or a file's summary) whose every number is written as an integer (`54`, `-3`: digits
//!   only) holds exact integers: bound 0.
//! - A column whose non-integer cells are all plain decimals with the same number of decimals
//!   (`%.3f`: `1234.567`, `0.001`) is rounded at that decimal: bound = half a unit of the last
//!   decimal.
//! - Any other column (exponent form `%e`, `%g`, shortest round-trip forms such as Rust's `{}` or
//!   Python's `repr`) holds as many significant digits as its longest non-integer cell, `d`: a
//!   cell's bound is half a unit in the `d`-th significant digit of its value (or in its own last
//!   digit, for an integer written with more digits). `%g` and the shortest forms drop
//!   trailing zeros (`0.7` for 0.700000000 at 9 digits), so the longest cell, not each cell's own
//!   length, tells the digits. Zero is exact there (a nonzero value is never written as zero in
//!   exponent, `%g` or shortest form).
//!
//! On top of that bound, the conversion of the decimal to the nearest `f64` moves the value by
//! at most half an ulp; [`crate::golden`]'s comparison adds that as a floating-point term.

/// How a number is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Form {
    /// Digits only, no point and no exponent (`54`).
    Integer,
    /// A decimal point and no exponent, with this many decimals (`1.500`: 3).
    Fixed(u32),
    /// With an exponent (`1.5e3`, `2E-7`).
    Exponent,
}

/// A number as written: its value and the decimal positions of its digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Written {
    /// The value (`f64` nearest to the decimal).
    pub value: f64,
    /// Significant digits written (leading zeros excluded, trailing zeros included); 0 for zero.
    pub significant: u32,
    /// Decimal exponent of the leading significant digit (`1.5e3`: 3; `0.07`: −2); 0 for zero.
    pub lead: i32,
    /// Decimal exponent of the last written digit (`1.500`: −3; `1.5e3`: 2; `120`: 0).
    pub last: i32,
    /// How it is written.
    pub form: Form,
}

/// Exponents are clamped to this magnitude (a decimal beyond it is 0 or not finite as an `f64`).
const EXPONENT_CLAMP: i64 = 100_000;

/// `0.5·10^e` as an `f64` (0 below the subnormal range, +inf above `f64::MAX`).
pub(crate) fn half_unit(e: i32) -> f64 {
    format!("5e{}", i64::from(e) - 1).parse().unwrap_or(f64::INFINITY)
}

/// Parse a decimal number as a CSV or summary cell writes it: optional sign, digits with at most
/// one point (at least one digit), optional exponent. `None` for anything else (`inf`, `NaN`,
/// hexadecimal, an empty cell) or a value that is not finite.
pub(crate) fn parse_written(text: &str) -> Option<Written> {
    let s = text.strip_prefix(['+', '-']).unwrap_or(text);
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(k) => (&s[..k], Some(&s[k + 1..])),
        None => (s, None),
    };
    let (int_part, frac_part) = match mantissa.split_once('.') {
        Some((i, f)) => (i, Some(f)),
        None => (mantissa, None),
    };
    let frac = frac_part.unwrap_or("");
    let digits_ok = |d: &str| d.bytes().all(|b| b.is_ascii_digit());
    if int_part.len() + frac.len() == 0 || !digits_ok(int_part) || !digits_ok(frac) {
        return None;
    }
    let exp: i64 = match exponent {
        None => 0,
        Some(e) => {
            let body = e.strip_prefix(['+', '-']).unwrap_or(e);
            if body.is_empty() || !digits_ok(body) {
                return None;
            }
            // saturate: a thousand-digit exponent is still 0 or not finite
            let magnitude = body.bytes().fold(0i64, |acc, b| (acc * 10 + i64::from(b - b'0')).min(EXPONENT_CLAMP));
            if e.starts_with('-') { -magnitude } else { magnitude }
        }
    };
    let value: f64 = text.parse().ok()?;
    if !value.is_finite() {
        return None;
    }
    let clamp = |v: i64| v.clamp(-EXPONENT_CLAMP, EXPONENT_CLAMP) as i32;
    let last = clamp(exp - frac.len() as i64);
    // leading significant digit: the first nonzero digit of int_part then frac
    let all = int_part.bytes().chain(frac.bytes());
    let first_nonzero = all.clone().position(|b| b != b'0');
    let (significant, lead) = match first_nonzero {
        None => (0, 0),
        Some(pos) => {
            let total = int_part.len() + frac.len();
            let significant = (total - pos) as u32;
            // the digit at position `pos` of the concatenated digits has exponent
            // exp + (int_len − 1 − pos)
            (significant, clamp(exp + int_part.len() as i64 - 1 - pos as i64))
        }
    };
    let form = match (exponent, frac_part) {
        (Some(_), _) => Form::Exponent,
        (None, Some(f)) => Form::Fixed(f.len() as u32),
        (None, None) => Form::Integer,
    };
    Some(Written { value, significant, lead, last, form })
}

/// How the cells of one column (or one file's summary numbers) are rounded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Rounding {
    /// Every cell an integer: exact.
    Exact,
    /// `%.Nf`: each cell at its last decimal.
    Fixed,
    /// `d` significant digits (the longest cell's).
    Significant(u32),
}

impl Rounding {
    /// The rule of a column from its cells.
    pub(crate) fn of<'a>(cells: impl Iterator<Item = &'a Written> + Clone) -> Rounding {
        if cells.clone().all(|w| w.form == Form::Integer) {
            return Rounding::Exact;
        }
        let mut decimals = None;
        let fixed = cells.clone().filter(|w| w.form != Form::Integer).all(|w| match (w.form, decimals) {
            (Form::Fixed(n), None) => {
                decimals = Some(n);
                true
            }
            (Form::Fixed(n), Some(m)) => n == m,
            _ => false,
        });
        if fixed {
            return Rounding::Fixed;
        }
        // an integer's digits say nothing of the writer's precision (hcpdem writes integral
        // values in full: 199128 in a 9-digit file, 123456789012 too)
        Rounding::Significant(
            cells.filter(|w| w.form != Form::Integer).map(|w| w.significant).max().unwrap_or(1).max(1),
        )
    }

    /// The rounding bound of one cell under this rule.
    pub(crate) fn bound(&self, w: &Written) -> f64 {
        match *self {
            Rounding::Exact => 0.0,
            Rounding::Fixed if w.form == Form::Integer => 0.0,
            Rounding::Fixed => half_unit(w.last),
            // zero is exact here: exponent, `%g` and shortest forms never write a nonzero value
            // as zero (a `%.Nf` column, where they do, is the rule above)
            Rounding::Significant(_) if w.significant == 0 => 0.0,
            Rounding::Significant(d) => {
                let d = i64::from(d.max(w.significant));
                half_unit((i64::from(w.lead) - d + 1).clamp(-EXPONENT_CLAMP, EXPONENT_CLAMP) as i32)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(s: &str) -> Written {
        parse_written(s).unwrap()
    }

    #[test]
    fn digits_and_positions() {
        let x = w("1.48331588e2");
        assert_eq!((x.significant, x.lead, x.last, x.form), (9, 2, -6, Form::Exponent));
        let x = w("-0.0070");
        assert_eq!((x.significant, x.lead, x.last, x.form), (2, -3, -4, Form::Fixed(4)));
        let x = w("120");
        assert_eq!((x.significant, x.lead, x.last, x.form), (3, 2, 0, Form::Integer));
        let x = w("-0.00000000e0");
        assert_eq!((x.significant, x.last), (0, -8));
        assert_eq!(w("5.").form, Form::Fixed(0));
        assert_eq!(w(".5").lead, -1);
        for bad in ["", "-", "e5", "1e", "inf", "NaN", "0x10", "1.2.3", "1e400", "1_0", " 1"] {
            assert!(parse_written(bad).is_none(), "{bad}");
        }
        // a huge exponent saturates instead of overflowing
        assert_eq!(w("1e-99999999999999999999").value, 0.0);
    }

    #[test]
    fn bounds_follow_the_column_rule() {
        let golden = [w("1.48331588e2"), w("0"), w("2.84296577e-3")];
        let r = Rounding::of(golden.iter());
        assert_eq!(r, Rounding::Significant(9));
        assert_eq!(r.bound(&golden[0]), 5e-7);
        assert_eq!(r.bound(&golden[1]), 0.0);
        assert_eq!(r.bound(&golden[2]), 5e-12);
        // %g drops zeros: 0.7 in a 9-digit column is 0.700000000
        let g = [w("0.7"), w("1.23456789")];
        let r = Rounding::of(g.iter());
        assert_eq!(r.bound(&g[0]), 5e-10);
        // %.3f: every cell at its third decimal, whatever its size
        let f = [w("1234.567"), w("0.001")];
        let r = Rounding::of(f.iter());
        assert_eq!(r, Rounding::Fixed);
        assert_eq!(r.bound(&f[1]), 5e-4);
        // counts are exact
        let c = [w("54"), w("0")];
        assert_eq!(Rounding::of(c.iter()).bound(&c[0]), 0.0);
        // the exponent extremes stay finite or zero
        assert_eq!(half_unit(-400), 0.0);
        assert!(half_unit(308) > 1e307 && half_unit(308).is_finite());
    }
}
