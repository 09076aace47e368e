//! Helpers shared by the whole-device tests: build a device from JSON text,
//! run it quietly, read tallies, and read the reference tables in tests/data.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use lightguide::device::Device;
use lightguide::run::{RunOptions, RunResult, simulate};
use lightguide::scene::Scene;
use lightguide::tally::{Estimate, Unit};

pub struct Run {
    pub device: Device,
    pub scene: Scene,
    pub result: RunResult,
}

pub fn run_json(json: &str, threads: usize) -> Run {
    run_json_in(
        json,
        Path::new("."),
        RunOptions {
            threads: Some(threads),
            ..Default::default()
        },
    )
}

/// Parse, validate, build and run device JSON whose relative files live in `dir`.
pub fn run_json_in(json: &str, dir: &Path, opts: RunOptions) -> Run {
    let device = Device::from_json(json, "test.json", dir).unwrap_or_else(|e| panic!("{e}"));
    run_device(device, opts)
}

/// Load and run a device file.
pub fn run_file(path: &Path, opts: RunOptions) -> Run {
    let device = Device::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    run_device(device, opts)
}

pub fn run_device(device: Device, opts: RunOptions) -> Run {
    let scene = Scene::build(&device, "test.json").unwrap_or_else(|e| panic!("{e}"));
    let result = simulate(&device, &scene, &opts).unwrap_or_else(|e| panic!("{e}"));
    Run {
        device,
        scene,
        result,
    }
}

impl Run {
    pub fn face(&self, name: &str) -> usize {
        self.scene
            .faces
            .iter()
            .position(|f| f.name == name)
            .unwrap_or_else(|| panic!("no face {name}"))
    }

    pub fn escaped(&self, name: &str) -> Estimate {
        self.result
            .stats
            .get(self.result.layout.escaped(Unit::W, self.face(name)))
    }

    pub fn emitted(&self) -> Estimate {
        self.result.stats.get(self.result.layout.emitted(Unit::W))
    }

    /// Relative flux-balance residual in W and lm.
    pub fn balance(&self) -> (f64, f64) {
        let l = &self.result.layout;
        let m = self.result.stats.means();
        (
            l.balance_residual(m, Unit::W) / m[l.emitted(Unit::W)],
            l.balance_residual(m, Unit::Lm) / m[l.emitted(Unit::Lm)],
        )
    }
}

/// tests/data/<name>: the reference tables the tests compare against,
/// copied into the repository (their sources: tests/data/README.md).
pub fn reference(name: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    assert!(
        path.exists(),
        "reference table {} is missing",
        path.display()
    );
    path
}

/// Rows of a CSV with a header, as (header → value) maps of strings
/// (lines starting with '#' are comments).
pub fn read_csv(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .unwrap();
    let headers = rd.headers().unwrap().clone();
    rd.records()
        .map(|r| {
            headers
                .iter()
                .zip(r.unwrap().iter())
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

pub fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// summary.json keys that are timings (differ between runs of the same seed).
pub const TIMING_KEYS: [&str; 5] = [
    "wall_s",
    "rays_per_s",
    "segments_per_s",
    "backward_pass_thread_s",
    "threads",
];

/// Mean radiance (W unit) of some cells of map m of one estimator, and its
/// SE (the cells taken as independent).
pub fn cells_mean(
    run: &Run,
    m: usize,
    est: lightguide::tally::Estimator,
    cells: &[usize],
) -> Estimate {
    let k = cells.len() as f64;
    let (mut v, mut e) = (0.0, 0.0);
    for &c in cells {
        let x = run
            .result
            .stats
            .get(run.result.layout.map(m, est, Unit::W, c));
        v += x.mean / k;
        e += x.std_err.powi(2) / (k * k);
    }
    Estimate {
        mean: v,
        std_err: e.sqrt(),
    }
}

/// Point–point, point–beam and forward-only estimates of map 0 agree cell by
/// cell within 4 joint SE; returns (point, beam, forward) per cell.
pub fn assert_estimators_agree(run: &Run, cells: usize, what: &str) -> Vec<[Estimate; 3]> {
    use lightguide::tally::Estimator;
    let l = &run.result.layout;
    let s = &run.result.stats;
    (0..cells)
        .map(|c| {
            let get = |e: Estimator| s.get(l.map(0, e, Unit::W, c));
            let (p, b, f) = (
                get(Estimator::Point),
                get(Estimator::Beam),
                get(Estimator::Forward),
            );
            for (name, x, y) in [
                ("point vs beam", p, b),
                ("beam vs forward", b, f),
                ("point vs forward", p, f),
            ] {
                let tol = 4.0 * (x.std_err.powi(2) + y.std_err.powi(2)).sqrt();
                assert!(
                    (x.mean - y.mean).abs() <= tol,
                    "{what}, cell {c}, {name}: {x:?} vs {y:?}"
                );
            }
            [p, b, f]
        })
        .collect()
}

// ---- whole-run outputs (batch ranges, merge, resume, MPI) ----

/// summary.json without the fields that are timings, plus the other outputs' bytes.
pub fn outputs(dir: &Path) -> (serde_json::Value, Vec<(String, Vec<u8>)>) {
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    // Timings, and how the run was made: how it stopped (a merge says
    // "merged") and how many rays this process traced (a merge none).
    for k in TIMING_KEYS.iter().chain(&["stop_reason", "rays_traced"]) {
        s.as_object_mut().unwrap().remove(*k);
    }
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "summary.json" && !n.starts_with('.'))
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect();
    files.sort();
    (s, files)
}

pub fn assert_same_outputs(a: &Path, b: &Path) {
    let (sa, fa) = outputs(a);
    let (sb, fb) = outputs(b);
    assert_eq!(sa, sb, "summary.json differs");
    assert_eq!(
        fa.iter().map(|f| &f.0).collect::<Vec<_>>(),
        fb.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x.1 == y.1, "{} differs", x.0);
    }
}

/// A small device with a luminance map, a camera and a far field.
pub fn small_run_device(dir: &Path) -> String {
    let text = r#"{
  "name": "runs", "ambient": "air",
  "media": { "m": { "sigma_s": 0.05, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [60, 40, 4] }, "material": "pmma", "medium": "m" } ],
  "sources": [ { "type": "led", "name": "edge", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [40, 4],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "lm": 10 } } ],
  "observers": [
    { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [6, 4], "queries_per_cell": 2 },
    { "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 },
    { "type": "camera", "name": "cam", "position": [0, -80, 80], "look_at": [0, 0, 0], "fov_deg": 40, "resolution": [24, 16] } ],
  "emitting_face": "slab.+z",
  "simulation": { "rays": 60000, "batches": 12, "seed": 5, "threads": 2 }
}"#;
    let p = dir.join("runs.json");
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

// ---- the binary ----

/// Run the lightguide binary.
pub fn lg(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .args(args)
        // A fixed issue date in IES/LDT files: runs compared byte for byte
        // may straddle midnight.
        .env("SOURCE_DATE_EPOCH", "1765800000")
        .output()
        .expect("run lightguide")
}

/// Run the lightguide binary; it must succeed.
pub fn ok(args: &[&str]) {
    let o = lg(args);
    assert!(
        o.status.success(),
        "lightguide {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A small valid device (a doped guide, one LED, a far field) that the
/// bad-input tests break one field at a time.
pub const GOOD: &str = r#"{
  "name": "ok",
  "media": { "diffuser": { "sigma_s": 0.05, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [20, 10, 2] }, "material": "pmma", "medium": "diffuser" } ],
  "sources": [ { "type": "led", "name": "led", "position": [-10.2, 0, 0], "direction": [1, 0, 0], "size": [2, 1],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "white_led", "variant": "warm" }, "flux": { "lm": 10 } } ],
  "observers": [ { "type": "far_field", "name": "ff" } ],
  "emitting_face": "guide.+z",
  "simulation": { "rays": 2000, "batches": 4 }
}"#;
