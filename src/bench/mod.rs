//! `lightguide bench`: run time against error, measured.
//!
//! Four studies, each in its own file, all run in this process on built-in
//! devices so the figures are reproducible anywhere:
//! - `estimators`: relative RMSE against wall time and rays of point–point,
//!   point–beam and the forward-only estimate on the edge-lit benchmark slab
//!   over a concentration sweep, each against a long run of the best one;
//! - `throughput`: rays/s per core, thread scaling, the time split between
//!   backward pass, forward pass and deposits, and peak memory;
//! - `skips`: each run-plan skip with and without it (time and result);
//! - `target`: time to a target error at the defaults, slabs and panel,
//!   against independent references;
//! - `plot`: the log-log plots.
//!
//! Sizes: `Full` for the committed report, `Quick` for a few minutes,
//! `Smoke` for the CI test.

pub mod estimators;
pub mod plot;
pub mod skips;
pub mod target;
pub mod throughput;

use std::path::Path;

use serde_json::{Value, json};

use crate::Error;
use crate::device::Device;
use crate::run::{RunOptions, RunResult, simulate};
use crate::scene::Scene;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    Smoke,
    Quick,
    Full,
}

impl Size {
    pub fn name(self) -> &'static str {
        match self {
            Size::Smoke => "smoke",
            Size::Quick => "quick",
            Size::Full => "full",
        }
    }
    /// Timing repetitions (the median is reported).
    pub fn reps(self) -> usize {
        match self {
            Size::Full => 3,
            _ => 1,
        }
    }
}

pub struct BenchOptions {
    pub size: Size,
    /// Threads for the estimator study (0: all cores).
    pub threads: usize,
    pub progress: bool,
}

/// Run a device given as JSON text.
pub fn run_json(json: &str, threads: usize) -> Result<(Device, Scene, RunResult), Error> {
    let device = Device::from_json(json, "bench device", Path::new("."))?;
    run_device(device, threads)
}

/// A device given as JSON text, validated and built.
pub fn load(json: &str) -> Result<(Device, Scene), Error> {
    let device = Device::from_json(json, "bench device", Path::new("."))?;
    let scene = Scene::build(&device, "bench device")?;
    Ok((device, scene))
}

pub fn run_device(device: Device, threads: usize) -> Result<(Device, Scene, RunResult), Error> {
    let scene = Scene::build(&device, "bench device")?;
    let r = simulate(
        &device,
        &scene,
        &RunOptions {
            threads: Some(threads),
            ..Default::default()
        },
    )?;
    Ok((device, scene, r))
}

/// The machine, in words: CPU model, cores, memory.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let mem_gib = proc_kb("/proc/meminfo", "MemTotal").map_or(0.0, |kb| kb / 1024.0 / 1024.0);
    format!(
        "{cpu}, {} cores, {mem_gib:.0} GiB",
        std::thread::available_parallelism().map_or(1, |n| n.get())
    )
}

/// A "Key: N kB" line of a /proc file, in kB.
pub fn proc_kb(file: &str, key: &str) -> Option<f64> {
    std::fs::read_to_string(file).ok().and_then(|s| {
        s.lines().find(|l| l.starts_with(key)).and_then(|l| {
            l.split_whitespace()
                .nth(1)
                .and_then(|k| k.parse::<f64>().ok())
        })
    })
}

pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Everything the bench measured, and the files it writes.
pub struct BenchReport {
    pub summary: Value,
    pub files: Vec<(String, Vec<u8>)>,
}

pub fn run(opts: &BenchOptions) -> Result<BenchReport, Error> {
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        opts.threads
    };
    let t0 = std::time::Instant::now();
    let say = |s: &str| {
        if opts.progress {
            eprintln!("[{:6.1} s] {s}", t0.elapsed().as_secs_f64());
        }
    };
    say("estimators: concentration sweep");
    let est = estimators::run(opts.size, threads, &say)?;
    say("time to target: defaults against independent references");
    let tgt = target::run_study(opts.size, threads, &say)?;
    say("throughput: rays/s, scaling, time split, memory");
    let thr = throughput::run(opts.size, threads)?;
    say("skips: each run-plan skip with and without it");
    let skp = skips::run(opts.size)?;
    let machine = machine();
    let summary = json!({
        "size": opts.size.name(),
        "machine": machine,
        "threads": threads,
        "wall_s": t0.elapsed().as_secs_f64(),
        "estimators": est.summary,
        "time_to_target": tgt.summary,
        "throughput": thr.summary,
        "skips": skp.summary,
    });
    let readme = readme(
        &machine,
        opts.size,
        threads,
        &est,
        &tgt,
        &thr,
        &skp,
        t0.elapsed().as_secs_f64(),
    );
    let mut files = plot::estimator_plots(&est.rows)?;
    files.extend([
        ("estimators.csv".to_string(), est.csv),
        ("crossover.csv".to_string(), est.crossover_csv),
        ("time_to_target.csv".to_string(), tgt.csv),
        ("throughput.csv".to_string(), thr.csv),
        ("skips.csv".to_string(), skp.csv),
    ]);
    files.push(("README.md".to_string(), readme.into_bytes()));
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| Error::json("bench summary", e))?;
    files.push(("summary.json".to_string(), text.into_bytes()));
    Ok(BenchReport { summary, files })
}

fn readme(
    machine: &str,
    size: Size,
    threads: usize,
    est: &estimators::Study,
    tgt: &target::Study,
    thr: &throughput::Study,
    skp: &skips::Study,
    wall_s: f64,
) -> String {
    let mut s = String::new();
    s.push_str("# lightguide benchmark\n\n");
    s.push_str(&format!(
        "Written by `lightguide bench{}` in {wall_s:.0} s on {machine}; estimator study on {threads} threads. \
         Timings on this machine vary by about ±20 % between runs: compare rows of one report.\n\n",
        match size {
            Size::Full => "",
            Size::Quick => " --quick",
            Size::Smoke => " (smoke size)",
        }
    ));
    s.push_str(&est.markdown);
    s.push_str(&tgt.markdown);
    s.push_str(&thr.markdown);
    s.push_str(&skp.markdown);
    s.push_str("\nFiles: `estimators.csv` (every run of the sweep), `crossover.csv`, `time_to_target.csv`, `throughput.csv`, `skips.csv`, `summary.json`, `rmse_vs_time.png`, `rmse_vs_rays.png`.\n");
    s
}
