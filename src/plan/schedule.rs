//! Which batches a run traces and how many rays each holds. A fixed run
//! splits its rays over the device's batches (or a range of them); a time-
//! or error-controlled run keeps the device's batch size and adds batches.

use super::options::RunOptions;
use crate::device::Simulation;

/// Most batches an open-ended (time or error controlled) run may take.
pub const MAX_OPEN_BATCHES: u32 = 100_000;

#[derive(Clone, Debug)]
pub struct Schedule {
    /// Batches [first, last) to run (an open-ended run may stop earlier).
    pub first: u32,
    pub last: u32,
    pub open_ended: bool,
    rays: u64,
    batches: u32,
    batch_size: u64,
}

impl Schedule {
    pub fn new(sim: &Simulation, rays: u64, opts: &RunOptions) -> Result<Schedule, crate::Error> {
        let open_ended = opts.time_limit_s.is_some() || opts.target.is_some();
        if open_ended && (opts.batch_range.is_some() || opts.checkpoint.is_some()) {
            return Err(crate::Error::option(
                "--batches, --checkpoint and --resume",
                "batch ranges, checkpoints and resume work with fixed-size runs, not with --time or --target-error",
            ));
        }
        let batch_size = batch_size(sim);
        let max_batches: u32 = if !open_ended {
            sim.batches
        } else if let Some(r) = opts.rays {
            (r / batch_size).clamp(2, MAX_OPEN_BATCHES as u64) as u32
        } else {
            MAX_OPEN_BATCHES
        };
        let (first, last) = match opts.batch_range {
            Some((a, b)) if a < b && b <= sim.batches => (a, b),
            Some((a, b)) => {
                return Err(crate::Error::option(
                    format!("--batches {a}..{b}"),
                    format!(
                        "must be a non-empty range within 0..{} (the device's simulation.batches)",
                        sim.batches
                    ),
                ));
            }
            None => (0, max_batches),
        };
        Ok(Schedule {
            first,
            last,
            open_ended,
            rays,
            batches: sim.batches,
            batch_size,
        })
    }

    /// The same run's batches [first, last) only (an MPI rank's share,
    /// `rank_range`): each keeps the rays it has in the whole run.
    pub fn within(&self, first: u32, last: u32) -> Schedule {
        Schedule {
            first,
            last,
            ..self.clone()
        }
    }

    /// Rays in batch b.
    pub fn rays_of(&self, b: u32) -> u64 {
        if self.open_ended {
            self.batch_size
        } else {
            batch_rays(self.rays, self.batches, b)
        }
    }
}

/// The run's rays: `--rays`, else the device's, at least one per batch.
pub fn run_rays(sim: &Simulation, rays: Option<u64>) -> u64 {
    rays.unwrap_or(sim.rays).max(u64::from(sim.batches))
}

/// The run's seed: `--seed`, else the device's.
pub fn run_seed(sim: &Simulation, seed: Option<u64>) -> u64 {
    seed.unwrap_or(sim.seed)
}

/// The device's batch size: the rays of each batch an open-ended run adds
/// (simulation.rays / simulation.batches, at least one).
pub fn batch_size(sim: &Simulation) -> u64 {
    (sim.rays / u64::from(sim.batches)).max(1)
}

/// Whether `--rays` can make a run of the device's batches: a fixed run needs
/// a ray per batch; an open-ended one adds batches of the device's batch
/// size, and an error bar needs two of them.
pub fn check_rays(
    sim: &Simulation,
    rays: Option<u64>,
    open_ended: bool,
) -> Result<(), crate::Error> {
    // Open-ended runs add batches of the device's batch size; --rays is their budget.
    let batch_size = batch_size(sim);
    if let Some(r) = rays.filter(|&r| open_ended && r < 2 * batch_size) {
        return Err(crate::Error::option(
            format!("--rays {r}"),
            format!(
                "with --time or --target-error the run adds batches of the device's {batch_size} rays (simulation.rays / simulation.batches), and an error bar needs two; give at least {}",
                2 * batch_size
            ),
        ));
    }
    if let Some(r) = rays.filter(|&r| r < u64::from(sim.batches) && !open_ended) {
        return Err(crate::Error::option(
            format!("--rays {r}"),
            format!(
                "fewer rays than the device's {} batches (simulation.batches); give at least {0}",
                sim.batches
            ),
        ));
    }
    Ok(())
}

/// Rays in batch b when `rays` are split over `batches` as evenly as possible.
pub fn batch_rays(rays: u64, batches: u32, b: u32) -> u64 {
    let base = rays / batches as u64;
    base + u64::from((b as u64) < rays % batches as u64)
}

/// Batches [first, last) of process `rank` among `size` (MPI ranks, see distributed.rs): contiguous, sizes
/// differing by at most one, in rank order.
pub fn rank_range(batches: u32, rank: u32, size: u32) -> (u32, u32) {
    let at = |r: u32| (batches as u64 * r as u64 / size as u64) as u32;
    (at(rank), at(rank + 1))
}

#[cfg(test)]
mod tests {
    use super::rank_range;

    #[test]
    fn rank_ranges_tile_the_batches() {
        for batches in [1u32, 2, 7, 20, 101] {
            for size in 1u32..9 {
                let mut next = 0;
                for r in 0..size {
                    let (a, b) = rank_range(batches, r, size);
                    assert_eq!(a, next);
                    assert!(b >= a && b - a <= batches.div_ceil(size));
                    next = b;
                }
                assert_eq!(next, batches);
            }
        }
    }
}
