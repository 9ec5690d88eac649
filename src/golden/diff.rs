//! Two curves (or two tables of curves and their summaries) compared within tolerances.

use serde::Serialize;

use super::curve::{Curve, Interp, is_count};
use super::table::{Table, Value};
use crate::error::{Error, Result, check_non_negative};

/// Pointwise tolerance: a point agrees when `|new − old| ≤ abs + rel·|old|`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Absolute part, in the unit of y.
    pub abs: f64,
    /// Relative part, of `|old|`.
    pub rel: f64,
}

impl Tolerance {
    /// The allowed `|new − old|` at a point whose old value is `old`.
    pub fn allowed(&self, old: f64) -> f64 {
        self.abs + self.rel * old.abs()
    }
}

/// The grid two curves are compared on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Grid {
    /// The old (golden) curve's x values, and the new curve's beyond the old range.
    Old,
    /// Every x value of either curve.
    Union,
}

/// Options of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiffOptions {
    /// Pointwise tolerance of the curves.
    pub tolerance: Tolerance,
    /// Relative tolerance of summary numbers: `|new − old| ≤ summary_rel·|old|`.
    pub summary_rel: f64,
    /// The comparison grid.
    pub grid: Grid,
    /// Also fail on a changed `…digest` entry (by default reported only: the curves are compared
    /// within tolerances, the digests bit for bit, and only the first is the test).
    pub strict_digest: bool,
}

impl Default for DiffOptions {
    /// Exact agreement at the files' precision: relative 1e-9 is below the half unit in the ninth
    /// digit of a golden file (5e-9 relative at most, 5e-10 at least), so two files written from
    /// the same numbers agree and a change in the ninth digit can show.
    fn default() -> Self {
        DiffOptions {
            tolerance: Tolerance { abs: 0.0, rel: 1e-9 },
            summary_rel: 1e-9,
            grid: Grid::Old,
            strict_digest: false,
        }
    }
}

impl DiffOptions {
    /// Check the tolerances (finite, ≥ 0), naming the bad one.
    pub fn validate(&self) -> Result<()> {
        check_non_negative("abs_tol", self.tolerance.abs)?;
        check_non_negative("rel_tol", self.tolerance.rel)?;
        check_non_negative("summary_rel_tol", self.summary_rel)?;
        Ok(())
    }
}

/// One grid point of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointDelta {
    /// Abscissa.
    pub x: f64,
    /// The old curve there (`None` outside its range).
    pub old: Option<f64>,
    /// The new curve there.
    pub new: Option<f64>,
    /// The allowed `|new − old|`.
    pub allowed: f64,
}

impl PointDelta {
    /// `new − old`, where both exist.
    pub fn delta(&self) -> Option<f64> {
        Some(self.new? - self.old?)
    }
    /// Outside the tolerance, or covered by one curve only.
    pub fn differs(&self) -> bool {
        self.delta().is_none_or(|d| d.abs() > self.allowed)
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
    /// Grid points in the slice.
    pub points: usize,
    /// Of which differ.
    pub differing: usize,
    /// The largest `|Δ|` and where (both curves present).
    pub max_abs_delta: Option<(f64, f64)>,
    /// Mean `Δ = new − old` over the points both curves cover.
    pub mean_delta: Option<f64>,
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
    /// Grid points compared.
    pub compared: usize,
    /// Points outside the tolerance or covered by one curve only.
    pub differing: usize,
    /// Points covered by the old curve only.
    pub only_old: usize,
    /// Points covered by the new curve only.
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
    /// The largest difference.
    pub largest: Option<Largest>,
    /// Ten slices of the compared range.
    pub bins: Vec<Bin>,
    /// Grid points not compared: just past one curve's end, closer than its sample spacing there.
    pub skipped_at_ends: usize,
    /// Every grid point (not in JSON: the bins summarise them).
    #[serde(skip)]
    pub points: Vec<PointDelta>,
}

impl CurveDiff {
    /// No point differs.
    pub fn same(&self) -> bool {
        self.differing == 0
    }

    /// Two curves with no common point (each just past the other's end): they differ, and there
    /// is nothing to tabulate.
    fn disjoint(old: &Curve, new: &Curve, opts: &DiffOptions, skipped_at_ends: usize) -> CurveDiff {
        let (po, pn) = (old.peak(), new.peak());
        CurveDiff {
            x_name: old.x_name.clone(),
            y_name: old.y_name.clone(),
            tolerance: opts.tolerance,
            compared: 0,
            differing: skipped_at_ends.max(1),
            only_old: 0,
            only_new: 0,
            old_range: old.x_range(),
            new_range: new.x_range(),
            old_samples: old.x.len(),
            new_samples: new.x.len(),
            first_parting: None,
            peak_old: Peak { x: po.0, y: po.1 },
            peak_new: Peak { x: pn.0, y: pn.1 },
            largest: None,
            bins: vec![],
            skipped_at_ends,
            points: vec![],
        }
    }
}

fn comparison_grid(old: &Curve, new: &Curve, grid: Grid) -> Vec<f64> {
    let (lo, hi) = old.x_range();
    let mut xs: Vec<f64> = match grid {
        Grid::Old => old.x.iter().copied().chain(new.x.iter().copied().filter(|x| *x < lo || *x > hi)).collect(),
        Grid::Union => old.x.iter().chain(&new.x).copied().collect(),
    };
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs
}

/// Compare `new` against `old` (the golden) with `interp` on the grid of `opts`.
pub fn diff_curves(old: &Curve, new: &Curve, interp: Interp, opts: &DiffOptions) -> CurveDiff {
    let grid = comparison_grid(old, new, opts.grid);
    let mut skipped_at_ends = 0;
    let points: Vec<PointDelta> = grid
        .iter()
        .filter_map(|&x| {
            let (o, n) = (old.value_at(x, interp), new.value_at(x, interp));
            // a point just past the end of the other curve, closer than that curve's own sample
            // spacing there, is where its data stop, not a difference: it is not compared
            let past_end = (o.is_none() && within_reach(old, x)) || (n.is_none() && within_reach(new, x));
            if past_end {
                skipped_at_ends += 1;
                return None;
            }
            Some(PointDelta { x, old: o, new: n, allowed: opts.tolerance.allowed(o.unwrap_or(0.0)) })
        })
        .collect();
    if points.is_empty() {
        return CurveDiff::disjoint(old, new, opts, skipped_at_ends);
    }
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
    let largest = points
        .iter()
        .filter_map(|p| p.delta().map(|d| (p, d.abs())))
        .filter(|(_, d)| *d > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, d)| Largest { at: *p, abs_delta: d });
    let (px_old, py_old) = old.peak();
    let (px_new, py_new) = new.peak();
    CurveDiff {
        x_name: old.x_name.clone(),
        y_name: old.y_name.clone(),
        tolerance: opts.tolerance,
        compared: points.len(),
        differing,
        only_old: points.iter().filter(|p| p.old.is_some() && p.new.is_none()).count(),
        only_new: points.iter().filter(|p| p.old.is_none() && p.new.is_some()).count(),
        old_range: old.x_range(),
        new_range: new.x_range(),
        old_samples: old.x.len(),
        new_samples: new.x.len(),
        first_parting,
        peak_old: Peak { x: px_old, y: py_old },
        peak_new: Peak { x: px_new, y: py_new },
        largest,
        bins: bins(&points, 10),
        skipped_at_ends,
        points,
    }
}

/// True when `x` lies outside `c`'s range by at most `c`'s sample spacing at that end.
fn within_reach(c: &Curve, x: f64) -> bool {
    let n = c.x.len();
    let (lo, hi) = c.x_range();
    let first = if n > 1 { c.x[1] - c.x[0] } else { 0.0 };
    let last = if n > 1 { c.x[n - 1] - c.x[n - 2] } else { 0.0 };
    (x < lo && lo - x <= first) || (x > hi && x - hi <= last)
}

/// `n` equal slices of the grid's x range.
fn bins(points: &[PointDelta], n: usize) -> Vec<Bin> {
    let (lo, hi) = (points[0].x, points[points.len() - 1].x);
    let width = (hi - lo) / n as f64;
    let mut out: Vec<Bin> = (0..n)
        .map(|b| Bin {
            x_from: lo + b as f64 * width,
            x_to: if b + 1 == n { hi } else { lo + (b + 1) as f64 * width },
            points: 0,
            differing: 0,
            max_abs_delta: None,
            mean_delta: None,
        })
        .collect();
    let mut sums = vec![(0.0, 0usize); n];
    for p in points {
        let b = if width > 0.0 { (((p.x - lo) / width) as usize).min(n - 1) } else { 0 };
        let bin = &mut out[b];
        bin.points += 1;
        bin.differing += p.differs() as usize;
        if let Some(d) = p.delta() {
            sums[b].0 += d;
            sums[b].1 += 1;
            if bin.max_abs_delta.is_none_or(|(m, _)| d.abs() > m) {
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
    /// Identical.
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
}

impl SummaryDelta {
    /// Fails the comparison.
    pub fn fails(&self) -> bool {
        self.status == SummaryStatus::Changed
    }
}

/// Compare two summaries key by key (old order, then keys only in new).
pub fn diff_summaries(old: &[(String, Value)], new: &[(String, Value)], opts: &DiffOptions) -> Vec<SummaryDelta> {
    let find = |list: &[(String, Value)], key: &str| list.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone());
    let keys = old.iter().map(|(k, _)| k).chain(new.iter().map(|(k, _)| k).filter(|k| find(old, k).is_none()));
    keys.map(|key| {
        let (o, n) = (find(old, key), find(new, key));
        let status = match (&o, &n) {
            (Some(a), Some(b)) if a == b => SummaryStatus::Same,
            (Some(Value::Number(a)), Some(Value::Number(b))) if (b - a).abs() <= opts.summary_rel * a.abs() => {
                SummaryStatus::Within
            }
            _ if key.ends_with("digest") && !opts.strict_digest => SummaryStatus::DigestChanged,
            _ => SummaryStatus::Changed,
        };
        SummaryDelta { key: key.clone(), old: o, new: n, status }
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
    /// Summary entries (empty unless both sides have a summary).
    pub summary: Vec<SummaryDelta>,
    /// The verdict: every curve within tolerance and no failing summary entry.
    pub same: bool,
}

/// Compare `new` against `old` (the golden): y columns `ys` against column `x`, all with
/// `opts.tolerance`, and the summaries when both have one. Integer columns (counts) are compared
/// as step functions.
pub fn diff_tables(old: &Table, new: &Table, x: &str, ys: &[String], opts: &DiffOptions) -> Result<TableDiff> {
    let columns: Vec<(String, Tolerance)> = ys.iter().map(|y| (y.clone(), opts.tolerance)).collect();
    diff_tables_with(old, new, x, &columns, opts)
}

/// [`diff_tables`] with a tolerance per column (a force in N, a count, a time each in its unit).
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
    let mut curves = Vec::with_capacity(columns.len());
    for (y, tolerance) in columns {
        let column_opts = DiffOptions { tolerance: *tolerance, ..*opts };
        column_opts.validate().map_err(|e| Error::Invalid(format!("column `{y}`: {e}")))?;
        let (a, b) = (old.curve(x, y)?, new.curve(x, y)?);
        let interp = if is_count(&a.y) && is_count(&b.y) { Interp::Previous } else { Interp::Linear };
        curves.push(diff_curves(&a, &b, interp, &column_opts));
    }
    let (so, sn) = (old.summary(), new.summary());
    let summary = if so.is_empty() || sn.is_empty() { vec![] } else { diff_summaries(&so, &sn, opts) };
    let same = curves.iter().all(CurveDiff::same) && !summary.iter().any(SummaryDelta::fails);
    Ok(TableDiff { old: old.source.clone(), new: new.source.clone(), options: *opts, curves, summary, same })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x: &[f64], f: impl Fn(f64) -> f64) -> Curve {
        Curve::new("x", "y", x.to_vec(), x.iter().map(|&v| f(v)).collect()).unwrap()
    }

    #[test]
    fn a_longer_new_curve_differs_on_the_old_grid() {
        let old = line(&[0.0, 1.0, 2.0], |x| x);
        let new = line(&[0.0, 1.0, 2.0, 3.0, 4.0], |x| x);
        let d = diff_curves(&old, &new, Interp::Linear, &DiffOptions::default());
        // x = 3 is one old spacing past the old end (not compared), x = 4 is new data
        assert_eq!((d.compared, d.differing, d.only_new, d.only_old, d.skipped_at_ends), (4, 1, 1, 0, 1));
        assert_eq!(d.first_parting.unwrap().at.x, 4.0);
        assert_eq!(d.first_parting.unwrap().last_agreeing_x, Some(2.0));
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
