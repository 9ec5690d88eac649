//! CLI of the virtual specimens: `specimen`, `search-bench`, `templates` (issue 3).

use std::io::{IsTerminal as _, Write as _};
use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use hcpdem::calibrate::InterfaceRule;
use hcpdem::fsio;
use hcpdem::specimen::{self, DatabaseSpec, Mix, PebbleSpec, SpecimenParams, TemplateDb};

/// The files of `specimen --out`: data files (byte-identical for a seed) and the run's timings apart.
const FILES: [&str; 5] = ["specimen.json", "summary.json", "summary.txt", "specimen.svg", "timings.json"];

/// The specimen's keys ([`SpecimenParams`]) and the flags of `hcpdem specimen` that set them;
/// `diameter_m` is fixed (0.1 m) here.
const SPECIMEN_WORDS: [(&str, &str); 7] = [
    ("ball_radius_m", "--ball-radius-m"),
    ("cutoff_mm", "--cutoff-mm"),
    ("pebbles.max_pebbles", "--pebbles"),
    ("volumetrics.air_voids_pct", "--air-voids-pct"),
    ("volumetrics.rubber_pct", "--rubber-pct"),
    ("air_voids_pct", "--air-voids-pct"),
    ("or lower diameter_m", "(the diameter is 0.1 m here)"),
];

/// Interface stiffness rule.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum RuleArg {
    /// Harmonic mean 2k₁k₂/(k₁+k₂): reproduces Table 2's printed interface values.
    Table2,
    /// Paper Eq. (22) as printed: springs in series k₁k₂/(k₁+k₂).
    Eq22,
}

/// Specimen subcommands.
#[derive(Subcommand)]
pub enum SpecimenCommand {
    /// Build a virtual asphalt specimen (Section 3): JSON, summary and SVG.
    Specimen {
        /// Mix number of Table 1 (1, 2, 3).
        #[arg(long, default_value_t = 1)]
        mix: u32,
        /// A user mix file (TOML or JSON: name, sieves_mm, passing_pct, asphalt_pct) instead of --mix.
        #[arg(long)]
        mix_file: Option<PathBuf>,
        /// RNG seed.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Output directory for specimen.json, summary.txt, summary.json, specimen.svg (data: the same
        /// for the same seed, byte for byte) and timings.json; written as one set: a failed run
        /// leaves an earlier set there untouched.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the summary as JSON instead of text (and no progress bar).
        #[arg(long)]
        json: bool,
        /// Pebbles per clump (fidelity knob: more pebbles, smaller area error).
        #[arg(long, default_value_t = 40)]
        pebbles: u32,
        /// Mastic cut-off sieve, mm.
        #[arg(long, allow_negative_numbers = true, default_value_t = 2.36)]
        cutoff_mm: f64,
        /// Air voids, % of the specimen volume.
        #[arg(long, allow_negative_numbers = true, default_value_t = 4.0)]
        air_voids_pct: f64,
        /// Rubber, % by mass of the mix.
        #[arg(long, allow_negative_numbers = true, default_value_t = 1.0)]
        rubber_pct: f64,
        /// HCP ball radius, m (default: Table 2's R = 4.76e-4 m).
        #[arg(long, allow_negative_numbers = true)]
        ball_radius_m: Option<f64>,
        /// Interface stiffness rule.
        #[arg(long, value_enum, default_value = "table2")]
        interface_rule: RuleArg,
    },
    /// The three grouping searches at the paper's scale (88,489 balls, 142,266 pebbles).
    SearchBench {
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Mix of the clump skeleton.
        #[arg(long, default_value_t = 1)]
        mix: u32,
        /// Seed of the clump skeleton.
        #[arg(long, default_value_t = 7)]
        seed: u64,
        /// Balls of the naive method's subsample (its time is extrapolated; the second
        /// linearity point uses twice as many).
        #[arg(long, default_value_t = 400)]
        naive_balls: usize,
    },
    /// The aggregate template database: shape measures and pebble area errors.
    Templates {
        /// Regenerate the database from its generator and write it here
        /// (the shipped one: data/aggregate_templates.json).
        #[arg(long)]
        write: Option<PathBuf>,
        /// Pebble counts to report the area error for.
        #[arg(long, value_delimiter = ',', default_value = "10,20,40,80,160")]
        pebbles: Vec<u32>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

fn progress(n: u64, hidden: bool) -> ProgressBar {
    let hidden = hidden || !std::io::stderr().is_terminal() || !std::io::stdout().is_terminal();
    let pb = ProgressBar::with_draw_target(
        Some(n),
        if hidden { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() },
    );
    pb.set_style(
        ProgressStyle::with_template("expansion {bar:30} {pos}/{len} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb
}

/// Dispatch a specimen subcommand. Everything goes through checked writes: stdout errors (a
/// closed pipe, a full disk) are errors, not panics; `--out` is written as one atomic output set
/// and `templates --write` as one atomic file (see `hcpdem::fsio`).
pub fn run(cmd: SpecimenCommand) -> Result<()> {
    // the only bare I/O errors are those of standard output (files go through fsio, which names them)
    run_checked(cmd).map_err(|e| if e.is::<std::io::Error>() { e.context("writing to standard output") } else { e })
}

fn run_checked(cmd: SpecimenCommand) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match cmd {
        SpecimenCommand::Specimen {
            mix,
            mix_file,
            seed,
            out: out_dir,
            json,
            pebbles,
            cutoff_mm,
            air_voids_pct,
            rubber_pct,
            ball_radius_m,
            interface_rule,
        } => {
            let mut guard = fsio::Guard::new();
            if let Some(input) = &mix_file {
                guard.input("--mix-file", input);
            }
            if let Some(dir) = &out_dir {
                guard.output_set_of("--out", dir, &FILES);
            }
            guard.check()?;
            let mix = match mix_file {
                Some(p) => Mix::from_file(&p)?,
                None => specimen::table1(mix)?,
            };
            let mut params = SpecimenParams::with_mix(mix, seed);
            params.pebbles = PebbleSpec { max_pebbles: pebbles, ..PebbleSpec::default() };
            params.cutoff_mm = cutoff_mm;
            params.volumetrics.air_voids_pct = air_voids_pct;
            params.volumetrics.rubber_pct = rubber_pct;
            if let Some(r) = ball_radius_m {
                params.ball_radius_m = r;
            }
            params.interface_rule = match interface_rule {
                RuleArg::Table2 => InterfaceRule::Table2Harmonic,
                RuleArg::Eq22 => InterfaceRule::Eq22Series,
            };
            params.check().map_err(|e| e.renamed(&SPECIMEN_WORDS))?;
            // open the output set before the expensive build, so that a bad --out fails at once
            let mut set = out_dir.as_deref().map(|d| fsio::OutputSet::create(d, &FILES)).transpose()?;
            let pb = progress(params.expansion.steps as u64, json);
            let s = specimen::build(&params, |rec| {
                pb.set_message(format!("scale {:.4}, {} DEM steps", rec.scale, rec.relaxation.steps));
                pb.inc(1);
            })
            .map_err(|e| e.renamed(&SPECIMEN_WORDS))?;
            pb.finish_and_clear();
            let mut doc = specimen::specimen_json(&s);
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&doc.summary)?)?;
            } else {
                write!(out, "{}", specimen::summary_text(&doc))?;
            }
            if let Some(mut set) = set.take() {
                let timings = specimen::split_timings(&mut doc);
                set.write(FILES[4], (serde_json::to_string_pretty(&timings)? + "\n").as_bytes())?;
                set.write(FILES[0], serde_json::to_string(&doc)?.as_bytes())?;
                set.write(FILES[1], serde_json::to_string_pretty(&doc.summary)?.as_bytes())?;
                set.write(FILES[2], specimen::summary_text(&doc).as_bytes())?;
                set.write(FILES[3], specimen::svg_picture(&s).as_bytes())?;
                let dir = set.target().display().to_string();
                set.commit()?;
                if !json {
                    writeln!(out, "\nwrote {} in {dir}", FILES.join(", "))?;
                }
            }
        }
        SpecimenCommand::SearchBench { json, mix, seed, naive_balls } => {
            let b = specimen::search_bench(mix, seed, naive_balls)?;
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&b)?)?;
            } else {
                writeln!(
                    out,
                    "{} seed {}: {} clumps, ball radius {:.4e} m (paper's 88,489 balls), paper's narrowed estimate {} steps",
                    b.mix, b.seed, b.clumps, b.ball_radius_m, b.paper_narrowed_steps
                )?;
                write!(out, "{}", specimen::search_table(&b.reports))?;
                for (n, s) in &b.naive_linearity {
                    writeln!(out, "  naive subsample {n:>6} balls: {s:.4} s = {:.3e} s/ball", s / *n as f64)?;
                }
            }
        }
        SpecimenCommand::Templates { write, pebbles, json } => {
            let spec = PebbleSpec::default();
            for &k in &pebbles {
                PebbleSpec { max_pebbles: k, ..spec }.check().context("--pebbles")?;
            }
            let db = match &write {
                Some(path) => {
                    let db = specimen::generate_database(&DatabaseSpec::default())?;
                    fsio::write_atomic(path, (serde_json::to_string_pretty(&db)? + "\n").as_bytes())?;
                    db
                }
                None => TemplateDb::shipped()?,
            };
            let mut rows = Vec::new();
            for t in &db.templates {
                let mut errs = Vec::new();
                for &k in &pebbles {
                    let d = specimen::decompose(&t.outline, &PebbleSpec { max_pebbles: k, ..spec })?;
                    errs.push((k, d.area_error()));
                }
                rows.push((t.id, t.spec, t.measures, errs));
            }
            if json {
                writeln!(out, "{}", serde_json::to_string_pretty(&rows)?)?;
            } else {
                write!(
                    out,
                    "{:>3} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6}",
                    "id", "D2", "D3", "D8", "elong", "circ", "convex", "round", "regul"
                )?;
                for k in &pebbles {
                    write!(out, " {:>7}", format!("err@{k}"))?;
                }
                writeln!(out)?;
                for (id, s, m, errs) in &rows {
                    write!(
                        out,
                        "{id:>3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.3} {:>6.2}",
                        s.d2, s.d3, s.d8, m.elongation, m.circularity, m.convexity, m.roundness, m.regularity
                    )?;
                    for (_, e) in errs {
                        write!(out, " {:>6.2}%", 100.0 * e)?;
                    }
                    writeln!(out)?;
                }
                if let Some(p) = write {
                    writeln!(out, "wrote {}", p.display())?;
                }
            }
        }
    }
    out.flush()?;
    Ok(())
}
