//! The overlay SVG of a comparison: both curves above, their difference shaded below on its own
//! axis with the allowed band, the point where they part marked on both.
//!
//! The cost is linear in the number of points and the output bounded whatever the input: each
//! series is reduced to the first, lowest, highest and last point of each of [`COLUMNS`] slices
//! of x (every extreme a pixel column shows is kept), and the panels are drawn in coordinates
//! scaled to `[0, 1]` (ticks labelled in the data's units), so a curve spanning `[0, 1.7e308]`
//! or values near `f64::MAX` draw like any other.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::diff::{Check, CurveDiff, between, fraction};
use super::table::shorten;
use super::text::num;
use crate::error::{Error, Result};

const OLD: RGBColor = RGBColor(31, 119, 180);
const NEW: RGBColor = RGBColor(214, 39, 40);
const MARK: RGBColor = RGBColor(90, 90, 90);
const BAND: RGBColor = RGBColor(150, 150, 150);
/// Differing points marked in the Δ panel, at most.
const MAX_MARKERS: usize = 5000;
/// Slices of x each series is reduced to (a few per pixel column of the 960 px figure).
pub(crate) const COLUMNS: usize = 2000;

fn plot_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Invalid(format!("plotting failed: {e:?}"))
}

/// A data range and its map to `[0, 1]` (overflow-free at any magnitude).
#[derive(Debug, Clone, Copy)]
struct Axis {
    lo: f64,
    hi: f64,
}

impl Axis {
    /// The range of `values` (finite ones), widened when it is a point.
    fn of(values: impl Iterator<Item = f64>) -> Axis {
        let (lo, hi) =
            values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if !lo.is_finite() {
            return Axis { lo: 0.0, hi: 1.0 };
        }
        if hi > lo {
            return Axis { lo, hi };
        }
        let pad = 0.5 * lo.abs().max(1e-12);
        Axis { lo: lo - pad, hi: hi + pad }
    }
    fn unit(&self, v: f64) -> f64 {
        fraction(self.lo, self.hi, v)
    }
    fn data(&self, t: f64) -> f64 {
        between(self.lo, self.hi, t)
    }
}

/// The first, lowest, highest and last point of each of `COLUMNS` slices of `[0, 1]` in x, in
/// x order (points in unit coordinates, sorted by x).
pub(crate) fn decimate(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= 4 * COLUMNS {
        return points.to_vec();
    }
    let mut out = Vec::with_capacity(4 * COLUMNS);
    let mut start = 0;
    while start < points.len() {
        let column = ((points[start].0 * COLUMNS as f64) as usize).min(COLUMNS - 1);
        let mut end = start + 1;
        while end < points.len() && ((points[end].0 * COLUMNS as f64) as usize).min(COLUMNS - 1) == column {
            end += 1;
        }
        let slice = &points[start..end];
        let lowest = (0..slice.len()).min_by(|&a, &b| slice[a].1.total_cmp(&slice[b].1)).unwrap_or(0);
        let highest = (0..slice.len()).max_by(|&a, &b| slice[a].1.total_cmp(&slice[b].1)).unwrap_or(0);
        let mut keep = vec![0, lowest, highest, slice.len() - 1];
        keep.sort_unstable();
        keep.dedup();
        out.extend(keep.into_iter().map(|k| slice[k]));
        start = end;
    }
    out
}

/// The overlay of `d` as SVG text (960 × 680 px): upper panel the old curve (thick, blue) and the
/// new (thin, red) with their peaks; lower panel `Δ = new − old` of the points compared exactly,
/// shaded, with the allowed band in grey and the differing points marked; a dashed line where
/// they first part.
pub fn overlay_svg(d: &CurveDiff, old_label: &str, new_label: &str) -> Result<String> {
    if d.points.is_empty() {
        return Err(Error::Invalid(format!("{}: the curves have no points to plot", shorten(&d.y_name))));
    }
    let x_axis = Axis::of([d.points[0].x, d.points[d.points.len() - 1].x].into_iter());
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let caption = if d.same() {
            format!("{} against {}: all {} points agree", shorten(&d.y_name), shorten(&d.x_name), d.compared)
        } else {
            let part = d.first_parting.map(|p| format!("; they part at x = {}", num(p.at.x))).unwrap_or_default();
            format!("{}: {} of {} points differ{part}", shorten(&d.y_name), d.differing, d.compared)
        };
        let root = root.titled(&caption, ("sans-serif", 20)).map_err(plot_err)?;
        let (upper, lower) = root.split_vertically(400);
        curves_panel(&upper, d, x_axis, old_label, new_label)?;
        delta_panel(&lower, d, x_axis)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A panel over unit x and `ys` (unit coordinates), its ticks labelled in data units.
fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    d: &CurveDiff,
    (x_axis, y_label): (Axis, &dyn Fn(f64) -> f64),
    ys: (f64, f64),
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, ys.0..ys.1)
        .map_err(plot_err)?;
    let x_tick = |t: &f64| num(x_axis.data(*t));
    let y_tick = |t: &f64| num(y_label(*t));
    chart
        .configure_mesh()
        .x_desc(shorten(&d.x_name))
        .y_desc(y_desc)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .light_line_style(RGBColor(242, 242, 242))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(plot_err)?;
    Ok(chart)
}

/// The dashed line where the curves part, then the legend at `legend`.
fn finish<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    d: &CurveDiff,
    x_axis: Axis,
    (y0, y1): (f64, f64),
    legend: SeriesLabelPosition,
) -> Result<()> {
    if let Some(p) = d.first_parting {
        let style = ShapeStyle { color: MARK.to_rgba(), filled: false, stroke_width: 1 };
        let x = x_axis.unit(p.at.x);
        chart
            .draw_series(DashedLineSeries::new(vec![(x, y0), (x, y1)], 6, 4, style))
            .map_err(plot_err)?
            .label(format!("they part at x = {}", num(p.at.x)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    crate::report::draw_legend(chart, legend)?;
    Ok(())
}

fn curves_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &CurveDiff,
    x_axis: Axis,
    old: &str,
    new: &str,
) -> Result<()> {
    let y_axis = Axis::of(d.points.iter().flat_map(|p| [p.old, p.new]).flatten().chain([d.peak_old.y, d.peak_new.y]));
    let unit = |x: f64, y: f64| (x_axis.unit(x), y_axis.unit(y));
    let old_pts: Vec<(f64, f64)> = d.points.iter().filter_map(|p| Some(unit(p.x, p.old?))).collect();
    let new_pts: Vec<(f64, f64)> = d.points.iter().filter_map(|p| Some(unit(p.x, p.new?))).collect();
    let ys = (-0.06, 1.06);
    let mut chart = panel(area, d, (x_axis, &|t| y_axis.data(t)), ys, &shorten(&d.y_name))?;
    let thick = ShapeStyle { color: OLD.mix(0.55), filled: false, stroke_width: 4 };
    let thin = ShapeStyle { color: NEW.to_rgba(), filled: false, stroke_width: 1 };
    chart
        .draw_series(LineSeries::new(decimate(&old_pts), thick))
        .map_err(plot_err)?
        .label(format!("old: {old}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], thick));
    chart
        .draw_series(LineSeries::new(decimate(&new_pts), thin))
        .map_err(plot_err)?
        .label(format!("new: {new}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], thin));
    let peaks = [(d.peak_old, OLD, 7), (d.peak_new, NEW, 4)];
    chart
        .draw_series(peaks.iter().map(|(p, c, r)| Circle::new(unit(p.x, p.y), *r, c.filled())))
        .map_err(plot_err)?
        .label(format!(
            "peaks: old {} at {}, new {} at {}",
            num(d.peak_old.y),
            num(d.peak_old.x),
            num(d.peak_new.y),
            num(d.peak_new.x)
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 4, NEW.filled()));
    finish(&mut chart, d, x_axis, ys, SeriesLabelPosition::UpperLeft)
}

fn delta_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &CurveDiff, x_axis: Axis) -> Result<()> {
    let exact: Vec<(f64, f64, f64)> = d
        .points
        .iter()
        .filter(|p| p.check == Check::Exact)
        .filter_map(|p| Some((x_axis.unit(p.x), p.delta()?, p.allowed)))
        .filter(|(_, dy, a)| dy.is_finite() && a.is_finite())
        .collect();
    let top = exact.iter().map(|&(_, dy, a)| dy.abs().max(a)).fold(0.0, f64::max);
    let top = if top > 0.0 && top.is_finite() { top } else { 1.0 };
    // Δ in units of `top`; a screened or overflowing Δ beyond the panel is drawn at its edge
    let scale = |v: f64| (v / top).clamp(-1.08, 1.08);
    let ys = (-1.1, 1.1);
    let mut chart = panel(area, d, (x_axis, &|t| t * top), ys, &format!("Δ {} = new − old", shorten(&d.y_name)))?;
    if let (Some(first), Some(last)) = (exact.first(), exact.last()) {
        let upper = decimate(&exact.iter().map(|&(x, _, a)| (x, scale(a))).collect::<Vec<_>>());
        let band: Vec<(f64, f64)> = upper.iter().copied().chain(upper.iter().rev().map(|&(x, a)| (x, -a))).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, BAND.mix(0.3).filled())))
            .map_err(plot_err)?
            .label("allowed band")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BAND.mix(0.3).filled()));
        let deltas = decimate(&exact.iter().map(|&(x, dy, _)| (x, scale(dy))).collect::<Vec<_>>());
        let shade: Vec<(f64, f64)> = std::iter::once((first.0, 0.0))
            .chain(deltas.iter().copied())
            .chain(std::iter::once((last.0, 0.0)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(shade, NEW.mix(0.35).filled()))).map_err(plot_err)?;
        let line = ShapeStyle { color: NEW.to_rgba(), filled: false, stroke_width: 1 };
        chart
            .draw_series(LineSeries::new(deltas, line))
            .map_err(plot_err)?
            .label("Δ = new − old")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], NEW.mix(0.35).filled()));
    }
    let outside: Vec<(f64, f64)> = d
        .points
        .iter()
        .filter(|p| p.differs())
        .map(|p| (x_axis.unit(p.x), p.delta().map_or(1.08, scale)))
        .take(MAX_MARKERS)
        .collect();
    chart
        .draw_series(outside.iter().map(|&p| Circle::new(p, 2, NEW.filled())))
        .map_err(plot_err)?
        .label("outside the allowed difference")
        .legend(|(x, y)| Circle::new((x + 10, y), 2, NEW.filled()));
    finish(&mut chart, d, x_axis, ys, SeriesLabelPosition::UpperMiddle)
}
