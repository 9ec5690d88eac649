//! CLI of the IDT test: `hcpdem idt`, and `hcpdem run idt.toml`.

use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use hcpdem::lab::{self, BondBreak, IdtRun, IdtTest, Observer, Sample};
use hcpdem::report;
use hcpdem::scene::{IdtScene, IdtSpec, SpecimenSpec, StripShape};

use crate::specimen::RuleArg;

/// Strip shape.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum StripArg {
    /// ASTM D6931 strips, concave with the specimen's radius.
    Curved,
    /// Flat platens.
    Flat,
}

/// `hcpdem idt`: the indirect tensile test on a virtual specimen.
#[derive(Args)]
pub struct IdtArgs {
    /// Mix number of Table 1 (1, 2, 3).
    #[arg(long, default_value_t = 1)]
    pub mix: u32,
    /// A user mix file (TOML or JSON) instead of --mix.
    #[arg(long, conflicts_with = "mix")]
    pub mix_file: Option<PathBuf>,
    /// RNG seed of the specimen.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Top strip speed, mm/s (the paper's "50 mm/s").
    #[arg(long, allow_negative_numbers = true, default_value_t = 50.0)]
    pub rate_mm_per_s: f64,
    /// Strip shape.
    #[arg(long, value_enum, default_value = "curved")]
    pub strip: StripArg,
    /// Strip width, m (ASTM D6931: 12.7 mm).
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0127)]
    pub strip_width_m: f64,
    /// Coulomb friction of the strip contacts.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub strip_friction: f64,
    /// Stop post-peak when the load falls below this fraction of the peak.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.4)]
    pub stop_fraction_of_peak: f64,
    /// The post-peak stop reads the load averaged over this much strip travel, m (0: the load of
    /// each step).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-4)]
    pub stop_hold_m: f64,
    /// Stop when the strip has moved this far, m (default: 10% of the diameter).
    #[arg(long, allow_negative_numbers = true)]
    pub max_displacement_m: Option<f64>,
    /// Step budget (default: the steps to the displacement limit plus 10%, refused beyond 1e9
    /// steps; a budget given here accepts its cost).
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// HCP ball radius, m (default: Table 2's R = 4.76e-4 m).
    #[arg(long, allow_negative_numbers = true)]
    pub ball_radius_m: Option<f64>,
    /// Interface stiffness rule.
    #[arg(long, value_enum, default_value = "table2")]
    pub interface_rule: RuleArg,
    /// Local damping α.
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.7)]
    pub local_damping: f64,
    /// Accept a rate above the quasi-static limit (v/c > 1e-3 of the mastic's P-wave speed).
    #[arg(long)]
    pub allow_dynamic: bool,
    /// Measure where the DEM step's time goes (reported in the summary's timing; one test only).
    #[arg(long, conflicts_with_all = ["twin_rates", "sla_rates", "strip_sensitivity", "paper"])]
    pub profile: bool,
    /// Output directory for curve.csv, summary.json, curve.svg and cracks.svg (written as a set:
    /// into a temporary directory, then swapped in).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON (and no progress bar).
    #[arg(long)]
    pub json: bool,
    /// Accept a run whose step budget ended before its stop: exit 0 instead of 3 (one test only).
    #[arg(long, conflicts_with_all = ["twin_rates", "sla_rates", "strip_sensitivity", "paper"])]
    pub allow_unconverged: bool,
    /// Instead of the test: the twin check (static path to the first break against the DEM at
    /// these rates, mm/s, comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        conflicts_with_all = ["sla_rates", "strip_sensitivity", "paper", "out"]
    )]
    pub twin_rates: Option<Vec<f64>>,
    /// Twin check: factor on every bond strength (the solvers are compared in the small-strain
    /// range; see `lab::idt_twin`).
    #[arg(long, allow_negative_numbers = true, requires = "twin_rates")]
    pub twin_strength_scale: Option<f64>,
    /// Instead of the test: the rate-free static curve to the peak (sequentially linear analysis)
    /// against DEM curves at these rates, mm/s, under the static path's assumptions (with --out:
    /// sla.csv and sla.svg).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true, conflicts_with_all = ["strip_sensitivity", "paper"])]
    pub sla_rates: Option<Vec<f64>>,
    /// Instead of the test: its sensitivity to the strips — curved and flat, each at these widths,
    /// m (comma-separated), all else as given; prints the first break and the peak of each.
    #[arg(
        long,
        value_delimiter = ',',
        allow_negative_numbers = true,
        conflicts_with_all = ["paper", "out", "strip", "strip_width_m"]
    )]
    pub strip_sensitivity: Option<Vec<f64>>,
    /// The paper's Section 4 across mixes and seeds (`--paper`; see `crate::paper`).
    #[command(flatten)]
    pub paper: crate::paper::PaperArgs,
}

/// The IDT scene's keys and the flags of `hcpdem idt` that set them: the library's errors (in the
/// scene's words) are reported in the flags' ([`hcpdem::Error::renamed`]).
pub const IDT_WORDS: [(&str, &str); 15] = [
    ("specimen.ball_radius_m", "--ball-radius-m"),
    ("specimen.mix_file", "--mix-file"),
    ("specimen.mix", "--mix"),
    ("specimen.seed", "--seed"),
    ("specimen.interface_rule", "--interface-rule"),
    ("idt.rate_mm_per_s", "--rate-mm-per-s"),
    ("idt.strip_width_m", "--strip-width-m"),
    ("idt.strip_friction", "--strip-friction"),
    ("idt.stop_fraction_of_peak", "--stop-fraction-of-peak"),
    ("idt.stop_hold_m", "--stop-hold-m"),
    ("idt.max_displacement_m", "--max-displacement-m"),
    ("idt.max_steps", "--max-steps"),
    ("idt.allow_dynamic = true", "--allow-dynamic"),
    ("dem.local_damping", "--local-damping"),
    ("use flat strips", "use --strip flat"),
];

/// `error` (of the library, in the IDT scene's words) in the words of `hcpdem idt`'s flags, with
/// `extra` pairs for a sweep's own flags.
pub fn in_flags(error: anyhow::Error, extra: &[(String, String)]) -> anyhow::Error {
    match error.downcast::<hcpdem::Error>() {
        Ok(e) => {
            let mut words: Vec<(&str, &str)> = IDT_WORDS.to_vec();
            words.extend(extra.iter().map(|(a, b)| (a.as_str(), b.as_str())));
            e.renamed(&words).into()
        }
        Err(other) => other,
    }
}

/// The words of a sweep's values: `rates_mm_per_s[k]` is value `k + 1` of `flag`.
fn sweep_words(flag: &str, values: usize) -> Vec<(String, String)> {
    let mut w: Vec<(String, String)> =
        (0..values).map(|k| (format!("rates_mm_per_s[{k}]"), format!("{flag} (value {})", k + 1))).collect();
    w.push(("strength_scale".into(), "--twin-strength-scale".into()));
    w
}

impl IdtArgs {
    /// The scene these arguments describe.
    pub fn scene(&self) -> IdtScene {
        let mut scene = IdtScene {
            name: None,
            specimen: SpecimenSpec {
                mix: self.mix,
                mix_file: self.mix_file.clone(),
                seed: self.seed,
                ball_radius_m: self.ball_radius_m,
                interface_rule: match self.interface_rule {
                    RuleArg::Table2 => hcpdem::scene::InterfaceRuleKey::Table2,
                    RuleArg::Eq22 => hcpdem::scene::InterfaceRuleKey::Eq22,
                },
                ..Default::default()
            },
            idt: IdtSpec {
                strip: match self.strip {
                    StripArg::Curved => StripShape::Curved,
                    StripArg::Flat => StripShape::Flat,
                },
                strip_width_m: self.strip_width_m,
                strip_friction: self.strip_friction,
                rate_mm_per_s: self.rate_mm_per_s,
                stop_fraction_of_peak: self.stop_fraction_of_peak,
                stop_hold_m: self.stop_hold_m,
                max_displacement_m: self.max_displacement_m,
                max_steps: self.max_steps,
                allow_dynamic: self.allow_dynamic,
                ..Default::default()
            },
            dem: Default::default(),
            check: Default::default(),
        };
        scene.dem.local_damping = self.local_damping;
        scene.dem.profile = self.profile;
        scene
    }
}

/// The progress bar: load against the peak so far.
struct Progress {
    bar: Option<ProgressBar>,
    peak_n: f64,
}

impl Observer for Progress {
    fn sample(&mut self, s: &Sample, fraction: f64) {
        self.peak_n = self.peak_n.max(s.load_n);
        if let Some(b) = &self.bar {
            b.set_position((fraction * 1000.0) as u64);
            b.set_message(format!(
                "P = {:.3} kN (peak {:.3} kN), δ = {:.4} mm, {} bonds broken",
                s.load_n * 1e-3,
                self.peak_n * 1e-3,
                s.displacement_m * 1e3,
                s.bonds_broken[0] + s.bonds_broken[1]
            ));
        }
    }
    fn bond_break(&mut self, _e: &BondBreak) {}
}

fn bar(quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
    b.set_style(ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {msg}").ok()?);
    Some(b)
}

/// Run an IDT scene: build, run, write the output set, print the summary. A run whose step budget
/// ended before its stop (post-peak or the displacement limit) is an [`crate::Unconverged`] error
/// unless `allow_unconverged`.
pub fn run_scene(scene: &IdtScene, out: Option<&Path>, json: bool, allow_unconverged: bool) -> Result<()> {
    let test = IdtTest::from_scene(scene)?;
    let setup = test.setup(|_| {})?;
    let mut progress = Progress { bar: bar(json), peak_n: 0.0 };
    let run = lab::run_idt(&test, setup, &mut progress)?;
    if let Some(b) = progress.bar {
        b.finish_and_clear();
    }
    if let Some(dir) = out {
        write_outputs(&run, dir)?;
    }
    let verdict = (run.summary.stop == "max_steps").then(|| {
        format!(
            "NOT FINISHED: the step budget ({} steps) ended before the post-peak stop or the displacement limit; the \
             peak below may not be the test's",
            run.summary.steps
        )
    });
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&run.summary)?)?;
    } else {
        if let Some(v) = &verdict {
            writeln!(o, "{v}")?;
        }
        write!(o, "{}", report::idt_text(&run.summary))?;
    }
    o.flush()?;
    match verdict {
        Some(v) if !allow_unconverged => Err(crate::Unconverged(v).into()),
        _ => Ok(()),
    }
}

/// The files of an IDT output set (`idt --out`, `run idt.toml --out`, each run of `--paper`).
pub const IDT_FILES: [&str; 4] = ["curve.csv", "summary.json", "curve.svg", "cracks.svg"];

/// The files of `idt --sla-rates … --out`.
const SLA_FILES: [&str; 2] = ["sla.csv", "sla.svg"];

/// `hcpdem idt ...`: every error in the words of its flags.
pub fn run(args: &IdtArgs) -> Result<()> {
    let extra = match (&args.twin_rates, &args.sla_rates) {
        (Some(r), _) => sweep_words("--twin-rates", r.len()),
        (_, Some(r)) => sweep_words("--sla-rates", r.len()),
        _ => Vec::new(),
    };
    run_mode(args).map_err(|e| in_flags(e, &extra))
}

fn run_mode(args: &IdtArgs) -> Result<()> {
    // clap drops a requirement that conflicts with a present option: these are checked here
    if let Some(opt) = args.paper.misplaced() {
        return Err(crate::Usage(format!("{opt} applies only with --paper")).into());
    }
    if args.twin_strength_scale.is_some() && args.twin_rates.is_none() {
        return Err(crate::Usage("--twin-strength-scale applies only with --twin-rates".into()).into());
    }
    if args.paper.paper {
        return crate::paper::run(args);
    }
    // the mix file against the output directory, before anything runs
    let mut guard = hcpdem::fsio::Guard::new();
    if let Some(m) = &args.mix_file {
        guard.input("--mix-file", m);
    }
    if let Some(d) = &args.out {
        guard.output_set_of("--out", d, if args.sla_rates.is_some() { &SLA_FILES } else { &IDT_FILES });
    }
    guard.check()?;
    if let Some(rates) = &args.twin_rates {
        if !twin(&args.scene(), rates, args.twin_strength_scale.unwrap_or(1.0), args.json)? {
            anyhow::bail!("IDT twin check failed");
        }
        return Ok(());
    }
    if let Some(widths) = &args.strip_sensitivity {
        return strip_sensitivity(&args.scene(), widths, args.json);
    }
    if let Some(rates) = &args.sla_rates {
        return sla(&args.scene(), rates, args.out.as_deref(), args.json);
    }
    run_scene(&args.scene(), args.out.as_deref(), args.json, args.allow_unconverged)
}

/// The IDT with curved and flat strips at each of `widths_m`.
fn strip_sensitivity(base: &IdtScene, widths_m: &[f64], json: bool) -> Result<()> {
    // every width is checked (both shapes) before the first run
    let mut tests = Vec::new();
    for shape in [StripShape::Curved, StripShape::Flat] {
        for (k, &w) in widths_m.iter().enumerate() {
            let mut scene = base.clone();
            scene.idt.strip = shape;
            scene.idt.strip_width_m = w;
            let test = IdtTest::from_scene(&scene).map_err(|e| {
                e.renamed(&[(
                    "idt.strip_width_m",
                    &format!("--strip-sensitivity (value {}, {} strip)", k + 1, shape.name()),
                )])
            })?;
            tests.push(test);
        }
    }
    let mut rows = Vec::new();
    for test in &tests {
        let setup = test.setup(|_| {})?;
        let run = lab::run_idt(test, setup, &mut lab::Quiet)?;
        rows.push(run.summary);
    }
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&rows)?)?;
        return Ok(());
    }
    writeln!(
        o,
        "strip sensitivity: {} seed {}, R = {:.4e} m, {} mm/s",
        rows[0].mix,
        rows[0].seed,
        rows[0].ball_radius_m,
        rows[0].rate.rate_m_per_s * 1e3
    )?;
    writeln!(
        o,
        "{:>7} {:>9} {:>15} {:>14} {:>13} {:>14} {:>9} {:>9} {:>18}",
        "strip", "width mm", "first break N", "δ first m", "peak N", "δ peak m", "S_t MPa", "broken", "stop"
    )?;
    for r in &rows {
        let (fb, fd) = r.first_break.as_ref().map_or(("-".to_string(), "-".to_string()), |f| {
            (format!("{:.6e}", f.load_n), format!("{:.6e}", f.displacement_m))
        });
        writeln!(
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
        )?;
    }
    Ok(())
}

/// The static curve to the peak against DEM curves at `rates`.
fn sla(scene: &IdtScene, rates: &[f64], out: Option<&Path>, json: bool) -> Result<()> {
    let test = IdtTest::from_scene(scene)?;
    let setup = test.setup(|_| {})?;
    let runs = lab::idt_sla_comparison(&test, &setup, rates, 1_000_000)?;
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&runs)?)?;
    } else {
        writeln!(o, "{}: rate-free static curve against the DEM (same supports, frictionless contacts)", test.name)?;
        writeln!(
            o,
            "{:<30} {:>13} {:>13} {:>8} {:>18} {:>10} {:>9}",
            "run", "peak N", "δ at peak m", "broken", "stop", "work", "wall s"
        )?;
        for r in &runs {
            writeln!(
                o,
                "{:<30} {:>13.6e} {:>13.6e} {:>8} {:>18} {:>10} {:>9.2}",
                r.label,
                r.measurements.peak_load_n,
                r.measurements.peak_displacement_m,
                r.measurements.breaks.len(),
                r.stop(),
                r.work(),
                r.wall_s()
            )?;
        }
        writeln!(o, "work: linear solves (static) or DEM steps")?;
    }
    if let Some(dir) = out {
        let mut csv = String::from("run,strip_displacement_m,load_n\n");
        for r in &runs {
            for (d, p) in &r.curve() {
                csv.push_str(&format!("{},{:.8e},{:.8e}\n", r.label, d, p));
            }
        }
        let series: Vec<(String, Vec<(f64, f64)>)> = runs
            .iter()
            .map(|r| (r.label.clone(), r.curve().iter().map(|&(d, p)| (d * 1e3, p * 1e-3)).collect()))
            .collect();
        let svg = report::xy_svg(
            "IDT: rate-free static path against the DEM",
            "strip displacement, mm",
            "load, kN",
            &series,
        )?;
        let mut set = hcpdem::fsio::OutputSet::create(dir, &SLA_FILES)?;
        set.write("sla.csv", csv.as_bytes())?;
        set.write("sla.svg", svg.as_bytes())?;
        set.commit()?;
    }
    Ok(())
}

/// The IDT twin check of a scene at `rates` mm/s; prints the table (or JSON).
pub fn twin(scene: &IdtScene, rates: &[f64], strength_scale: f64, json: bool) -> Result<bool> {
    let test = IdtTest::from_scene(scene)?;
    let setup = test.setup(|_| {})?;
    let t = lab::idt_twin(&test, &setup, rates, strength_scale)?;
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&t)?)?;
    } else {
        write!(o, "{}", report::idt_twin_text(&t))?;
    }
    Ok(t.pass)
}

/// Write curve.csv, summary.json, curve.svg and cracks.svg into `dir` as one set
/// ([`hcpdem::fsio::OutputSet`]): everything is written into a staging directory first and then
/// swapped in, so a failed run leaves the previous set intact.
pub fn write_outputs(run: &IdtRun, dir: &Path) -> Result<()> {
    let mut set = hcpdem::fsio::OutputSet::create(dir, &IDT_FILES)?;
    set.write("curve.csv", curve_csv(run).as_bytes())?;
    set.write("summary.json", (serde_json::to_string_pretty(&run.summary)? + "\n").as_bytes())?;
    let svg = report::idt_curve_svg(std::slice::from_ref(&run.summary.name), &[&run.curve])?;
    set.write("curve.svg", svg.as_bytes())?;
    set.write("cracks.svg", report::cracks_svg(&run.setup, &run.measurements).as_bytes())?;
    set.commit().with_context(|| format!("writing the IDT output set {}", dir.display()))?;
    Ok(())
}

fn curve_csv(run: &IdtRun) -> String {
    let mut s = String::from(lab::CurvePoint::CSV_HEADER);
    s.push('\n');
    for p in &run.curve {
        s.push_str(&p.csv_row());
        s.push('\n');
    }
    s
}
