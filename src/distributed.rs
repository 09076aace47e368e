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
//! Memory: rank 0 holds the records of all batches until it assembles them
//! (batches × tally length × 8 bytes).

use mpi::traits::*;

use crate::Error;
use crate::checkpoint::BatchRecord;
use crate::device::Device;
use crate::run::{RunOptions, RunResult, assemble, rank_range, setup, simulate};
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
            Error::Output("MPI could not be initialised (already initialised?)".into())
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
    pub fn simulate(
        &self,
        device: &Device,
        scene: &Scene,
        opts: &RunOptions,
        fingerprint: u64,
    ) -> Result<Option<RunResult>, Error> {
        simulate_mpi(&self.universe.world(), device, scene, opts, fingerprint)
    }
}

fn simulate_mpi(
    world: &mpi::topology::SimpleCommunicator,
    device: &Device,
    scene: &Scene,
    opts: &RunOptions,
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
        return Err(Error::Output(
            "--mpi runs the device's fixed run: no --time, --target-error, --batches or --checkpoint".into(),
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
            keep_records: true,
            progress: opts.progress && me.rank == 0,
            ..opts.clone()
        };
        Ok(simulate(device, scene, &o)?.records)
    };
    let tally_len = setup(device, scene, opts).layout.len();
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
    let mut records = match own() {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: rank 0: {e}");
            world.abort(2)
        }
    };
    let mut failures = Vec::new();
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
            let rec = BatchRecord::from_bytes(&bytes, fingerprint, tally_len)
                .map_err(|e| Error::Output(format!("a batch record from rank {k}: {e}")))?;
            records.push(rec);
        }
    }
    if !failures.is_empty() {
        return Err(Error::Output(failures.join("; ")));
    }
    let mut r = assemble(device, scene, opts, records)?;
    r.wall_s = start.elapsed().as_secs_f64();
    r.stop_reason = format!("rays ({} MPI ranks)", me.size);
    Ok(Some(r))
}
