//! CLI of the DEM solver: `run --solver dem`, `check`, `tradeoff`, `bench-dem` (issue 4).

use std::path::Path;

use anyhow::{Result, bail};
use clap::Subcommand;

use hcpdem::scene::Scene;

/// DEM subcommands.
#[derive(Subcommand)]
pub enum DemCommand {
    /// Step a bonded HCP lattice and print ball-steps per second.
    BenchDem {
        /// Balls in the lattice.
        #[arg(long, default_value_t = 100_000)]
        balls: u32,
    },
}

/// Run a scene with the DEM solver.
pub fn run_scene(_scene: &Scene, _json: bool, _contact_forces: Option<&Path>) -> Result<()> {
    bail!("the DEM solver is not implemented yet (issue 4)")
}

/// Dispatch a DEM subcommand.
pub fn run(cmd: DemCommand) -> Result<()> {
    match cmd {
        DemCommand::BenchDem { .. } => bail!("bench-dem is not implemented yet (issue 4)"),
    }
}
