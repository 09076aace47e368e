//! The MPI route (cargo feature `mpi`): `mpirun -n N lightguide simulate
//! DEVICE --mpi` splits the device's fixed run into N contiguous batch ranges,
//! one per rank. Every rank traces its range with its own threads; ranks
//! 1..N send their batch records (the checkpoint format, see checkpoint.rs)
//! to rank 0, which pushes all batches in batch order — the same arithmetic
//! as a single-process run, so the result is identical bit for bit, and
//! writes the outputs. The random streams depend on (seed, batch, ray) only,
//! never on the rank or the thread.
//!
//! Failure: a rank whose run fails sends its error to rank 0, which reports
//! it; if rank 0 itself fails it aborts the job (MPI_Abort), so no rank waits
//! forever on a send.
//!
//! Memory: rank 0 pushes the batches into the statistics as they arrive, in
//! batch order, so it holds its own share of the records (batches / N ×
//! tally length × 8 bytes) and one record more, never the whole run's.

use mpi::traits::*;

use crate::Error;
use crate::checkpoint::BatchRecord;
use crate::device::Device;
use crate::plan::Plan;
use crate::run::{Accumulator, RunOptions, RunResult, rank_range, simulate_with};
use crate::scene::Scene;

/// Header a rank sends before its records: their count, or `FAILED` followed
/// by the error message's bytes.
const FAILED: u64 = u64::MAX;

/// What this process is in the MPI job.
#[derive(Clone, Copy, Debug)]
pub struct Rank {
    pub rank: u32,
    pub size: u32,
}

/// This process's membership of the MPI job; MPI is finalised when it drops.
pub struct Mpi {
    universe: mpi::environment::Universe,
}

impl Mpi {
    /// MPI_Init (once per process).
    pub fn init() -> Result<Mpi, Error> {
        let universe = mpi::initialize().ok_or_else(|| {
            Error::program("MPI", "could not be initialised (already initialised?)")
        })?;
        Ok(Mpi { universe })
    }

    pub fn rank(&self) -> Rank {
        let world = self.universe.world();
        Rank {
            rank: world.rank() as u32,
            size: world.size() as u32,
        }
    }

    /// Run the device's fixed run across the job. Rank 0 gets the whole
    /// run's result; the other ranks get `None` once their records are sent.
    /// `fingerprint` stamps the records (checkpoint::run_fingerprint).
    /// The run of `plan` over every rank (each traces its `rank_range`);
    /// rank 0 gets the result, the others None.
    pub fn simulate(
        &self,
        device: &Device,
        scene: &Scene,
        opts: &RunOptions,
        plan: Plan,
        fingerprint: u64,
    ) -> Result<Option<RunResult>, Error> {
        simulate_mpi(
            &self.universe.world(),
            device,
            scene,
            opts,
            plan,
            fingerprint,
        )
    }
}

fn simulate_mpi(
    world: &mpi::topology::SimpleCommunicator,
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
    plan: Plan,
    fingerprint: u64,
) -> Result<Option<RunResult>, Error> {
    let me = Rank {
        rank: world.rank() as u32,
        size: world.size() as u32,
    };
    if opts.time_limit_s.is_some()
        || opts.target.is_some()
        || opts.batch_range.is_some()
        || opts.checkpoint.is_some()
    {
        return Err(Error::option(
            "--mpi",
            "runs the device's fixed run: no --time, --target-error, --batches or --checkpoint",
        ));
    }
    let start = std::time::Instant::now();
    let batches = device.simulation.batches;
    let (first, last) = rank_range(batches, me.rank, me.size);
    let own = || -> Result<Vec<BatchRecord>, Error> {
        if first == last {
            return Ok(Vec::new());
        }
        let o = RunOptions {
            batch_range: Some((first, last)),
            records_only: true,
            progress: opts.progress && me.rank == 0,
            ..opts.clone()
        };
        let mut own_plan = plan.clone();
        own_plan.run.schedule = plan.run.schedule.within(first, last);
        Ok(simulate_with(device, scene, &o, own_plan)?.records)
    };
    let tally_len = plan.run.layout.len();
    if me.rank != 0 {
        let root = world.process_at_rank(0);
        match own() {
            Ok(records) => {
                root.send(&(records.len() as u64));
                for r in &records {
                    root.send(&r.to_bytes(fingerprint)[..]);
                }
            }
            Err(e) => {
                root.send(&FAILED);
                root.send(e.to_string().as_bytes());
            }
        }
        return Ok(None);
    }
    let own_records = match own() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: rank 0: {e}");
            world.abort(2)
        }
    };
    // Batches are pushed in batch order as they arrive (ranks hold
    // contiguous ranges in rank order), so rank 0 keeps only its own records.
    let mut acc = Accumulator::new(&plan);
    let mut next = 0u32;
    let mut failures = Vec::new();
    let mut take = |rec: BatchRecord, from: u32, failures: &mut Vec<String>| {
        if !failures.is_empty() {
            return;
        }
        if rec.batch != next || rec.tally.len() != tally_len {
            failures.push(format!(
                "rank {from}: sent batch {} where batch {next} was due",
                rec.batch
            ));
            return;
        }
        acc.push(&plan, rec.tally, &rec.counters);
        next += 1;
    };
    for rec in own_records {
        take(rec, 0, &mut failures);
    }
    // Every rank's messages are received even after a failure, so none
    // waits forever in a send.
    for k in 1..me.size {
        let src = world.process_at_rank(k as i32);
        let (n, _) = src.receive::<u64>();
        if n == FAILED {
            let (msg, _) = src.receive_vec::<u8>();
            failures.push(format!("rank {k}: {}", String::from_utf8_lossy(&msg)));
            continue;
        }
        for _ in 0..n {
            let (bytes, _) = src.receive_vec::<u8>();
            match BatchRecord::from_bytes(&bytes, fingerprint, tally_len) {
                Ok(rec) => take(rec, k, &mut failures),
                Err(e) => failures.push(format!("rank {k}: a batch record: {e}")),
            }
        }
    }
    if !failures.is_empty() {
        return Err(Error::program("MPI", failures.join("; ")));
    }
    if next != batches {
        return Err(Error::program(
            "MPI",
            format!("the ranks sent {next} of {batches} batches"),
        ));
    }
    let mut r = acc.finish(plan, 0.0, String::new());
    r.wall_s = start.elapsed().as_secs_f64();
    r.traced = r.counters; // every batch was traced by the ranks of this run
    r.stop_reason = format!("rays ({} MPI ranks)", me.size);
    Ok(Some(r))
}
