//! A sampled curve `y(x)`, its interpolation and the fixed resampling grid.

use crate::error::{Error, Num, Result, check_positive};

/// How a curve is evaluated between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interp {
    /// Linear between the two samples around x.
    Linear,
    /// The last sample at or before x (a step function: counts).
    Previous,
}

/// A curve sampled at non-decreasing x, with the rounding bound of each stored number.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Name of the x column.
    pub x_name: String,
    /// Name of the y column.
    pub y_name: String,
    /// Abscissae, non-decreasing.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Rounding bound of each abscissa (`|true x − x| ≤ x_bound`; 0 for exact values), in the unit
    /// of x: half a unit in the last digit the file stored (see [`crate::golden`]).
    pub x_bound: Vec<f64>,
    /// Rounding bound of each ordinate, in the unit of y.
    pub y_bound: Vec<f64>,
    /// The step of a golden file's grid (`x = k·step`), when the curve is one: the curve it was
    /// resampled from reaches up to one step past its first and last x.
    pub declared_step: Option<f64>,
}

impl Curve {
    /// A curve from columns of equal length, at least one point, finite values, x never
    /// decreasing (a repeated x is a vertical step; the later sample wins); exact values
    /// (bounds 0).
    pub fn new(x_name: &str, y_name: &str, x: Vec<f64>, y: Vec<f64>) -> Result<Curve> {
        if x.len() != y.len() {
            return Err(Error::Invalid(format!("`{x_name}` has {} values, `{y_name}` {}", x.len(), y.len())));
        }
        if x.is_empty() {
            return Err(Error::Invalid(format!("curve `{y_name}` against `{x_name}` has no points")));
        }
        if let Some(k) = (0..x.len()).find(|&k| !x[k].is_finite() || !y[k].is_finite()) {
            return Err(Error::Invalid(format!(
                "point {k}: `{x_name}` = {}, `{y_name}` = {} is not finite",
                Num(x[k]),
                Num(y[k])
            )));
        }
        if let Some(k) = (1..x.len()).find(|&k| x[k] < x[k - 1]) {
            return Err(Error::Invalid(format!(
                "`{x_name}` decreases at point {k} ({} after {}); a curve needs x that never decreases",
                Num(x[k]),
                Num(x[k - 1])
            )));
        }
        let n = x.len();
        Ok(Curve {
            x_name: x_name.to_string(),
            y_name: y_name.to_string(),
            x,
            y,
            x_bound: vec![0.0; n],
            y_bound: vec![0.0; n],
            declared_step: None,
        })
    }

    /// The curve with the rounding bounds of its abscissae and ordinates (finite, ≥ 0, one per
    /// point).
    pub fn with_bounds(mut self, x_bound: Vec<f64>, y_bound: Vec<f64>) -> Result<Curve> {
        let n = self.x.len();
        if x_bound.len() != n || y_bound.len() != n {
            return Err(Error::Invalid(format!(
                "curve `{}`: {} points but {} x bounds and {} y bounds",
                self.y_name,
                n,
                x_bound.len(),
                y_bound.len()
            )));
        }
        if let Some(b) = x_bound.iter().chain(&y_bound).find(|b| !(b.is_finite() && **b >= 0.0)) {
            return Err(Error::Invalid(format!(
                "curve `{}`: rounding bound {} is not finite and ≥ 0",
                self.y_name,
                Num(*b)
            )));
        }
        self.x_bound = x_bound;
        self.y_bound = y_bound;
        Ok(self)
    }

    /// `(min x, max x)`.
    pub fn x_range(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// The highest point `(x, y)` (the first, when several share the maximum).
    pub fn peak(&self) -> (f64, f64) {
        let mut best = 0;
        for k in 1..self.y.len() {
            if self.y[k] > self.y[best] {
                best = k;
            }
        }
        (self.x[best], self.y[best])
    }

    /// `y(q)`, or `None` outside the sampled range (no extrapolation).
    pub fn value_at(&self, q: f64, interp: Interp) -> Option<f64> {
        let (lo, hi) = self.x_range();
        if !(lo..=hi).contains(&q) {
            return None;
        }
        // last sample with x <= q
        let i = self.x.partition_point(|&x| x <= q) - 1;
        if self.x[i] == q || interp == Interp::Previous {
            return Some(self.y[i]);
        }
        let (x0, x1, y0, y1) = (self.x[i], self.x[i + 1], self.y[i], self.y[i + 1]);
        Some(lerp(x0, x1, y0, y1, q))
    }

    /// The curve at every grid point (`None` outside its range).
    pub fn resample(&self, grid: &[f64], interp: Interp) -> Vec<Option<f64>> {
        grid.iter().map(|&q| self.value_at(q, interp)).collect()
    }
}

/// The line through `(x0, y0)` and `(x1, y1)` (x0 < x1) at `q`: `y0 + (y1 − y0)·(q − x0)/(x1 − x0)`,
/// the form every golden file was resampled with; where a difference overflows (values near
/// ±`f64::MAX`) the same line in a form that cannot.
pub(crate) fn lerp(x0: f64, x1: f64, y0: f64, y1: f64, q: f64) -> f64 {
    let t = (q - x0) / (x1 - x0);
    let t = if t.is_finite() { t } else { (q / 2.0 - x0 / 2.0) / (x1 / 2.0 - x0 / 2.0) };
    let v = y0 + (y1 - y0) * t;
    if v.is_finite() { v } else { y0 * (1.0 - t) + y1 * t }
}

/// True when every value is an integer (below 2^53): such a column is a count and is resampled
/// step-wise.
pub(crate) fn is_count(values: &[f64]) -> bool {
    values.iter().all(|v| v.fract() == 0.0 && v.abs() < 9.007_199_254_740_992e15)
}

/// The grid `x = k·step` for every integer `k` with `lo ≤ k·step ≤ hi` (each point one product, so
/// the same bits everywhere). At most ten million points.
pub fn fixed_grid(lo: f64, hi: f64, step: f64) -> Result<Vec<f64>> {
    check_positive("step", step)?;
    let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
    if !(k0.is_finite() && k1.is_finite()) || k1 - k0 > 1e7 {
        return Err(Error::OutOfRange {
            field: "step".into(),
            value: step,
            allowed: format!("a step giving at most 1e7 points over [{lo:e}, {hi:e}]"),
        });
    }
    let (k0, k1) = (k0 as i64, k1 as i64);
    // the division may round k·step just outside [lo, hi]: keep only points inside
    Ok((k0 - 1..=k1 + 1).map(|k| k as f64 * step).filter(|x| (lo..=hi).contains(x)).collect())
}

/// `v` rounded to `digits` significant digits (through the decimal text, as a file stores it).
pub fn round_significant(v: f64, digits: usize) -> f64 {
    format!("{:.*e}", digits.max(1) - 1, v).parse().unwrap_or(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: &[f64], y: &[f64]) -> Curve {
        Curve::new("x", "y", x.to_vec(), y.to_vec()).unwrap()
    }

    #[test]
    fn interpolation_is_linear_and_right_continuous_at_a_drop() {
        let k = c(&[0.0, 1.0, 1.0, 2.0], &[0.0, 10.0, 4.0, 6.0]);
        assert_eq!(k.value_at(0.5, Interp::Linear), Some(5.0));
        assert_eq!(k.value_at(1.0, Interp::Linear), Some(4.0)); // the later sample at a repeated x
        assert_eq!(k.value_at(1.5, Interp::Linear), Some(5.0));
        assert_eq!(k.value_at(1.5, Interp::Previous), Some(4.0));
        assert_eq!(k.value_at(2.0, Interp::Linear), Some(6.0));
        assert_eq!(k.value_at(2.0001, Interp::Linear), None);
        assert_eq!(k.value_at(-1e-12, Interp::Linear), None);
        assert_eq!(k.peak(), (1.0, 10.0));
    }

    #[test]
    fn bad_curves_are_refused_with_the_reason() {
        let e = Curve::new("d", "f", vec![0.0, 2.0, 1.0], vec![0.0; 3]).unwrap_err().to_string();
        assert!(e.contains("`d` decreases at point 2"), "{e}");
        let e = Curve::new("d", "f", vec![0.0], vec![f64::NAN]).unwrap_err().to_string();
        assert!(e.contains("not finite"), "{e}");
        assert!(Curve::new("d", "f", vec![], vec![]).is_err());
    }

    #[test]
    fn grid_is_integer_multiples_inside_the_range() {
        let g = fixed_grid(0.15, 1.0, 0.1).unwrap();
        assert_eq!(g.len(), 9); // 0.2 … 1.0
        for (n, x) in g.iter().enumerate() {
            assert_eq!(*x, (n as f64 + 2.0) * 0.1);
        }
        assert!(fixed_grid(0.0, 1.0, 0.0).is_err());
        assert!(fixed_grid(0.0, 1.0, 1e-9).is_err());
    }

    #[test]
    fn rounding_keeps_the_digits_asked_for() {
        assert_eq!(round_significant(1.234_567_89, 3), 1.23);
        assert_eq!(round_significant(-9.996e-7, 3), -1.0e-6);
    }
}
