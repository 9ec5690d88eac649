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

/// The campaign's own files (beside one directory per calibration of run directories).
const PAPER_FILES: [&str; 4] = ["paper_runs.csv", "paper.txt", "paper.json", "fig15c.svg"];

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
    /// calibration; mean ± sd against the paper's lab and DEM peaks, and a Fig. 15c SVG (--out:
    /// written as one set with every run's directory; a failed or interrupted campaign leaves an
    /// earlier one whole).
    #[arg(long, conflicts_with_all = ["seed", "mix", "mix_file"])]
    pub paper: bool,
    /// --paper: number of seeds, from 7 (1 to 1000; default 3).
    #[arg(long, requires = "paper")]
    pub seeds: Option<u64>,
    /// --paper: the CI size (R = 1.5 mm, 912 balls for Mix 1) unless --ball-radius-m is given.
    #[arg(long, requires = "paper")]
    pub quick: bool,
    /// --paper: which laws (default: both).
    #[arg(long, value_enum, requires = "paper")]
    pub laws: Option<LawsArg>,
    /// --paper: the mixes (default: 1,2,3).
    #[arg(long, value_delimiter = ',', requires = "paper")]
    pub mixes: Option<Vec<u32>>,
    /// --paper: reuse the runs already in --out (LAWS/mixM_seedS/, as `hcpdem idt --out` writes
    /// them) when their summary is of the same test.
    #[arg(long, requires_all = ["out", "paper"])]
    pub resume: bool,
}

/// Most seeds of a campaign (`--seeds`): 1000 (3 mixes × 2 calibrations × 1000 seeds is 6000
/// IDTs, days of CPU at the CI size).
pub const MAX_SEEDS: u64 = 1000;

/// The files of an IDT run directory that `--resume` reads back (and carries into the new set).
const RUN_FILES: [&str; 2] = ["summary.json", "curve.csv"];

/// A run read back from the earlier campaign's directory `dir` (`None`: not there), and the
/// bytes of every file of that directory, to carry into the new set.
type ReadBack = Option<(PaperRun, Vec<(String, Vec<u8>)>)>;

fn read_back(c: Calibration, mix: u32, test: &lab::IdtTest, dir: &Path) -> Result<ReadBack> {
    let (summary, curve) = (dir.join(RUN_FILES[0]), dir.join(RUN_FILES[1]));
    if !summary.is_file() || !curve.is_file() {
        return Ok(None);
    }
    let text = |p: &Path| hcpdem::fsio::read_text(p, "--resume");
    let run = PaperRun::from_output_set(c, mix, test, &text(&summary)?, &text(&curve)?)
        .with_context(|| format!("--resume: {}", dir.display()))?;
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let path = entry.with_context(|| format!("listing {}", dir.display()))?.path();
        if path.is_file() {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            files.push((name, hcpdem::fsio::read_bytes(&path, "--resume")?));
        }
    }
    files.sort();
    Ok(Some((run, files)))
}

impl PaperArgs {
    /// The options of `--paper` given without it (clap drops a requirement that conflicts with a
    /// present option, e.g. `--seeds 3 --seed 5`, so it is checked here).
    pub fn misplaced(&self) -> Option<&'static str> {
        if self.paper {
            return None;
        }
        [
            (self.seeds.is_some(), "--seeds"),
            (self.quick, "--quick"),
            (self.laws.is_some(), "--laws"),
            (self.mixes.is_some(), "--mixes"),
            (self.resume, "--resume"),
        ]
        .iter()
        .find_map(|(given, name)| given.then_some(*name))
    }
}

/// `hcpdem idt --paper`: with `--out`, every file — the tables, the figure and one IDT output set
/// per run — is written into one [`hcpdem::fsio::OutputSet`], committed after the last run.
pub fn run(args: &IdtArgs) -> Result<()> {
    let p = &args.paper;
    let n_seeds = p.seeds.unwrap_or(3);
    if !(1..=MAX_SEEDS).contains(&n_seeds) {
        bail!("--seeds = {n_seeds}: give 1 to {MAX_SEEDS} seeds");
    }
    let Some(last_seed) = lab::FIRST_SEED.checked_add(n_seeds) else {
        bail!("--seeds = {n_seeds}: the seeds from {} overflow a 64-bit seed", lab::FIRST_SEED);
    };
    let mixes = p.mixes.clone().unwrap_or_else(|| vec![1, 2, 3]);
    let mut base: IdtScene = args.scene();
    if p.quick && args.ball_radius_m.is_none() {
        base.specimen.ball_radius_m = Some(QUICK_RADIUS_M);
    }
    let seeds: Vec<u64> = (lab::FIRST_SEED..last_seed).collect();
    let calibrations = match p.laws.unwrap_or(LawsArg::Both) {
        LawsArg::Both => vec![Calibration::Table2, Calibration::Exact],
        LawsArg::Table2 => vec![Calibration::Table2],
        LawsArg::Exact => vec![Calibration::Exact],
    };
    if let Some(m) = mixes.iter().enumerate().find_map(|(k, m)| mixes[..k].contains(m).then_some(m)) {
        bail!("--mixes: Mix {m} is given twice (each mix's runs would be counted twice)");
    }
    let tests = lab::paper_tests(&base, &calibrations, &mixes, &seeds)?;
    let run_dir = |c: &Calibration, mix: &u32, test: &lab::IdtTest| {
        Path::new(c.name()).join(format!("mix{mix}_seed{}", test.specimen.seed))
    };
    // the output set, checked and opened before the first run: the runs' directories are written
    // into its staging directory, and the earlier campaign is replaced only by a complete one
    let mut guard = hcpdem::fsio::Guard::new();
    if let Some(dir) = &args.out {
        guard.output_set_of("--out", dir, &PAPER_FILES);
        if p.resume {
            for (c, mix, test) in &tests {
                for f in RUN_FILES {
                    guard.carried_input("--resume", &dir.join(run_dir(c, mix, test)).join(f));
                }
            }
        }
    }
    guard.check()?;
    let mut set = match &args.out {
        Some(dir) => Some(hcpdem::fsio::OutputSet::create(dir, &PAPER_FILES)?),
        None => None,
    };
    let mut runs = Vec::with_capacity(tests.len());
    let mut failed: Vec<serde_json::Value> = Vec::new();
    for (k, (c, mix, test)) in tests.iter().enumerate() {
        let rel = run_dir(c, mix, test);
        let label = format!("[{}/{}] {} laws, Mix {mix}, seed {}", k + 1, tests.len(), c.name(), test.specimen.seed);
        let reused = match (&args.out, p.resume) {
            (Some(d), true) => read_back(*c, *mix, test, &d.join(&rel))?,
            _ => None,
        };
        let row = match reused {
            Some((r, files)) => {
                eprintln!(
                    "{label}: read back from {}",
                    args.out.as_ref().map_or(rel.clone(), |d| d.join(&rel)).display()
                );
                if let Some(set) = &set {
                    let to = set.staging_dir().join(&rel);
                    std::fs::create_dir_all(&to).with_context(|| format!("creating {}", to.display()))?;
                    for (name, bytes) in &files {
                        hcpdem::fsio::write_file(&to.join(name), bytes)?;
                    }
                }
                r
            }
            None => match lab::run_paper_test(*c, *mix, test, &mut lab::Quiet) {
                Ok((run, row)) => {
                    if let Some(set) = &set {
                        crate::idt::write_outputs(&run, &set.staging_dir().join(&rel))?;
                    }
                    row
                }
                // a run that stops with an error (a ball ejected, an instability) is reported
                // and left out of the statistics; the table says how many seeds each row has
                Err(e) => {
                    let e = crate::idt::in_flags(e.into(), &[]);
                    eprintln!("{label}: FAILED: {e:#}");
                    failed.push(serde_json::json!({
                        "calibration": c.name(), "mix": mix, "seed": test.specimen.seed, "error": format!("{e:#}"),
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
    if runs.is_empty() {
        bail!("every run of the campaign failed ({} runs; see above): no table to write", failed.len());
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
    if let (Some(mut set), Some(dir)) = (set.take(), &args.out) {
        let mut csv = String::from(lab::PAPER_RUN_CSV_HEADER);
        csv.push('\n');
        for r in &runs {
            csv.push_str(&r.csv_row());
            csv.push('\n');
        }
        let bands = lab::curve_bands(&runs, BAND_STEP_M)?;
        set.write("paper_runs.csv", csv.as_bytes())?;
        set.write("paper.txt", text.as_bytes())?;
        set.write("paper.json", (serde_json::to_string_pretty(&json)? + "\n").as_bytes())?;
        set.write("fig15c.svg", report::paper_curves_svg(&bands, &runs)?.as_bytes())?;
        set.commit().with_context(|| format!("writing the campaign's output set {}", dir.display()))?;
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
    const FILES: [&str; 3] = ["idt_tradeoff.csv", "idt_tradeoff.svg", "idt_tradeoff.txt"];
    hcpdem::fsio::Guard::new().output_set("--out", dir).check()?;
    let mut set = hcpdem::fsio::OutputSet::create(dir, &FILES)?;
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
    set.write(FILES[0], csv.as_bytes())?;
    set.write(FILES[1], report::idt_tradeoff_svg(&rows)?.as_bytes())?;
    set.write(FILES[2], text.as_bytes())?;
    set.commit()?;
    print!("{text}");
    eprintln!("wrote idt_tradeoff.csv, idt_tradeoff.svg and idt_tradeoff.txt in {}", dir.display());
    Ok(())
}
