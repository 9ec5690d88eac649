//! Reports: fixed-precision text tables, JSON, and SVG figures. Solvers never print; this module
//! formats what they return.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::lab::{ConfinedReport, Validation};
use crate::lattice::{LatticeKind, PeriodicLattice};
use crate::statics::homogenise;

fn opt(v: Option<f64>, prec: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.prec$e}"),
        _ => "-".to_string(),
    }
}

fn ratio(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.4}"),
        _ => "-".to_string(),
    }
}

/// The validation table at fixed precision, without timings (stable across machines: this is
/// what the snapshot test pins).
pub fn validation_table(v: &Validation) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<52} {:>6} {:>11} {:>11} {:>11} {:>11} {:>8} {:>8} {:>8} {:>8}",
        "case", "sec", "paper_th", "exact", "static", "paper_dem", "st/ex", "pth/ex", "pdem/pth", "pdem/st"
    );
    for r in &v.rows {
        let _ = writeln!(
            s,
            "{:<52} {:>6} {:>11} {:>11} {:>11} {:>11} {:>8} {:>8} {:>8} {:>8}",
            r.case,
            r.section,
            opt(r.paper_theory, 4),
            opt(Some(r.exact_theory), 4),
            opt(Some(r.static_oracle), 4),
            opt(r.paper_dem, 4),
            ratio(Some(r.static_over_exact)),
            ratio(r.paper_theory_over_exact),
            ratio(r.paper_dem_over_paper_theory),
            ratio(r.paper_dem_over_static),
        );
    }
    s
}

/// The finite-size law with timings (machine-dependent).
pub fn finite_size_table(v: &Validation) -> String {
    let mut s = String::new();
    for law in &v.finite_size {
        let _ = writeln!(s, "{}: 1 − E_app/E_∞ ≈ {:.4}·rows^(−{:.3})", law.series, law.prefactor, law.exponent);
        let _ = writeln!(s, "  {:>6} {:>12} {:>10}", "rows", "deficit", "seconds");
        for (rows, d, secs) in &law.points {
            let _ = writeln!(s, "  {rows:>6} {d:>12.5e} {secs:>10.4}");
        }
    }
    s
}

/// A confined report as text.
pub fn confined_text(r: &ConfinedReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "scene            {}", r.scene);
    let _ = writeln!(s, "solver           {}", r.solver);
    let _ = writeln!(
        s,
        "lattice          {} {} x {} ({} balls, {} contacts, {} wall contacts)",
        r.lattice.name(),
        r.columns,
        r.rows,
        r.balls,
        r.contacts,
        r.wall_contacts
    );
    let _ = writeln!(s, "box              W = {:.6e} m, H = {:.6e} m, t = {} m", r.width_m, r.height_m, r.thickness_m);
    let _ = writeln!(s, "load             {} at strain {:e}", r.load.name(), r.strain);
    let _ = writeln!(s, "top wall force   {:.9e} N", r.top_wall_force_n);
    let _ = writeln!(s, "stress           {:.9e} Pa", r.stress_pa);
    let _ = writeln!(s, "apparent modulus {:.9e} Pa", r.apparent_modulus_pa);
    let th = &r.theory;
    let _ = writeln!(
        s,
        "paper theory     {:.9e} Pa   (ratio {:.6})",
        th.paper_modulus_pa,
        r.apparent_modulus_pa / th.paper_modulus_pa
    );
    let _ = writeln!(
        s,
        "exact constrained{:.9e} Pa   (ratio {:.6})",
        th.exact_constrained_modulus_pa,
        r.apparent_modulus_pa / th.exact_constrained_modulus_pa
    );
    let _ = writeln!(s, "exact Young 2D   {:.9e} Pa, Poisson {:.6}", th.exact_young_pa, th.exact_poisson);
    if let (Some(fb), Some(b)) = (r.first_break_stress_pa, &r.first_break) {
        let _ = writeln!(
            s,
            "first break      {:.9e} Pa at strain {:.6e}: contact ({}, {}) {:?}",
            fb,
            r.first_break_strain.unwrap_or(f64::NAN),
            b.i,
            b.j,
            b.mode
        );
        let _ = writeln!(
            s,
            "  paper theory   {}   exact (infinite lattice) {}",
            opt(th.paper_first_break_stress_pa, 6),
            opt(th.exact_first_break_stress_pa, 6)
        );
    }
    if let Some(c) = &r.static_cost {
        let _ = writeln!(
            s,
            "cost             {} DOFs (rotation {}), {} matrix entries; assembly {:.4} s, factor {:.4} s, solve {:.4} s; residual {:.2e}",
            c.dofs,
            if !c.rotation_modelled {
                "dropped: ks = 0 decouples it".to_string()
            } else if c.rotations_pinned.is_empty() {
                "modelled".to_string()
            } else {
                format!("modelled; {} pinned against a force-free gear mode", c.rotations_pinned.len())
            },
            c.matrix_nonzeros,
            c.assembly_s,
            c.factor_s,
            c.solve_s,
            c.relative_residual
        );
    }
    s
}

fn plot_err<E: std::fmt::Debug>(e: E) -> Error {
    Error::Invalid(format!("plotting failed: {e:?}"))
}

/// Draw a chart's legend (the series labels) at `position`, boxed on a translucent white ground:
/// the legend style of every plot of the crate.
pub(crate) fn draw_legend<'a, DB, CT>(chart: &mut ChartContext<'a, DB, CT>, position: SeriesLabelPosition) -> Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(plot_err)
}

/// One line of a plot: label, colour, points, dashed?
pub type Series<'a> = (&'a str, RGBColor, Vec<(f64, f64)>, bool);

/// A series with an owned label.
type OwnedSeries = (String, RGBColor, Vec<(f64, f64)>, bool);

fn borrow(series: &[OwnedSeries]) -> Vec<Series<'_>> {
    series.iter().map(|(l, c, d, dash)| (l.as_str(), *c, d.clone(), *dash)).collect()
}

/// Write an SVG line plot of `series` to `path` (axes fitted to the data).
pub fn line_plot(path: &Path, caption: &str, xdesc: &str, ydesc: &str, series: &[Series<'_>]) -> Result<()> {
    line_plot_at(path, caption, xdesc, ydesc, series, SeriesLabelPosition::LowerRight)
}

/// [`line_plot`] with the legend at `legend`.
pub fn line_plot_at(
    path: &Path,
    caption: &str,
    xdesc: &str,
    ydesc: &str,
    series: &[Series<'_>],
    legend: SeriesLabelPosition,
) -> Result<()> {
    let svg = line_plot_svg(caption, xdesc, ydesc, series, legend)?;
    std::fs::write(path, svg).map_err(|e| Error::Invalid(format!("cannot write {}: {e}", path.display())))
}

/// The SVG text of a line plot of `series` (axes fitted to the data), legend at `legend`.
pub fn line_plot_svg(
    caption: &str,
    xdesc: &str,
    ydesc: &str,
    series: &[Series<'_>],
    legend: SeriesLabelPosition,
) -> Result<String> {
    let mut svg = String::new();
    // only finite points are drawn (a NaN or an infinity has no place on an axis, and would make
    // the axes' labels NaN); a plot with none is an error
    let finite: Vec<OwnedSeries> = series
        .iter()
        .map(|(l, c, d, dash)| {
            (l.to_string(), *c, d.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect(), *dash)
        })
        .collect();
    let series = &borrow(&finite)[..];
    let pts = series.iter().flat_map(|s| s.2.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(Error::Invalid(format!("the plot \"{caption}\" has no finite point to draw")));
    }
    if !((x1 - x0).is_finite() && (y1 - y0).is_finite()) {
        return Err(Error::Invalid(format!(
            "the plot \"{caption}\" spans {x0:e} … {x1:e} × {y0:e} … {y1:e}: wider than f64 can draw"
        )));
    }
    let pad = 0.08 * (y1 - y0).max(1e-9 * y1.abs().max(1.0));
    if x0 >= x1 {
        (x0, x1) = (x0 - 0.5 * x0.abs().max(1e-12), x1 + 0.5 * x1.abs().max(1e-12));
    }
    {
        let root = SVGBackend::with_string(&mut svg, (760, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, ("sans-serif", 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(plot_err)?;
        chart.configure_mesh().x_desc(xdesc).y_desc(ydesc).draw().map_err(plot_err)?;
        for (label, colour, data, dashed) in series {
            let style = ShapeStyle { color: colour.to_rgba(), filled: false, stroke_width: 2 };
            let legend_line = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 20, y)], style);
            if *dashed {
                chart
                    .draw_series(DashedLineSeries::new(data.clone(), 8, 5, style))
                    .map_err(plot_err)?
                    .label(*label)
                    .legend(legend_line);
            } else if data.len() == 1 {
                chart
                    .draw_series(data.iter().map(|&p| Circle::new(p, 5, style.filled())))
                    .map_err(plot_err)?
                    .label(*label)
                    .legend(move |(x, y)| Circle::new((x + 10, y), 5, style.filled()));
            } else {
                // markers only where the points are few enough to be data, not a sampled curve
                let markers = if data.len() <= 30 { 3 } else { 0 };
                chart
                    .draw_series(LineSeries::new(data.clone(), style).point_size(markers))
                    .map_err(plot_err)?
                    .label(*label)
                    .legend(legend_line);
            }
        }
        draw_legend(&mut chart, legend)?;
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// Write the SVG figures answering the paper's Figs. 6, 8 and 9 into `dir`.
pub fn validation_plots(v: &Validation, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Invalid(format!("cannot create {}: {e}", dir.display())))?;
    let pick = |prefix: &str| -> Vec<&crate::lab::ValidationRow> {
        v.rows.iter().filter(|r| r.case.starts_with(prefix)).collect()
    };
    let cols = |r: &crate::lab::ValidationRow| -> f64 {
        r.case.rsplit('.').next().and_then(|s| s.split('x').next()).and_then(|s| s.parse().ok()).unwrap_or(0.0)
    };
    let kpa = 1e-3;
    let mut out = Vec::new();
    // Fig. 6: SCC and HCP without bonding (ks = 0)
    let mut series = Vec::new();
    let palette = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
    for (k, (prefix, name)) in [("stiffness.scc.ks0.", "SCC"), ("stiffness.hcp.ks0.", "HCP")].iter().enumerate() {
        let rows = pick(prefix);
        let st: Vec<(f64, f64)> = rows.iter().map(|r| (cols(r), r.static_oracle * kpa)).collect();
        let ex: Vec<(f64, f64)> = rows.iter().map(|r| (cols(r), r.exact_theory * kpa)).collect();
        series.push((format!("{name} static oracle (finite box)"), palette[k], st, false));
        series.push((
            format!("{name} exact infinite lattice = paper Eq. ({})", if k == 0 { 6 } else { 12 }),
            palette[k],
            ex,
            true,
        ));
        let dem: Vec<(f64, f64)> = rows.iter().filter_map(|r| r.paper_dem.map(|d| (cols(r), d * kpa))).collect();
        if !dem.is_empty() {
            series.push((format!("{name} paper's reported DEM"), palette[2 + k], dem, false));
        }
    }
    let refs = borrow(&series);
    let p = dir.join("fig6_modulus_vs_size_no_bond.svg");
    line_plot_at(
        &p,
        "Fig. 6 answer: confined modulus vs model size (kn = 1e5 N/m, ks = 0)",
        "columns (rows = 2 × columns)",
        "modulus, kPa",
        &refs,
        SeriesLabelPosition::MiddleRight,
    )?;
    out.push(p);
    // Fig. 8: HCP with bonding (ks = kn)
    let rows = pick("stiffness.hcp.ks_eq_kn.");
    let st: Vec<(f64, f64)> = rows.iter().map(|r| (cols(r), r.static_oracle * kpa)).collect();
    let ex: Vec<(f64, f64)> = rows.iter().map(|r| (cols(r), r.exact_theory * kpa)).collect();
    let dem: Vec<(f64, f64)> = rows.iter().filter_map(|r| r.paper_dem.map(|d| (cols(r), d * kpa))).collect();
    let p = dir.join("fig8_modulus_vs_size_bonded.svg");
    line_plot(
        &p,
        "Fig. 8 answer: HCP confined modulus vs size (kn = ks = 1e5 N/m)",
        "columns (rows = 2 × columns)",
        "modulus, kPa",
        &[
            ("static oracle (finite box)", palette[1], st, false),
            ("exact = paper Eq. (17)", palette[1], ex, true),
            ("paper's reported DEM", palette[3], dem, false),
        ],
    )?;
    out.push(p);
    // Fig. 9: modulus vs loading direction, from the homogenised periodic lattices at 1° steps
    // (the validation table samples the same tensors every 15°)
    let (kn, r) = (crate::theory::PAPER_KN_N_PER_M, crate::theory::PAPER_RADIUS_M);
    let degrees: Vec<f64> = (0..=90).map(f64::from).collect();
    let mut series: Vec<OwnedSeries> = Vec::new();
    let curves: [(LatticeKind, f64, &str, bool, RGBColor); 5] = [
        (LatticeKind::Hcp, 1.0, "HCP ks = kn: Young = constrained (homogenised)", true, palette[1]),
        (LatticeKind::Hcp, 0.0, "HCP ks = 0: constrained (homogenised)", false, palette[0]),
        (LatticeKind::Hcp, 0.0, "HCP ks = 0: Young (homogenised)", true, RGBColor(255, 127, 14)),
        (LatticeKind::Scc, 1.0, "SCC ks = kn: Young (homogenised)", true, palette[2]),
        (LatticeKind::Scc, 0.5, "SCC ks = kn/2: Young (homogenised)", true, palette[3]),
    ];
    for (kind, ks_ratio, name, young, colour) in curves {
        let cell = PeriodicLattice::new(kind, 4, 4, r)?;
        let h = homogenise(&cell, kn, ks_ratio * kn, 1.0)?;
        let pts = degrees
            .iter()
            .map(|&d| {
                let phi = d.to_radians();
                let v = if young { h.stiffness.young_pa(phi) } else { h.stiffness.constrained_modulus_pa(phi) };
                (d, v * kpa)
            })
            .collect();
        series.push((name.to_string(), colour, pts, false));
    }
    for (ks_ratio, name) in [(1.0, "paper Sec. 2.4 formula, ks = kn"), (0.0, "paper Sec. 2.4 formula, ks = 0")] {
        let pts = degrees
            .iter()
            .filter(|&&d| d <= 30.0)
            .map(|&d| (d, crate::theory::eq23_paper_anisotropy_pa(d.to_radians(), kn, ks_ratio * kn, 1.0) * kpa))
            .collect();
        series.push((name.to_string(), if ks_ratio == 1.0 { palette[1] } else { palette[0] }, pts, true));
    }
    let refs = borrow(&series);
    let p = dir.join("fig9_modulus_vs_direction.svg");
    line_plot_at(
        &p,
        "Fig. 9 answer: modulus vs loading direction φ (kn = 1e5 N/m; dashed: the paper's formula)",
        "φ, degrees from the x axis (a lattice bond direction)",
        "modulus, kPa",
        &refs,
        SeriesLabelPosition::LowerRight,
    )?;
    out.push(p);
    Ok(out)
}

/// The trade-off plot: error against steps, one series per (size, knob).
pub fn tradeoff_plot(rows: &[crate::lab::TradeoffRow], path: &std::path::Path) -> Result<()> {
    use plotters::style::RGBColor;
    let colours = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    let mut keys: Vec<(String, String)> = Vec::new();
    for r in rows {
        let k = (r.size.clone(), r.varied.clone());
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    let labels: Vec<String> = keys.iter().map(|(s, v)| format!("{s} {v}")).collect();
    let series: Vec<Series<'_>> = keys
        .iter()
        .enumerate()
        .filter(|(_, (_, v))| v != "strain")
        .map(|(n, (s, v))| {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.size == s && &r.varied == v)
                .map(|r| ((r.steps as f64).log10(), r.error_vs_converged.max(1e-12).log10()))
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (labels[n].as_str(), colours[n % colours.len()], pts, s != "40x80")
        })
        .collect();
    line_plot(
        path,
        "DEM vs static oracle: error against cost (one knob varied at a time)",
        "log10(steps)",
        "log10 |E_dem/E_converged - 1|",
        &series,
    )
}

/// An IDT summary as text.
pub fn idt_text(s: &crate::lab::IdtSummary) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "test             {}", s.name);
    let _ = writeln!(
        o,
        "specimen         {} seed {}, D = {} m, t = {} m, R = {:.4e} m: {} balls, {} bonded contacts",
        s.mix, s.seed, s.diameter_m, s.thickness_m, s.ball_radius_m, s.balls, s.contacts
    );
    let _ = writeln!(
        o,
        "strips           {} {} mm wide, friction {}, kn {:.3e} N/m; seated by {:.3e} / {:.3e} m",
        s.strip,
        s.strip_width_m * 1e3,
        s.strip_friction,
        s.strip_kn_n_per_m,
        s.seating_m[0],
        s.seating_m[1]
    );
    let dens: Vec<String> = s.densities_kg_per_m3.iter().map(|(g, r)| format!("{g} {r:.0}")).collect();
    let _ = writeln!(o, "densities        {} kg/m³; local damping {}", dens.join(", "), s.local_damping);
    let _ = writeln!(
        o,
        "rate             {} mm/s = {:.3e} of the mastic P-wave speed {:.1} m/s (limit {:.0e}); transit D/c = {:.3e} s",
        s.rate.rate_m_per_s * 1e3,
        s.rate.rate_over_wave_speed,
        s.rate.wave_speed_m_per_s,
        s.rate.limit,
        s.rate.transit_time_s
    );
    let _ = writeln!(
        o,
        "peak             {:.6e} N at {:.6e} m; S_t = 2P/(πDt) = {:.6e} Pa (largest load at any step {:.6e} N)",
        s.peak_force_n, s.displacement_at_peak_m, s.indirect_tensile_strength_pa, s.peak_force_any_step_n
    );
    if let Some(fb) = &s.first_break {
        // the peak is the curve's (its samples); a break between samples may come at a larger load,
        // never above the largest load of any step
        let (of, reference) = if fb.load_n > s.peak_force_n {
            ("the largest load", s.peak_force_any_step_n)
        } else {
            ("the peak", s.peak_force_n)
        };
        let _ = writeln!(
            o,
            "first break      {:.6e} N at {:.6e} m ({:.1}% of {of}): {} {:?} at ({:.4e}, {:.4e}) m, r/R = {:.3}",
            fb.load_n,
            fb.displacement_m,
            100.0 * fb.load_n / reference,
            fb.phases,
            fb.mode,
            fb.x_m,
            fb.y_m,
            fb.radius_fraction
        );
    }
    let _ = writeln!(o, "bonds broken     {} tensile, {} shear", s.bonds_broken[0], s.bonds_broken[1]);
    for p in &s.bonds_broken_by_pair {
        let _ = writeln!(
            o,
            "  {:<22} {:>7} tensile {:>7} shear  of {:>7} bonded",
            p.phases, p.tensile, p.shear, p.bonded_at_start
        );
    }
    let _ = writeln!(
        o,
        "force balance    top {:.6e} N, bottom {:.6e} N at the peak sample (|Δ|/top {:.3e}; worst over the curve {:.3e} of the peak)",
        s.force_balance.top_at_peak_n,
        s.force_balance.bottom_at_peak_n,
        s.force_balance.relative_at_peak,
        s.force_balance.max_relative
    );
    let _ = writeln!(
        o,
        "stop             {} (final load {:.3} of the peak) after {} steps, dt = {:.4e} s ({:.3}·dt_crit), {:.4e} s simulated, {} contact searches",
        s.stop,
        s.final_load_over_peak,
        s.steps,
        s.dt_s,
        s.dt_s / s.dt_crit_s,
        s.time_s,
        s.contact_searches
    );
    if let Some(dt0) = s.initial_dt_s {
        let _ = writeln!(
            o,
            "time step        reduced {} time(s) from {:.4e} s to {:.4e} s: contacts that formed during the run \
             stiffened the assembly, and each reduction keeps the step at the run's fraction of the new critical step",
            s.dt_reductions, dt0, s.dt_s
        );
    }
    if s.balls_ejected > 0 {
        let _ = writeln!(
            o,
            "ejected          {} ball(s) broke loose and left the domain (taken out of the run)",
            s.balls_ejected
        );
    }
    let _ = writeln!(
        o,
        "cost             {:.2} s wall, {:.3e} ball-steps/s (machine-dependent)",
        s.timing.wall_s, s.timing.ball_steps_per_s
    );
    if let Some(p) = &s.timing.profile {
        let total = p.search_s + p.ball_contacts_s + p.walls_s + p.integrate_s;
        let pct = |x: f64| 100.0 * x / total.max(f64::MIN_POSITIVE);
        let _ = writeln!(
            o,
            "step time        contacts + integration (fused) {:.1}%, walls {:.1}%, supports and bookkeeping {:.1}%, contact search {:.1}% ({:.3e} s per step)",
            pct(p.ball_contacts_s),
            pct(p.walls_s),
            pct(p.integrate_s),
            pct(p.search_s),
            total / p.steps.max(1) as f64
        );
    }
    o
}

/// The IDT force–displacement plot (like the paper's Fig. 15): load of the top strip, kN, against
/// its displacement, mm; one line per curve.
pub fn idt_curve_svg(names: &[String], curves: &[&[crate::lab::CurvePoint]]) -> Result<String> {
    let series: Vec<(String, Vec<(f64, f64)>)> = names
        .iter()
        .zip(curves)
        .map(|(n, c)| (n.clone(), c.iter().map(|p| (p.displacement_m * 1e3, p.top_force_n * 1e-3)).collect()))
        .collect();
    xy_svg("IDT: top strip load against its displacement", "strip displacement, mm", "load, kN", &series)
}

/// The specimen with its broken bonds drawn by mode (tensile red, shear blue), at the peak and at
/// the end, side by side; balls shaded by phase, strips in black.
pub fn cracks_svg(setup: &crate::lab::IdtSetup, m: &crate::lab::Measurements) -> String {
    use crate::contact::BondCheck;
    let model = &setup.model;
    let b = &model.balls;
    let d = setup.specimen.params.diameter_m;
    let px = 460.0;
    let k = px / (1.1 * d);
    let off = 0.05 * d;
    let mut o = String::new();
    let _ = write!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}"><rect width="100%" height="100%" fill="white"/>"#,
        w = 2.0 * px + 60.0,
        h = px + 60.0
    );
    let peak_breaks = m.breaks.iter().filter(|e| e.step <= m.peak_step).count();
    let panels = [
        (20.0, format!("at the peak: {peak_breaks} bonds broken")),
        (40.0 + px, format!("at the end ({}): {} bonds broken", m.stop.name(), m.breaks.len())),
    ];
    let shade = |g: u32| match model.group_names.get(g as usize).map(|s| s.as_str()) {
        Some("aggregate") => "rgb(200,190,160)",
        Some("rubber") => "rgb(90,90,90)",
        _ => "rgb(232,232,232)",
    };
    for (panel, (x0, title)) in panels.iter().enumerate() {
        let sx = |x: f64| x0 + (x + off) * k;
        let sy = |y: f64| 40.0 + px - (y + off) * k;
        let _ = write!(o, r#"<text x="{x0}" y="24" font-family="sans-serif" font-size="14">{title}</text>"#);
        for i in 0..b.len() {
            let _ = write!(
                o,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{:.2}" fill="{}"/>"#,
                sx(b.x_m[i]),
                sy(b.y_m[i]),
                b.radius_m[i] * k,
                shade(b.group[i])
            );
        }
        let limit = if panel == 0 { peak_breaks } else { m.breaks.len() };
        for e in &m.breaks[..limit] {
            let (i, j) = (e.i as usize, e.j as usize);
            let colour = if e.mode == BondCheck::TensileBreak { "rgb(214,39,40)" } else { "rgb(31,90,200)" };
            let _ = write!(
                o,
                r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}" stroke-width="2"/>"#,
                sx(b.x_m[i]),
                sy(b.y_m[i]),
                sx(b.x_m[j]),
                sy(b.y_m[j])
            );
        }
        for w in setup.top_walls.iter().chain(&setup.bottom_walls) {
            if let Some([a, c]) = model.walls[*w as usize].segment_m {
                let _ = write!(
                    o,
                    r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="black" stroke-width="3"/>"#,
                    sx(a[0]),
                    sy(a[1]),
                    sx(c[0]),
                    sy(c[1])
                );
            }
        }
    }
    let _ = write!(
        o,
        r#"<text x="20" y="{}" font-family="sans-serif" font-size="12">broken bonds: tensile (red), shear (blue); balls: aggregate (tan), mastic (grey), rubber (dark)</text></svg>"#,
        px + 52.0
    );
    o
}

/// The IDT twin check as text.
pub fn idt_twin_text(t: &crate::lab::IdtTwin) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "IDT twin check: {} ({} balls, bond strengths × {})", t.name, t.balls, t.strength_scale);
    let _ = writeln!(
        o,
        "static path: first break {:.6e} N at δ = {:.6e} m (contact {}); secant P(δ/2)/(δ/2) = {:.6e} N/m, tangent {:.6e} N/m; {} events, {} factorisations, {:.2} s; pin reaction {:.2e} of the load at the first break (≤ {:.2e} along the path)",
        t.static_first_break_load_n,
        t.static_first_break_displacement_m,
        t.static_first_break_contact,
        t.static_secant_stiffness_n_per_m,
        t.static_tangent_stiffness_n_per_m,
        t.static_events,
        t.static_factorisations,
        t.static_seconds,
        t.static_pin_reaction_at_first_break,
        t.static_pin_reaction_over_load
    );
    let _ = writeln!(
        o,
        "{:>10} {:>10} {:>14} {:>11} {:>14} {:>11} {:>9} {:>10} {:>9}",
        "rate mm/s", "v/c", "secant N/m", "dem/st-1", "first break N", "dem/st-1", "same", "steps", "wall s"
    );
    for r in &t.rates {
        let _ = writeln!(
            o,
            "{:>10} {:>10.3e} {:>14.6e} {:>+11.3e} {:>14.6e} {:>+11.3e} {:>9} {:>10} {:>9.2}",
            r.rate_mm_per_s,
            r.rate_over_wave_speed,
            r.secant_stiffness_n_per_m,
            r.stiffness_difference,
            r.first_break_load_n,
            r.first_break_difference,
            r.same_bond,
            r.steps,
            r.wall_s
        );
    }
    let _ = writeln!(
        o,
        "tolerances at the slowest rate: stiffness {:.1e}, first break {:.1e}: {}",
        t.stiffness_tolerance,
        t.first_break_tolerance,
        if t.pass { "PASS" } else { "FAIL" }
    );
    o
}

/// An SVG line plot of named `(x, y)` series (axes fitted to the data, legend upper right).
pub fn xy_svg(caption: &str, xdesc: &str, ydesc: &str, series: &[(String, Vec<(f64, f64)>)]) -> Result<String> {
    let colours = [
        RGBColor(0, 0, 0),
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
    ];
    let s: Vec<Series<'_>> = series
        .iter()
        .enumerate()
        .map(|(k, (l, pts))| (l.as_str(), colours[k % colours.len()], pts.clone(), false))
        .collect();
    line_plot_svg(caption, xdesc, ydesc, &s, SeriesLabelPosition::UpperRight)
}

/// `golden/static_modulus_vs_size.csv`: the static oracle's deficit `1 − E_app/E_∞` against the
/// number of rows, for every series of the finite-size law (9 significant digits: a real change of
/// 1e-9 relative shows as a diff). `v` must be a [`crate::lab::validate`]`(true)` run.
pub fn golden_modulus_vs_size_csv(v: &Validation) -> String {
    let mut text = String::from(
        "# series,rows,deficit_1_minus_eapp_over_einf (hcpdem static oracle, kn = kw = 1e5 N/m, R = 0.01 m, t = 1 m)\n",
    );
    for law in &v.finite_size {
        for (rows, deficit, _) in &law.points {
            let _ = writeln!(text, "{},{rows},{deficit:.9e}", law.series);
        }
    }
    text
}

/// `golden/validation.csv`: every row of the validation table, values only (no timings), 9
/// significant digits.
pub fn golden_validation_csv(v: &Validation) -> String {
    let mut text = String::from("# case,paper_theory,exact_theory,static_oracle,paper_dem\n");
    let f = |x: Option<f64>| x.map(|v| format!("{v:.9e}")).unwrap_or_default();
    for r in &v.rows {
        let _ = writeln!(
            text,
            "{},{},{},{},{}",
            r.case,
            f(r.paper_theory),
            f(Some(r.exact_theory)),
            f(Some(r.static_oracle)),
            f(r.paper_dem)
        );
    }
    text
}

// ---------------------------------------------------------------- the paper's Section 4 (issue 8)

fn mean_sd_text(s: &crate::lab::MeanSd, scale: f64, prec: usize) -> String {
    if s.n == 0 {
        "-".into()
    } else if s.sd.is_nan() {
        format!("{:.prec$}", s.mean * scale)
    } else {
        format!("{:.prec$} ± {:.prec$}", s.mean * scale, s.sd * scale)
    }
}

/// The Section 4 table as text: one row per calibration and mix (mean ± sample sd over the
/// seeds), the paper's lab and DEM peaks and our errors against them, the ratios to Mix 1; then
/// the exact calibration's micro-parameters (`exact`, when it ran) with the clamped ν said.
pub fn paper_text(stats: &[crate::lab::PaperStat], exact: Option<&[crate::specimen::ExactPhase]>) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<7} {:>3} {:>2} {:>16} {:>15} {:>15} {:>16} {:>7} {:>8} {:>7} {:>8} {:>5} {:>20}",
        "laws",
        "mix",
        "n",
        "peak kN",
        "S_t MPa",
        "δ_peak mm",
        "first break kN",
        "lab kN",
        "vs lab",
        "DEM kN",
        "vs DEM",
        "±2sd",
        "P/P_mix1 ours|lab|DEM"
    );
    for s in stats {
        let _ = writeln!(
            o,
            "{:<7} {:>3} {:>2} {:>16} {:>15} {:>15} {:>16} {:>7.2} {:>+7.1}% {:>7.2} {:>+7.1}% {:>5} {:>20}",
            s.calibration.name(),
            s.mix,
            s.peak_force_n.n,
            mean_sd_text(&s.peak_force_n, 1e-3, 3),
            mean_sd_text(&s.indirect_tensile_strength_pa, 1e-6, 3),
            mean_sd_text(&s.displacement_at_peak_m, 1e3, 3),
            mean_sd_text(&s.first_break_load_n, 1e-3, 3),
            s.paper_lab_peak_n * 1e-3,
            100.0 * s.error_vs_lab,
            s.paper_dem_peak_n * 1e-3,
            100.0 * s.error_vs_paper_dem,
            if s.lab_within_2sd { "yes" } else { "no" },
            format!(
                "{}|{:.3}|{:.3}",
                s.peak_over_mix1.map_or("-".into(), |r| format!("{r:.3}")),
                s.lab_over_mix1,
                s.paper_dem_over_mix1
            )
        );
    }
    let _ = writeln!(
        o,
        "(the paper's S_t = 2P/(πDt), D = 100 mm, t = 63 mm: lab {}; its DEM {} MPa; it prints no displacement at the peak)",
        crate::lab::PAPER_LAB_PEAK_N.map(|p| format!("{:.3}", crate::lab::paper_st_pa(p) * 1e-6)).join(", "),
        crate::lab::PAPER_DEM_PEAK_N.map(|p| format!("{:.3}", crate::lab::paper_st_pa(p) * 1e-6)).join(", ")
    );
    if let Some(phases) = exact {
        let _ = writeln!(
            o,
            "exact calibration (plane stress, Table 2's E, ν, σ, τ, μ; interface springs by the interface rule):"
        );
        for p in phases {
            let m = &p.micro;
            let shear = if m.shear_n == f64::MAX {
                "unbounded (ks = 0: no bond carries shear)".into()
            } else {
                format!("{:.4e} N", m.shear_n)
            };
            let nu = if p.clamped {
                format!("ν = {} CLAMPED to {:.4} (the HCP lattice's maximum, ks = 0)", p.poisson_asked, p.poisson_used)
            } else if p.poisson_asked.is_nan() {
                format!("ν = {:.4} (of its springs)", p.poisson_used)
            } else {
                format!("ν = {}", p.poisson_used)
            };
            let _ = writeln!(
                o,
                "  {:<9} kn = {:.4e} N/m, ks = {:.4e} N/m, T_f = {:.4e} N, S_f = {shear}; {nu}; lattice E = {:.4e} Pa",
                p.name, m.kn_n_per_m, m.ks_n_per_m, m.tensile_n, m.achieved_young_pa
            );
        }
    }
    o
}

const MIX_COLOURS: [RGBColor; 3] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44)];

/// The paper's Fig. 15c done across seeds: load against strip displacement per mix, every seed's
/// curve thin, the mean over the seeds bold with a ±1 sd band, and the paper's lab peak of the
/// mix as a dashed line; one panel per calibration.
pub fn paper_curves_svg(bands: &[crate::lab::CurveBand], runs: &[crate::lab::PaperRun]) -> Result<String> {
    let mut cals: Vec<crate::specimen::Calibration> = Vec::new();
    for b in bands {
        if !cals.contains(&b.calibration) {
            cals.push(b.calibration);
        }
    }
    if cals.is_empty() {
        return Err(Error::Invalid("no curves to plot".into()));
    }
    let x1 = runs.iter().filter_map(|r| r.curve.last().map(|p| p[0] * 1e3)).fold(0.0, f64::max).max(1e-6);
    let y1 = runs
        .iter()
        .flat_map(|r| r.curve.iter().map(|p| p[1] * 1e-3))
        .chain(crate::lab::PAPER_LAB_PEAK_N.map(|p| p * 1e-3))
        .fold(0.0, f64::max)
        * 1.08;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560 * cals.len() as u32, 500)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        for (area, cal) in root.split_evenly((1, cals.len())).iter().zip(&cals) {
            let mut chart = ChartBuilder::on(area)
                .caption(format!("IDT, {} laws: mean ± sd over seeds", cal.name()), ("sans-serif", 17))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..x1, 0.0..y1)
                .map_err(plot_err)?;
            chart.configure_mesh().x_desc("strip displacement, mm").y_desc("load, kN").draw().map_err(plot_err)?;
            for b in bands.iter().filter(|b| b.calibration == *cal) {
                let colour = MIX_COLOURS[(b.mix as usize + 2) % 3];
                for r in runs.iter().filter(|r| r.calibration == *cal && r.mix == b.mix) {
                    let pts = r.curve.iter().map(|p| (p[0] * 1e3, p[1] * 1e-3));
                    chart.draw_series(LineSeries::new(pts, colour.mix(0.3).stroke_width(1))).map_err(plot_err)?;
                }
                let full: Vec<usize> = (0..b.displacement_m.len()).filter(|&k| b.count[k] == b.runs).collect();
                if b.runs > 1 {
                    let upper = full.iter().map(|&k| (b.displacement_m[k] * 1e3, (b.mean_n[k] + b.sd_n[k]) * 1e-3));
                    let lower =
                        full.iter().rev().map(|&k| (b.displacement_m[k] * 1e3, (b.mean_n[k] - b.sd_n[k]) * 1e-3));
                    let outline: Vec<(f64, f64)> = upper.chain(lower).collect();
                    chart
                        .draw_series(std::iter::once(Polygon::new(outline, colour.mix(0.2).filled())))
                        .map_err(plot_err)?;
                }
                let mean = full.iter().map(|&k| (b.displacement_m[k] * 1e3, b.mean_n[k] * 1e-3));
                let style = colour.stroke_width(3);
                chart
                    .draw_series(LineSeries::new(mean, style))
                    .map_err(plot_err)?
                    .label(format!("Mix {} ({} seeds)", b.mix, b.runs))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                let lab = crate::lab::PAPER_LAB_PEAK_N[b.mix as usize - 1] * 1e-3;
                chart
                    .draw_series(DashedLineSeries::new(vec![(0.0, lab), (x1, lab)], 6, 4, colour.stroke_width(1)))
                    .map_err(plot_err)?
                    .label(format!("Mix {} lab peak {lab:.2} kN", b.mix))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(1)));
            }
            draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

/// The IDT trade-off sweep as text: per knob, each run's peak, first break, displacement at the
/// peak and cost, with the peak against its reference; then the seed noise floor per radius.
pub fn idt_tradeoff_text(rows: &[crate::lab::IdtTradeoffRow]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{:<8} {:>4} {:>7} {:>6} {:>8} {:>9} {:>5} {:>10} {:>11} {:>10} {:>10} {:>9} {:>9} {:>9}  reference",
        "varied",
        "seed",
        "R mm",
        "balls",
        "mm/s",
        "v/c",
        "α",
        "peak kN",
        "1st brk kN",
        "δ_peak mm",
        "steps",
        "wall s",
        "cpu s",
        "vs ref"
    );
    for r in rows {
        let p = &r.point;
        let _ = writeln!(
            o,
            "{:<8} {:>4} {:>7.3} {:>6} {:>8} {:>9.2e} {:>5} {:>10.4} {:>11.4} {:>10.4} {:>10} {:>9.1} {:>9.1} {:>+8.2}%  {}",
            p.varied,
            p.seed,
            p.ball_radius_m * 1e3,
            r.balls,
            p.rate_mm_per_s,
            r.rate_over_wave_speed,
            p.local_damping,
            r.peak_force_n * 1e-3,
            r.first_break_load_n * 1e-3,
            r.displacement_at_peak_m * 1e3,
            r.steps,
            r.wall_s,
            r.cpu_s,
            100.0 * r.peak_vs_reference,
            r.reference
        );
    }
    for (radius, cv, n) in crate::lab::seed_noise_floor(rows) {
        let _ = writeln!(
            o,
            "seed noise floor at R = {} mm: sd/mean of the peak {:.2}% over {n} seeds",
            radius * 1e3,
            100.0 * cv
        );
    }
    o
}

/// The IDT trade-off plot: the peak against its reference (%, `peak_vs_reference`) against the
/// rate (log), the radius and the damping, with the seed noise floor (±sd/mean, dashed) and ±1%
/// (dotted grey); and the cost (on-CPU seconds, log) against the rate per radius.
pub fn idt_tradeoff_svg(rows: &[crate::lab::IdtTradeoffRow]) -> Result<String> {
    let floor = crate::lab::seed_noise_floor(rows).iter().map(|f| f.1).fold(0.0, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 820)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        let panels = root.split_evenly((2, 2));
        let colours = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
        // series: (panel, label, points); panel 0 rate, 1 radius, 2 damping, 3 cost
        type Lines = Vec<(String, Vec<(f64, f64)>)>;
        let mut lines: [Lines; 4] = Default::default();
        let mut add = |panel: usize, label: String, x: f64, y: f64| match lines[panel].iter_mut().find(|l| l.0 == label)
        {
            Some(l) => l.1.push((x, y)),
            None => lines[panel].push((label, vec![(x, y)])),
        };
        for r in rows {
            let p = &r.point;
            let pct = 100.0 * r.peak_vs_reference;
            let rmm = p.ball_radius_m * 1e3;
            match p.varied.as_str() {
                "rate" => {
                    add(0, format!("R {rmm} mm"), p.rate_mm_per_s.log10(), pct);
                    add(3, format!("R {rmm} mm"), p.rate_mm_per_s.log10(), r.cpu_s.max(1e-3).log10());
                }
                "radius" => add(1, format!("{} mm/s", p.rate_mm_per_s), rmm, pct),
                "damping" => add(2, format!("{} mm/s, R {rmm} mm", p.rate_mm_per_s), p.local_damping, pct),
                _ => {}
            }
        }
        let titles = [
            ("peak vs the slowest rate, %", "log10 rate, mm/s", "peak / slowest − 1, %"),
            ("peak vs the finest radius, %", "ball radius R, mm", "peak / finest − 1, %"),
            ("peak vs α = 0.7, %", "local damping α", "peak / (α = 0.7) − 1, %"),
            ("cost of the rate sweep", "log10 rate, mm/s", "log10 CPU seconds"),
        ];
        for (k, area) in panels.iter().enumerate() {
            let pts = lines[k].iter().flat_map(|l| l.1.iter().copied());
            let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
            for (x, y) in pts.filter(|p| p.0.is_finite() && p.1.is_finite()) {
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
            }
            if !x0.is_finite() {
                continue;
            }
            if k < 3 {
                let band = (100.0 * floor).max(1.0);
                (y0, y1) = (y0.min(-band), y1.max(band));
            }
            let (xpad, ypad) = (0.05 * (x1 - x0).max(1e-3), 0.08 * (y1 - y0).max(1e-3));
            let (x0, x1, y0, y1) = (x0 - xpad, x1 + xpad, y0 - ypad, y1 + ypad);
            let mut chart = ChartBuilder::on(area)
                .caption(titles[k].0, ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(plot_err)?;
            chart.configure_mesh().x_desc(titles[k].1).y_desc(titles[k].2).draw().map_err(plot_err)?;
            if k < 3 {
                let grey = RGBColor(150, 150, 150).stroke_width(1);
                for y in [-1.0, 1.0] {
                    chart.draw_series(DashedLineSeries::new(vec![(x0, y), (x1, y)], 2, 3, grey)).map_err(plot_err)?;
                }
                let black = BLACK.stroke_width(1);
                for (n, y) in [-100.0 * floor, 100.0 * floor].into_iter().enumerate() {
                    let s = chart
                        .draw_series(DashedLineSeries::new(vec![(x0, y), (x1, y)], 8, 4, black))
                        .map_err(plot_err)?;
                    if n == 0 {
                        s.label(format!("seed noise ±{:.2}%", 100.0 * floor))
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], black));
                    }
                }
            }
            for (n, (label, data)) in lines[k].iter().enumerate() {
                let style = colours[n % colours.len()].stroke_width(2);
                let mut data = data.clone();
                data.sort_by(|a, b| a.0.total_cmp(&b.0));
                chart
                    .draw_series(LineSeries::new(data, style).point_size(3))
                    .map_err(plot_err)?
                    .label(label.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
            draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        root.present().map_err(plot_err)?;
    }
    Ok(svg)
}

// ------------------------------------------------------------ command-line tables

/// The table of `hcpdem idt --strip-sensitivity`: one row per run of
/// [`crate::campaign::strip_sensitivity`] (strip, width, first break, peak, `S_t`, bonds broken,
/// stop), under a line naming the mix, seed, radius and rate of the first.
pub fn strip_sensitivity_text(rows: &[crate::lab::IdtSummary]) -> String {
    let mut o = String::new();
    let Some(first) = rows.first() else {
        return "strip sensitivity: no run\n".into();
    };
    let _ = writeln!(
        o,
        "strip sensitivity: {} seed {}, R = {:.4e} m, {} mm/s",
        first.mix,
        first.seed,
        first.ball_radius_m,
        first.rate.rate_m_per_s * 1e3
    );
    let _ = writeln!(
        o,
        "{:>7} {:>9} {:>15} {:>14} {:>13} {:>14} {:>9} {:>9} {:>18}",
        "strip", "width mm", "first break N", "δ first m", "peak N", "δ peak m", "S_t MPa", "broken", "stop"
    );
    for r in rows {
        let (fb, fd) = r.first_break.as_ref().map_or(("-".to_string(), "-".to_string()), |f| {
            (format!("{:.6e}", f.load_n), format!("{:.6e}", f.displacement_m))
        });
        let _ = writeln!(
            o,
            "{:>7} {:>9.2} {:>15} {:>14} {:>13.6e} {:>14.6e} {:>9.4} {:>9} {:>18}",
            r.strip,
            r.strip_width_m * 1e3,
            fb,
            fd,
            r.peak_force_n,
            r.displacement_at_peak_m,
            r.indirect_tensile_strength_pa * 1e-6,
            r.bonds_broken[0] + r.bonds_broken[1],
            r.stop
        );
    }
    o
}

/// The table of `hcpdem idt --sla-rates`: the rate-free static curve of test `name` against the
/// DEM, one row per run of [`crate::lab::idt_sla_comparison`].
pub fn sla_text(name: &str, runs: &[crate::lab::SlaRun]) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{name}: rate-free static curve against the DEM (same supports, frictionless contacts)");
    let _ = writeln!(
        o,
        "{:<30} {:>13} {:>13} {:>8} {:>18} {:>10} {:>9}",
        "run", "peak N", "δ at peak m", "broken", "stop", "work", "wall s"
    );
    for r in runs {
        let _ = writeln!(
            o,
            "{:<30} {:>13.6e} {:>13.6e} {:>8} {:>18} {:>10} {:>9.2}",
            r.label,
            r.measurements.peak_load_n,
            r.measurements.peak_displacement_m,
            r.measurements.breaks.len(),
            r.stop(),
            r.work(),
            r.wall_s()
        );
    }
    let _ = writeln!(o, "work: linear solves (static) or DEM steps");
    o
}

/// The DEM column of `validate --dem`: the static oracle, this crate's DEM and the paper's DEM.
pub fn validation_dem_table(v: &Validation) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<34} {:>14} {:>14} {:>14} {:>12} {:>14}",
        "case (DEM column)", "static", "dem", "paper DEM", "dem/static-1", "dem/paper DEM"
    );
    for r in v.rows.iter().filter(|r| r.dem.is_some()) {
        let d = r.dem.unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "{:<34} {:>14.6e} {:>14.6e} {:>14} {:>+12.3e} {:>14}",
            r.case,
            r.static_oracle,
            d,
            r.paper_dem.map_or("-".to_string(), |p| format!("{p:.6e}")),
            d / r.static_oracle - 1.0,
            r.paper_dem.map_or("-".to_string(), |p| format!("{:.4}", d / p)),
        );
    }
    s
}

/// `hcpdem calibrate --table2`: `R·t` implied by the strength rows, then every row of Table 2
/// printed against its recomputation.
pub fn table2_text(radius_times_thickness_m2: f64, rows: &[crate::calibrate::Table2Row]) -> String {
    let (rt, t) = (radius_times_thickness_m2, crate::calibrate::PAPER_THICKNESS_M);
    let mut o = String::new();
    let _ = writeln!(o, "R·t implied by the strength rows: {rt:.6e} m²; with t = {t} m, R = {:.6e} m", rt / t);
    let _ =
        writeln!(o, "{:<10} {:<20} {:>12} {:>12} {:>8}  how", "material", "quantity", "printed", "recomputed", "ratio");
    for r in rows {
        let _ = writeln!(
            o,
            "{:<10} {:<20} {:>12.5e} {:>12.5e} {:>8.4}  {}",
            r.material, r.quantity, r.printed, r.recomputed, r.ratio, r.how
        );
    }
    o
}

/// `hcpdem calibrate`: the micro-parameters and what the lattice then has.
pub fn calibrate_text(micro: &crate::calibrate::Micro) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "kn = {:.6e} N/m, ks = {:.6e} N/m, T_f = {:.6e} N, S_f = {:.6e} N, μ = {}",
        micro.kn_n_per_m, micro.ks_n_per_m, micro.tensile_n, micro.shear_n, micro.friction
    );
    let _ = writeln!(
        o,
        "the lattice then has: E = {:.6e} Pa, ν = {:.6}, constrained modulus {:.6e} Pa",
        micro.achieved_young_pa, micro.achieved_poisson, micro.achieved_constrained_pa
    );
    let _ = writeln!(
        o,
        "first bond break: uniaxial tension at {:.6e} Pa, pure shear at {:.6e} Pa (worst direction)",
        micro.achieved_tensile_strength_pa, micro.achieved_shear_strength_pa
    );
    o
}

/// `hcpdem check SCENE` of a box scene: the two oracles' moduli, their difference against the
/// tolerance and the verdict; the first-break stresses when both have one.
pub fn twin_check_text(c: &crate::lab::TwinCheck) -> String {
    let mut text = format!(
        "{}: static {:.9e} Pa, dem {:.9e} Pa, difference {:+.3e} (tolerance {:.1e}) {}  [{} steps, {:.2} s]\n",
        c.scene,
        c.static_modulus_pa,
        c.dem_modulus_pa,
        c.relative_difference,
        c.tolerance,
        if c.pass { "PASS" } else { "FAIL" },
        c.dem.steps,
        c.dem.wall_s
    );
    if let (Some(a), Some(b)) = (c.static_first_break_stress_pa, c.dem_first_break_stress_pa) {
        text += &format!("  first break: static {a:.6e} Pa, dem {b:.6e} Pa, difference {:+.3e}\n", b / a - 1.0);
    }
    text
}
