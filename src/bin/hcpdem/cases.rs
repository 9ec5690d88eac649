//! CLI of the neutral case files (issue 9): `cases export`, and `grade` (with its alias
//! `check --results`): another code's results graded against the oracle.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use clap::{Args, Subcommand};

use hcpdem::cases::{self, GradeOptions, Overall};

/// Neutral-case subcommands.
#[derive(Subcommand)]
pub enum CasesCommand {
    /// Every case as neutral files for implementations in any language (spec/cases-export.md).
    Cases {
        #[command(subcommand)]
        action: CasesAction,
    },
    /// Grade another code's results file against the oracle (the same as `check --results FILE`).
    /// Exit status: 0 pass, 1 a failure, 4 incomplete (required cases absent), 2 a usage error.
    Grade(GradeArgs),
}

/// `hcpdem grade FILE…`.
#[derive(Args)]
pub struct GradeArgs {
    /// Results files (JSON, CSV or the compact contact-force CSV, plain or gzip;
    /// spec/cases-export.md). Several are graded as one.
    #[arg(required = true)]
    pub results: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Every case of the suite is required (the default; an incomplete file exits with status 4).
    #[arg(long, conflicts_with_all = ["allow_incomplete", "cases"])]
    pub require_all: bool,
    /// Accept a file that reports only some cases (every row given must still pass).
    #[arg(long)]
    pub allow_incomplete: bool,
    /// The cases required, as ids or patterns with `*`, comma-separated (e.g. `scene.*,static.*`);
    /// cases outside them are still graded when reported.
    #[arg(long, value_delimiter = ',')]
    pub cases: Option<Vec<String>>,
}

/// What to do with the cases.
#[derive(Subcommand)]
pub enum CasesAction {
    /// Write index.json and one directory per case (case.json, balls/contacts/walls CSV and the
    /// oracle's expected contact forces), as one atomic set: an interrupted or failed export leaves
    /// the old directory whole. A directory holding files hcpdem did not write is refused.
    Export {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Dispatch a neutral-case subcommand.
pub fn run(cmd: CasesCommand) -> Result<()> {
    let out = match cmd {
        CasesCommand::Cases { action: CasesAction::Export { out } } => out,
        CasesCommand::Grade(a) => {
            let options = GradeOptions { cases: a.cases, allow_incomplete: a.allow_incomplete };
            return check_results(&a.results, a.json, &options);
        }
    };
    let index = cases::export_all(&out, &cases::suite()?, &cases::dynamic_suite()?)?;
    let dynamic = &index.dynamic_cases;
    let mut stdout = std::io::stdout().lock();
    for c in &index.cases {
        writeln!(
            stdout,
            "{:<52} {:>6} balls {:>6} contacts  requires {}",
            c.id,
            c.balls,
            c.contacts,
            c.required.join(", ")
        )?;
    }
    for c in dynamic {
        writeln!(
            stdout,
            "{:<52} {:>6} balls {:>6} steps     requires {}",
            c.id,
            c.balls,
            c.steps,
            c.required.join(", ")
        )?;
    }
    writeln!(
        stdout,
        "wrote {} cases, {} dynamic cases (spec/cases-dynamic.md) and {}",
        index.cases.len(),
        dynamic.len(),
        out.join("index.json").display()
    )?;
    Ok(())
}

/// `grade` (`check --results`) on a file that passed every graded row but leaves required cases out:
/// exit status [`EXIT_INCOMPLETE`].
#[derive(Debug)]
pub struct Incomplete(pub String);

impl std::fmt::Display for Incomplete {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} (exit status 4; --allow-incomplete or --cases accepts a subset)", self.0)
    }
}

impl std::error::Error for Incomplete {}

/// Exit status of `grade` (`check --results`) on an incomplete file (every row given passed).
pub const EXIT_INCOMPLETE: u8 = 4;

/// `grade FILE… [--json] [--allow-incomplete | --cases …]` and its alias `check --results FILE…`:
/// grade another code's results against the oracle ([`cases::grade_files`]); exit status 1 when anything fails, is missing or unknown, 4 when every row
/// passes but required cases are absent.
pub fn check_results(paths: &[PathBuf], json: bool, options: &GradeOptions) -> Result<()> {
    let refs: Vec<&Path> = paths.iter().map(PathBuf::as_path).collect();
    let grade = cases::grade_files(&refs, options)?;
    let mut out = std::io::stdout().lock();
    if json {
        writeln!(out, "{}", serde_json::to_string_pretty(&grade)?)?;
    } else {
        write!(out, "{grade}")?;
    }
    out.flush()?;
    let names = paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ");
    match grade.verdict {
        Overall::Pass => Ok(()),
        Overall::Fail => bail!("{names}: the results do not agree with the oracle (see the table)"),
        Overall::Incomplete => Err(Incomplete(format!(
            "{names}: every row given passed, but {} of the {} required cases are not in the results (listed above)",
            grade.missing_cases.len(),
            grade.required_cases.len()
        ))
        .into()),
    }
}
