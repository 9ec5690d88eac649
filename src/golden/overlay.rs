//! The overlay SVG of a comparison: both curves above, their difference shaded below on its own
//! axis with the tolerance band, the point where they part marked on both.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::curve::round_significant;
use super::diff::CurveDiff;
use super::text::num;
use crate::error::{Error, Result};

const OLD: RGBColor = RGBColor(31, 119, 180);
const NEW: RGBColor = RGBColor(214, 39, 40);
const MARK: RGBColor = RGBColor(90, 90, 90);
const BAND: RGBColor = RGBColor(150, 150, 150);
/// Differing points marked in the Δ panel, at most.
const MAX_MARKERS: usize = 5000;

fn plot_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Invalid(format!("plotting failed: {e:?}"))
}

/// Tick labels: the shortest decimal of the value at 6 significant digits (no float noise).
fn tick(v: &f64) -> String {
    format!("{}", round_significant(*v, 6))
}

fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.06 * (hi - lo) } else { 0.5 * lo.abs().max(1e-12) };
    (lo - pad, hi + pad)
}

/// The overlay of `d` as SVG text (960 × 680 px): upper panel the old curve (thick, blue) and the
/// new (thin, red) with their peaks; lower panel `Δ = new − old` shaded, the tolerance band in
/// grey; a dashed line where they first part.
pub fn overlay_svg(d: &CurveDiff, old_label: &str, new_label: &str) -> Result<String> {
    if d.points.is_empty() {
        return Err(Error::Invalid(format!("{}: the curves have no common x to plot", d.y_name)));
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (960, 680)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let caption = if d.same() {
            format!("{} against {}: all {} points within tolerance", d.y_name, d.x_name, d.compared)
        } else {
            let part = d.first_parting.map(|p| format!("; they part at x = {}", num(p.at.x))).unwrap_or_default();
            format!("{}: {} of {} points differ{part}", d.y_name, d.differing, d.compared)
        };
        let root = root.titled(&caption, ("sans-serif", 20)).map_err(plot_err)?;
        let (upper, lower) = root.split_vertically(400);
        curves_panel(&upper, d, old_label, new_label)?;
        delta_panel(&lower, d)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

fn x_span(d: &CurveDiff) -> (f64, f64) {
    let (lo, hi) = (d.points[0].x, d.points[d.points.len() - 1].x);
    if hi > lo { (lo, hi) } else { (lo - 0.5 * lo.abs().max(1e-12), hi + 0.5 * hi.abs().max(1e-12)) }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A panel over `xs × ys` with its axes drawn.
fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    d: &CurveDiff,
    ys: (f64, f64),
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    let (x0, x1) = x_span(d);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, ys.0..ys.1)
        .map_err(plot_err)?;
    chart
        .configure_mesh()
        .x_desc(d.x_name.as_str())
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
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
    (y0, y1): (f64, f64),
    legend: SeriesLabelPosition,
) -> Result<()> {
    if let Some(p) = d.first_parting {
        let style = ShapeStyle { color: MARK.to_rgba(), filled: false, stroke_width: 1 };
        chart
            .draw_series(DashedLineSeries::new(vec![(p.at.x, y0), (p.at.x, y1)], 6, 4, style))
            .map_err(plot_err)?
            .label(format!("they part at x = {}", num(p.at.x)))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    crate::report::draw_legend(chart, legend)?;
    Ok(())
}

fn curves_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &CurveDiff, old: &str, new: &str) -> Result<()> {
    let old_pts: Vec<(f64, f64)> = d.points.iter().filter_map(|p| Some((p.x, p.old?))).collect();
    let new_pts: Vec<(f64, f64)> = d.points.iter().filter_map(|p| Some((p.x, p.new?))).collect();
    let ys = span(old_pts.iter().chain(&new_pts).map(|p| p.1));
    let mut chart = panel(area, d, ys, &d.y_name)?;
    let thick = ShapeStyle { color: OLD.mix(0.55), filled: false, stroke_width: 4 };
    let thin = ShapeStyle { color: NEW.to_rgba(), filled: false, stroke_width: 1 };
    chart
        .draw_series(LineSeries::new(old_pts, thick))
        .map_err(plot_err)?
        .label(format!("old: {old}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], thick));
    chart
        .draw_series(LineSeries::new(new_pts, thin))
        .map_err(plot_err)?
        .label(format!("new: {new}"))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], thin));
    let peaks = [(d.peak_old, OLD, 7), (d.peak_new, NEW, 4)];
    chart
        .draw_series(peaks.iter().map(|(p, c, r)| Circle::new((p.x, p.y), *r, c.filled())))
        .map_err(plot_err)?
        .label(format!(
            "peaks: old {} at {}, new {} at {}",
            num(d.peak_old.y),
            num(d.peak_old.x),
            num(d.peak_new.y),
            num(d.peak_new.x)
        ))
        .legend(|(x, y)| Circle::new((x + 10, y), 4, NEW.filled()));
    finish(&mut chart, d, ys, SeriesLabelPosition::UpperLeft)
}

fn delta_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, d: &CurveDiff) -> Result<()> {
    let both: Vec<(f64, f64, f64)> = d.points.iter().filter_map(|p| Some((p.x, p.delta()?, p.allowed))).collect();
    let top = both.iter().map(|&(_, dy, a)| dy.abs().max(a)).fold(0.0, f64::max);
    let top = if top > 0.0 { 1.1 * top } else { 1.0 };
    let mut chart = panel(area, d, (-top, top), &format!("Δ {} = new − old", d.y_name))?;
    if let (Some(first), Some(last)) = (both.first(), both.last()) {
        let band: Vec<(f64, f64)> =
            both.iter().map(|&(x, _, a)| (x, a)).chain(both.iter().rev().map(|&(x, _, a)| (x, -a))).collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, BAND.mix(0.3).filled())))
            .map_err(plot_err)?
            .label("tolerance band")
            .legend(|(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], BAND.mix(0.3).filled()));
        let shade: Vec<(f64, f64)> = std::iter::once((first.0, 0.0))
            .chain(both.iter().map(|&(x, dy, _)| (x, dy)))
            .chain(std::iter::once((last.0, 0.0)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(shade, NEW.mix(0.35).filled()))).map_err(plot_err)?;
        let outside: Vec<(f64, f64)> =
            d.points.iter().filter(|p| p.differs()).filter_map(|p| Some((p.x, p.delta()?))).take(MAX_MARKERS).collect();
        chart
            .draw_series(outside.iter().map(|&p| Circle::new(p, 2, NEW.filled())))
            .map_err(plot_err)?
            .label("outside tolerance")
            .legend(|(x, y)| Circle::new((x + 10, y), 2, NEW.filled()));
        let line = ShapeStyle { color: NEW.to_rgba(), filled: false, stroke_width: 1 };
        chart
            .draw_series(LineSeries::new(both.iter().map(|&(x, dy, _)| (x, dy)), line))
            .map_err(plot_err)?
            .label("Δ = new − old")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], NEW.mix(0.35).filled()));
    }
    finish(&mut chart, d, (-top, top), SeriesLabelPosition::UpperMiddle)
}
