//! One simulation run: the plan, the batches in parallel (rayon over batches,
//! each with its own stream), merged in batch order into batch statistics.

use std::time::Instant;

use rayon::prelude::*;

mod loaded;
pub mod pilot;
mod stop;

pub use crate::plan::schedule::{batch_rays, rank_range};
pub use crate::plan::{MapError, RunOptions, Target, TargetOutput};
pub use loaded::Loaded;
use stop::StopRules;
pub use stop::target_error;

use crate::checkpoint::BatchRecord;
use crate::device::Device;
use crate::error::BatchesError;
use crate::plan::Plan;
use crate::scene::Scene;
use crate::stats::groups::BatchGroups;
use crate::tally::illuminance::IlluminanceTarget;
use crate::tally::map::MapGeom;
use crate::tally::{BatchStats, FarFieldBins, Layout};
use crate::transport::{Counters, Forward};

pub struct RunResult {
    pub plan: Plan,
    pub layout: Layout,
    pub far_fields: Vec<FarFieldBins>,
    pub stats: BatchStats,
    pub counters: Counters,
    pub rays: u64,
    pub batches: u32,
    /// Index of the first batch run (a `--batches a..b` part starts at a):
    /// batches first_batch .. first_batch + batches were run.
    pub first_batch: u32,
    pub seed: u64,
    pub threads: usize,
    pub wall_s: f64,
    pub emitting_face: Option<usize>,
    pub maps: Vec<MapGeom>,
    /// Per map, per batch: the primary estimator's luminance per cell
    /// (lm/(mm² sr)), kept for jackknife errors of the uniformity figures.
    pub map_batches: Vec<Vec<Vec<f64>>>,
    /// Per map, per batch: the primary estimator's X, Y (lm), Z of every
    /// cell, as [X of each cell | Y | Z] (results/colour.rs).
    pub map_colour_batches: Vec<Vec<Vec<f64>>>,
    /// Per far field of one face, per batch: X, Y (lm), Z of every bin, as
    /// [X of each bin | Y | Z] (results/viewing.rs); empty for the others.
    pub far_field_batches: Vec<Vec<Vec<f64>>>,
    /// Per far field, per group of batches (stats/groups.rs: one batch per
    /// group up to 512 batches): each bin's W, Stokes Q, U, V (W) and X, Y
    /// (lm), Z, as [W of each bin | Q | U | V | X | Y | Z]: the ratios per bin
    /// (q, u, v, DoLP, x, y) are formed from their totals over batches
    /// (results/far_field.rs), not averaged per batch.
    pub far_field_bin_batches: Vec<BatchGroups>,
    /// Illuminance maps (tally/illuminance.rs).
    pub illuminance: Vec<IlluminanceTarget>,
    /// Per illuminance map, per batch: the flux arriving in each cell, as
    /// [lm of each cell | W of each cell], kept for the errors of its total
    /// (cells share rays) and of its uniformity figures.
    pub illuminance_batches: Vec<Vec<Vec<f64>>>,
    /// Per film stack, per batch: its block of the tally (Layout::stack_block).
    pub stack_batches: Vec<Vec<Vec<f64>>>,
    /// Why the run stopped: "rays", "time" or "target error".
    pub stop_reason: String,
    /// What this process traced (resumed runs skip the checkpointed batches,
    /// merges trace none): the rays and segments its rates are over.
    pub traced: Counters,
    /// The batches' raw tallies, in batch order, when `records_only` asked.
    pub records: Vec<BatchRecord>,
}

/// Batch tallies merged in batch order: statistics, counters and the
/// per-batch map values kept for jackknife errors.
pub struct Accumulator {
    pub stats: BatchStats,
    pub counters: Counters,
    pub map_batches: Vec<Vec<Vec<f64>>>,
    pub map_colour_batches: Vec<Vec<Vec<f64>>>,
    pub far_field_batches: Vec<Vec<Vec<f64>>>,
    pub far_field_bin_batches: Vec<BatchGroups>,
    pub illuminance_batches: Vec<Vec<Vec<f64>>>,
    pub stack_batches: Vec<Vec<Vec<f64>>>,
    pub rays: u64,
    pub batches: u32,
}

impl Accumulator {
    pub fn new(plan: &Plan) -> Accumulator {
        let s = &plan.run;
        Accumulator {
            stats: BatchStats::new(s.layout.derived_len()),
            counters: Counters::default(),
            map_batches: vec![Vec::new(); s.maps.len()],
            map_colour_batches: vec![Vec::new(); s.maps.len()],
            far_field_batches: vec![Vec::new(); s.far_fields.len()],
            far_field_bin_batches: vec![BatchGroups::default(); s.far_fields.len()],
            illuminance_batches: vec![Vec::new(); s.illuminance.len()],
            stack_batches: vec![Vec::new(); s.layout.stack_films.len()],
            rays: 0,
            batches: 0,
        }
    }

    /// Take one batch's tally (consumed: `derive` extends it in place).
    pub fn push(&mut self, plan: &Plan, v: Vec<f64>, c: &Counters) {
        let s = &plan.run;
        for (m, g) in s.maps.iter().enumerate() {
            let e = g.estimators.primary();
            let cells = g.cells[0] * g.cells[1];
            let unit = |u: crate::tally::Unit| -> Vec<f64> {
                (0..cells).map(|k| v[s.layout.map(m, e, u, k)]).collect()
            };
            let lm = unit(crate::tally::Unit::Lm);
            let mut xyz = unit(crate::tally::Unit::X);
            xyz.extend_from_slice(&lm);
            xyz.extend(unit(crate::tally::Unit::Z));
            self.map_batches[m].push(lm);
            self.map_colour_batches[m].push(xyz);
        }
        for (k, ff) in s.far_fields.iter().enumerate() {
            if ff.face.is_some() {
                let v = &v;
                let xyz = [
                    crate::tally::Unit::X,
                    crate::tally::Unit::Lm,
                    crate::tally::Unit::Z,
                ]
                .into_iter()
                .flat_map(|u| (0..ff.len()).map(move |b| v[s.layout.far_field(k, u, b)]))
                .collect();
                self.far_field_batches[k].push(xyz);
            }
            let l = &s.layout;
            let mut bins = Vec::with_capacity(7 * ff.len());
            bins.extend((0..ff.len()).map(|b| v[l.far_field(k, crate::tally::Unit::W, b)]));
            for c in 0..3 {
                bins.extend((0..ff.len()).map(|b| v[l.far_field_stokes(k, c, b)]));
            }
            for u in [
                crate::tally::Unit::X,
                crate::tally::Unit::Lm,
                crate::tally::Unit::Z,
            ] {
                bins.extend((0..ff.len()).map(|b| v[l.far_field(k, u, b)]));
            }
            self.far_field_bin_batches[k].push(bins);
        }
        for (k, target) in s.illuminance.iter().enumerate() {
            let cells = |u| (0..target.n_cells()).map(move |c| s.layout.illuminance(k, u, c));
            let lm_w = cells(crate::tally::Unit::Lm)
                .chain(cells(crate::tally::Unit::W))
                .map(|i| v[i])
                .collect();
            self.illuminance_batches[k].push(lm_w);
        }
        for (k, b) in self.stack_batches.iter_mut().enumerate() {
            b.push(v[s.layout.stack_block(k)].to_vec());
        }
        self.stats.push(&s.layout.derive(v, s.emitting_face));
        self.rays += c.rays;
        self.batches += 1;
        self.counters.add(c);
    }

    pub fn finish(self, plan: Plan, wall_s: f64, stop_reason: String) -> RunResult {
        // The decisions stay in the plan; the result keeps its own copy of
        // what its readers index by.
        let s = plan.run.clone();
        RunResult {
            plan,
            layout: s.layout,
            far_fields: s.far_fields,
            stats: self.stats,
            counters: self.counters,
            rays: self.rays,
            batches: self.batches,
            first_batch: 0,
            seed: s.seed,
            threads: s.threads,
            wall_s,
            emitting_face: s.emitting_face,
            maps: s.maps,
            map_batches: self.map_batches,
            map_colour_batches: self.map_colour_batches,
            far_field_batches: self.far_field_batches,
            far_field_bin_batches: self.far_field_bin_batches,
            illuminance: s.illuminance,
            illuminance_batches: self.illuminance_batches,
            stack_batches: self.stack_batches,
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
    let s = Plan::new(device, scene, opts)?;
    records.sort_by_key(|r| r.batch);
    let want = device.simulation.batches;
    for (k, r) in records.iter().enumerate() {
        if r.batch != k as u32 {
            return Err(if r.batch < k as u32 {
                BatchesError::Twice { batch: r.batch }
            } else {
                BatchesError::Missing {
                    batch: k as u32,
                    have: records.len(),
                    want,
                }
            }
            .into());
        }
    }
    if records.len() != want as usize {
        return Err(BatchesError::MissingFrom {
            have: records.len(),
            want,
        }
        .into());
    }
    let mut acc = Accumulator::new(&s);
    for r in records {
        if r.tally.len() != s.run.layout.len() {
            return Err(BatchesError::Length { batch: r.batch }.into());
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
    simulate_with(device, scene, opts, prepare(device, scene, opts)?)
}

/// The plan, and then the pilot where a target run on a map leaves its
/// queries to the run (pilot.rs): everything decided before batch 0.
pub fn prepare(device: &Device, scene: &Scene, opts: &RunOptions) -> Result<Plan, crate::Error> {
    let mut plan = Plan::new(device, scene, opts)?;
    pilot::tune(device, scene, opts, &mut plan)?;
    Ok(plan)
}

/// `simulate` with its plan made by the caller (`prepare`), who may print it
/// first: the plan is decided once, and this reads it.
pub fn simulate_with(
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
    plan: Plan,
) -> Result<RunResult, crate::Error> {
    let sim = &device.simulation;
    let setup = &plan.run;
    let threads = setup.threads;
    let mut fwd = Forward::new(
        scene,
        &setup.layout,
        &setup.far_fields,
        &setup.maps,
        &setup.illuminance,
        sim.max_events,
        sim.absorption,
        plan.polarized(),
    );
    fwd.window = setup.window.clone();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| crate::Error::Threads { threads, source })?;
    let start = Instant::now();
    let mut acc = Accumulator::new(&plan);
    let schedule = &setup.schedule;
    let rules = StopRules::new(
        opts,
        &setup.maps,
        &setup.layout,
        setup.emitting_face.is_some(),
    )?;
    // Chunks bound memory to a few hundred batch tallies; order is kept.
    // Checkpointed runs write after every chunk, so theirs are short.
    let chunk = if schedule.open_ended || opts.checkpoint.is_some() {
        (2 * threads as u32).max(2)
    } else {
        256
    };
    let (b_first, b_last) = (schedule.first, schedule.last);
    // Batches a checkpoint already holds are not traced, nor counted in rates.
    let held = match &opts.checkpoint {
        Some(ck) => (b_first..b_last).filter(|&b| ck.holds(b)).count() as u32,
        None => 0,
    };
    let progress = crate::progress::Progress::new(
        opts.progress,
        (!schedule.open_ended).then_some(u64::from(b_last - b_first - held)),
    );
    let mut first = b_first;
    let mut stop_reason = "rays".to_string();
    let mut kept = Vec::new();
    let mut traced = Counters::default();
    while first < b_last {
        let last = (first + chunk).min(b_last);
        let run = |b: u32| {
            let r = crate::transport::trace_batch(&fwd, setup.seed, b as u64, schedule.rays_of(b));
            progress.batch_done(schedule.rays_of(b));
            r
        };
        let Some(records) = run_chunk(
            &pool,
            opts,
            first..last,
            setup.layout.len(),
            &mut traced,
            run,
        )?
        else {
            progress.finish();
            return Err(interrupted_error(opts, b_first, b_last));
        };
        for rec in records {
            if opts.records_only {
                kept.push(rec);
            } else {
                acc.push(&plan, rec.tally, &rec.counters);
            }
        }
        first = last;
        if let Some(why) = rules.check(&acc.stats, &acc.map_batches, first, &start) {
            stop_reason = why;
            break;
        }
    }
    progress.finish();
    if opts.batch_range.is_some() {
        stop_reason = format!("batch range {b_first}..{b_last} of {}", sim.batches);
    }
    let wall_s = start.elapsed().as_secs_f64();
    let mut r = acc.finish(plan, wall_s, stop_reason);
    r.records = kept;
    r.traced = traced;
    r.first_batch = b_first;
    Ok(r)
}

/// One chunk of batches in order: those a checkpoint holds are read, the
/// rest traced in parallel (and checkpointed). None if the run was stopped
/// (Ctrl-C) before every batch of the chunk finished.
fn run_chunk(
    pool: &rayon::ThreadPool,
    opts: &RunOptions,
    batches: std::ops::Range<u32>,
    tally_len: usize,
    traced: &mut Counters,
    run: impl Fn(u32) -> (Vec<f64>, Counters) + Sync,
) -> Result<Option<Vec<BatchRecord>>, crate::Error> {
    let first = batches.start;
    let mut records: Vec<Option<BatchRecord>> = batches
        .clone()
        .map(|b| match &opts.checkpoint {
            Some(ck) => ck.read(b, tally_len),
            None => Ok(None),
        })
        .collect::<Result<_, _>>()?;
    let todo: Vec<u32> = batches
        .filter(|&b| records[(b - first) as usize].is_none())
        .collect();
    let stopped = || {
        opts.stop
            .as_ref()
            .is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
    };
    let results: Vec<Option<(Vec<f64>, Counters)>> = pool.install(|| {
        todo.par_iter()
            .map(|&b| if stopped() { None } else { Some(run(b)) })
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
        return Ok(None);
    }
    Ok(Some(records.into_iter().flatten().collect()))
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
