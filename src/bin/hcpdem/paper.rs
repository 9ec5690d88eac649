//! CLI of the paper's Section 4 across mixes and seeds (`hcpdem idt --paper`) and of the IDT's
//! speed/accuracy trade (`hcpdem tradeoff --idt`).

use std::io::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use hcpdem::lab::{self, IdtTradeoffRow, PaperRun};
use hcpdem::report;
use hcpdem::scene::IdtScene;
use hcpdem::specimen::{self, Calibration};

use crate::idt::IdtArgs;

/// The CI-size ball radius of `--paper --quick`, m (the IDT scene spec/scenes/idt/idt_ci_mix1_seed7.toml).
const QUICK_RADIUS_M: f64 = 1.5e-3;

/// Resampling step of the Fig. 15c curves, m.
const BAND_STEP_M: f64 = 2e-5;

/// Which laws `--paper` runs.
#[derive(Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum LawsArg {
    /// Table 2 as printed and the exact calibration.
    Both,
    /// Table 2 as printed (harmonic-mean interface).
    Table2,
    /// The exact calibration of Table 2's macro-properties (ν clamped to 1/3).
    Exact,
}

/// `hcpdem idt --paper …`: the options of the Section 4 table (the test's other options are its
/// conditions; their defaults are the paper's).
#[derive(Args)]
pub struct PaperArgs {
    /// The paper's Section 4: Mix 1–3 × seeds with Table 2 as printed and with the exact
    /// calibration; mean ± sd against the paper's lab and DEM peaks, and a Fig. 15c SVG (--out).
    #[arg(long)]
    pub paper: bool,
    /// --paper: number of seeds, from 7.
    #[arg(long, default_value_t = 3, requires = "paper")]
    pub seeds: u64,
    /// --paper: the CI size (R = 1.5 mm, 912 balls for Mix 1) unless --ball-radius-m is given.
    #[arg(long, requires = "paper")]
    pub quick: bool,
    /// --paper: which laws.
    #[arg(long, value_enum, default_value = "both", requires = "paper")]
    pub laws: LawsArg,
    /// --paper: the mixes.
    #[arg(long, value_delimiter = ',', default_values_t = [1u32, 2, 3], requires = "paper")]
    pub mixes: Vec<u32>,
    /// --paper: reuse the runs already in --out (LAWS/mixM_seedS/, as `hcpdem idt --out` writes
    /// them) when their summary is of the same test.
    #[arg(long, requires = "out")]
    pub resume: bool,
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    hcpdem::fsio::write_atomic(path, bytes).with_context(|| format!("writing {}", path.display()))
}

fn read_back(c: Calibration, mix: u32, test: &lab::IdtTest, dir: &Path) -> Result<Option<PaperRun>> {
    let (summary, curve) = (dir.join("summary.json"), dir.join("curve.csv"));
    if !summary.exists() || !curve.exists() {
        return Ok(None);
    }
    let text = |p: &Path| std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()));
    let run = PaperRun::from_output_set(c, mix, test, &text(&summary)?, &text(&curve)?)
        .with_context(|| format!("--resume: {}", dir.display()))?;
    Ok(Some(run))
}

/// `hcpdem idt --paper`.
pub fn run(args: &IdtArgs) -> Result<()> {
    let p = &args.paper;
    if p.seeds == 0 {
        bail!("--seeds: at least 1 (got 0)");
    }
    let mut base: IdtScene = args.scene();
    if p.quick && args.ball_radius_m.is_none() {
        base.specimen.ball_radius_m = Some(QUICK_RADIUS_M);
    }
    let seeds: Vec<u64> = (lab::FIRST_SEED..lab::FIRST_SEED + p.seeds).collect();
    let calibrations = match p.laws {
        LawsArg::Both => vec![Calibration::Table2, Calibration::Exact],
        LawsArg::Table2 => vec![Calibration::Table2],
        LawsArg::Exact => vec![Calibration::Exact],
    };
    let tests = lab::paper_tests(&base, &calibrations, &p.mixes, &seeds)?;
    let mut runs = Vec::with_capacity(tests.len());
    let mut failed: Vec<serde_json::Value> = Vec::new();
    for (k, (c, mix, test)) in tests.iter().enumerate() {
        let dir = args.out.as_ref().map(|d| d.join(c.name()).join(format!("mix{mix}_seed{}", test.specimen.seed)));
        let label = format!("[{}/{}] {} laws, Mix {mix}, seed {}", k + 1, tests.len(), c.name(), test.specimen.seed);
        let reused = match (&dir, p.resume) {
            (Some(d), true) => read_back(*c, *mix, test, d)?,
            _ => None,
        };
        let row = match reused {
            Some(r) => {
                eprintln!(
                    "{label}: read back from {}",
                    dir.as_ref().map_or(String::new(), |d| d.display().to_string())
                );
                r
            }
            None => match lab::run_paper_test(*c, *mix, test, &mut lab::Quiet) {
                Ok((run, row)) => {
                    if let Some(d) = &dir {
                        crate::idt::write_outputs(&run, d)?;
                    }
                    row
                }
                // a run that stops with an error (a ball ejected, an instability) is reported
                // and left out of the statistics; the table says how many seeds each row has
                Err(e) => {
                    eprintln!("{label}: FAILED: {e}");
                    failed.push(serde_json::json!({
                        "calibration": c.name(), "mix": mix, "seed": test.specimen.seed, "error": e.to_string(),
                    }));
                    continue;
                }
            },
        };
        eprintln!(
            "{label}: peak {:.4} kN at {:.4} mm, {} balls, {} steps, {:.1} s wall{}",
            row.peak_force_n * 1e-3,
            row.displacement_at_peak_m * 1e3,
            row.balls,
            row.steps,
            row.wall_s,
            row.cpu_s.map_or(String::new(), |c| format!(", {c:.1} s CPU"))
        );
        runs.push(row);
    }
    let stats = lab::paper_table(&runs)?;
    let exact = if calibrations.contains(&Calibration::Exact) {
        let s = &tests[0].2.specimen;
        Some(specimen::exact_phase_micro(s.ball_radius_m, s.thickness_m, s.interface_rule, &s.rubber)?)
    } else {
        None
    };
    let mut text = report::paper_text(&stats, exact.as_ref().map(|e| e.as_slice()));
    if !failed.is_empty() {
        text.push_str(&format!("\n{} run(s) failed and are not in the statistics:\n", failed.len()));
        for f in &failed {
            text.push_str(&format!(
                "  {} laws, Mix {}, seed {}: {}\n",
                f["calibration"].as_str().unwrap_or("?"),
                f["mix"],
                f["seed"],
                f["error"].as_str().unwrap_or("?")
            ));
        }
    }
    let json = serde_json::json!({
        "conditions": base, "stats": stats, "runs": runs, "failed_runs": failed, "exact_calibration": exact,
    });
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let mut csv = String::from(lab::PAPER_RUN_CSV_HEADER);
        csv.push('\n');
        for r in &runs {
            csv.push_str(&r.csv_row());
            csv.push('\n');
        }
        let bands = lab::curve_bands(&runs, BAND_STEP_M)?;
        write(&dir.join("paper_runs.csv"), csv.as_bytes())?;
        write(&dir.join("paper.txt"), text.as_bytes())?;
        write(&dir.join("paper.json"), (serde_json::to_string_pretty(&json)? + "\n").as_bytes())?;
        write(&dir.join("fig15c.svg"), report::paper_curves_svg(&bands, &runs)?.as_bytes())?;
        eprintln!(
            "wrote paper_runs.csv, paper.txt, paper.json, fig15c.svg and one IDT output set per run in {}",
            dir.display()
        );
    }
    let mut o = std::io::stdout().lock();
    if args.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&json)?)?;
    } else {
        write!(o, "{text}")?;
    }
    Ok(())
}

/// `hcpdem tradeoff --idt [--quick]`: the IDT sweep of [`lab::idt_tradeoff_grid`] on the paper's
/// conditions; writes `idt_tradeoff.csv`, `idt_tradeoff.svg` and `idt_tradeoff.txt` into `dir`.
pub fn idt_tradeoff(dir: &Path, quick: bool) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let grid = lab::idt_tradeoff_grid(quick);
    let base = IdtScene {
        name: None,
        specimen: Default::default(),
        idt: Default::default(),
        dem: Default::default(),
        check: Default::default(),
    };
    eprintln!("{}", IdtTradeoffRow::CSV_HEADER);
    let rows = lab::idt_tradeoff(&base, &grid, &mut |r| eprintln!("{}", r.csv_row()))?;
    let mut csv = String::from(IdtTradeoffRow::CSV_HEADER);
    csv.push('\n');
    for r in &rows {
        csv.push_str(&r.csv_row());
        csv.push('\n');
    }
    let text = report::idt_tradeoff_text(&rows);
    write(&dir.join("idt_tradeoff.csv"), csv.as_bytes())?;
    write(&dir.join("idt_tradeoff.svg"), report::idt_tradeoff_svg(&rows)?.as_bytes())?;
    write(&dir.join("idt_tradeoff.txt"), text.as_bytes())?;
    print!("{text}");
    eprintln!("wrote idt_tradeoff.csv, idt_tradeoff.svg and idt_tradeoff.txt in {}", dir.display());
    Ok(())
}
