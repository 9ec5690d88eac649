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
    #[arg(long)]
    pub mix_file: Option<PathBuf>,
    /// RNG seed of the specimen.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Top strip speed, mm/s (the paper's "50 mm/s").
    #[arg(long, default_value_t = 50.0)]
    pub rate_mm_per_s: f64,
    /// Strip shape.
    #[arg(long, value_enum, default_value = "curved")]
    pub strip: StripArg,
    /// Strip width, m (ASTM D6931: 12.7 mm).
    #[arg(long, default_value_t = 0.0127)]
    pub strip_width_m: f64,
    /// Coulomb friction of the strip contacts.
    #[arg(long, default_value_t = 0.0)]
    pub strip_friction: f64,
    /// Stop post-peak when the load falls below this fraction of the peak.
    #[arg(long, default_value_t = 0.4)]
    pub stop_fraction_of_peak: f64,
    /// Stop when the strip has moved this far, m (default: 10% of the diameter).
    #[arg(long)]
    pub max_displacement_m: Option<f64>,
    /// HCP ball radius, m (default: Table 2's R = 4.76e-4 m).
    #[arg(long)]
    pub ball_radius_m: Option<f64>,
    /// Interface stiffness rule.
    #[arg(long, value_enum, default_value = "table2")]
    pub interface_rule: RuleArg,
    /// Local damping α.
    #[arg(long, default_value_t = 0.7)]
    pub local_damping: f64,
    /// Accept a rate above the quasi-static limit (v/c > 1e-3 of the mastic's P-wave speed).
    #[arg(long)]
    pub allow_dynamic: bool,
    /// Output directory for curve.csv, summary.json, curve.svg and cracks.svg (written as a set:
    /// into a temporary directory, then swapped in).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON (and no progress bar).
    #[arg(long)]
    pub json: bool,
    /// Instead of the test: the twin check (static path to the first break against the DEM at
    /// these rates, mm/s, comma-separated).
    #[arg(long, value_delimiter = ',')]
    pub twin_rates: Option<Vec<f64>>,
    /// Twin check: factor on every bond strength (the solvers are compared in the small-strain
    /// range; see `lab::idt_twin`).
    #[arg(long, default_value_t = 1.0)]
    pub twin_strength_scale: f64,
    /// The paper's Section 4 across mixes and seeds (`--paper`; see `crate::paper`).
    #[command(flatten)]
    pub paper: crate::paper::PaperArgs,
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
                max_displacement_m: self.max_displacement_m,
                allow_dynamic: self.allow_dynamic,
                ..Default::default()
            },
            dem: Default::default(),
            check: Default::default(),
        };
        scene.dem.local_damping = self.local_damping;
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

/// Run an IDT scene: build, run, write the output set, print the summary.
pub fn run_scene(scene: &IdtScene, out: Option<&Path>, json: bool) -> Result<()> {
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
    let mut o = std::io::stdout().lock();
    if json {
        writeln!(o, "{}", serde_json::to_string_pretty(&run.summary)?)?;
    } else {
        write!(o, "{}", report::idt_text(&run.summary))?;
    }
    Ok(())
}

/// `hcpdem idt ...`.
pub fn run(args: &IdtArgs) -> Result<()> {
    if args.paper.paper {
        return crate::paper::run(args);
    }
    if let Some(rates) = &args.twin_rates {
        if !twin(&args.scene(), rates, args.twin_strength_scale, args.json)? {
            anyhow::bail!("IDT twin check failed");
        }
        return Ok(());
    }
    run_scene(&args.scene(), args.out.as_deref(), args.json)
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

/// Write curve.csv, summary.json, curve.svg and cracks.svg into `dir` as one set: everything is
/// written into a temporary sibling directory first, then swapped in, so a failed run leaves the
/// previous set intact.
pub fn write_outputs(run: &IdtRun, dir: &Path) -> Result<()> {
    let files = vec![
        ("curve.csv".to_string(), curve_csv(run).into_bytes()),
        ("summary.json".to_string(), (serde_json::to_string_pretty(&run.summary)? + "\n").into_bytes()),
        (
            "curve.svg".to_string(),
            report::idt_curve_svg(std::slice::from_ref(&run.summary.name), &[&run.curve])?.into_bytes(),
        ),
        ("cracks.svg".to_string(), report::cracks_svg(&run.setup, &run.measurements).into_bytes()),
    ];
    crate::output::write_set(dir, &files).with_context(|| format!("writing the IDT output set {}", dir.display()))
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
