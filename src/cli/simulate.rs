//! `simulate` (with batch ranges, checkpoints and resume) and `merge`.

use std::path::{Path, PathBuf};

use clap::Args;

use super::{load, parse_duration, parse_fraction};
use crate::Error;
use crate::checkpoint::{Checkpoint, FNV_OFFSET, Manifest, checkpoint_dir, fnv1a, run_fingerprint};
use crate::results::Results;
use crate::run::Loaded;
use crate::run::{RunOptions, RunResult};

#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// The device file (not needed with --resume).
    #[arg(required_unless_present = "resume")]
    pub device: Option<PathBuf>,
    /// Output folder (default: reports/<device name>/).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub run: super::args::RunArgs,
    /// Stop after this long (e.g. 90s, 2m, 1h); batches keep the device's size.
    #[arg(long, value_parser = parse_duration)]
    pub time: Option<f64>,
    /// Stop once the target output's relative standard error reaches this (e.g. 1% or 0.01).
    #[arg(long, value_parser = parse_fraction)]
    pub target_error: Option<f64>,
    /// The output --target-error watches: `efficiency` (default), `map:NAME`
    /// (a luminance map's or camera's RMS SE over its mean luminance),
    /// `cells:NAME` (the worst of its lit cells' own relative SEs) or
    /// `9-point:NAME` (the relative SE of a face map's 9-point uniformity).
    /// A map target first runs a short pilot (its batches are not in the
    /// result): queries per cell chosen for the target where the device
    /// leaves them out, and for `cells:` a weight window that sends forward
    /// photons to the dim cells; the run plan says what it chose.
    #[arg(long)]
    pub target: Option<String>,
    /// Run only batches A..B of the device's fixed run (e.g. 0..50), keeping
    /// their records in OUT/checkpoint/ for `lightguide merge`.
    #[arg(long, value_parser = parse_range)]
    pub batches: Option<(u32, u32)>,
    /// Write every finished batch to OUT/checkpoint/ so that an interrupted
    /// run can go on with --resume OUT.
    #[arg(long)]
    pub checkpoint: bool,
    /// Also write OUT/report.html (see `lightguide report`).
    #[arg(long)]
    pub report: bool,
    /// Split the run over the ranks of an MPI job (`mpirun -n N lightguide
    /// simulate DEVICE --mpi`); rank 0 writes the outputs, identical bit for
    /// bit to the single-process run. Needs a build with `--features mpi`.
    #[arg(long, conflicts_with_all = ["resume", "batches", "checkpoint", "time", "target_error"])]
    pub mpi: bool,
    /// Go on with the checkpointed run in this folder: only missing batches run.
    #[arg(long, conflicts_with_all = ["device", "out", "rays", "seed", "batches", "time", "target_error"])]
    pub resume: Option<PathBuf>,
}

/// "0..50" (end exclusive).
fn parse_range(s: &str) -> Result<(u32, u32), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("not a batch range: {s:?} (e.g. 0..50)"))?;
    let p = |x: &str| {
        x.trim()
            .parse::<u32>()
            .map_err(|_| format!("not a batch range: {s:?} (e.g. 0..50)"))
    };
    let (a, b) = (p(a)?, p(b)?);
    if a >= b {
        return Err(format!("empty batch range {s:?}: the end is exclusive"));
    }
    Ok((a, b))
}

fn hash_hex(bytes: &[u8]) -> String {
    format!("{:016x}", fnv1a(bytes, FNV_OFFSET))
}

fn read_device_bytes(path: &Path) -> Result<Vec<u8>, Error> {
    crate::device::files::read_capped(path, crate::device::files::MAX_DEVICE_BYTES).map_err(
        |message| {
            Error::Device(crate::device::DeviceError {
                file: path.display().to_string(),
                location: "file".into(),
                message,
            })
        },
    )
}

/// What the run is, from the arguments or, on --resume, from the folder's
/// manifest: (device, out, rays, seed, batch range, checkpointing).
type Request = (
    PathBuf,
    PathBuf,
    Option<u64>,
    Option<u64>,
    Option<(u32, u32)>,
    bool,
);

fn request(a: &SimulateArgs) -> Result<Request, Error> {
    Ok(match &a.resume {
        Some(dir) => {
            let m = Manifest::read(&checkpoint_dir(dir))?;
            let bytes = read_device_bytes(&m.device)?;
            if hash_hex(&bytes) != m.device_hash {
                return Err(Error::file(
                    &m.device,
                    "the device file changed since the checkpointed run started; cannot resume",
                ));
            }
            let range = (m.range != [0, m.batches]).then_some((m.range[0], m.range[1]));
            (
                m.device,
                dir.clone(),
                Some(m.rays),
                Some(m.seed),
                range,
                true,
            )
        }
        None => {
            let device = a
                .device
                .clone()
                .ok_or_else(|| Error::option("DEVICE", "no device file given"))?;
            (
                device,
                PathBuf::new(),
                a.run.rays,
                a.run.seed,
                a.batches,
                a.checkpoint || a.batches.is_some(),
            )
        }
    })
}

/// `--target-error E [--target efficiency|map:NAME|cells:NAME|9-point:NAME]`.
fn target(a: &SimulateArgs) -> Result<Option<crate::run::Target>, Error> {
    Ok(match (a.target_error, a.target.as_deref()) {
        (None, None) => None,
        (None, Some(_)) => return Err(Error::option("--target", "needs --target-error")),
        (Some(e), t) => Some(crate::run::Target {
            rel_error: e,
            output: match t {
                None | Some("efficiency") => crate::run::TargetOutput::Efficiency,
                Some(x) => {
                    let found = crate::run::MapError::ALL.into_iter().find_map(|rule| {
                        x.strip_prefix(rule.name())
                            .and_then(|n| n.strip_prefix(':'))
                            .map(|n| (n, rule))
                    });
                    let Some((name, rule)) = found else {
                        return Err(Error::option(
                            format!("--target {x:?}"),
                            "use efficiency, map:NAME, cells:NAME or 9-point:NAME",
                        ));
                    };
                    crate::run::TargetOutput::Map {
                        name: name.to_string(),
                        rule,
                    }
                }
            },
        }),
    })
}

/// The checkpoint of a fixed-size run in `out`: its manifest written (or
/// checked against the one there, which must be this run's unless resuming).
fn checkpoint(
    a: &SimulateArgs,
    device_path: &std::path::Path,
    d: &crate::device::Device,
    out: &std::path::Path,
    rays: Option<u64>,
    seed: Option<u64>,
    range: Option<(u32, u32)>,
) -> Result<Checkpoint, Error> {
    if a.time.is_some() || a.target_error.is_some() {
        return Err(Error::option(
            "--batches, --checkpoint and --resume",
            "work with fixed-size runs, not with --time or --target-error",
        ));
    }
    let sim = &d.simulation;
    let eff_rays = crate::plan::schedule::run_rays(sim, rays);
    let eff_seed = crate::plan::schedule::run_seed(sim, seed);
    let bytes = read_device_bytes(device_path)?;
    let fp = run_fingerprint(&bytes, eff_seed, eff_rays, sim.batches);
    let dir = checkpoint_dir(out);
    let abs = std::fs::canonicalize(device_path).map_err(|e| Error::io(device_path, e))?;
    let r = range.unwrap_or((0, sim.batches));
    let manifest = Manifest {
        device: abs,
        device_hash: hash_hex(&bytes),
        seed: eff_seed,
        rays: eff_rays,
        batches: sim.batches,
        range: [r.0, r.1],
        fingerprint: format!("{fp:016x}"),
    };
    if let Ok(old) = Manifest::read(&dir) {
        if old != manifest && a.resume.is_none() {
            return Err(Error::file(
                &dir,
                format!(
                    "holds the checkpoint of another run; resume it (--resume {}) or choose another --out",
                    out.display()
                ),
            ));
        }
    }
    manifest.write(&dir)?;
    Ok(Checkpoint {
        dir,
        fingerprint: fp,
    })
}

pub fn run(a: SimulateArgs) -> Result<(), Error> {
    if a.mpi {
        return run_mpi(a);
    }
    let (device_path, out, rays, seed, range, checkpointing) = request(&a)?;
    let loaded = load(&device_path)?;
    let (d, scene) = (&loaded.device, &loaded.scene);
    let open_ended = a.time.is_some() || a.target_error.is_some();
    crate::plan::schedule::check_rays(&d.simulation, rays, open_ended)?;
    let out = if a.resume.is_some() {
        out
    } else {
        a.out
            .clone()
            .unwrap_or_else(|| PathBuf::from("reports").join(&d.name))
    };
    // Checked and held before tracing: a long run is not traced for nothing.
    let _lock = super::outdir::claim(&out)?;
    let target = target(&a)?;
    let mut opts = RunOptions {
        time_limit_s: a.time,
        target,
        rays,
        seed,
        threads: a.run.threads,
        progress: !a.run.quiet,
        batch_range: range,
        checkpoint: None,
        records_only: false,
        stop: None,
    };
    if checkpointing {
        opts.checkpoint = Some(checkpoint(&a, &device_path, &d, &out, rays, seed, range)?);
    }
    let plan = crate::run::prepare(d, scene, &opts)?;
    if !a.run.quiet {
        print!("{plan}");
    }
    // Ctrl-C: finish the batches under way, keep the checkpointed ones, say how to go on.
    let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let flag = stop.clone();
    let _ = ctrlc::set_handler(move || flag.store(true, std::sync::atomic::Ordering::Relaxed));
    opts.stop = Some(stop);
    let r = match crate::run::simulate_with(d, scene, &opts, plan) {
        Err(Error::Interrupted(m)) if opts.checkpoint.is_some() => {
            return Err(Error::Interrupted(format!(
                "{m}; resume with: lightguide simulate --resume {}",
                out.display()
            )));
        }
        other => other?,
    };
    finish(&out, &loaded, &r)?;
    if a.report {
        crate::report::html::write_report(&out)?;
        println!("wrote report.html into {}", out.display());
    }
    // A whole checkpointed run needs its records no more; ranges keep them for merge.
    if checkpointing && range.is_none() {
        let _ = std::fs::remove_dir_all(checkpoint_dir(&out));
    }
    Ok(())
}

#[cfg(not(feature = "mpi"))]
fn run_mpi(_: SimulateArgs) -> Result<(), Error> {
    Err(Error::option(
        "--mpi",
        "this lightguide was built without MPI; rebuild with `cargo build --release --features mpi` (needs Open MPI and libclang: Debian's libopenmpi-dev, openmpi-bin, libclang-dev)",
    ))
}

/// `mpirun -n N lightguide simulate DEVICE --mpi`: rank 0 prints and writes.
#[cfg(feature = "mpi")]
fn run_mpi(a: SimulateArgs) -> Result<(), Error> {
    let mpi = crate::distributed::Mpi::init()?;
    let me = mpi.rank();
    let device_path = a
        .device
        .clone()
        .ok_or_else(|| Error::option("DEVICE", "no device file given"))?;
    let loaded = load(&device_path)?;
    let (d, scene) = (&loaded.device, &loaded.scene);
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("reports").join(&d.name));
    let opts = RunOptions {
        rays: a.run.rays,
        seed: a.run.seed,
        threads: a.run.threads,
        progress: !a.run.quiet && me.rank == 0,
        ..Default::default()
    };
    let sim = &d.simulation;
    let plan = crate::plan::Plan::new(d, scene, &opts)?;
    let bytes = read_device_bytes(&device_path)?;
    let fp = run_fingerprint(&bytes, plan.run.seed, plan.run.rays, sim.batches);
    if me.rank == 0 && !a.run.quiet {
        print!("{plan}");
        println!(
            "MPI: {} ranks, batches split {}",
            me.size,
            (0..me.size)
                .map(|r| {
                    let (x, y) = crate::run::rank_range(sim.batches, r, me.size);
                    format!("{x}..{y}")
                })
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let Some(r) = mpi.simulate(d, scene, &opts, plan, fp)? else {
        return Ok(());
    };
    // Rank 0 alone writes; claimed after the ranks have sent their batches,
    // so that a refusal cannot leave a rank waiting in a send.
    let _lock = super::outdir::claim(&out)?;
    finish(&out, &loaded, &r)?;
    if a.report {
        crate::report::html::write_report(&out)?;
        println!("wrote report.html into {}", out.display());
    }
    Ok(())
}

/// Write the report and print the run's figures (the console formats the
/// same results as the files).
fn finish(out: &Path, loaded: &Loaded, r: &RunResult) -> Result<(), Error> {
    let results = Results::new(&loaded.device, &loaded.scene, r);
    let written = crate::report::write_all(out, &loaded.device, &results)?;
    let s = &results.summary;
    let (em, em_lm) = (s.flux.emitted_w, s.flux.emitted_lm);
    if s.rays_traced == 0 {
        println!(
            "{} rays in {} batches, merged from batch records (none traced here)",
            s.rays, s.batches
        );
    } else {
        let resumed = if s.rays_traced < s.rays {
            format!(
                " ({} traced now, the rest from the checkpoint)",
                s.rays_traced
            )
        } else {
            String::new()
        };
        println!(
            "{} rays in {} batches{resumed}, {} threads: {:.2} s, {:.3e} rays/s, {:.3e} segments/s",
            s.rays, s.batches, s.threads, s.wall_s, s.rays_per_s, s.segments_per_s
        );
    }
    println!(
        "emitted {:.6} W ({:.4} ± {:.4} lm)",
        em.mean, em_lm.mean, em_lm.std_err
    );
    if let (Some(face), Some(e)) = (&s.emitting_face, s.efficiency) {
        println!("efficiency ({face}): {:.5} ± {:.5}", e.mean, e.std_err);
    }
    println!("stopped on: {}", s.stop_reason);
    println!(
        "flux balance residual: {:.2e} (relative)",
        s.flux.balance_relative_residual_w
    );
    println!("wrote {} into {}", written.files.join(", "), out.display());
    for w in &written.warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// `lightguide merge DIR...`: the records of batch-range runs → one report.
pub fn merge(dirs: &[PathBuf], out: Option<PathBuf>) -> Result<(), Error> {
    let manifests: Vec<Manifest> = dirs
        .iter()
        .map(|d| Manifest::read(&checkpoint_dir(d)))
        .collect::<Result<_, _>>()?;
    let m0 = &manifests[0];
    for (m, d) in manifests.iter().zip(dirs).skip(1) {
        if m.fingerprint != m0.fingerprint {
            return Err(Error::file(
                d,
                format!(
                    "from another run than {} (device, seed, rays or batches differ)",
                    dirs[0].display()
                ),
            ));
        }
    }
    let bytes = read_device_bytes(&m0.device)?;
    if hash_hex(&bytes) != m0.device_hash {
        return Err(Error::file(
            &m0.device,
            "the device file changed since the runs; cannot merge",
        ));
    }
    let loaded = load(&m0.device)?;
    let (d, scene) = (&loaded.device, &loaded.scene);
    let fp = m0.fingerprint()?;
    let setup_opts = RunOptions {
        rays: Some(m0.rays),
        seed: Some(m0.seed),
        ..Default::default()
    };
    let len = crate::plan::Plan::new(d, scene, &setup_opts)?
        .run
        .layout
        .len();
    let mut records = Vec::new();
    for (m, dir) in manifests.iter().zip(dirs) {
        let ck = Checkpoint {
            dir: checkpoint_dir(dir),
            fingerprint: fp,
        };
        for b in m.range[0]..m.range[1] {
            match ck.read(b, len)? {
                Some(r) => records.push(r),
                None => {
                    return Err(Error::file(
                        dir,
                        format!(
                            "batch {b} of its range {}..{} is missing (the run did not finish: resume it first)",
                            m.range[0], m.range[1]
                        ),
                    ));
                }
            }
        }
    }
    let r = crate::run::assemble(&d, &scene, &setup_opts, records)?;
    let out = out.unwrap_or_else(|| PathBuf::from("reports").join(&d.name));
    let _lock = super::outdir::claim(&out)?;
    finish(&out, &loaded, &r)
}
