//! Each thing the run plan can skip, measured with and without the skip on
//! the same device, rays and seed (one thread, median time of the reps):
//! the time saved and the result (efficiency of the top face, or the
//! absorbed fraction where faces differ) with its standard error.

use serde_json::{Value, json};

use super::{Size, median};
use crate::Error;
use crate::device::Device;
use crate::run::RunResult;
use crate::scene::Scene;
use crate::tally::{Estimate, Unit};

pub struct Study {
    pub csv: Vec<u8>,
    pub markdown: String,
    pub summary: Value,
}

/// An edge-lit slab with pieces swapped in.
fn slab(
    medium: &str,
    spectrum: &str,
    shape: &str,
    observers: &str,
    polarization: &str,
    rays: u64,
) -> String {
    format!(
        r#"{{
  "name": "skip-slab", "ambient": "vacuum",
  "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
  "media": {{ "m": {medium} }},
  "bodies": [ {{ "name": "slab", "shape": {shape}, "material": "n149", "medium": "m" }} ],
  "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {spectrum}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 }} {observers} ],
  "emitting_face": "slab.+z",
  "simulation": {{ "rays": {rays}, "batches": 20, "seed": 11, "threads": 1, "polarization": "{polarization}" }}
}}"#
    )
}

const HG: &str = r#"{ "sigma_s": 0.03, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } }"#;
const ZERO: &str = r#"{ "sigma_s": 0.0, "sigma_a": 0.0, "phase": { "type": "hg", "g": 0.7 } }"#;
const MONO: &str = r#"{ "type": "monochromatic", "wavelength_nm": 555 }"#;
const WHITE: &str = r#"{ "type": "white_led", "variant": "neutral" }"#;
const BOX: &str = r#"{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }"#;
const MESH: &str = r#"{ "type": "mesh", "file": "slab.obj" }"#;
const MAP: &str = r#", { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [20, 12], "queries_per_cell": 8, "estimator": "point", "forward_cone_deg": 0 }"#;

/// The 100 × 60 × 4 mm slab as an OBJ (12 triangles, outward winding).
fn slab_obj() -> String {
    let (x, y, z) = (50.0, 30.0, 2.0);
    let mut s = String::new();
    for i in 0..8 {
        let sx = if i & 1 == 0 { -x } else { x };
        let sy = if i & 2 == 0 { -y } else { y };
        let sz = if i & 4 == 0 { -z } else { z };
        s.push_str(&format!("v {sx} {sy} {sz}\n"));
    }
    // Vertex k+1 has bits (x, y, z) of k; faces wound counter-clockwise from outside.
    for f in [
        [1, 3, 4, 2], // -z
        [5, 6, 8, 7], // +z
        [1, 2, 6, 5], // -y
        [3, 7, 8, 4], // +y
        [1, 5, 7, 3], // -x
        [2, 4, 8, 6], // +x
    ] {
        s.push_str(&format!(
            "f {} {} {}\nf {} {} {}\n",
            f[0], f[1], f[2], f[0], f[2], f[3]
        ));
    }
    s
}

fn run_timed(
    json: &str,
    dir: &std::path::Path,
    reps: usize,
) -> Result<(f64, (Scene, RunResult)), Error> {
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let device = Device::from_json(json, "bench device", dir)?;
        let (_, scene, r) = super::run_device(device, 1)?;
        walls.push(r.wall_s);
        last = Some((scene, r));
    }
    let r = last.ok_or_else(|| Error::option("--reps", "no repetitions"))?;
    Ok((median(walls), r))
}

fn efficiency(_: &Scene, r: &RunResult) -> Estimate {
    r.stats.get(r.layout.efficiency(Unit::W))
}

/// Fraction of the emitted flux leaving through the far edge (slab.+x).
fn far_edge(scene: &Scene, r: &RunResult) -> Estimate {
    let Some(face) = scene.faces.iter().position(|f| f.name == "slab.+x") else {
        return Estimate {
            mean: f64::NAN,
            std_err: f64::NAN,
        };
    };
    let e = r.stats.get(r.layout.escaped(Unit::W, face));
    let w = r.stats.get(r.layout.emitted(Unit::W)).mean;
    Estimate {
        mean: e.mean / w,
        std_err: e.std_err / w,
    }
}

fn absorbed(_: &Scene, r: &RunResult) -> Estimate {
    let e = r.stats.get(r.layout.absorbed_volume(Unit::W, 0));
    let w = r.stats.get(r.layout.emitted(Unit::W)).mean;
    Estimate {
        mean: e.mean / w,
        std_err: e.std_err / w,
    }
}

pub fn run(size: Size) -> Result<Study, Error> {
    let reps = size.reps();
    let rays = match size {
        Size::Full => 1_000_000,
        Size::Quick => 300_000,
        Size::Smoke => 20_000,
    };
    let dir = std::env::temp_dir().join(format!("lightguide-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    std::fs::write(dir.join("slab.obj"), slab_obj()).map_err(|e| Error::io(&dir, e))?;
    type Metric = fn(&Scene, &RunResult) -> Estimate;
    let cases: Vec<(&str, &str, String, String, &str, Metric)> = vec![
        (
            "backward pass",
            "no observer needs query points (far field only) vs the same device with a luminance map (backward pass and its deposits run)",
            slab(HG, MONO, BOX, "", "auto", rays),
            slab(HG, MONO, BOX, MAP, "auto", rays),
            "efficiency",
            efficiency,
        ),
        (
            "volume transport",
            "a clear slab with no medium vs the same slab holding a medium with σ_s = σ_a = 0 (free-flight code runs)",
            slab(HG, MONO, BOX, "", "auto", rays).replace(r#", "medium": "m""#, ""),
            slab(ZERO, MONO, BOX, "", "auto", rays),
            "far-edge fraction",
            far_edge,
        ),
        (
            "polarization",
            "scalar transport (auto: HG depolarizes) vs Stokes vectors forced on; the difference is the scalar approximation's bias",
            slab(HG, MONO, BOX, "", "auto", rays),
            slab(HG, MONO, BOX, "", "on", rays),
            "efficiency",
            efficiency,
        ),
        (
            "spectral sampling",
            "one wavelength (monochromatic 555 nm) vs a white LED spectrum sampled per ray, nothing dispersive (W results equal)",
            slab(HG, MONO, BOX, "", "auto", rays),
            slab(HG, WHITE, BOX, "", "auto", rays),
            "efficiency",
            efficiency,
        ),
        (
            "mesh BVH",
            "the slab as an exact box vs the same slab as a 12-triangle OBJ mesh behind a BVH",
            slab(HG, MONO, BOX, "", "auto", rays).replace(r#""emitting_face": "slab.+z","#, ""),
            slab(HG, MONO, MESH, "", "auto", rays).replace(r#""emitting_face": "slab.+z","#, ""),
            "absorbed fraction",
            absorbed,
        ),
    ];
    let mut csv = String::from(
        "skip,with_skip_s,without_skip_s,time_saved_fraction,result,with_skip,with_skip_se,without_skip,without_skip_se,z\n",
    );
    let mut md = format!(
        "## What the run plan skips, measured\n\n\
         Edge-lit slab (σ_s 0.03/mm unless stated), {rays} rays, 1 thread, median of {reps}. \
         z = (without − with)/√(SE₁² + SE₂²).\n\n\
         | skip | compared | with skip s | without s | time saved | result with skip | without | z |\n|---|---|---|---|---|---|---|---|\n"
    );
    let mut rows = Vec::new();
    for (name, what, with, without, metric_name, metric) in cases {
        let (t1, (s1, r1)) = run_timed(&with, &dir, reps)?;
        let (t2, (s2, r2)) = run_timed(&without, &dir, reps)?;
        let (a, b) = (metric(&s1, &r1), metric(&s2, &r2));
        let z = (b.mean - a.mean) / (a.std_err.powi(2) + b.std_err.powi(2)).sqrt().max(1e-300);
        let saved = 1.0 - t1 / t2;
        csv.push_str(&format!(
            "{name},{t1:.4},{t2:.4},{saved:.4},{metric_name},{:.6},{:.6},{:.6},{:.6},{z:.2}\n",
            a.mean, a.std_err, b.mean, b.std_err
        ));
        md.push_str(&format!(
            "| {name} | {what} | {t1:.2} | {t2:.2} | {:.0} % | {metric_name} {:.5} ± {:.5} | {:.5} ± {:.5} | {z:.1} |\n",
            100.0 * saved,
            a.mean,
            a.std_err,
            b.mean,
            b.std_err
        ));
        rows.push(json!({ "skip": name, "compared": what, "with_skip_s": t1, "without_skip_s": t2, "time_saved_fraction": saved,
            "result": metric_name, "with_skip": [a.mean, a.std_err], "without_skip": [b.mean, b.std_err], "z": z }));
    }
    let _ = std::fs::remove_dir_all(&dir);
    md.push('\n');
    Ok(Study {
        csv: csv.into_bytes(),
        markdown: md,
        summary: Value::Array(rows),
    })
}
