//! Two curves (or two tables of curves and their summaries) compared within tolerances, at the
//! precision each side stored (the method: [`crate::golden`]'s module doc).

use std::collections::BTreeMap;

use serde::Serialize;

use super::curve::{Curve, Interp, is_count, lerp};
use super::table::{Entry, Table, Value, shorten};
use crate::error::{Error, Result, check_non_negative};

/// Pointwise tolerance: a point agrees when `|new − old| ≤ abs + rel·|old|` beyond the two
/// sides' stored precision — the crate's one tolerance type, [`crate::grade::Tolerance`], with
/// OLD's value as its scale.
pub use crate::grade::Tolerance;

/// How the samples of NEW between OLD's samples are judged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Grid {
    /// OLD is the reference at its own x (a golden file, resampled): OLD's samples are compared
    /// with NEW's interpolation exactly, NEW's samples at OLD's x exactly, and NEW's samples between
    /// OLD's samples (where OLD holds no value) against OLD's interpolation widened by the screen
    /// allowance ([`DiffOptions::screen_factor`]).
    Old,
    /// Both curves resolve each other: every sample of either is compared exactly with the other's
    /// interpolation (no screen between samples).
    Union,
}

/// Default of [`DiffOptions::screen_factor`] (see [`crate::golden`] for how it was chosen).
pub const SCREEN_FACTOR: f64 = 16.0;

/// Options of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiffOptions {
    /// Pointwise tolerance of the curves, on top of the stored precision.
    pub tolerance: Tolerance,
    /// Relative tolerance of summary numbers: `|new − old| ≤ summary_rel·|old|` on top of the
    /// stored precision.
    pub summary_rel: f64,
    /// How NEW's samples between OLD's are judged.
    pub grid: Grid,
    /// Also fail on a changed `…digest` entry (by default reported only: the curves are compared
    /// within tolerances, the digests bit for bit, and only the first is the test).
    pub strict_digest: bool,
    /// The screen between OLD's samples and past a curve's ends: `factor ×` the curve's largest
    /// leave-one-out error (how far its own samples stray from the line through their
    /// neighbours). 0 compares there exactly too.
    pub screen_factor: f64,
    /// Compare the summaries (when either side has one; a side without one then lacks every
    /// entry of the other).
    pub summaries: bool,
}

impl Default for DiffOptions {
    /// Agreement at the stored precision: tolerances 0 on top of the two sides' rounding bounds,
    /// so a curve re-rounded to any number of digits agrees with itself, and any change larger
    /// than the rounding of the digits stored shows.
    fn default() -> Self {
        DiffOptions {
            tolerance: Tolerance { abs: 0.0, rel: 0.0 },
            summary_rel: 0.0,
            grid: Grid::Old,
            strict_digest: false,
            screen_factor: SCREEN_FACTOR,
            summaries: true,
        }
    }
}

impl DiffOptions {
    /// Check the tolerances (finite, ≥ 0), naming the bad one.
    pub fn validate(&self) -> Result<()> {
        self.tolerance.check("abs_tol", "rel_tol")?;
        check_non_negative("summary_rel_tol", self.summary_rel)?;
        check_non_negative("screen_factor", self.screen_factor)?;
        Ok(())
    }
}

/// Which curve a compared sample is from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The reference.
    Old,
    /// The curve checked.
    New,
}

/// How a sample was compared with the other curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Check {
    /// With the other curve's interpolation at its x (or the other's own sample there), within
    /// the tolerance and the two sides' stored precision.
    Exact,
    /// Where the other curve holds no value (between its samples under [`Grid::Old`], or within
    /// its reach past an end): with its interpolation or extrapolation, widened by its screen.
    Screened,
    /// Beyond the other curve's range and reach: a difference.
    OneSided,
}

/// One compared sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointDelta {
    /// Abscissa.
    pub x: f64,
    /// The old curve there (`None` outside its reach).
    pub old: Option<f64>,
    /// The new curve there.
    pub new: Option<f64>,
    /// The allowed `|new − old|`: tolerance + `precision` + `screen`.
    pub allowed: f64,
    /// Whose sample it is (the other value is that curve's interpolation).
    pub sample_of: Side,
    /// How it was compared.
    pub check: Check,
    /// The part of `allowed` that is stored precision: both sides' rounding bounds (with the
    /// rounding of x carried into y) and floating-point arithmetic.
    pub precision: f64,
    /// The part of `allowed` that is the screen (0 unless `check` is `Screened`).
    pub screen: f64,
    /// The values the other curve can have at this sample, its rounding and the rounding of x
    /// included (`None` for a one-sided sample): the sample differs when it lies farther from
    /// this range than the tolerance, its own rounding and the screen allow (`allowed` is that
    /// distance seen from the reference value, on the sample's side of it).
    pub reference: Option<(f64, f64)>,
}

impl PointDelta {
    /// `new − old`, where both exist.
    pub fn delta(&self) -> Option<f64> {
        Some(self.new? - self.old?)
    }
    /// Outside the allowed difference, or covered by one curve only.
    pub fn differs(&self) -> bool {
        self.delta().is_none_or(|d| !crate::grade::within(d, self.allowed))
    }
}

/// Where two curves first part: the first point both cover whose values differ (or, when all
/// those agree, the first point one curve alone covers), and the last agreeing point before it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Parting {
    /// The first differing point.
    pub at: PointDelta,
    /// The last point before it within tolerance, if any.
    pub last_agreeing_x: Option<f64>,
}

/// The highest point of a curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Abscissa.
    pub x: f64,
    /// Value.
    pub y: f64,
}

/// The largest difference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Largest {
    /// The point.
    pub at: PointDelta,
    /// `|new − old|` there.
    pub abs_delta: f64,
}

/// Differences over one slice of the x range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bin {
    /// Lower end (inclusive).
    pub x_from: f64,
    /// Upper end.
    pub x_to: f64,
    /// Points in the slice.
    pub points: usize,
    /// Of which differ.
    pub differing: usize,
    /// The largest `|Δ|` and where, over the points compared exactly and those that differ.
    pub max_abs_delta: Option<(f64, f64)>,
    /// Mean `Δ = new − old` over the points compared exactly.
    pub mean_delta: Option<f64>,
}

/// How one curve's samples were compared.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct Checked {
    /// Compared exactly.
    pub exact: usize,
    /// Screened.
    pub screened: usize,
    /// Beyond the other curve's reach.
    pub one_sided: usize,
}

/// The screen a curve puts on the other's samples where it holds no value.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Screen {
    /// [`DiffOptions::screen_factor`].
    pub factor: f64,
    /// The curve's largest leave-one-out error: how far one of its samples lies from what the
    /// curve's interpolation rule gives at its x without it (the line through its two neighbours;
    /// for a step-function column, the previous sample).
    pub leave_one_out: f64,
    /// The x of that sample.
    pub at_x: Option<f64>,
    /// `factor × leave_one_out`: the allowance added to the other curve's samples there.
    pub allowance: f64,
    /// How far the curve reaches past its first and its last x (a golden file's step, else its
    /// sample spacing at that end): the other's samples that far out are screened against its
    /// extrapolation, farther ones are one-sided.
    pub reach: (f64, f64),
}

/// The comparison of one y column.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveDiff {
    /// x column.
    pub x_name: String,
    /// y column.
    pub y_name: String,
    /// Tolerance applied.
    pub tolerance: Tolerance,
    /// Points compared: every sample of either curve (a sample both have at the same x once).
    pub compared: usize,
    /// Points outside their allowed difference or covered by one curve only.
    pub differing: usize,
    /// Samples of the old curve beyond the new one's reach.
    pub only_old: usize,
    /// Samples of the new curve beyond the old one's reach.
    pub only_new: usize,
    /// x range of the old curve.
    pub old_range: (f64, f64),
    /// x range of the new curve.
    pub new_range: (f64, f64),
    /// Old samples.
    pub old_samples: usize,
    /// New samples.
    pub new_samples: usize,
    /// Where they first part.
    pub first_parting: Option<Parting>,
    /// The old curve's peak (over its own samples).
    pub peak_old: Peak,
    /// The new curve's peak.
    pub peak_new: Peak,
    /// The largest difference among the points compared exactly.
    pub largest: Option<Largest>,
    /// Ten slices of the compared range.
    pub bins: Vec<Bin>,
    /// Samples of either curve just past the other's end, within its reach (screened against
    /// its extrapolation; before this report format, such points were skipped).
    pub skipped_at_ends: usize,
    /// How OLD's samples were compared.
    pub old_checked: Checked,
    /// How NEW's samples were compared.
    pub new_checked: Checked,
    /// OLD's screen on NEW's samples.
    pub screen_old: Screen,
    /// NEW's screen on OLD's samples (only past NEW's ends).
    pub screen_new: Screen,
    /// The largest difference among the screened points.
    pub largest_screened: Option<Largest>,
    /// Every point (not in JSON: the bins summarise them).
    #[serde(skip)]
    pub points: Vec<PointDelta>,
}

impl CurveDiff {
    /// No point differs.
    pub fn same(&self) -> bool {
        self.differing == 0
    }
}

/// Floating-point slack of one comparison, in ulps of the largest magnitude involved: the
/// decimal-to-binary conversion of each side (½ ulp each) and the interpolation's few operations.
const FP_ULPS: f64 = 16.0;

/// `max` over a range of a fixed array, in `O(32·log₃₂ n)`: block maxima, level above level.
#[derive(Debug, Clone)]
struct RangeMax {
    levels: Vec<Vec<f64>>,
}

const FANOUT: usize = 32;

impl RangeMax {
    fn new(values: Vec<f64>) -> RangeMax {
        let mut levels = vec![values];
        while levels[levels.len() - 1].len() > FANOUT {
            let below = &levels[levels.len() - 1];
            let above = below.chunks(FANOUT).map(|c| c.iter().copied().fold(f64::NEG_INFINITY, f64::max)).collect();
            levels.push(above);
        }
        RangeMax { levels }
    }

    /// The maximum over indices `a..b` (`-inf` when empty).
    fn max(&self, mut a: usize, mut b: usize) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for (l, data) in self.levels.iter().enumerate() {
            if b <= a {
                break;
            }
            if b - a <= 2 * FANOUT || l + 1 == self.levels.len() {
                return data[a..b].iter().copied().fold(best, f64::max);
            }
            while !a.is_multiple_of(FANOUT) {
                best = best.max(data[a]);
                a += 1;
            }
            while !b.is_multiple_of(FANOUT) {
                b -= 1;
                best = best.max(data[b]);
            }
            a /= FANOUT;
            b /= FANOUT;
        }
        best
    }
}

/// A curve prepared as the reference of the other's samples.
struct Reference<'a> {
    c: &'a Curve,
    interp: Interp,
    /// `−(y − bound)`: the lowest values, negated.
    lower: RangeMax,
    /// `y + bound`.
    upper: RangeMax,
    x_bound: RangeMax,
    /// `|y| + bound`: the magnitudes an interpolation works with (for its rounding error).
    magnitude: RangeMax,
    max_x_bound: f64,
    screen: Screen,
}

/// `(lower, upper)` of a value and its bound.
fn span_of(y: f64, b: f64) -> (f64, f64) {
    (y - b, y + b)
}

fn hull(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    (a.0.min(b.0), a.1.max(b.1))
}

impl<'a> Reference<'a> {
    fn new(c: &'a Curve, interp: Interp, factor: f64) -> Reference<'a> {
        let (leave_one_out, at_x) = leave_one_out(c, interp);
        let allowance = (factor * leave_one_out).min(f64::MAX);
        let max_x_bound = c.x_bound.iter().copied().fold(0.0, f64::max);
        Reference {
            c,
            interp,
            lower: RangeMax::new(c.y.iter().zip(&c.y_bound).map(|(y, b)| b - y).collect()),
            upper: RangeMax::new(c.y.iter().zip(&c.y_bound).map(|(y, b)| y + b).collect()),
            x_bound: RangeMax::new(c.x_bound.clone()),
            magnitude: RangeMax::new(c.y.iter().zip(&c.y_bound).map(|(y, b)| y.abs() + b).collect()),
            max_x_bound,
            screen: Screen { factor, leave_one_out, at_x, allowance, reach: reach(c) },
        }
    }

    fn len(&self) -> usize {
        self.c.x.len()
    }

    /// Indices `i0..i1` of the samples with `a ≤ x ≤ b`.
    fn indices(&self, a: f64, b: f64) -> (usize, usize) {
        (self.c.x.partition_point(|&x| x < a), self.c.x.partition_point(|&x| x <= b))
    }

    fn sample(&self, i: usize) -> (f64, f64) {
        span_of(self.c.y[i], self.c.y_bound[i])
    }

    /// The half-width of the window around `x` that holds both the true abscissa of a sample
    /// written as `x ± own` and every abscissa of this curve whose rounding could put it at that
    /// point: `own + max(x bound)` over the samples in the window and one beyond each side,
    /// grown until it holds (a fixed point; the module doc says why that suffices).
    fn window(&self, x: f64, own: f64) -> f64 {
        if self.max_x_bound == 0.0 {
            return own;
        }
        let n = self.len();
        let j = self.c.x.partition_point(|&v| v <= x);
        let mut w = own + self.x_bound.max(j.saturating_sub(1), (j + 1).min(n)).max(0.0);
        for _ in 0..64 {
            let (i0, i1) = self.indices(x - w, x + w);
            let m = self.x_bound.max(i0.saturating_sub(1), (i1 + 1).min(n));
            if own + m <= w {
                return w;
            }
            w = own + m;
        }
        own + self.max_x_bound
    }

    /// `(lower, value, upper, scale)` of the curve at `q` inside its range; `scale` the largest
    /// magnitude the evaluation used (for its rounding error).
    fn at(&self, q: f64) -> (f64, f64, f64, f64) {
        let i = self.c.x.partition_point(|&x| x <= q).max(1) - 1;
        if self.c.x[i] == q || i + 1 == self.len() || self.interp == Interp::Previous {
            let (l, u) = self.sample(i);
            return (l, self.c.y[i], u, l.abs().max(u.abs()));
        }
        let (x0, x1) = (self.c.x[i], self.c.x[i + 1]);
        let ((l0, u0), (l1, u1)) = (self.sample(i), self.sample(i + 1));
        let (lo, hi) = (lerp(x0, x1, l0, l1, q), lerp(x0, x1, u0, u1, q));
        // `y0 + (y1 − y0)·t` errs by a few ulps of |y0| + |result| (|y1 − y0|·|t| ≤ both)
        let scale = (l0.abs().max(u0.abs()) + lo.abs().max(hi.abs())).min(f64::MAX);
        (lo, lerp(x0, x1, self.c.y[i], self.c.y[i + 1], q), hi, scale)
    }

    /// The steepest the curve's values within their bounds can rise or fall on the segment
    /// holding `q` (0 for a step function and at the ends).
    fn slope_at(&self, q: f64) -> f64 {
        let i = self.c.x.partition_point(|&x| x <= q).max(1) - 1;
        if self.interp == Interp::Previous || i + 1 >= self.len() || self.c.x[i + 1] <= self.c.x[i] {
            return 0.0;
        }
        // in halves: neither difference overflows near ±f64::MAX
        let rise =
            (self.c.y[i + 1] / 2.0 - self.c.y[i] / 2.0).abs() + (self.c.y_bound[i] + self.c.y_bound[i + 1]) / 2.0;
        (rise / (self.c.x[i + 1] / 2.0 - self.c.x[i] / 2.0)).min(f64::MAX)
    }

    /// `(lower, upper, scale)` over `[a, b] ∩` the range, and whether a sample lies in `[a, b]`.
    /// The ends `x ∓ w` of a window are rounded to `f64` (a window narrower than half an ulp of
    /// x collapses onto x): the values there are widened by the slope times an ulp.
    fn over(&self, a: f64, b: f64) -> (f64, f64, f64, bool) {
        let (x0, xn) = self.c.x_range();
        let (a, b) = (a.max(x0), b.min(xn));
        let (i0, i1) = self.indices(a, b);
        let (la, _, ua, sa) = self.at(a);
        let (lb, _, ub, sb) = self.at(b);
        let ulp = 2.0 * f64::EPSILON * a.abs().max(b.abs()) + f64::MIN_POSITIVE;
        let (pa, pb) = ((self.slope_at(a) * ulp).min(f64::MAX), (self.slope_at(b) * ulp).min(f64::MAX));
        let widen = |l: f64, u: f64, p: f64| ((l - p).max(f64::MIN), (u + p).min(f64::MAX));
        let mut r = hull(widen(la, ua, pa), widen(lb, ub, pb));
        let mut scale = sa.max(sb);
        if i1 > i0 {
            r = hull(r, (-self.lower.max(i0, i1), self.upper.max(i0, i1)));
            scale = scale.max(self.magnitude.max(i0, i1));
        }
        (r.0, r.1, scale, i1 > i0)
    }

    /// `(lower, value, upper, scale)` of the extrapolation to `q` past an end: from the
    /// outermost sample at that end (beyond a vertical drop at the end, the curve continues from
    /// its outer side) along the end segment's slope; a step function keeps the outermost value.
    fn beyond(&self, q: f64) -> (f64, f64, f64, f64) {
        let (x0, xn) = self.c.x_range();
        let n = self.len();
        let left = q < x0;
        // the outermost sample, the end segment's inner sample (the group's last sample at the
        // left end, its first at the right end) and the nearest sample at another x
        let (outer, inner, off) = if left {
            let g = self.c.x.partition_point(|&x| x <= x0);
            (0, g - 1, (g < n).then_some(g))
        } else {
            let g = self.c.x.partition_point(|&x| x < xn);
            (n - 1, g, g.checked_sub(1))
        };
        let (y_outer, b_outer) = (self.c.y[outer], self.c.y_bound[outer]);
        let (Some(o), Interp::Linear) = (off, self.interp) else {
            return (y_outer - b_outer, y_outer, y_outer + b_outer, y_outer.abs() + b_outer);
        };
        let (xe, xo) = (self.c.x[inner], self.c.x[o]);
        // the slope's line through the inner sample, moved to start at the outer one
        let line = lerp(xe, xo, self.c.y[inner], self.c.y[o], q);
        let v = if inner == outer { line } else { line - self.c.y[inner] + y_outer };
        let v = if v.is_finite() { v } else { y_outer };
        let t = ((q - xe) / (xo - xe)).abs();
        let bound = b_outer + t * (self.c.y_bound[inner] + self.c.y_bound[o]);
        let m = |k: usize| self.c.y[k].abs() + self.c.y_bound[k];
        let scale = ((1.0 + t) * m(inner) + t * m(o) + m(outer) + v.abs()).min(f64::MAX);
        (v - bound, v, v + bound, scale)
    }
}

/// The curve's largest leave-one-out error and the x of that sample: how far a sample lies from
/// what the curve's interpolation rule gives there without it — for a linear curve
/// `|y_j − line(j−1, j+1)(x_j)|`, for a step function `|y_j − y_{j−1}|` (its largest jump).
fn leave_one_out(c: &Curve, interp: Interp) -> (f64, Option<f64>) {
    let mut best = (0.0, None);
    let n = c.x.len();
    let (from, to) = match interp {
        Interp::Linear => (1, n.saturating_sub(1)),
        Interp::Previous => (1, n),
    };
    for j in from..to {
        let e = match interp {
            Interp::Linear => {
                let (xa, xb) = (c.x[j - 1], c.x[j + 1]);
                if xa == xb {
                    continue;
                }
                (c.y[j] - lerp(xa, xb, c.y[j - 1], c.y[j + 1], c.x[j])).abs()
            }
            Interp::Previous => (c.y[j] - c.y[j - 1]).abs(),
        };
        let e = if e.is_nan() { f64::MAX } else { e.min(f64::MAX) };
        if e > best.0 {
            best = (e, Some(c.x[j]));
        }
    }
    best
}

/// How far a curve reaches past its first and last x: a golden file's step, else its first and
/// last sample spacing (0 for a curve at one x).
fn reach(c: &Curve) -> (f64, f64) {
    if let Some(s) = c.declared_step {
        return (s, s);
    }
    let (x0, xn) = c.x_range();
    let first = c.x.iter().find(|&&x| x > x0).map_or(0.0, |x| x - x0);
    let last = c.x.iter().rev().find(|&&x| x < xn).map_or(0.0, |x| xn - x);
    (first, last)
}

/// Rank of each sample among the samples at its x and their number (a vertical drop is a group
/// of two or more).
fn groups(x: &[f64]) -> Vec<(usize, usize)> {
    let mut out = vec![(0, 1); x.len()];
    let mut start = 0;
    for k in 1..=x.len() {
        if k == x.len() || x[k] != x[start] {
            for (r, g) in out[start..k].iter_mut().enumerate() {
                *g = (r, k - start);
            }
            start = k;
        }
    }
    out
}

/// Sample `k` of `p` (from `side`) compared with the reference `q`. `exact_between`: a sample
/// between `q`'s samples is compared exactly (else screened).
fn compare_sample(
    p: &Curve,
    k: usize,
    (rank, size): (usize, usize),
    q: &Reference,
    exact_between: bool,
    tol: Tolerance,
    side: Side,
) -> PointDelta {
    let (x, bx, y, by) = (p.x[k], p.x_bound[k], p.y[k], p.y_bound[k]);
    let w = q.window(x, bx);
    let (x0, xn) = q.c.x_range();
    let (a, b) = (x - w, x + w);
    // (lower, value, upper, magnitude used) of the reference there
    let ((lo, value, hi, used), check) = if b < x0 || a > xn {
        let (gap, reach) = if b < x0 { (x0 - b, q.screen.reach.0) } else { (a - xn, q.screen.reach.1) };
        if gap.is_nan() || gap > reach {
            let mine = Some(y);
            let (old, new) = if side == Side::Old { (mine, None) } else { (None, mine) };
            return PointDelta {
                x,
                old,
                new,
                allowed: 0.0,
                sample_of: side,
                check: Check::OneSided,
                precision: 0.0,
                screen: 0.0,
                reference: None,
            };
        }
        let ((la, _, ua, sa), (lb, _, ub, sb)) = (q.beyond(a), q.beyond(b));
        let (l, u) = hull((la, ua), (lb, ub));
        ((l, q.beyond(x).1, u, sa.max(sb)), Check::Screened)
    } else if w == 0.0 {
        let (i0, i1) = q.indices(x, x);
        if i1 > i0 {
            // the reference has samples at exactly this x: match a vertical drop rank by rank,
            // its first sample with the left limit and its last with the value
            let m = i1 - i0;
            let j = if size == m {
                Some(i0 + rank)
            } else if size == 1 {
                None
            } else if rank == 0 {
                Some(i0)
            } else if rank + 1 == size {
                Some(i1 - 1)
            } else {
                None
            };
            let r = match j {
                Some(j) => {
                    let (l, u) = q.sample(j);
                    (l, q.c.y[j], u, l.abs().max(u.abs()))
                }
                None => {
                    let (l, u) = (-q.lower.max(i0, i1), q.upper.max(i0, i1));
                    (l, l / 2.0 + u / 2.0, u, l.abs().max(u.abs()))
                }
            };
            (r, Check::Exact)
        } else {
            (q.at(x), if exact_between { Check::Exact } else { Check::Screened })
        }
    } else {
        let (lo, hi, scale, has) = q.over(a, b);
        let value = if (x0..=xn).contains(&x) { q.at(x).1 } else { lo / 2.0 + hi / 2.0 };
        ((lo, value, hi, scale), if has || exact_between { Check::Exact } else { Check::Screened })
    };
    let screen = if check == Check::Screened { q.screen.allowance } else { 0.0 };
    // the reference's possible values are [lo, hi] ∋ value: the sample must reach it on its own
    // side of `value` (a symmetric `value ± half` would accept samples beyond the other end)
    let half = if y >= value { hi - value } else { value - lo }.max(0.0);
    let scale = lo.abs().max(hi.abs()).max(y.abs()).max(used);
    let precision = (half + by + FP_ULPS * f64::EPSILON * scale).min(f64::MAX);
    let old_magnitude = if side == Side::Old { y.abs() } else { lo.abs().max(hi.abs()) };
    let allowed = (tol.allowed(old_magnitude) + precision + screen).min(f64::MAX);
    let (old, new) = if side == Side::Old { (y, value) } else { (value, y) };
    PointDelta {
        x,
        old: Some(old),
        new: Some(new),
        allowed,
        sample_of: side,
        check,
        precision,
        screen,
        reference: Some((lo, hi)),
    }
}

/// How far a point is beyond its allowed difference (`+inf` for a one-sided point).
fn excess(p: &PointDelta) -> f64 {
    match p.delta() {
        Some(d) => d.abs() - p.allowed,
        None => f64::INFINITY,
    }
}

fn tally(points: &[PointDelta]) -> Checked {
    let mut c = Checked::default();
    for p in points {
        match p.check {
            Check::Exact => c.exact += 1,
            Check::Screened => c.screened += 1,
            Check::OneSided => c.one_sided += 1,
        }
    }
    c
}

/// Both lists (each in x order) merged in x order. A sample both curves have at the same x and
/// rank is one point: the one further beyond its allowance when either differs, else the one
/// with the wider allowance (the weaker of the two checks, so that the report never claims a
/// closer agreement than was checked).
fn merge(
    old: Vec<PointDelta>,
    new: Vec<PointDelta>,
    old_groups: &[(usize, usize)],
    new_groups: &[(usize, usize)],
) -> Vec<PointDelta> {
    let width = |p: &PointDelta| p.allowed + p.reference.map_or(0.0, |(lo, hi)| hi - lo);
    let mut out = Vec::with_capacity(old.len() + new.len());
    let (mut i, mut j) = (0, 0);
    while i < old.len() || j < new.len() {
        let take_old = match (old.get(i), new.get(j)) {
            (Some(o), Some(n)) => {
                let (ko, kn) = ((o.x, old_groups[i].0), (n.x, new_groups[j].0));
                if ko == kn && o.check == Check::Exact && n.check == Check::Exact {
                    let keep_new = if o.differs() || n.differs() { excess(n) > excess(o) } else { width(n) > width(o) };
                    out.push(if keep_new { *n } else { *o });
                    i += 1;
                    j += 1;
                    continue;
                }
                ko.0 < kn.0 || (ko.0 == kn.0 && ko.1 <= kn.1)
            }
            (Some(_), None) => true,
            _ => false,
        };
        if take_old {
            out.push(old[i]);
            i += 1;
        } else {
            out.push(new[j]);
            j += 1;
        }
    }
    out
}

/// Compare `new` against `old` (the reference) with `interp` (both directions: every sample of
/// each curve against the other; see [`Grid`] and the module doc).
pub fn diff_curves(old: &Curve, new: &Curve, interp: Interp, opts: &DiffOptions) -> CurveDiff {
    let tol = opts.tolerance;
    let (ref_old, ref_new) =
        (Reference::new(old, interp, opts.screen_factor), Reference::new(new, interp, opts.screen_factor));
    let (go, gn) = (groups(&old.x), groups(&new.x));
    let old_points: Vec<PointDelta> =
        (0..old.x.len()).map(|k| compare_sample(old, k, go[k], &ref_new, true, tol, Side::Old)).collect();
    let new_exact_between = opts.grid == Grid::Union || opts.screen_factor == 0.0;
    let new_points: Vec<PointDelta> =
        (0..new.x.len()).map(|k| compare_sample(new, k, gn[k], &ref_old, new_exact_between, tol, Side::New)).collect();
    let (old_checked, new_checked) = (tally(&old_points), tally(&new_points));
    // samples past the other curve's end, within its reach (screened against its extrapolation)
    let (lo, hi) = old.x_range();
    let skipped_at_ends = old_checked.screened
        + new_points.iter().filter(|p| p.check == Check::Screened && (p.x < lo || p.x > hi)).count();
    let points = merge(old_points, new_points, &go, &gn);
    let differing = points.iter().filter(|p| p.differs()).count();
    // where the values part: the first point both cover that differs; only when there is none,
    // the first point one curve alone covers (a longer or shorter run)
    let first = points
        .iter()
        .position(|p| p.delta().is_some() && p.differs())
        .or_else(|| points.iter().position(PointDelta::differs));
    let first_parting = first.map(|k| Parting {
        at: points[k],
        last_agreeing_x: points[..k].iter().rev().find(|p| !p.differs()).map(|p| p.x),
    });
    let largest_of = |check: Check| {
        points
            .iter()
            .filter(|p| p.check == check)
            .filter_map(|p| p.delta().map(|d| (p, d.abs())))
            .filter(|(_, d)| *d > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(p, d)| Largest { at: *p, abs_delta: d })
    };
    let (px_old, py_old) = old.peak();
    let (px_new, py_new) = new.peak();
    CurveDiff {
        x_name: old.x_name.clone(),
        y_name: old.y_name.clone(),
        tolerance: tol,
        compared: points.len(),
        differing,
        only_old: old_checked.one_sided,
        only_new: new_checked.one_sided,
        old_range: old.x_range(),
        new_range: new.x_range(),
        old_samples: old.x.len(),
        new_samples: new.x.len(),
        first_parting,
        peak_old: Peak { x: px_old, y: py_old },
        peak_new: Peak { x: px_new, y: py_new },
        largest: largest_of(Check::Exact),
        bins: bins(&points, 10),
        skipped_at_ends,
        old_checked,
        new_checked,
        screen_old: ref_old.screen,
        screen_new: ref_new.screen,
        largest_screened: largest_of(Check::Screened),
        points,
    }
}

/// `lo + (hi − lo)·f` without overflow.
pub(crate) fn between(lo: f64, hi: f64, f: f64) -> f64 {
    lo * (1.0 - f) + hi * f
}

/// `(v − lo)/(hi − lo)` without overflow (0 when `hi = lo`).
pub(crate) fn fraction(lo: f64, hi: f64, v: f64) -> f64 {
    let span = hi / 2.0 - lo / 2.0;
    if span > 0.0 { (v / 2.0 - lo / 2.0) / span } else { 0.0 }
}

/// `n` equal slices of the points' x range.
fn bins(points: &[PointDelta], n: usize) -> Vec<Bin> {
    let (lo, hi) = (points[0].x, points[points.len() - 1].x);
    let mut out: Vec<Bin> = (0..n)
        .map(|b| Bin {
            x_from: between(lo, hi, b as f64 / n as f64),
            x_to: if b + 1 == n { hi } else { between(lo, hi, (b + 1) as f64 / n as f64) },
            points: 0,
            differing: 0,
            max_abs_delta: None,
            mean_delta: None,
        })
        .collect();
    let mut sums = vec![(0.0, 0usize); n];
    for p in points {
        let b = ((fraction(lo, hi, p.x) * n as f64) as usize).min(n - 1);
        let bin = &mut out[b];
        bin.points += 1;
        bin.differing += p.differs() as usize;
        if let Some(d) = p.delta() {
            if p.check == Check::Exact {
                sums[b].0 += d;
                sums[b].1 += 1;
            }
            if (p.check == Check::Exact || p.differs()) && bin.max_abs_delta.is_none_or(|(m, _)| d.abs() > m) {
                bin.max_abs_delta = Some((d.abs(), p.x));
            }
        }
    }
    for (bin, (sum, count)) in out.iter_mut().zip(sums) {
        bin.mean_delta = (count > 0).then(|| sum / count as f64);
    }
    out.retain(|b| b.points > 0);
    out
}

/// How a summary entry compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SummaryStatus {
    /// Equal at the stored precision (texts identical; numbers within both sides' rounding).
    Same,
    /// Different, within the tolerance.
    Within,
    /// Different beyond the tolerance, or present on one side only.
    Changed,
    /// A changed digest, reported only (see [`DiffOptions::strict_digest`]).
    DigestChanged,
}

/// One summary entry before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryDelta {
    /// Key.
    pub key: String,
    /// Old value.
    pub old: Option<Value>,
    /// New value.
    pub new: Option<Value>,
    /// Verdict.
    pub status: SummaryStatus,
    /// For two numbers: the allowed `|new − old|` (tolerance and both rounding bounds).
    pub allowed: Option<f64>,
}

impl SummaryDelta {
    /// Fails the comparison.
    pub fn fails(&self) -> bool {
        self.status == SummaryStatus::Changed
    }
}

/// Compare two summaries of exact values key by key (old order, then keys only in new).
pub fn diff_summaries(old: &[(String, Value)], new: &[(String, Value)], opts: &DiffOptions) -> Vec<SummaryDelta> {
    let exact = |l: &[(String, Value)]| -> Vec<Entry> {
        l.iter().map(|(key, value)| Entry { key: key.clone(), value: value.clone(), bound: 0.0 }).collect()
    };
    diff_summary_entries(&exact(old), &exact(new), opts)
}

/// Compare two summaries key by key (old order, then keys only in new), numbers at their
/// stored precision: equal within both rounding bounds is `Same`, within
/// `summary_rel·|old|` more is `Within`.
pub fn diff_summary_entries(old: &[Entry], new: &[Entry], opts: &DiffOptions) -> Vec<SummaryDelta> {
    let index = |l: &[Entry]| -> BTreeMap<String, usize> {
        let mut m = BTreeMap::new();
        for (i, e) in l.iter().enumerate() {
            m.entry(e.key.clone()).or_insert(i);
        }
        m
    };
    let (io, inew) = (index(old), index(new));
    let keys = old.iter().map(|e| &e.key).chain(new.iter().map(|e| &e.key).filter(|k| !io.contains_key(*k)));
    keys.map(|key| {
        let (o, n) = (io.get(key).map(|&i| &old[i]), inew.get(key).map(|&i| &new[i]));
        let mut allowed = None;
        let status = match (o.map(|e| &e.value), n.map(|e| &e.value)) {
            (Some(Value::Number(a)), Some(Value::Number(b))) => {
                let (bo, bn) = (o.map_or(0.0, |e| e.bound), n.map_or(0.0, |e| e.bound));
                // no arithmetic but the subtraction: the two decimal conversions (½ ulp each)
                let precision = bo + bn + 4.0 * f64::EPSILON * a.abs().max(b.abs());
                let d = b - a;
                let tol = Tolerance { abs: precision, rel: opts.summary_rel }.allowed(*a);
                allowed = Some(tol);
                if crate::grade::within(d, precision) {
                    SummaryStatus::Same
                } else if crate::grade::within(d, tol) {
                    SummaryStatus::Within
                } else {
                    SummaryStatus::Changed
                }
            }
            (Some(a), Some(b)) if a == b => SummaryStatus::Same,
            _ if key.ends_with("digest") && !opts.strict_digest => SummaryStatus::DigestChanged,
            _ => SummaryStatus::Changed,
        };
        SummaryDelta {
            key: key.clone(),
            old: o.map(|e| e.value.clone()),
            new: n.map(|e| e.value.clone()),
            status,
            allowed,
        }
    })
    .collect()
}

/// Two tables compared: one [`CurveDiff`] per y column and the summaries.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableDiff {
    /// The old table's source.
    pub old: String,
    /// The new table's source.
    pub new: String,
    /// Options used.
    pub options: DiffOptions,
    /// One per compared y column.
    pub curves: Vec<CurveDiff>,
    /// Summary entries (every key of either side, when either has a summary and
    /// [`DiffOptions::summaries`] is on).
    pub summary: Vec<SummaryDelta>,
    /// The summaries were compared (either side has one, and [`DiffOptions::summaries`]).
    pub summary_compared: bool,
    /// Why they were not compared, or that one side has none (its entries then all show as
    /// changed).
    pub summary_note: Option<String>,
    /// Columns only OLD has (with `--all`: each a difference).
    pub columns_only_in_old: Vec<String>,
    /// Columns only NEW has.
    pub columns_only_in_new: Vec<String>,
    /// The verdict: every curve within tolerance, no failing summary entry, no one-sided column.
    pub same: bool,
}

/// Column names for a message: all of them up to 20, else the first 20 and a count.
fn column_list(t: &Table) -> String {
    let n = t.header.len();
    let shown: Vec<String> = t.header.iter().take(20).map(|h| shorten(h)).collect();
    if n > 20 { format!("{}, … ({n} columns)", shown.join(", ")) } else { shown.join(", ") }
}

fn column_index(t: &Table) -> BTreeMap<&str, usize> {
    t.header.iter().enumerate().map(|(i, h)| (h.as_str(), i)).collect()
}

/// The error for a column one of the tables lacks: names it and both column sets.
fn missing_column(old: &Table, new: &Table, name: &str, role: &str, in_old: bool, in_new: bool) -> Error {
    let side = match (in_old, in_new) {
        (false, false) => "neither OLD nor NEW has it",
        (false, true) => "OLD has no such column",
        _ => "NEW has no such column",
    };
    Error::Invalid(format!(
        "{role} column `{}`: {side}; OLD ({}) has {}; NEW ({}) has {}",
        shorten(name),
        old.source,
        column_list(old),
        new.source,
        column_list(new)
    ))
}

/// Compare `new` against `old` (the reference): y columns `ys` against column `x`, all with
/// `opts.tolerance`, and the summaries. Integer columns (counts) are compared as step functions.
pub fn diff_tables(old: &Table, new: &Table, x: &str, ys: &[String], opts: &DiffOptions) -> Result<TableDiff> {
    let columns: Vec<(String, Tolerance)> = ys.iter().map(|y| (y.clone(), opts.tolerance)).collect();
    diff_tables_with(old, new, x, &columns, opts)
}

/// [`diff_tables`] of every column the two have in common but `x`; a column only one has is a
/// difference (listed in [`TableDiff::columns_only_in_old`] and `…_new`).
pub fn diff_all_columns(old: &Table, new: &Table, x: &str, opts: &DiffOptions) -> Result<TableDiff> {
    let (io, inew) = (column_index(old), column_index(new));
    let common: Vec<String> = old.header.iter().filter(|h| *h != x && inew.contains_key(h.as_str())).cloned().collect();
    let only_old: Vec<String> =
        old.header.iter().filter(|h| *h != x && !inew.contains_key(h.as_str())).cloned().collect();
    let only_new: Vec<String> =
        new.header.iter().filter(|h| *h != x && !io.contains_key(h.as_str())).cloned().collect();
    if common.is_empty() {
        return Err(Error::Invalid(format!(
            "no column besides `{}` is in both: OLD ({}) has {}; NEW ({}) has {}",
            shorten(x),
            old.source,
            column_list(old),
            new.source,
            column_list(new)
        )));
    }
    let mut d = diff_tables(old, new, x, &common, opts)?;
    d.same &= only_old.is_empty() && only_new.is_empty();
    d.columns_only_in_old = only_old;
    d.columns_only_in_new = only_new;
    Ok(d)
}

/// Why a table has no summary to compare, for the report.
fn no_summary(t: &Table, side: &str) -> String {
    format!("{side} ({}) has no summary (no `# key = value` line, no summary.json)", t.source)
}

/// [`diff_tables`] with a tolerance per column (a force in N, a count, a time each in its unit).
/// Errors: no column, a column given twice or equal to `x`, a column either table lacks (naming
/// both column sets), a curve that is not one (x decreasing, a cell not a number).
pub fn diff_tables_with(
    old: &Table,
    new: &Table,
    x: &str,
    columns: &[(String, Tolerance)],
    opts: &DiffOptions,
) -> Result<TableDiff> {
    opts.validate()?;
    if columns.is_empty() {
        return Err(Error::Invalid("no y column to compare".into()));
    }
    let (io, inew) = (column_index(old), column_index(new));
    let find = |name: &str, role: &str| -> Result<(usize, usize)> {
        match (io.get(name), inew.get(name)) {
            (Some(&a), Some(&b)) => Ok((a, b)),
            (a, b) => Err(missing_column(old, new, name, role, a.is_some(), b.is_some())),
        }
    };
    let (xo, xn) = find(x, "x")?;
    let mut seen = BTreeMap::new();
    for (y, _) in columns {
        if y == x {
            return Err(Error::Invalid(format!(
                "y column `{}` is the x column: compare another column against it (the columns are {})",
                shorten(y),
                column_list(old)
            )));
        }
        if seen.insert(y.as_str(), ()).is_some() {
            return Err(Error::Invalid(format!("y column `{}` is given twice", shorten(y))));
        }
    }
    let mut located = Vec::with_capacity(columns.len());
    for (y, tolerance) in columns {
        located.push((find(y, "y")?, *tolerance));
    }
    // every compared sample becomes a point: refuse what the machine cannot hold
    let points = (old.len() as u64 + new.len() as u64).saturating_mul(columns.len() as u64);
    crate::budget::check_memory(
        "the comparison's points",
        points.saturating_mul(2 * std::mem::size_of::<PointDelta>() as u64),
        "the curves' length or the number of y columns",
    )?;
    let mut curves = Vec::with_capacity(columns.len());
    for ((yo, yn), tolerance) in located {
        let column_opts = DiffOptions { tolerance, ..*opts };
        let y = &old.header[yo];
        column_opts.validate().map_err(|e| Error::Invalid(format!("column `{}`: {e}", shorten(y))))?;
        let (a, b) = (old.curve_at(xo, yo)?, new.curve_at(xn, yn)?);
        let interp = if is_count(&a.y) && is_count(&b.y) { Interp::Previous } else { Interp::Linear };
        curves.push(diff_curves(&a, &b, interp, &column_opts));
    }
    let (summary, summary_note) = match (opts.summaries, old.has_summary(), new.has_summary()) {
        (false, _, _) => (None, Some("not compared (--no-summary)".to_string())),
        (true, false, false) => (None, Some("not compared: neither side has one".to_string())),
        (true, o, n) => {
            // a side without a summary lacks every entry of the other: each shows as changed
            let note = match (o, n) {
                (true, false) => Some(no_summary(new, "NEW")),
                (false, true) => Some(no_summary(old, "OLD")),
                _ => None,
            };
            (Some(diff_summary_entries(&old.summary_entries(), &new.summary_entries(), opts)), note)
        }
    };
    let summary_compared = summary.is_some();
    let summary = summary.unwrap_or_default();
    let same = curves.iter().all(CurveDiff::same) && !summary.iter().any(SummaryDelta::fails);
    Ok(TableDiff {
        old: old.source.clone(),
        new: new.source.clone(),
        options: *opts,
        curves,
        summary,
        summary_compared,
        summary_note,
        columns_only_in_old: vec![],
        columns_only_in_new: vec![],
        same,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x: &[f64], f: impl Fn(f64) -> f64) -> Curve {
        Curve::new("x", "y", x.to_vec(), x.iter().map(|&v| f(v)).collect()).unwrap()
    }

    #[test]
    fn a_longer_new_curve_differs() {
        let old = line(&[0.0, 1.0, 2.0], |x| x);
        let new = line(&[0.0, 1.0, 2.0, 3.0, 4.0], |x| x);
        let d = diff_curves(&old, &new, Interp::Linear, &DiffOptions::default());
        // x = 3 is one old spacing past the old end (screened against the extrapolation, which
        // it matches), x = 4 is beyond it: new data
        assert_eq!((d.compared, d.differing, d.only_new, d.only_old, d.skipped_at_ends), (5, 1, 1, 0, 1));
        assert_eq!(d.new_checked, Checked { exact: 3, screened: 1, one_sided: 1 });
        assert_eq!(d.first_parting.unwrap().at.x, 4.0);
        assert_eq!(d.first_parting.unwrap().last_agreeing_x, Some(3.0));
    }

    #[test]
    fn a_vertical_drop_is_matched_rank_by_rank() {
        let old = Curve::new("x", "y", vec![0.0, 1.0, 1.0, 2.0], vec![0.0, 10.0, 4.0, 6.0]).unwrap();
        // the pre-drop value moved to the post-drop value: no sample value is new, the curve is
        let new = Curve::new("x", "y", vec![0.0, 1.0, 1.0, 2.0], vec![0.0, 4.0, 4.0, 6.0]).unwrap();
        let d = diff_curves(&old, &new, Interp::Linear, &DiffOptions::default());
        assert_eq!(d.differing, 1, "{:?}", d.points);
        assert_eq!(d.first_parting.unwrap().at.x, 1.0);
        assert!(diff_curves(&old, &old, Interp::Linear, &DiffOptions::default()).same());
    }

    /// A vertical drop of three samples with exact x: its middle sample is matched with the
    /// other's middle sample; with x rounded (17 digits), its first and last samples still must
    /// reach the other drop's range from their own side (a symmetric band around the other's
    /// value would accept 81 against `{79, 80}`).
    #[test]
    fn drops_are_compared_sample_by_sample() {
        let drop =
            |mid: f64| Curve::new("x", "y", vec![0.0, 1.0, 1.0, 1.0, 2.0], vec![0.0, 9.0, mid, 4.0, 5.0]).unwrap();
        let d = diff_curves(&drop(7.0), &drop(8.0), Interp::Linear, &DiffOptions::default());
        assert_eq!((d.differing, d.first_parting.map(|p| p.at.new)), (1, Some(Some(8.0))), "{:?}", d.points);
        let table = |a: i64, b: i64| {
            Table::parse(
                &format!("x,n\n1.5000000000000000e0,{a}\n1.5000000000000000e0,{b}\n2.5000000000000000e0,82\n"),
                "t",
            )
            .unwrap()
        };
        let (old, new) = (table(79, 80), table(81, 80));
        let d = diff_tables(&old, &new, "x", &["n".to_string()], &DiffOptions::default()).unwrap();
        assert!(!d.same, "{}", d.text());
        assert!(diff_tables(&old, &old, "x", &["n".to_string()], &DiffOptions::default()).unwrap().same);
    }

    #[test]
    fn range_max_agrees_with_a_scan() {
        let v: Vec<f64> = (0..5000).map(|k| ((k * 7919) % 1013) as f64).collect();
        let r = RangeMax::new(v.clone());
        for (a, b) in [(0, 5000), (3, 4), (31, 33), (100, 4000), (4999, 5000), (7, 7), (1000, 1100)] {
            let want = v[a..b].iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(r.max(a, b), want, "{a}..{b}");
        }
    }

    #[test]
    fn summary_numbers_within_text_exact_digest_reported() {
        let o = vec![
            ("peak".to_string(), Value::Number(100.0)),
            ("mode".to_string(), Value::Text("shear".into())),
            ("final_state_digest".to_string(), Value::Text("aa".into())),
        ];
        let mut n = o.clone();
        n[0].1 = Value::Number(100.5);
        n[2].1 = Value::Text("bb".into());
        let opts = DiffOptions { summary_rel: 0.01, ..DiffOptions::default() };
        let s = diff_summaries(&o, &n, &opts);
        let st: Vec<_> = s.iter().map(|d| d.status).collect();
        assert_eq!(st, vec![SummaryStatus::Within, SummaryStatus::Same, SummaryStatus::DigestChanged]);
        let strict = DiffOptions { strict_digest: true, summary_rel: 0.001, ..opts };
        let st: Vec<_> = diff_summaries(&o, &n, &strict).iter().map(|d| d.status).collect();
        assert_eq!(st, vec![SummaryStatus::Changed, SummaryStatus::Same, SummaryStatus::Changed]);
    }

    #[test]
    fn negative_tolerances_are_refused_by_name() {
        let opts = DiffOptions { tolerance: Tolerance { abs: -1.0, rel: 0.0 }, ..DiffOptions::default() };
        assert!(opts.validate().unwrap_err().to_string().contains("abs_tol"));
    }
}
