//! CLI of the DEM solver: `run --solver dem`, `check`, `tradeoff`, `bench-dem` (issue 4).

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::Subcommand;
use indicatif::{ProgressBar, ProgressStyle};

use hcpdem::lab::{self, HistorySample};
use hcpdem::report;
use hcpdem::scene::Scene;

/// DEM subcommands.
#[derive(Subcommand)]
pub enum DemCommand {
    /// Run a scene with both oracles and print their difference against the stated tolerance
    /// (exit status 1 when it fails); or, with --results, grade another code's results file
    /// (the same as `hcpdem grade FILE`).
    Check {
        /// Scene files (TOML).
        #[arg(required_unless_present = "results")]
        scenes: Vec<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Grade this results file (JSON, CSV or the compact contact-force CSV, plain or gzip;
        /// spec/cases-export.md) against the oracle instead. Repeat to grade several files as one.
        /// Exit status: 0 pass, 1 a failure, 4 incomplete (required cases absent).
        #[arg(long, conflicts_with = "scenes")]
        results: Vec<PathBuf>,
        /// With --results: every case of the suite is required (the default; an incomplete file
        /// exits with status 4).
        #[arg(long, requires = "results", conflicts_with_all = ["allow_incomplete", "cases"])]
        require_all: bool,
        /// With --results: accept a file that reports only some cases (every row given must
        /// still pass).
        #[arg(long, requires = "results")]
        allow_incomplete: bool,
        /// With --results: the cases required, as ids or patterns with `*`, comma-separated
        /// (e.g. `scene.*,static.*`); cases outside them are still graded when reported.
        #[arg(long, requires = "results", value_delimiter = ',')]
        cases: Option<Vec<String>>,
    },
    /// Step a bonded HCP lattice (normal + shear springs, rotation) and print ball-steps per second.
    BenchDem {
        /// Balls in the lattice (a square-ish HCP box of about this many balls).
        #[arg(long, default_value_t = 100_000)]
        balls: u32,
        /// Steps to time.
        #[arg(long, default_value_t = 200)]
        steps: u64,
        /// SIMD path of the force pass: scalar, avx2 or avx512 (default: the widest this CPU
        /// supports; every path gives the same bits).
        #[arg(long)]
        path: Option<String>,
        /// Measure what a broken bond, a contact search and unbonded contacts cost instead
        /// (best of `--steps` repetitions).
        #[arg(long)]
        events: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Sweep loading rate, damping and time-step factor on the 40×80 and 60×120 HCP cases; write
    /// CSV and SVG of the error against the static oracle versus wall time and steps.
    Tradeoff {
        /// Output directory.
        #[arg(long, default_value = "tradeoff")]
        out: PathBuf,
        /// Only the 40×80 case and a reduced grid (for a quick look).
        #[arg(long)]
        quick: bool,
        /// Instead: the IDT's peak, first break and cost against rate, ball radius, damping and
        /// seed (`crate::paper::idt_tradeoff`).
        #[arg(long)]
        idt: bool,
    },
}

/// Run a scene with the DEM solver (`run SCENE --solver dem`).
pub fn run_scene(
    scene: &Scene,
    json: bool,
    contact_forces: Option<&Path>,
    history: Option<&Path>,
    allow_unconverged: bool,
) -> Result<()> {
    let bar = progress(json);
    let mut rows: Vec<HistorySample> = Vec::new();
    let started = std::time::Instant::now();
    let mut shown = false;
    let run = lab::dem_box_run(scene, &mut |s, frac| {
        rows.push(*s);
        if let Some(b) = &bar {
            // appear only once the run has lasted a couple of seconds
            if !shown && started.elapsed().as_secs_f64() > 2.0 {
                b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                b.enable_steady_tick(std::time::Duration::from_millis(500));
                shown = true;
            }
            b.set_position((frac * 1000.0) as u64);
        }
    })?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if let Some(path) = history {
        let mut text = format!("{}\n", HistorySample::CSV_HEADER);
        for r in &rows {
            text.push_str(&r.csv_row());
            text.push('\n');
        }
        hcpdem::fsio::write_atomic(path, text.as_bytes())?;
    }
    if let Some(path) = contact_forces {
        let mut text = String::from("i,j,fn_n,fs_n,bonded\n");
        let c = &run.measurements.contacts;
        for k in 0..c.len() {
            text.push_str(&format!("{},{},{:.12e},{:.12e},{}\n", c.i[k], c.j[k], c.fn_n[k], c.fs_n[k], c.bonded[k]));
        }
        hcpdem::fsio::write_atomic(path, text.as_bytes())?;
    }
    let rep = &run.report;
    let d = &rep.dem;
    let verdict = (!d.converged).then(|| {
        format!(
            "NOT CONVERGED: the mean force ratio {:.3e} did not fall below {:.1e} within dem.max_steps = {}; the numbers \
             below are not an equilibrium",
            d.final_ratio, d.target_ratio, d.steps
        )
    });
    let mut out = std::io::stdout().lock();
    if json {
        writeln!(out, "{}", serde_json::to_string_pretty(&rep)?)?;
    } else {
        if let Some(v) = &verdict {
            writeln!(out, "{v}")?;
        }
        write!(out, "{}", report::confined_text(&rep.confined))?;
        writeln!(
            out,
            "DEM: {} steps ({} {} + {} hold), dt = {:.4e} s = {:.3}·dt_crit, α = {}, final mean force ratio {:.3e} \
             (target {:.1e}, {}), {:.3} s wall, {:.3e} ball-steps/s",
            d.steps,
            rep.schedule.ramp_steps,
            if rep.schedule.profile.starts_with("servo") { "servo approach" } else { "ramp" },
            d.hold_steps,
            d.dt_s,
            d.dt_factor,
            d.local_damping,
            d.final_ratio,
            d.target_ratio,
            if d.converged { "converged" } else { "NOT converged" },
            d.wall_s,
            d.ball_steps_per_s
        )?;
        writeln!(
            out,
            "peak stress {:.6e} Pa; bonds broken (tension, shear) {:?}",
            rep.peak_stress_pa, rep.bonds_broken
        )?;
        if d.dt_reductions > 0 {
            writeln!(
                out,
                "time step: reduced {} time(s), to {:.4e} s, when contacts that formed stiffened the assembly",
                d.dt_reductions, d.dt_s
            )?;
        }
        if rep.bonds_broken != [0, 0] {
            writeln!(
                out,
                "note: bonds broke during the run, so the apparent modulus above is the secant stiffness of the damaged \
                 box and the first break is the measured one"
            )?;
        }
        if rep.schedule.profile.starts_with("servo") {
            writeln!(
                out,
                "servo: target {:.6e} Pa (compression positive), wall moved {:.6e} m inward; strain is the result",
                scene.dem.servo_stress_pa.unwrap_or(f64::NAN),
                rep.schedule.target_displacement_m
            )?;
        }
    }
    out.flush()?;
    match verdict {
        Some(v) if !allow_unconverged => Err(crate::Unconverged(v).into()),
        _ => Ok(()),
    }
}

fn progress(quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::with_draw_target(Some(1000), indicatif::ProgressDrawTarget::hidden());
    b.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {percent}% (ramp, then hold to equilibrium)")
            .ok()?,
    );
    Some(b)
}

/// Dispatch a DEM subcommand.
pub fn run(cmd: DemCommand) -> Result<()> {
    match cmd {
        DemCommand::Check { results, json, allow_incomplete, cases, .. } if !results.is_empty() => {
            let options = hcpdem::cases::GradeOptions { cases, allow_incomplete };
            crate::cases::check_results(&results, json, &options)
        }
        DemCommand::Check { scenes, json, .. } => check(&scenes, json),
        DemCommand::BenchDem { balls, steps, path, events: true, json } => {
            hcpdem::dynamics::bench::check_cost("--steps", balls, steps.saturating_mul(4))?;
            let path = path.map(|p| hcpdem::dynamics::SimdPath::parse(&p)).transpose()?;
            let e = hcpdem::dynamics::bench::event_costs(balls, steps.min(u32::MAX as u64) as u32, path)?;
            let mut out = std::io::stdout().lock();
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&e)?)?;
            } else {
                writeln!(
                    out,
                    "{} balls, {} contacts, path {}: step {:.3e} s; {} bonds broken in one step: +{:.3e} s per break; \
                     a contact search: +{:.3e} s; all contacts unbonded: step {:.3e} s",
                    e.balls,
                    e.contacts,
                    e.simd_path.name(),
                    e.step_s,
                    e.breaks,
                    e.per_break_s,
                    e.search_s,
                    e.unbonded_step_s
                )?;
            }
            Ok(())
        }
        DemCommand::BenchDem { balls, steps, path, events: false, json } => {
            let path = path.map(|p| hcpdem::dynamics::SimdPath::parse(&p)).transpose()?;
            let r = hcpdem::dynamics::bench::run(balls, steps, path)?;
            let mut out = std::io::stdout().lock();
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&r)?)?;
            } else {
                writeln!(
                    out,
                    "{} balls, {} contacts, {} steps in {:.3} s: {:.3e} ball-steps/s ({:.3e} contact-steps/s), single thread",
                    r.balls, r.contacts, r.steps, r.seconds, r.ball_steps_per_s, r.contact_steps_per_s
                )?;
                if let (Some(c), Some(b)) = (r.cpu_seconds, r.ball_steps_per_cpu_s) {
                    writeln!(out, "on-CPU time {c:.3} s: {b:.3e} ball-steps per CPU-second (shared machines)")?;
                }
                writeln!(
                    out,
                    "path {}; {:.0} B/ball, {:.1} B/contact ({:.3} lanes/contact); {:.0} B moved per ball-step; \
                     stream {:.1} GB/s → bandwidth bound {:.3e} ball-steps/s; digest {}",
                    r.simd_path.name(),
                    r.bytes_per_ball,
                    r.bytes_per_contact,
                    r.lanes_per_contact,
                    r.bytes_moved_per_ball_step,
                    r.stream_gb_per_s,
                    r.roofline_ball_steps_per_s,
                    r.digest
                )?;
            }
            Ok(())
        }
        DemCommand::Tradeoff { out, quick, idt: true } => crate::paper::idt_tradeoff(&out, quick),
        DemCommand::Tradeoff { out, quick, idt: false } => tradeoff(&out, quick),
    }
}

/// `check SCENE…`: the twin check of every scene ([`hcpdem::campaign::check_scenes`]); exit
/// status 1 when any fails.
fn check(paths: &[PathBuf], json: bool) -> Result<()> {
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let checks = hcpdem::campaign::check_scenes(&refs);
    let mut out = std::io::stdout().lock();
    if json {
        let values: Vec<&serde_json::Value> = checks.iter().map(|c| &c.json).collect();
        writeln!(out, "{}", serde_json::to_string_pretty(&values)?)?;
    } else {
        for c in &checks {
            write!(out, "{}", c.text)?;
        }
    }
    if !checks.iter().all(|c| c.pass) {
        bail!("twin check failed");
    }
    Ok(())
}

fn tradeoff(dir: &Path, quick: bool) -> Result<()> {
    // the set is checked before the (long) sweep and replaced as a whole after it
    let mut set = hcpdem::fsio::OutputSet::create(dir, &["tradeoff.csv", "tradeoff.svg"])?;
    let rows = lab::tradeoff(quick, &mut |r| crate::note!("{}", r.csv_row()))?;
    let mut csv = format!("{}\n", lab::TradeoffRow::CSV_HEADER);
    for r in &rows {
        csv.push_str(&r.csv_row());
        csv.push('\n');
    }
    set.write("tradeoff.csv", csv.as_bytes())?;
    report::tradeoff_plot(&rows, &set.path("tradeoff.svg"))?;
    set.commit()?;
    crate::note!("wrote {}/tradeoff.csv and tradeoff.svg", dir.display());
    Ok(())
}
