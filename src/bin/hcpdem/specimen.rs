//! CLI of the virtual specimens: `specimen`, `search-bench` (issue 3).

use anyhow::{Result, bail};
use clap::Subcommand;

/// Specimen subcommands.
#[derive(Subcommand)]
pub enum SpecimenCommand {
    /// Build a virtual asphalt specimen.
    Specimen {
        /// Mix number of Table 1 (1, 2, 3).
        #[arg(long, default_value_t = 1)]
        mix: u32,
    },
}

/// Dispatch a specimen subcommand.
pub fn run(cmd: SpecimenCommand) -> Result<()> {
    match cmd {
        SpecimenCommand::Specimen { .. } => bail!("specimen is not implemented yet (issue 3)"),
    }
}
