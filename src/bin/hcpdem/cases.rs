//! CLI of the neutral case files (issue 9): `cases export`, and the grader behind
//! `check --results`.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Subcommand;

use hcpdem::cases;

/// Neutral-case subcommands.
#[derive(Subcommand)]
pub enum CasesCommand {
    /// Every case as neutral files for implementations in any language (spec/cases-export.md).
    Cases {
        #[command(subcommand)]
        action: CasesAction,
    },
}

/// What to do with the cases.
#[derive(Subcommand)]
pub enum CasesAction {
    /// Write index.json and one directory per case (case.json, balls/contacts/walls CSV and the
    /// oracle's expected contact forces).
    Export {
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Dispatch a neutral-case subcommand.
pub fn run(cmd: CasesCommand) -> Result<()> {
    let CasesCommand::Cases { action: CasesAction::Export { out } } = cmd;
    let index = cases::export(&out, &cases::suite()?)?;
    let dynamic = cases::export_dynamic(&out, &cases::dynamic_suite()?)?;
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
    for c in &dynamic {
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

/// `check --results FILE [--json]`: grade another code's results against the oracle; an error
/// (exit status 1) when anything fails, is missing or is unknown.
pub fn check_results(path: &Path, json: bool) -> Result<()> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let results = cases::parse_results(&text).with_context(|| path.display().to_string())?;
    let grade = cases::grade(&results)?;
    let mut out = std::io::stdout().lock();
    if json {
        writeln!(out, "{}", serde_json::to_string_pretty(&grade)?)?;
    } else {
        write!(out, "{grade}")?;
    }
    if !grade.pass {
        bail!("{}: the results do not agree with the oracle (see the table)", path.display());
    }
    Ok(())
}
