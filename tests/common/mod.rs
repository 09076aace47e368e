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

// ---- scattering surfaces (tests/abg.rs, tests/bsdf_table.rs) ----

/// A 400 mm plate with `finish` (JSON) at z = 0 in vacuum, lit by a 1 W
/// pencil-like beam arriving `incidence_deg` off the normal travelling
/// toward +x, and a far field about +z (phi_zero +x, 10° × 30° bins).
pub fn beam_on_plate(finish: &str, incidence_deg: f64) -> String {
    let inc = incidence_deg.to_radians();
    format!(
        r#"{{
      "name": "plate", "ambient": "vacuum",
      "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, -1], "size": [400, 400, 2] }}, "finish": {finish} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [{x}, 0, {z}], "direction": [{dx}, 0, {dz}], "radius": 1,
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "far_field", "name": "ff", "axis": [0, 0, 1], "phi_zero": [1, 0, 0], "theta_step_deg": 10, "phi_step_deg": 30 }} ],
      "simulation": {{ "rays": 1000000, "batches": 100, "seed": 7 }}
    }}"#,
        x = -50.0 * inc.sin(),
        z = 50.0 * inc.cos(),
        dx = inc.sin(),
        dz = -inc.cos()
    )
}

/// Every far-field bin of `run` (from `beam_on_plate`) holds the flux
/// ∫ f(θ, φ) cos θ dω of the bin (midpoint rule, `m` × `m` per bin; a cap
/// shared by its ring's φ bins) plus `extra(ring, φ bin)`: |z| < 5 each,
/// χ² per bin near 1 (a cap counted once). Returns χ² per bin.
pub fn assert_far_field_follows(
    run: &Run,
    f: impl Fn(f64, f64) -> f64,
    extra: impl Fn(usize, usize) -> f64,
    m: usize,
) -> f64 {
    let bins = &run.result.far_fields[0];
    let (mut chi2, mut n) = (0.0, 0);
    for j in 0..bins.n_theta {
        let lo = ((j as f64 - 0.5) * 10f64).max(0.0).to_radians();
        let hi = ((j as f64 + 0.5) * 10f64).min(90.0).to_radians();
        for k in 0..bins.n_phi {
            let bin = j * bins.n_phi + k;
            let sim = run
                .result
                .stats
                .get(run.result.layout.far_field(0, Unit::W, bin));
            if lo >= hi {
                assert_eq!(sim.mean, 0.0, "no light below the plate");
                continue;
            }
            let (p_lo, p_hi) = if j == 0 {
                (0.0, 2.0 * std::f64::consts::PI)
            } else {
                let c = (k as f64 * 30.0).to_radians();
                (c - 15f64.to_radians(), c + 15f64.to_radians())
            };
            let (dt, dp) = ((hi - lo) / m as f64, (p_hi - p_lo) / m as f64);
            let mut e = 0.0;
            for u in 0..m {
                let th = lo + (u as f64 + 0.5) * dt;
                for v in 0..m {
                    let ph = p_lo + (v as f64 + 0.5) * dp;
                    e += f(th, ph) * th.cos() * th.sin() * dt * dp;
                }
            }
            if j == 0 {
                e /= bins.n_phi as f64;
            }
            e += extra(j, k);
            let z = (sim.mean - e) / sim.std_err.max(1e-300);
            assert!(
                z.abs() < 5.0,
                "bin θ {}°, φ {}°: {} ± {} vs {e}",
                j * 10,
                k * 30,
                sim.mean,
                sim.std_err
            );
            if j > 0 || k == 0 {
                chi2 += z * z;
                n += 1;
            }
        }
    }
    let per = chi2 / n as f64;
    assert!(
        (per - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(),
        "χ²/bin {per} over {n} bins"
    );
    per
}

/// A doped 40 × 20 × 3 mm guide over a sheet with `sheet` (JSON finish), lit
/// from its −x edge; a map of the top (8 × 4 cells, point–point and a 10°
/// forward cone) whose Lambertian bounces go `depth` deep before a surface
/// query.
pub fn guide_over_sheet(sheet: &str, depth: u32) -> String {
    format!(
        r#"{{
      "name": "guide", "ambient": "air",
      "media": {{ "m": {{ "sigma_s": 0.08, "sigma_a": 0.002, "phase": {{ "type": "hg", "g": 0.6 }} }} }},
      "bodies": [
        {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [40, 20, 3] }}, "material": "pmma", "medium": "m" }},
        {{ "name": "sheet", "shape": {{ "type": "box", "center": [0, 0, -1.8], "size": [44, 24, 0.4] }}, "finish": {sheet} }}
      ],
      "sources": [ {{ "type": "led", "name": "led", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [2, 1],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "emitting_face": "guide.+z",
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [8, 4], "estimator": "point", "queries_per_cell": 8, "forward_cone_deg": 10, "surface_depth": {depth} }} ],
      "simulation": {{ "rays": 200000, "batches": 20, "seed": 11 }}
    }}"#
    )
}

/// Two runs of `guide_over_sheet` describe the same physics: the same
/// efficiency (4 joint SE) and the same map cell by cell, point–point and
/// forward-only (|z| < 5, χ² per cell near 1).
pub fn assert_same_guide(a: &Run, b: &Run) {
    use lightguide::tally::Estimator;
    let eff = |r: &Run| r.result.stats.get(r.result.layout.efficiency(Unit::W));
    let (e1, e2) = (eff(a), eff(b));
    assert!(
        (e1.mean - e2.mean).abs() <= 4.0 * (e1.std_err.powi(2) + e2.std_err.powi(2)).sqrt(),
        "efficiency {e1:?} vs {e2:?}"
    );
    for est in [Estimator::Point, Estimator::Forward] {
        let mut chi2 = 0.0;
        for c in 0..32 {
            let get = |r: &Run| r.result.stats.get(r.result.layout.map(0, est, Unit::W, c));
            let (x, y) = (get(a), get(b));
            let z2 = (x.mean - y.mean).powi(2) / (x.std_err.powi(2) + y.std_err.powi(2));
            assert!(z2 < 25.0, "{est:?} cell {c}: {x:?} vs {y:?}");
            chi2 += z2;
        }
        let per = chi2 / 32.0;
        assert!(
            (per - 1.0).abs() < 4.0 * (2.0f64 / 32.0).sqrt(),
            "{est:?}: χ²/cell {per}"
        );
    }
}

/// A cosine (Lambertian) emitter's share of its flux in far-field bin `b`
/// of `bins` (θ step `step_deg`, axis along the emitter's normal): the exact
/// (sin²θ_hi − sin²θ_lo)/2 · Δφ/π over the bin's θ range (zero beyond 90°);
/// a pole cap's share spread over its ring's φ bins is the same formula.
pub fn cosine_share(bins: &lightguide::tally::FarFieldBins, b: usize, step_deg: f64) -> f64 {
    let j = b / bins.n_phi;
    let lo = ((j as f64 - 0.5) * step_deg).max(0.0).to_radians();
    let hi = ((j as f64 + 0.5) * step_deg).min(90.0).to_radians();
    if lo >= hi {
        0.0
    } else {
        (hi.sin().powi(2) - lo.sin().powi(2)) / 2.0 * bins.phi_step / std::f64::consts::PI
    }
}
