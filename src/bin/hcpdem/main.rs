//! The `hcpdem` command line.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand, ValueEnum};

use hcpdem::calibrate::{self, Flavour, Macro, Plane};
use hcpdem::lab;
use hcpdem::lattice::LatticeKind;
use hcpdem::report;

mod cases;
mod dem;
mod export;
mod golden;
mod idt;
mod paper;
mod specimen;

#[derive(Parser)]
#[command(
    name = "hcpdem",
    version,
    about = "Reference 2D DEM on the HCP lattice (Zhou et al. 2023): theory, static oracle, validation"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum SolverArg {
    /// The static lattice stiffness solve (faer sparse Cholesky).
    Static,
    /// The explicit DEM solver.
    Dem,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum FlavourArg {
    /// Table 2's formulas as printed.
    Paper,
    /// Exact lattice theory, plane stress.
    Exact,
    /// Exact lattice theory, plane strain.
    ExactPlaneStrain,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's Section 2 as a table: theory, exact theory, static oracle, paper's DEM.
    Validate {
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
        /// Also write SVG figures (answers to Figs. 6, 8, 9) into this directory.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Skip the larger sizes (100×200, 200×400) of the finite-size law.
        #[arg(long)]
        quick: bool,
        /// Also run the explicit DEM on every modulus and bond case (adds a DEM column; ~30 s).
        #[arg(long)]
        dem: bool,
    },
    /// Run a scene file.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Which oracle.
        #[arg(long, value_enum, default_value = "static")]
        solver: SolverArg,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Write every contact force as CSV (i, j, fn_n, fs_n) to this file.
        #[arg(long)]
        contact_forces: Option<PathBuf>,
        /// DEM only: write the run's history (wall force, energies, force ratio) as CSV.
        #[arg(long)]
        history: Option<PathBuf>,
        /// IDT scenes: the output directory (curve.csv, summary.json, curve.svg, cracks.svg).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Accept a DEM run that ended without meeting its criterion (equilibrium, post-peak)
        /// within its step budget: exit 0 instead of 3 (the report still says so first).
        #[arg(long)]
        allow_unconverged: bool,
    },
    /// Macro-properties → micro-parameters (and Table 2 recomputed with --table2).
    Calibrate {
        /// Lattice.
        #[arg(long, value_enum, default_value = "hcp")]
        lattice: LatticeArg,
        /// Formulas.
        #[arg(long, value_enum, default_value = "exact")]
        flavour: FlavourArg,
        /// Young's modulus, Pa.
        #[arg(long, allow_negative_numbers = true, default_value_t = 20e9)]
        young_pa: f64,
        /// Poisson's ratio.
        #[arg(long, allow_negative_numbers = true, default_value_t = 0.2)]
        poisson: f64,
        /// Tensile strength, Pa.
        #[arg(long, allow_negative_numbers = true, default_value_t = 15.27e6)]
        tensile_strength_pa: f64,
        /// Shear strength, Pa.
        #[arg(long, allow_negative_numbers = true, default_value_t = 30.54e6)]
        shear_strength_pa: f64,
        /// Friction coefficient.
        #[arg(long, allow_negative_numbers = true, default_value_t = 1.07)]
        friction: f64,
        /// Ball radius, m (default: Table 2's inferred R = 4.762e-4 m).
        #[arg(long, allow_negative_numbers = true)]
        radius_m: Option<f64>,
        /// Thickness, m (default: the paper's 0.063 m).
        #[arg(long, allow_negative_numbers = true, default_value_t = 0.063)]
        thickness_m: f64,
        /// Print Table 2, recomputed, instead.
        #[arg(long)]
        table2: bool,
        /// JSON output.
        #[arg(long)]
        json: bool,
    },
    /// The indirect tensile (IDT) test of the paper's Section 4 on a virtual specimen: writes
    /// curve.csv, summary.json, curve.svg and cracks.svg with --out.
    Idt(idt::IdtArgs),
    #[command(flatten)]
    Dem(dem::DemCommand),
    #[command(flatten)]
    Specimen(specimen::SpecimenCommand),
    #[command(flatten)]
    Cases(cases::CasesCommand),
    #[command(flatten)]
    Export(export::ExportCommand),
    /// Golden curves: compare two curves within tolerances (`golden diff`), make a golden file.
    #[command(subcommand)]
    Golden(golden::GoldenCommand),
}

/// The library's names of `calibrate`'s inputs and its flags.
const CALIBRATE_WORDS: [(&str, &str); 7] = [
    ("young_pa", "--young-pa"),
    ("poisson", "--poisson"),
    ("tensile_strength_pa", "--tensile-strength-pa"),
    ("shear_strength_pa", "--shear-strength-pa"),
    ("friction", "--friction"),
    ("radius_m", "--radius-m"),
    ("thickness_m", "--thickness-m"),
];

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
enum LatticeArg {
    /// Triangular.
    Hcp,
    /// Square.
    Scc,
}

/// A run that finished without meeting its criterion (the DEM's equilibrium, or the IDT's
/// post-peak stop) within its step budget: exit status [`EXIT_UNCONVERGED`], unless
/// `--allow-unconverged`.
#[derive(Debug)]
pub struct Unconverged(pub String);

impl std::fmt::Display for Unconverged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (exit status 3; --allow-unconverged accepts it)", self.0)
    }
}

impl std::error::Error for Unconverged {}

/// Exit status of a run that did not meet its criterion.
pub const EXIT_UNCONVERGED: u8 = 3;

/// A command-line usage error found after parsing (options that conflict given what a scene file
/// holds, e.g. `--history` with an IDT scene): printed like clap's own and exit status 2.
#[derive(Debug)]
pub struct Usage(pub String);

impl std::fmt::Display for Usage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl std::error::Error for Usage {}

/// Exit status of a usage error (clap's).
pub const EXIT_USAGE: u8 = 2;

/// Write a line to stderr; a failing stderr is ignored (never a panic).
#[macro_export]
macro_rules! note {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

fn main() -> std::process::ExitCode {
    match run(Cli::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            note!("error: {e:#}");
            if e.downcast_ref::<Unconverged>().is_some() {
                std::process::ExitCode::from(EXIT_UNCONVERGED)
            } else if e.downcast_ref::<cases::Incomplete>().is_some() {
                std::process::ExitCode::from(cases::EXIT_INCOMPLETE)
            } else if e.downcast_ref::<Usage>().is_some() {
                note!("\nFor more information, try '--help'.");
                std::process::ExitCode::from(EXIT_USAGE)
            } else {
                std::process::ExitCode::FAILURE
            }
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match cli.command {
        Command::Validate { json, plots, quick, dem: with_dem } => {
            let v = lab::validate_with_dem(!quick, with_dem)?;
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&v)?)?;
            } else {
                write!(out, "{}", report::validation_table(&v))?;
                writeln!(out)?;
                write!(out, "{}", report::finite_size_table(&v))?;
                if with_dem {
                    writeln!(out)?;
                    write!(out, "{}", report::validation_dem_table(&v))?;
                }
            }
            if let Some(dir) = plots {
                let names = [
                    "fig6_modulus_vs_size_no_bond.svg",
                    "fig8_modulus_vs_size_bonded.svg",
                    "fig9_modulus_vs_direction.svg",
                ];
                hcpdem::fsio::Guard::new().output_set("--plots", &dir).check()?;
                let set = hcpdem::fsio::OutputSet::create(&dir, &names)?;
                let written = report::validation_plots(&v, set.staging_dir())?;
                set.commit()?;
                for p in written {
                    note!("wrote {}", dir.join(p.file_name().unwrap_or_default()).display());
                }
            }
        }
        Command::Run { scene: scene_path, solver, json, contact_forces, history, out: out_dir, allow_unconverged } => {
            let scene = hcpdem::scene::AnyScene::from_file(&scene_path)?;
            // every input (the scene, and a mix file it names) against every output, before anything runs
            let mut guard = hcpdem::fsio::Guard::new();
            guard.input("SCENE", &scene_path);
            if let hcpdem::scene::AnyScene::Idt(s) = &scene
                && let Some(mix) = &s.specimen.mix_file
            {
                guard.input(&format!("specimen.mix_file of {}", scene_path.display()), mix);
            }
            for (key, p) in [("--contact-forces", &contact_forces), ("--history", &history)] {
                if let Some(p) = p {
                    guard.output_file(key, p);
                }
            }
            if let Some(dir) = &out_dir {
                guard.output_set_of("--out", dir, &idt::IDT_FILES);
            }
            let scene = match scene {
                hcpdem::scene::AnyScene::Box(s) => {
                    if out_dir.is_some() {
                        return Err(Usage(format!(
                            "--out: {} is a box scene, whose outputs are --contact-forces and --history (--out is the \
                             output directory of an IDT scene)",
                            scene_path.display()
                        ))
                        .into());
                    }
                    if history.is_some() && solver == SolverArg::Static {
                        return Err(Usage(
                            "--history is the DEM's history: give --solver dem (the static oracle has one state)"
                                .into(),
                        )
                        .into());
                    }
                    guard.check()?;
                    s
                }
                hcpdem::scene::AnyScene::Idt(s) => {
                    if solver == SolverArg::Static {
                        bail!("an IDT scene runs with --solver dem (the static oracle of an IDT is `hcpdem check`)");
                    }
                    if contact_forces.is_some() || history.is_some() {
                        return Err(Usage(format!(
                            "--contact-forces and --history are outputs of a box scene; {} is an IDT scene, whose \
                             curve, summary and plots go to --out DIR",
                            scene_path.display()
                        ))
                        .into());
                    }
                    guard.check()?;
                    return idt::run_scene(&s, out_dir.as_deref(), json, allow_unconverged);
                }
            };
            let run = match solver {
                SolverArg::Static => lab::static_box_run(&scene)?,
                SolverArg::Dem => {
                    return dem::run_scene(
                        &scene,
                        json,
                        contact_forces.as_deref(),
                        history.as_deref(),
                        allow_unconverged,
                    );
                }
            };
            let rep = &run.report;
            if let Some(path) = contact_forces {
                let c = &run.measurements.contacts;
                let mut text = String::from("i,j,fn_n,fs_n\n");
                for k in 0..c.len() {
                    text.push_str(&format!("{},{},{:.12e},{:.12e}\n", c.i[k], c.j[k], c.fn_n[k], c.fs_n[k]));
                }
                hcpdem::fsio::write_atomic(&path, text.as_bytes())?;
            }
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(rep)?)?;
            } else {
                write!(out, "{}", report::confined_text(rep))?;
            }
        }
        Command::Calibrate {
            lattice,
            flavour,
            young_pa,
            poisson,
            tensile_strength_pa,
            shear_strength_pa,
            friction,
            radius_m,
            thickness_m,
            table2,
            json,
        } => {
            if table2 {
                let rows = calibrate::table2_recomputed();
                let (rt, _) = calibrate::table2_radius_times_thickness_m2();
                if json {
                    writeln!(
                        out,
                        "{}",
                        serde_json::json!({ "radius_times_thickness_m2": rt, "thickness_m": calibrate::PAPER_THICKNESS_M, "radius_m": rt / calibrate::PAPER_THICKNESS_M, "rows": rows })
                    )?;
                } else {
                    write!(out, "{}", report::table2_text(rt, &rows))?;
                }
                return Ok(());
            }
            let (rt, _) = calibrate::table2_radius_times_thickness_m2();
            let material = Macro {
                young_pa,
                poisson,
                tensile_strength_pa,
                shear_strength_pa,
                friction,
                radius_m: radius_m.unwrap_or(rt / calibrate::PAPER_THICKNESS_M),
                thickness_m,
            };
            let kind = if lattice == LatticeArg::Hcp { LatticeKind::Hcp } else { LatticeKind::Scc };
            let fl = match flavour {
                FlavourArg::Paper => Flavour::Paper,
                FlavourArg::Exact => Flavour::Exact { plane: Plane::Stress },
                FlavourArg::ExactPlaneStrain => Flavour::Exact { plane: Plane::Strain },
            };
            let micro = calibrate::calibrate(kind, &material, fl).map_err(|e| e.renamed(&CALIBRATE_WORDS))?;
            if json {
                writeln!(
                    out,
                    "{}",
                    serde_json::to_string_pretty(
                        &serde_json::json!({ "macro": material, "flavour": fl, "lattice": kind, "micro": micro })
                    )?
                )?;
            } else {
                write!(out, "{}", report::calibrate_text(&micro))?;
            }
        }
        Command::Idt(args) => idt::run(&args)?,
        Command::Dem(cmd) => dem::run(cmd)?,
        Command::Specimen(cmd) => specimen::run(cmd)?,
        Command::Cases(cmd) => cases::run(cmd)?,
        Command::Export(cmd) => export::run(cmd)?,
        Command::Golden(cmd) => golden::run(cmd)?,
    }
    out.flush().map_err(|e| anyhow::anyhow!("writing to standard output: {e}"))?;
    Ok(())
}
