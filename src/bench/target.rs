//! Time to a target error at the defaults: what a user gets who gives the
//! target and nothing else (`--target-error E --target map:top` or
//! `cells:top`). The three benchmark slabs (σ_s 0.003, 0.03, 0.3/mm; 20×12
//! cells of 5 mm, every map parameter at its default) and the bundled panel
//! (devices/edge-lit-panel.json, to its 9-point uniformity). Each run's map
//! is compared with an independent reference of the same cells — a long run
//! with another seed and a weight window (so its dim cells are well known
//! too) — as the error a user would see:
//!
//!   map error  = √(max(0, Σ (L − L_ref)² − Σ SE_ref²) / n) / mean L_ref
//!   cell error = √(max(0, mean over cells of ((L − L_ref)² − SE_ref²)/L_ref²))
//!
//! (the reference's own noise removed), with χ² per cell of the run against
//! it (whether the run's error bars hold).

use serde_json::{Value, json};

use super::Size;
use crate::Error;
use crate::run::{MapError, RunOptions, RunResult, Target, TargetOutput, simulate, target_error};
use crate::transport::window::{FIRST_LOOK_FLOOR, WeightWindow};

static PANEL: &str = include_str!("../../devices/edge-lit-panel.json");

struct Params {
    sigma_s: Vec<f64>,
    target: f64,
    /// Time cap of each run, s.
    cap_s: f64,
    /// Reference: batches of 50 000 rays.
    ref_batches: u32,
    /// The panel's 9-point target (relative), None: not run.
    panel_target: Option<f64>,
}

fn params(size: Size) -> Params {
    match size {
        Size::Full => Params {
            sigma_s: vec![0.003, 0.03, 0.3],
            target: 0.01,
            cap_s: 240.0,
            ref_batches: 200,
            panel_target: Some(0.011),
        },
        Size::Quick => Params {
            sigma_s: vec![0.003, 0.03, 0.3],
            target: 0.02,
            cap_s: 60.0,
            ref_batches: 60,
            panel_target: Some(0.025),
        },
        Size::Smoke => Params {
            sigma_s: vec![0.03],
            target: 0.05,
            cap_s: 20.0,
            ref_batches: 16,
            panel_target: None,
        },
    }
}

/// The benchmark slab with a map of the top face at every default.
fn slab(sigma_s: f64, rays: u64, batches: u32, seed: u64) -> String {
    format!(
        r#"{{
  "name": "bench-slab", "ambient": "vacuum",
  "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
  "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": {}, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
  "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [20, 12] }} ],
  "emitting_face": "slab.+z",
  "simulation": {{ "rays": {rays}, "batches": {batches}, "seed": {seed} }}
}}"#,
        super::estimators::SIGMA_A
    )
}

/// The bundled panel with its luminance map's queries left to the run.
fn panel() -> Result<String, Error> {
    let mut v: Value =
        serde_json::from_str(PANEL).map_err(|e| Error::json("bundled panel device", e))?;
    if let Some(o) = v["observers"][0].as_object_mut() {
        o.remove("queries_per_cell");
    }
    Ok(v.to_string())
}

struct Row {
    case: String,
    rule: &'static str,
    target: f64,
    stop: String,
    wall_s: f64,
    batches: u32,
    rays_per_s: f64,
    estimator: &'static str,
    queries: u32,
    pilot: String,
    achieved: f64,
    map_error: f64,
    cell_error: f64,
    chi2: f64,
}

pub struct Study {
    pub csv: Vec<u8>,
    pub markdown: String,
    pub summary: Value,
}

fn run(json: &str, opts: &RunOptions) -> Result<RunResult, Error> {
    let (device, scene) = super::load(json)?;
    simulate(&device, &scene, opts)
}

/// The reference of a slab: a fixed run (seed 1001) with a weight window
/// from a first look (seed 1002), so its far cells, thousands of times
/// dimmer than the lit edge at σ_s 0.3, are as well known as the bright ones
/// (the window keeps every cell's expectation: tests/pilot.rs).
fn windowed_reference(sigma_s: f64, batches: u32, threads: usize) -> Result<RunResult, Error> {
    let opts = RunOptions {
        threads: Some(threads),
        ..Default::default()
    };
    let look = run(&slab(sigma_s, 50_000 * 20, 20, 1002), &opts)?;
    let (device, scene) = super::load(&slab(sigma_s, 50_000 * u64::from(batches), batches, 1001))?;
    let mut s = crate::plan::Plan::new(&device, &scene, &opts)?;
    if let Some(f) = s.run.maps[0].face_grid() {
        let region = scene.bodies[f.body].region;
        s.run.window = WeightWindow::from_map(
            region,
            f.origin,
            f.u,
            f.v,
            s.run.maps[0].cells,
            &cells(&look).0,
            FIRST_LOOK_FLOOR,
        );
    }
    crate::run::simulate_with(&device, &scene, &opts, s)
}

/// Mean and SE per cell of map 0's primary estimator (W/(mm² sr)).
fn cells(r: &RunResult) -> (Vec<f64>, Vec<f64>) {
    super::estimators::map_of(r, r.maps[0].estimators.primary())
}

/// Map error, cell error and χ² per cell against the reference.
fn errors(run: &RunResult, reference: &RunResult) -> (f64, f64, f64) {
    let (m, s) = cells(run);
    let (r, rs) = cells(reference);
    let n = m.len() as f64;
    let d2: f64 = m.iter().zip(&r).map(|(a, b)| (a - b).powi(2)).sum();
    let ref_var: f64 = rs.iter().map(|x| x * x).sum();
    let mean_ref = r.iter().sum::<f64>() / n;
    let map_error = ((d2 - ref_var).max(0.0) / n).sqrt() / mean_ref;
    let (mut rel, mut chi2, mut lit) = (0.0, 0.0, 0usize);
    for c in 0..m.len() {
        if r[c] > 0.0 {
            rel += ((m[c] - r[c]).powi(2) - rs[c] * rs[c]) / (r[c] * r[c]);
            chi2 += (m[c] - r[c]).powi(2) / (s[c] * s[c] + rs[c] * rs[c]);
            lit += 1;
        }
    }
    let lit = lit.max(1) as f64;
    (map_error, (rel / lit).max(0.0).sqrt(), chi2 / lit)
}

fn target_opts(threads: usize, map: &str, rule: MapError, rel: f64, cap_s: f64) -> RunOptions {
    RunOptions {
        threads: Some(threads),
        time_limit_s: Some(cap_s),
        target: Some(Target {
            output: TargetOutput::Map {
                name: map.into(),
                rule,
            },
            rel_error: rel,
        }),
        ..Default::default()
    }
}

/// A run to a target, timed whole: loading, the pilot and the batches
/// (what a user waits for), in s.
fn timed(json: &str, opts: &RunOptions) -> Result<(RunResult, f64), Error> {
    let start = std::time::Instant::now();
    let r = run(json, opts)?;
    Ok((r, start.elapsed().as_secs_f64()))
}

fn row(
    case: &str,
    rule: MapError,
    target: f64,
    (r, total_s): &(RunResult, f64),
    reference: Option<&RunResult>,
) -> Row {
    let g = &r.maps[0];
    let (map_error, cell_error, chi2) =
        reference.map_or((f64::NAN, f64::NAN, f64::NAN), |x| errors(r, x));
    let e = g.estimators.primary();
    Row {
        case: case.into(),
        rule: rule.name(),
        target,
        stop: r.stop_reason.clone(),
        wall_s: *total_s,
        batches: r.batches,
        rays_per_s: r.rays as f64 / r.wall_s.max(1e-9),
        estimator: e.name(),
        queries: if g.estimators.needs_queries() {
            g.queries
        } else {
            0
        },
        pilot: match (&r.plan.pilot, &r.plan.weight_window) {
            (Some(p), _) => format!(
                "{} → {} queries ({:.2}× modelled, {:.1} s)",
                p.default_queries, p.queries, p.predicted_gain, p.wall_s
            ),
            (None, Some(_)) => "weight window (2 × 8 batches)".into(),
            (None, None) => "-".into(),
        },
        // The figure the target rule reads, as the run ended.
        achieved: target_error(&r.layout, &r.maps, &r.stats, &r.map_batches, Some(0), rule),
        map_error,
        cell_error,
        chi2,
    }
}

pub fn run_study(size: Size, threads: usize, say: &dyn Fn(&str)) -> Result<Study, Error> {
    let p = params(size);
    let mut rows = Vec::new();
    for &s in &p.sigma_s {
        say(&format!("time to target: slab σ_s {s}: reference"));
        let reference = windowed_reference(s, p.ref_batches, threads)?;
        let case = format!("slab σ_s {s}");
        for rule in [MapError::Map, MapError::Cells] {
            say(&format!(
                "time to target: slab σ_s {s}: {}:top {}",
                rule.name(),
                p.target
            ));
            let r = timed(
                &slab(s, 200_000, 20, 1),
                &target_opts(threads, "top", rule, p.target, p.cap_s),
            )?;
            rows.push(row(&case, rule, p.target, &r, Some(&reference)));
        }
    }
    if let Some(t) = p.panel_target {
        say(&format!("time to target: panel 9-point:emitting_face {t}"));
        let r = timed(
            &panel()?,
            &target_opts(
                threads,
                "emitting_face",
                MapError::NinePoint,
                t,
                p.cap_s * 2.5,
            ),
        )?;
        rows.push(row("edge-lit panel", MapError::NinePoint, t, &r, None));
    }
    Ok(render(&rows, &p, threads))
}

fn render(rows: &[Row], p: &Params, threads: usize) -> Study {
    let mut csv = String::from(
        "case,rule,target,stop,wall_s,batches,rays_per_s,estimator,queries,pilot,achieved,map_error,cell_error,chi2_per_cell\n",
    );
    let mut md = String::from("\n## Time to a target error at the defaults\n\n");
    md.push_str(&format!(
        "`lightguide simulate --target-error E --target RULE:MAP` with nothing else given ({threads} threads, time cap {:.0} s; the panel {:.0} s). \
         Slabs: 100 × 60 × 4 mm, 20×12 cells, every map parameter at its default; the error is against an independent reference \
         (the same device, seed 1001, {} batches of 50 000 rays, with a weight window so that its dim cells are as well known as its bright ones), its own noise removed: map error = RMS over cells of (L − L_ref) over the \
         reference's map mean, cell error = RMS over cells of (L − L_ref)/L_ref; χ² per cell of the run against the reference says whether \
         its error bars hold. `map:` is the map's RMS standard error over its mean luminance; `cells:` is every lit cell's own relative SE, \
         the worst of them. The panel (devices/edge-lit-panel.json with `queries_per_cell` left to the run) runs to its 9-point uniformity's \
         relative SE; it has no reference here. Time is all a user waits for: loading, the pilot and the batches; rays/s is the batches'.\n\n",
        p.cap_s,
        p.cap_s * 2.5,
        p.ref_batches
    ));
    md.push_str("| case | target | stopped on | time s (all of it) | batches | rays/s | auto chose | pilot | reached | map error | cell error | χ²/cell |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    let mut summary = Vec::new();
    for r in rows {
        let chose = if r.queries > 0 {
            format!("{}, {} queries", r.estimator, r.queries)
        } else {
            r.estimator.to_string()
        };
        let pct = |x: f64| {
            if x.is_finite() {
                format!("{:.2} %", 100.0 * x)
            } else {
                "-".into()
            }
        };
        md.push_str(&format!(
            "| {} | {}: {} | {} | {:.1} | {} | {:.3e} | {chose} | {} | {} | {} | {} | {} |\n",
            r.case,
            r.rule,
            pct(r.target),
            r.stop,
            r.wall_s,
            r.batches,
            r.rays_per_s,
            r.pilot,
            pct(r.achieved),
            pct(r.map_error),
            pct(r.cell_error),
            if r.chi2.is_finite() {
                format!("{:.2}", r.chi2)
            } else {
                "-".into()
            },
        ));
        csv.push_str(&format!(
            "{},{},{},{},{:.3},{},{:.4e},{},{},{},{:.5},{:.5},{:.5},{:.3}\n",
            r.case,
            r.rule,
            r.target,
            r.stop.replace(',', ";"),
            r.wall_s,
            r.batches,
            r.rays_per_s,
            r.estimator,
            r.queries,
            r.pilot.replace(',', ";"),
            r.achieved,
            r.map_error,
            r.cell_error,
            r.chi2
        ));
        summary.push(json!({
            "case": r.case, "rule": r.rule, "target": r.target, "stop": r.stop, "wall_s": r.wall_s,
            "batches": r.batches, "rays_per_s": r.rays_per_s, "estimator": r.estimator, "queries": r.queries,
            "pilot": r.pilot, "achieved": r.achieved, "map_error": r.map_error, "cell_error": r.cell_error,
            "chi2_per_cell": r.chi2,
        }));
    }
    Study {
        csv: csv.into_bytes(),
        markdown: md,
        summary: Value::Array(summary),
    }
}
