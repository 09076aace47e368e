//! One simulation run: the plan, the batches in parallel (rayon over batches,
//! each with its own stream), merged in batch order into batch statistics.

use std::time::Instant;

use rayon::prelude::*;

use crate::checkpoint::{BatchRecord, Checkpoint};
use crate::device::Device;
use crate::plan::Plan;
use crate::scene::Scene;
use crate::tally::map::MapGeom;
pub use crate::tally::map::primary_estimator;
use crate::tally::{BatchStats, FarFieldBins, Layout};
use crate::transport::{Counters, Forward};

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
    /// A luminance map or camera by name: the mean relative SE over its cells.
    Map(String),
}

/// Batches before a target error is trusted (a 10-batch SE is ±24 %).
const MIN_BATCHES_FOR_TARGET: u32 = 10;
/// Most batches an open-ended (time or error controlled) run may take.
const MAX_OPEN_BATCHES: u32 = 100_000;

pub struct RunResult {
    pub plan: Plan,
    pub layout: Layout,
    pub far_fields: Vec<FarFieldBins>,
    pub stats: BatchStats,
    pub counters: Counters,
    pub rays: u64,
    pub batches: u32,
    pub seed: u64,
    pub threads: usize,
    pub wall_s: f64,
    pub emitting_face: Option<usize>,
    pub maps: Vec<MapGeom>,
    /// Per map, per batch: the primary estimator's luminance per cell
    /// (lm/(mm² sr)), kept for jackknife errors of the uniformity figures.
    pub map_batches: Vec<Vec<Vec<f64>>>,
    /// Why the run stopped: "rays", "time" or "target error".
    pub stop_reason: String,
    /// What this process traced (resumed runs skip the checkpointed batches,
    /// merges trace none): the rays and segments its rates are over.
    pub traced: Counters,
    /// The batches' raw tallies, in batch order, when `records_only` asked.
    pub records: Vec<BatchRecord>,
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

/// What a run fixes before its first batch.
pub struct Setup {
    pub plan: Plan,
    pub far_fields: Vec<FarFieldBins>,
    pub maps: Vec<MapGeom>,
    pub layout: Layout,
    pub emitting_face: Option<usize>,
    pub rays: u64,
    pub seed: u64,
    pub threads: usize,
}

pub fn setup(device: &Device, scene: &Scene, opts: &RunOptions) -> Setup {
    let sim = &device.simulation;
    let rays = opts.rays.unwrap_or(sim.rays).max(sim.batches as u64);
    let seed = opts.seed.unwrap_or(sim.seed);
    let threads_req = opts.threads.unwrap_or(sim.threads);
    let threads = if threads_req == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads_req
    };
    let plan = Plan::new(device, scene);
    let far_fields: Vec<FarFieldBins> = device.far_fields.iter().map(FarFieldBins::new).collect();
    let maps = crate::plan::map_geometry(device, scene);
    let layout = Layout::with_maps(
        scene.faces.len(),
        scene.bodies.len(),
        far_fields
            .iter()
            .map(|f| (f.len(), f.n_theta, f.analysers.len()))
            .collect(),
        maps.iter().map(|g| g.cells[0] * g.cells[1]).collect(),
    );
    let emitting_face = device
        .emitting_face
        .map(|f| scene.bodies[f.body].face_base as usize + f.local);
    Setup {
        plan,
        far_fields,
        maps,
        layout,
        emitting_face,
        rays,
        seed,
        threads,
    }
}

/// Batch tallies merged in batch order: statistics, counters and the
/// per-batch map values kept for jackknife errors.
pub struct Accumulator {
    pub stats: BatchStats,
    pub counters: Counters,
    pub map_batches: Vec<Vec<Vec<f64>>>,
    pub rays: u64,
    pub batches: u32,
}

impl Accumulator {
    pub fn new(s: &Setup) -> Accumulator {
        Accumulator {
            stats: BatchStats::new(s.layout.derived_len()),
            counters: Counters::default(),
            map_batches: vec![Vec::new(); s.maps.len()],
            rays: 0,
            batches: 0,
        }
    }

    /// Take one batch's tally (consumed: `derive` extends it in place).
    pub fn push(&mut self, s: &Setup, v: Vec<f64>, c: &Counters) {
        for (m, g) in s.maps.iter().enumerate() {
            let e = primary_estimator(g);
            let cells = g.cells[0] * g.cells[1];
            self.map_batches[m].push(
                (0..cells)
                    .map(|k| v[s.layout.map(m, e, crate::tally::Unit::Lm, k)])
                    .collect(),
            );
        }
        self.stats.push(&s.layout.derive(v, s.emitting_face));
        self.rays += c.rays;
        self.batches += 1;
        self.counters.add(c);
    }

    pub fn finish(self, s: Setup, wall_s: f64, stop_reason: String) -> RunResult {
        RunResult {
            plan: s.plan,
            layout: s.layout,
            far_fields: s.far_fields,
            stats: self.stats,
            counters: self.counters,
            rays: self.rays,
            batches: self.batches,
            seed: s.seed,
            threads: s.threads,
            wall_s,
            emitting_face: s.emitting_face,
            maps: s.maps,
            map_batches: self.map_batches,
            stop_reason,
            traced: Counters::default(),
            records: Vec::new(),
        }
    }
}

/// A run rebuilt from batch records (merge): every batch of the device's
/// fixed run exactly once, pushed in batch order.
pub fn assemble(
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
    mut records: Vec<BatchRecord>,
) -> Result<RunResult, crate::Error> {
    let s = setup(device, scene, opts);
    records.sort_by_key(|r| r.batch);
    let want = device.simulation.batches;
    for (k, r) in records.iter().enumerate() {
        if r.batch != k as u32 {
            return Err(crate::Error::Output(if r.batch < k as u32 {
                format!("batch {} appears twice", r.batch)
            } else {
                format!("batch {k} is missing (have {} of {want})", records.len())
            }));
        }
    }
    if records.len() != want as usize {
        return Err(crate::Error::Output(format!(
            "batches {}..{want} are missing (have {} of {want})",
            records.len(),
            records.len()
        )));
    }
    let mut acc = Accumulator::new(&s);
    for r in records {
        if r.tally.len() != s.layout.len() {
            return Err(crate::Error::Output(format!(
                "batch {}: tally length does not match the device",
                r.batch
            )));
        }
        acc.push(&s, r.tally, &r.counters);
    }
    Ok(acc.finish(s, 0.0, "merged".into()))
}

pub fn simulate(
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
) -> Result<RunResult, crate::Error> {
    simulate_with(device, scene, opts, setup(device, scene, opts))
}

/// `simulate` with its setup made by the caller (`setup`), who may print the
/// plan first: the plan is decided once.
pub fn simulate_with(
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
    setup: Setup,
) -> Result<RunResult, crate::Error> {
    let sim = &device.simulation;
    let (rays, seed, threads) = (setup.rays, setup.seed, setup.threads);
    let layout = &setup.layout;
    let maps = &setup.maps;
    let fwd = Forward::new(
        scene,
        layout,
        &setup.far_fields,
        maps,
        sim.max_events,
        sim.absorption,
        setup.plan.polarized(),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| crate::Error::Output(format!("cannot start {threads} threads: {e}")))?;
    let start = Instant::now();
    let mut acc = Accumulator::new(&setup);
    // Fixed runs split `rays` into the device's batches; time- or
    // error-controlled runs keep the device's batch size and add batches
    // until the first stopping rule is met (the ray budget is `--rays`, if given).
    let open_ended = opts.time_limit_s.is_some() || opts.target.is_some();
    if open_ended && (opts.batch_range.is_some() || opts.checkpoint.is_some()) {
        return Err(crate::Error::Output(
            "batch ranges, checkpoints and resume work with fixed-size runs, not with --time or --target-error".into(),
        ));
    }
    let batch_size = (sim.rays / sim.batches as u64).max(1);
    let max_batches: u32 = if !open_ended {
        sim.batches
    } else if let Some(r) = opts.rays {
        (r / batch_size).clamp(2, MAX_OPEN_BATCHES as u64) as u32
    } else {
        MAX_OPEN_BATCHES
    };
    let (b_first, b_last) = match opts.batch_range {
        Some((a, b)) if a < b && b <= sim.batches => (a, b),
        Some((a, b)) => {
            return Err(crate::Error::Output(format!(
                "--batches {a}..{b}: must be a non-empty range within 0..{} (the device's simulation.batches)",
                sim.batches
            )));
        }
        None => (0, max_batches),
    };
    let rays_of = |b: u32| {
        if open_ended {
            batch_size
        } else {
            batch_rays(rays, sim.batches, b)
        }
    };
    let target_index = match &opts.target {
        Some(Target {
            output: TargetOutput::Map(name),
            ..
        }) => Some(maps.iter().position(|g| &g.name == name).ok_or_else(|| {
            crate::Error::Output(format!(
                "--target map:{name}: no luminance map or camera named {name:?}"
            ))
        })?),
        Some(Target {
            output: TargetOutput::Efficiency,
            ..
        }) if setup.emitting_face.is_none() => {
            return Err(crate::Error::Output(
                "--target efficiency: the device names no emitting_face".into(),
            ));
        }
        _ => None,
    };
    let achieved = |stats: &BatchStats| -> f64 {
        match (&opts.target, target_index) {
            (Some(_), Some(m)) => {
                let g = &maps[m];
                let e = primary_estimator(g);
                let cells = g.cells[0] * g.cells[1];
                let rel: Vec<f64> = (0..cells)
                    .map(|c| stats.get(layout.map(m, e, crate::tally::Unit::Lm, c)))
                    .filter(|x| x.mean > 0.0)
                    .map(|x| x.std_err / x.mean)
                    .collect();
                if rel.is_empty() {
                    f64::NAN // every cell dark: no relative error exists
                } else {
                    rel.iter().sum::<f64>() / rel.len() as f64
                }
            }
            (Some(_), None) => {
                let x = stats.get(layout.efficiency(crate::tally::Unit::W));
                if x.mean > 0.0 {
                    x.std_err / x.mean
                } else {
                    f64::NAN // zero efficiency: no relative error exists
                }
            }
            _ => f64::INFINITY,
        }
    };
    // Chunks bound memory to a few hundred batch tallies; order is kept.
    // Checkpointed runs write after every chunk, so theirs are short.
    let chunk = if open_ended || opts.checkpoint.is_some() {
        (2 * threads as u32).max(2)
    } else {
        256
    };
    let to_run = b_last - b_first;
    // Batches a checkpoint already holds are not traced, nor counted in rates.
    let held = match &opts.checkpoint {
        Some(ck) => (b_first..b_last).filter(|&b| ck.holds(b)).count() as u32,
        None => 0,
    };
    let progress = crate::progress::Progress::new(
        opts.progress,
        (!open_ended).then_some(u64::from(to_run - held)),
    );
    let mut first = b_first;
    let mut stop_reason = "rays".to_string();
    let mut kept = Vec::new();
    let mut traced = Counters::default();
    while first < b_last {
        let last = (first + chunk).min(b_last);
        // Batches a checkpoint already holds are read, the rest computed.
        let mut records: Vec<Option<BatchRecord>> = (first..last)
            .map(|b| match &opts.checkpoint {
                Some(ck) => ck.read(b, layout.len()),
                None => Ok(None),
            })
            .collect::<Result<_, _>>()?;
        let todo: Vec<u32> = (first..last)
            .filter(|&b| records[(b - first) as usize].is_none())
            .collect();
        let stopped = || {
            opts.stop
                .as_ref()
                .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
        };
        let results: Vec<Option<(Vec<f64>, Counters)>> = pool.install(|| {
            todo.par_iter()
                .map(|&b| {
                    if stopped() {
                        return None;
                    }
                    let r = crate::transport::trace_batch(&fwd, seed, b as u64, rays_of(b));
                    progress.batch_done(rays_of(b));
                    Some(r)
                })
                .collect()
        });
        let interrupted = results.iter().any(Option::is_none) || stopped();
        for (&b, (tally, counters)) in todo
            .iter()
            .zip(results)
            .filter_map(|(b, r)| r.map(|r| (b, r)))
        {
            traced.add(&counters);
            let rec = BatchRecord {
                batch: b,
                counters,
                tally,
            };
            if let Some(ck) = &opts.checkpoint {
                ck.write(&rec)?;
            }
            records[(b - first) as usize] = Some(rec);
        }
        if interrupted {
            progress.finish();
            return Err(interrupted_error(opts, b_first, b_last));
        }
        for rec in records.into_iter().flatten() {
            if opts.records_only {
                kept.push(rec);
            } else {
                acc.push(&setup, rec.tally, &rec.counters);
            }
        }
        first = last;
        if let Some(t) = &opts.target {
            if first >= MIN_BATCHES_FOR_TARGET && achieved(&acc.stats).is_nan() {
                stop_reason = format!(
                    "target error undefined: {} is zero after {first} batches, so it has no relative error",
                    match &t.output {
                        TargetOutput::Map(name) => format!("every cell of map {name:?}"),
                        TargetOutput::Efficiency => "the efficiency".to_string(),
                    }
                );
                break;
            }
            if first >= MIN_BATCHES_FOR_TARGET && achieved(&acc.stats) <= t.rel_error {
                stop_reason = format!(
                    "target error: {:.4} ≤ {}",
                    achieved(&acc.stats),
                    t.rel_error
                );
                break;
            }
        }
        if let Some(limit) = opts.time_limit_s {
            if start.elapsed().as_secs_f64() >= limit && first >= 2 {
                stop_reason = format!("time: {:.1} s ≥ {limit} s", start.elapsed().as_secs_f64());
                break;
            }
        }
    }
    progress.finish();
    if opts.batch_range.is_some() {
        stop_reason = format!("batch range {b_first}..{b_last} of {}", sim.batches);
    }
    let wall_s = start.elapsed().as_secs_f64();
    let mut r = acc.finish(setup, wall_s, stop_reason);
    r.records = kept;
    r.traced = traced;
    Ok(r)
}

/// What an interrupted run kept: the checkpointed batches on disk, or none.
fn interrupted_error(opts: &RunOptions, first: u32, last: u32) -> crate::Error {
    crate::Error::Interrupted(match &opts.checkpoint {
        Some(ck) => {
            let held = (first..last).filter(|&b| ck.holds(b)).count();
            format!(
                "interrupted: {held} of {} batches are on disk in {}",
                last - first,
                ck.dir.display()
            )
        }
        None => "interrupted: nothing was written (run with --checkpoint to keep finished batches)"
            .into(),
    })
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
