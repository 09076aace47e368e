//! Options shared by the commands that run a device (simulate, sweep,
//! optimize), declared once and flattened into each.

use clap::Args;

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// Rays per run (overrides simulation.rays; sweep: per point, optimize: per iteration).
    #[arg(long)]
    pub rays: Option<u64>,
    /// Random seed (overrides simulation.seed).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads, 0 = all cores (overrides simulation.threads).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress output.
    #[arg(long, short)]
    pub quiet: bool,
}
