//! Argument parsing and dispatch; every subcommand lives in its own file.

mod scan;
mod step;

use clap::{Parser, Subcommand};
use sph_op::Result;

/// Meshless SPH solver for Maxwell's curl equations on precomputed sparse operators.
#[derive(Debug, Parser)]
#[command(name = "sph-op", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Sweep b/Δx against the consistency conditions (7)–(9) and report the
    /// admissible smoothing lengths.
    Scan(scan::ScanArgs),
    /// Run a scene (or the embedded default): assemble, step, observe, compare.
    Step(step::StepArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Scan(a) => scan::run(a),
        Command::Step(a) => step::run(a),
    }
}
