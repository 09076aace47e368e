//! Error against time for the five luminance estimators (docs/method.md §3) on
//! the edge-lit benchmark slab (100 × 60 × 4 mm, n 1.49, σ_a 0.001/mm, HG
//! g 0.7, a Lambertian emitter over one 60 × 4 mm edge 0.1 mm away; the
//! luminance of the top face along its normal) over a concentration sweep.
//!
//! Each estimator runs a ladder of progressive passes (batches of fixed
//! size: more batches = more forward rays and more, smaller query spheres).
//! The reference for each concentration is a long run of the kernel-free
//! column estimator with another seed (checked against point–beam in
//! tests/column.rs), so the kernel estimators' RMSE includes their bias. Errors are relative over the map:
//! RMSE = √(Σ (L − L_ref)² / Σ L_ref²), SE = √(Σ SE² / Σ L²).

use serde::Serialize;
use serde_json::{Value, json};

use super::Size;
use crate::Error;
use crate::device::Device;
use crate::plan::map_geometry;
use crate::run::RunResult;
use crate::scene::Scene;
use crate::tally::Estimator;
use crate::tally::Unit;

pub const ESTIMATORS: [(&str, Estimator); 5] = [
    ("point", Estimator::Point),
    ("beam", Estimator::Beam),
    ("forward", Estimator::Forward),
    ("column", Estimator::Column),
    ("ray", Estimator::Ray),
];

pub const SIGMA_A: f64 = 0.001;

struct Params {
    sigma_s: Vec<f64>,
    cells: [usize; 2],
    queries: u32,
    batch_rays: u64,
    ladder: Vec<u32>,
    ref_batches: u32,
}

fn params(size: Size) -> Params {
    match size {
        Size::Full => Params {
            sigma_s: vec![0.0003, 0.001, 0.003, 0.03, 0.3, 1.0],
            cells: [20, 12],
            queries: 8,
            batch_rays: 25_000,
            ladder: vec![10, 40, 160],
            ref_batches: 640,
        },
        Size::Quick => Params {
            sigma_s: vec![0.0003, 0.001, 0.003, 0.03, 0.3, 1.0],
            cells: [10, 6],
            queries: 8,
            batch_rays: 10_000,
            ladder: vec![5, 20, 80],
            ref_batches: 320,
        },
        Size::Smoke => Params {
            sigma_s: vec![0.03, 0.3],
            cells: [4, 2],
            queries: 4,
            batch_rays: 4_000,
            ladder: vec![4, 16],
            ref_batches: 64,
        },
    }
}

/// The benchmark slab as device JSON.
#[allow(clippy::too_many_arguments)]
pub fn slab_json(
    sigma_s: f64,
    estimator: &str,
    cells: [usize; 2],
    queries: u32,
    rays: u64,
    batches: u32,
    seed: u64,
    threads: usize,
) -> String {
    let radius = 0.5 * (100.0 / cells[0] as f64).min(60.0 / cells[1] as f64);
    let cone = if estimator == "forward" { 10.0 } else { 0.0 };
    format!(
        r#"{{
  "name": "bench-slab", "ambient": "vacuum",
  "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
  "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": {SIGMA_A}, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
  "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [{}, {}], "estimator": "{estimator}",
                   "forward_cone_deg": {cone}, "queries_per_cell": {queries}, "radius_mm": {radius} }} ],
  "emitting_face": "slab.+z",
  "simulation": {{ "rays": {rays}, "batches": {batches}, "seed": {seed}, "threads": {threads} }}
}}"#,
        cells[0], cells[1]
    )
}

/// Map mean and SE per cell (W/(mm² sr)) of one estimator.
pub fn map_of(r: &RunResult, est: Estimator) -> (Vec<f64>, Vec<f64>) {
    let g = &r.maps[0];
    let n = g.cells[0] * g.cells[1];
    let mut m = Vec::with_capacity(n);
    let mut s = Vec::with_capacity(n);
    for c in 0..n {
        let e = r.stats.get(r.layout.map(0, est, Unit::W, c));
        m.push(e.mean);
        s.push(e.std_err);
    }
    (m, s)
}

/// √(Σ SE² / Σ L²): the map's relative standard error.
pub fn rel_se(m: &[f64], s: &[f64]) -> f64 {
    let l2: f64 = m.iter().map(|x| x * x).sum();
    (s.iter().map(|x| x * x).sum::<f64>() / l2.max(1e-300)).sqrt()
}

/// √(Σ (L − L_ref)² / Σ L_ref²).
pub fn rel_rmse(m: &[f64], reference: &[f64]) -> f64 {
    let l2: f64 = reference.iter().map(|x| x * x).sum();
    let d2: f64 = m
        .iter()
        .zip(reference)
        .map(|(a, b)| (a - b) * (a - b))
        .sum();
    (d2 / l2.max(1e-300)).sqrt()
}

#[derive(Clone, Debug)]
pub struct Row {
    pub sigma_s: f64,
    pub sigma_t_r: f64,
    pub estimator: &'static str,
    pub batches: u32,
    pub rays: u64,
    pub wall_s: f64,
    pub rmse: f64,
    pub se: f64,
    pub ref_se: f64,
}

pub struct Study {
    pub rows: Vec<Row>,
    pub csv: Vec<u8>,
    pub crossover_csv: Vec<u8>,
    pub markdown: String,
    pub summary: Value,
}

/// What `auto` picks for this slab.
fn auto_pick(sigma_s: f64, p: &Params) -> Result<&'static str, Error> {
    let json = slab_json(sigma_s, "auto", p.cells, p.queries, 1000, 2, 1, 1);
    let device = Device::from_json(&json, "bench device", std::path::Path::new("."))?;
    let scene = Scene::build(&device, "bench device")?;
    let g = &map_geometry(&device, &scene)[0];
    if g.estimators.column.is_some() {
        return Ok("column");
    }
    Ok(
        match (g.estimators.point, g.estimators.beam, g.estimators.ray) {
            (_, _, true) => "ray",
            (true, true, _) => "both",
            (false, true, _) => "beam",
            _ => "point",
        },
    )
}

/// The estimators compared at one concentration (summary.json `crossover`).
#[derive(Clone, Debug, Serialize)]
pub struct Crossover {
    pub sigma_s: f64,
    pub sigma_t_r: f64,
    /// 1/(SE² t) of each estimator at the top of the ladder.
    pub efficiency_point: f64,
    pub efficiency_beam: f64,
    pub efficiency_forward: f64,
    /// The kernel-free column estimator (its RMSE is against the reference
    /// of point–point or point–beam: an independent method).
    pub efficiency_column: f64,
    /// The ray estimator (the observer's rays as queries, eq. 3b).
    pub efficiency_ray: f64,
    pub beam_over_point_time_efficiency: f64,
    pub ray_over_point_time_efficiency: f64,
    /// Column against the fastest of point, beam and ray, 1/(SE² t) each.
    pub column_over_best_time_efficiency: f64,
    pub faster: &'static str,
    pub auto_picks: &'static str,
    pub auto_agrees: bool,
    pub reference: Reference,
}

/// The long run the ladder's RMSE is measured against.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    pub estimator: &'static str,
    pub batches: u32,
    pub rays: u64,
    pub wall_s: f64,
    pub rel_se: f64,
}

/// One concentration: every estimator up the batch ladder, then the
/// reference run of the more efficient of point and beam.
fn concentration(
    sigma_s: f64,
    p: &Params,
    threads: usize,
    say: &dyn Fn(&str),
) -> Result<(Vec<Row>, Crossover), Error> {
    let radius = 0.5 * (100.0 / p.cells[0] as f64).min(60.0 / p.cells[1] as f64);
    let sigma_t_r = (sigma_s + SIGMA_A) * radius;
    let mut ladder: Vec<(usize, u32, f64, Vec<f64>, f64)> = Vec::new();
    for (k, &(name, est)) in ESTIMATORS.iter().enumerate() {
        for &b in &p.ladder {
            let json = slab_json(
                sigma_s,
                name,
                p.cells,
                p.queries,
                p.batch_rays * b as u64,
                b,
                7,
                threads,
            );
            let (_, _, r) = super::run_json(&json, threads)?;
            let (m, s) = map_of(&r, est);
            say(&format!(
                "  σ_s {sigma_s}: {name} {b} batches {:.2} s, SE {:.4}",
                r.wall_s,
                rel_se(&m, &s)
            ));
            let se = rel_se(&m, &s);
            ladder.push((k, b, r.wall_s, m, se));
        }
    }
    // Efficiency 1/(SE² t) at the top of the ladder picks the reference estimator.
    let top = *p.ladder.last().unwrap_or(&1);
    let eff = |k: usize| {
        ladder
            .iter()
            .find(|x| x.0 == k && x.1 == top)
            .map_or(0.0, |x| 1.0 / (x.4 * x.4 * x.2).max(1e-300))
    };
    // The fastest kernel estimator: point, beam or ray.
    let best = [0, 1, 4]
        .into_iter()
        .max_by(|&a, &b| eff(a).total_cmp(&eff(b)))
        .unwrap_or(0);
    // The reference: the column estimator, kernel-free (tests/column.rs checks
    // it against point–beam and docs/method.md against forward-only), so the
    // kernel estimators' RMSE shows their smoothing bias too.
    let (ref_name, ref_est) = ESTIMATORS[3];
    let json = slab_json(
        sigma_s,
        ref_name,
        p.cells,
        p.queries,
        p.batch_rays * p.ref_batches as u64,
        p.ref_batches,
        1_000_003,
        threads,
    );
    let (_, _, r) = super::run_json(&json, threads)?;
    let (ref_m, ref_s) = map_of(&r, ref_est);
    let ref_se = rel_se(&ref_m, &ref_s);
    say(&format!(
        "  σ_s {sigma_s}: reference {ref_name}, {} batches, {:.1} s, SE {ref_se:.4}",
        p.ref_batches, r.wall_s
    ));
    let rows = ladder
        .iter()
        .map(|(k, b, t, m, se)| Row {
            sigma_s,
            sigma_t_r,
            estimator: ESTIMATORS[*k].0,
            batches: *b,
            rays: p.batch_rays * *b as u64,
            wall_s: *t,
            rmse: rel_rmse(m, &ref_m),
            se: *se,
            ref_se,
        })
        .collect();
    let auto = auto_pick(sigma_s, p)?;
    let e = [eff(0), eff(1), eff(2), eff(3), eff(4)];
    let cross = Crossover {
        sigma_s,
        sigma_t_r,
        efficiency_point: e[0],
        efficiency_beam: e[1],
        efficiency_forward: e[2],
        efficiency_column: e[3],
        efficiency_ray: e[4],
        beam_over_point_time_efficiency: e[1] / e[0],
        ray_over_point_time_efficiency: e[4] / e[0],
        column_over_best_time_efficiency: e[3] / e[best],
        faster: ESTIMATORS[best].0,
        auto_picks: auto,
        auto_agrees: auto == "column" || auto == ESTIMATORS[best].0,
        reference: Reference {
            estimator: ref_name,
            batches: p.ref_batches,
            rays: p.batch_rays * p.ref_batches as u64,
            wall_s: r.wall_s,
            rel_se: ref_se,
        },
    };
    Ok((rows, cross))
}

pub fn run(size: Size, threads: usize, say: &dyn Fn(&str)) -> Result<Study, Error> {
    let p = params(size);
    let mut rows = Vec::new();
    let mut cross = Vec::new();
    for &sigma_s in &p.sigma_s {
        let (r, c) = concentration(sigma_s, &p, threads, say)?;
        rows.extend(r);
        cross.push(c);
    }
    let mut csv = String::from(
        "sigma_s_per_mm,sigma_t_r,estimator,batches,rays,wall_s,rel_rmse,rel_se,ref_rel_se\n",
    );
    for r in &rows {
        csv.push_str(&format!(
            "{},{:.5},{},{},{},{:.4},{:.6},{:.6},{:.6}\n",
            r.sigma_s,
            r.sigma_t_r,
            r.estimator,
            r.batches,
            r.rays,
            r.wall_s,
            r.rmse,
            r.se,
            r.ref_se
        ));
    }
    let (crossover_csv, markdown) = crossover_tables(&p, &rows, &cross);
    Ok(Study {
        rows,
        csv: csv.into_bytes(),
        crossover_csv,
        markdown,
        summary: json!({ "crossover": cross }),
    })
}

/// crossover.csv and the README's table: per concentration, the estimators'
/// RMSE and time at the top of the ladder, their efficiencies, what `auto` picks.
fn crossover_tables(p: &Params, rows: &[Row], cross: &[Crossover]) -> (Vec<u8>, String) {
    let mut ccsv = String::from(
        "sigma_s_per_mm,sigma_t_r,efficiency_point,efficiency_beam,efficiency_forward,efficiency_column,efficiency_ray,faster,auto_picks\n",
    );
    let mut md = format!(
        "## Estimators against concentration\n\n\
         Edge-lit slab 100 × 60 × 4 mm, n 1.49, σ_a {SIGMA_A}/mm, HG g 0.7, {}×{} cells, {} queries per cell per batch, \
         batches of {} rays, ladder {:?} batches, progressive radius (α 0.7) from half the cell pitch; \
         the reference is {} batches (another seed) of the kernel-free column estimator. \
         Efficiency = 1/(SE²·t) at the top of the ladder (SE from the batch spread, so bias is not in it; \
         RMSE against the reference shows bias — see estimators.csv and the plots).\n\n\
         | σ_s (1/mm) | σ_t·R | point: RMSE, t | beam: RMSE, t | forward-only: RMSE, t | column: RMSE, t | ray: RMSE, t | beam/point variance per ray | beam/point efficiency | ray/point efficiency | column/fastest efficiency | fastest kernel | auto picks | reference (SE) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        p.cells[0], p.cells[1], p.queries, p.batch_rays, p.ladder, p.ref_batches
    );
    let top = *p.ladder.last().unwrap_or(&1);
    for c in cross {
        let s = c.sigma_s;
        let get = |name: &str| {
            rows.iter()
                .find(|r| r.sigma_s == s && r.estimator == name && r.batches == top)
        };
        let cell = |name: &str| {
            get(name).map_or("-".into(), |r| {
                format!("{:.2} %, {:.1} s", 100.0 * r.rmse, r.wall_s)
            })
        };
        let var_ratio = match (get("beam"), get("point")) {
            (Some(b), Some(pt)) => format!("{:.2}", (b.se * b.se) / (pt.se * pt.se)),
            _ => "-".into(),
        };
        ccsv.push_str(&format!(
            "{},{:.5},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{},{}\n",
            s,
            c.sigma_t_r,
            c.efficiency_point,
            c.efficiency_beam,
            c.efficiency_forward,
            c.efficiency_column,
            c.efficiency_ray,
            c.faster,
            c.auto_picks
        ));
        md.push_str(&format!(
            "| {s} | {:.4} | {} | {} | {} | {} | {} | {var_ratio} | {:.2} | {:.2} | {:.1} | {} | {}{} | {} {:.2} % |\n",
            c.sigma_t_r,
            cell("point"),
            cell("beam"),
            cell("forward"),
            cell("column"),
            cell("ray"),
            c.beam_over_point_time_efficiency,
            c.ray_over_point_time_efficiency,
            c.column_over_best_time_efficiency,
            c.faster,
            c.auto_picks,
            if c.auto_agrees { "" } else { " (disagrees)" },
            c.reference.estimator,
            100.0 * c.reference.rel_se,
        ));
    }
    md.push('\n');
    (ccsv.into_bytes(), md)
}
