//! CLI of the paper's Section 4 across mixes and seeds (`hcpdem idt --paper`) and of the IDT's
//! speed/accuracy trade (`hcpdem tradeoff --idt`).

use std::io::Write as _;
use std::path::Path;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};

use hcpdem::campaign::{self, PaperCampaign};
use hcpdem::lab::{self, IdtTradeoffRow};
use hcpdem::scene::IdtScene;
use hcpdem::specimen::Calibration;

use crate::idt::IdtArgs;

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

/// `hcpdem idt --paper`: the arguments as a [`PaperCampaign`], run by [`campaign::run_paper`]
/// (progress on standard error), the table or JSON printed.
pub fn run(args: &IdtArgs) -> Result<()> {
    let p = &args.paper;
    let n_seeds = p.seeds.unwrap_or(3);
    if !(1..=campaign::MAX_SEEDS).contains(&n_seeds) {
        bail!("--seeds = {n_seeds}: give 1 to {} seeds", campaign::MAX_SEEDS);
    }
    let Some(last_seed) = lab::FIRST_SEED.checked_add(n_seeds) else {
        bail!("--seeds = {n_seeds}: the seeds from {} overflow a 64-bit seed", lab::FIRST_SEED);
    };
    let mut conditions: IdtScene = args.scene();
    if p.quick && args.ball_radius_m.is_none() {
        conditions.specimen.ball_radius_m = Some(campaign::QUICK_RADIUS_M);
    }
    let c = PaperCampaign {
        conditions,
        calibrations: match p.laws.unwrap_or(LawsArg::Both) {
            LawsArg::Both => vec![Calibration::Table2, Calibration::Exact],
            LawsArg::Table2 => vec![Calibration::Table2],
            LawsArg::Exact => vec![Calibration::Exact],
        },
        mixes: p.mixes.clone().unwrap_or_else(|| vec![1, 2, 3]),
        seeds: (lab::FIRST_SEED..last_seed).collect(),
        out: args.out.clone(),
        resume: p.resume,
    };
    let report = campaign::run_paper(&c, &crate::idt::IDT_WORDS, &mut |line| crate::note!("{line}"))?;
    let mut o = std::io::stdout().lock();
    if args.json {
        writeln!(o, "{}", serde_json::to_string_pretty(&report.json()?)?)?;
    } else {
        write!(o, "{}", report.text)?;
    }
    Ok(())
}

/// `hcpdem tradeoff --idt [--quick]`: the IDT sweep of [`lab::idt_tradeoff_grid`] on the paper's
/// conditions; writes `idt_tradeoff.csv`, `idt_tradeoff.svg` and `idt_tradeoff.txt` into `dir`.
pub fn idt_tradeoff(dir: &Path, quick: bool) -> Result<()> {
    hcpdem::fsio::Guard::new().output_set("--out", dir).check()?;
    let set = hcpdem::fsio::OutputSet::create(dir, &campaign::TRADEOFF_FILES)?;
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
    let text = campaign::write_idt_tradeoff(set, &rows)?;
    print!("{text}");
    eprintln!("wrote idt_tradeoff.csv, idt_tradeoff.svg and idt_tradeoff.txt in {}", dir.display());
    Ok(())
}
