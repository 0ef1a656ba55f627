//! Argument parsing and dispatch; every subcommand lives in its own file.

mod bench;
mod bench_scripts;
mod build;
mod check;
mod dispersion;
mod export;
mod plot;
mod resonances;
mod scan;
mod step;
mod stress;
mod sweep;

use clap::{Parser, Subcommand};
use sph_op::Result;

/// Meshless SPH solver for Maxwell's curl equations on precomputed sparse operators.
#[derive(Debug, Parser)]
#[command(name = "sph-op", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Memory limit for the memory estimates (e.g. 4G, 512M; default: the memory the
    /// machine has available, MemAvailable of /proc/meminfo, or SPH_OP_MAX_MEMORY).
    #[arg(long, global = true, value_name = "BYTES")]
    max_memory: Option<String>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Sweep b/Δx against the consistency conditions (7)–(9) and report the
    /// admissible smoothing lengths.
    Scan(scan::ScanArgs),
    /// Run a scene (or the embedded default): assemble, step, observe, compare.
    Step(step::StepArgs),
    /// Assemble the operators of a scene and save them to an operator file.
    Build(build::BuildArgs),
    /// Export an operator file for scipy (.npz) or MatrixMarket (.mtx) readers.
    Export(export::ExportArgs),
    /// Consistency residuals, dt_max and skew-adjointness of an operator file.
    Check(check::CheckArgs),
    /// Benchmarks: triad bandwidth, step throughput, scipy and MEEP, active set.
    Bench(bench::BenchArgs),
    /// Stability stress matrix (kernel × b × layout × jitter × variant × Courant);
    /// `--long-run`: 10⁶ steps of a closed 1-D line with the energy bound.
    Stress(stress::StressArgs),
    /// Error against run time on a validation scene, with MEEP, and the Pareto front.
    Sweep(sweep::SweepArgs),
    /// Numerical phase velocity of the lattice operators against particles per
    /// wavelength.
    Dispersion(dispersion::DispersionArgs),
    /// A PNG of one snapshot of a run folder (2-D, or 3-D with `output.slice`).
    Plot(plot::PlotArgs),
    /// Resonant frequencies, decay rates and Q of a probe record (`probes.csv`) by the
    /// matrix pencil method.
    Resonances(resonances::ResonancesArgs),
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    if let Some(m) = &cli.max_memory {
        sph_op::memory::set_memory_limit(sph_op::memory::parse_bytes(m, "--max-memory")?);
    }
    match cli.command {
        Command::Scan(a) => scan::run(a),
        Command::Step(a) => step::run(a),
        Command::Build(a) => build::run(a),
        Command::Export(a) => export::run(a),
        Command::Check(a) => check::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Stress(a) => stress::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Dispersion(a) => dispersion::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Resonances(a) => resonances::run(a),
    }
}
