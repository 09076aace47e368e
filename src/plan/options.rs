//! What the command line asks of a run: rays, seed, threads, limits, an error
//! target, a batch range, a checkpoint, and how the run may be stopped.

use crate::checkpoint::Checkpoint;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub rays: Option<u64>,
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    /// Print progress to stderr.
    pub progress: bool,
    /// Stop after this many seconds (checked between chunks of batches).
    pub time_limit_s: Option<f64>,
    /// Stop once this output's relative standard error is reached.
    pub target: Option<Target>,
    /// Run only batches [first, last) of the device's fixed run (split a run
    /// across processes; `merge` combines the parts).
    pub batch_range: Option<(u32, u32)>,
    /// Write each finished batch here, and take batches already there.
    pub checkpoint: Option<Checkpoint>,
    /// Return every batch's raw tally in `RunResult::records` instead of
    /// pushing it into the statistics, which stay empty (MPI ranks send the
    /// records to rank 0, which pushes all of them once).
    pub records_only: bool,
    /// Set (by a Ctrl-C handler) to stop at the next batch boundary: batches
    /// not yet started are skipped, finished ones are checkpointed, and the
    /// run returns `Error::Interrupted`.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

/// An error target: `--target-error 1% --target efficiency|map:NAME`.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub output: TargetOutput,
    /// Relative standard error to reach (0.01 for 1 %).
    pub rel_error: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TargetOutput {
    Efficiency,
    /// A luminance map or camera by name, its error measured by `rule`.
    Map {
        name: String,
        rule: MapError,
    },
}

/// How a map's relative error is measured for a target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MapError {
    /// `map:NAME`: the map's RMS standard error over its mean luminance,
    /// √(mean SE²)/mean L — the error of the map as a whole, as a map is
    /// compared with a reference (bright cells converge first, dim ones
    /// later).
    Map,
    /// `cells:NAME`: every lit cell's own relative SE, the worst of them —
    /// the dimmest cells too must reach the target.
    Cells,
    /// `9-point:NAME`: the relative SE of the map's 9-point uniformity
    /// (min/max over the VESA points; jackknife over batches).
    NinePoint,
}

impl MapError {
    pub const ALL: [MapError; 3] = [MapError::Map, MapError::Cells, MapError::NinePoint];

    /// Its prefix in `--target RULE:NAME` and its name in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            MapError::Map => "map",
            MapError::Cells => "cells",
            MapError::NinePoint => "9-point",
        }
    }
}
