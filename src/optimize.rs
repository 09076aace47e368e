//! Extraction-pattern design: iterate a printed-dot coverage table on one
//! face of a light guide, or a medium's concentration profile along one axis,
//! until the luminance map of a face is flat.
//!
//! Each iteration runs the device with the current design, averages the
//! map's cells over each design cell (L_k ± SE_k), and updates the design
//! multiplicatively toward the mean, x_k ← clamp(x_k (L̄/L_k)^γ_k, x_min, x_max),
//! with a noise-aware gain γ_k = γ / (1 + (SE_k / (L_k τ))²): a cell whose
//! luminance is known to worse than τ (10 %) moves less. Local extraction
//! grows with the local dot coverage and with the local concentration, so
//! both knobs take the same update. Iterations use fresh seeds, so the design
//! does not chase one run's noise. The best iteration (flattest map over the
//! design cells) is then evaluated again, with more rays and another seed,
//! beside the device as given and the starting design.

use std::path::Path;
use std::time::Instant;

use serde_json::{Value, json};

use crate::Error;
use crate::device::Device;
use crate::results::Uniformity;
use crate::run::{RunOptions, RunResult, simulate};
use crate::scene::Scene;
use crate::tally::{Estimate, Unit};

/// What the optimizer changes.
#[derive(Clone, Debug)]
pub enum Design {
    /// Printed white dots on a box face ("<body>.<face>", parallel to the
    /// map's face, on the same body): coverage per pattern cell, from a
    /// uniform print of coverage `start`. `cells` default: the map's cells
    /// over the largest of 4, 3, 2, 1 that divides both counts.
    Dots {
        face: String,
        reflectance: f64,
        start: f64,
        cells: Option<[usize; 2]>,
    },
    /// The concentration profile of medium `medium` along world axis `axis`
    /// (0, 1, 2; in the map face's plane), over the extent of the map's
    /// body: σ_s and σ_a multipliers per cell, from the device as given
    /// (all 1). `cells` default as for dots, along that axis.
    Concentration {
        medium: String,
        axis: usize,
        cells: Option<usize>,
    },
}

/// Coverage bounds of a printed pattern, and multiplier bounds of a profile.
const COVERAGE: (f64, f64) = (0.005, 1.0);
const MULTIPLIER: (f64, f64) = (0.01, 100.0);

pub struct OptimizeOptions {
    /// Changes to the device file before anything runs (e.g. a clearer guide
    /// whose extraction the dots take over), as `sweep --set` with one value.
    pub sets: Vec<crate::sweep::Axis>,
    pub design: Design,
    /// Luminance map to flatten (default: the device's first).
    pub map: Option<String>,
    pub gain: f64,
    pub iterations: u32,
    pub time_limit_s: Option<f64>,
    /// Rays per iteration and for the final evaluations.
    pub rays: u64,
    pub final_rays: u64,
    /// Base seed (default: the device's): iteration k runs seed + 1 + k, the
    /// final evaluations seed + 1000003.
    pub seed: Option<u64>,
    pub threads: Option<usize>,
    /// Queries per map cell in every run here (at least the device's): the
    /// map's noise limits what the update can see.
    pub queries_per_cell: u32,
    pub progress: bool,
}

#[derive(Clone, Debug)]
pub struct Iteration {
    pub k: u32,
    /// The design's values: dot coverage, or concentration multipliers.
    pub values: Vec<f64>,
    pub uniformity: Uniformity,
    /// CV of the map averaged over the design cells (the selection figure:
    /// far less noisy than the 9 single-cell readings).
    pub design_cv: f64,
    pub wall_s: f64,
    pub elapsed_s: f64,
}

pub struct Evaluation {
    pub device: Device,
    pub scene: Scene,
    pub result: RunResult,
    pub uniformity: Uniformity,
}

pub struct Outcome {
    /// Design cells along the map face's u and v (a profile along u is n×1,
    /// along v 1×n).
    pub pattern_cells: [usize; 2],
    pub history: Vec<Iteration>,
    pub best: usize,
    /// The device as given, the starting design (dots only: the uniform
    /// print; a profile starts as given) and the best design.
    pub before: Evaluation,
    pub start: Option<Evaluation>,
    pub after: Evaluation,
    pub optimized_json: Value,
    pub face_size_mm: [f64; 2],
    /// A profile's axis and extent (world mm), for its CSV.
    pub profile_axis: Option<(usize, f64, f64)>,
    /// The map's index in the device.
    pub map: usize,
}

fn dots_json(reflectance: f64, cells: [usize; 2], c: &[f64]) -> Value {
    json!({ "type": "dots", "reflectance": reflectance, "coverage": { "cells": cells, "values": c } })
}

/// Run a device document and take the uniformity of map `map`.
fn run_doc(
    doc: &Value,
    file: &str,
    dir: &Path,
    map: usize,
    rays: u64,
    seed: u64,
    threads: Option<usize>,
) -> Result<Evaluation, Error> {
    let device = Device::from_json(&doc.to_string(), file, dir)?;
    let scene = Scene::build(&device, file)?;
    let result = simulate(
        &device,
        &scene,
        &RunOptions {
            rays: Some(rays),
            seed: Some(seed),
            threads,
            ..Default::default()
        },
    )?;
    let uniformity = crate::results::uniformity(&result.maps[map], &result, map);
    Ok(Evaluation {
        device,
        scene,
        result,
        uniformity,
    })
}

/// The default number of design cells along a map side of `m` cells.
fn default_cells(m: &[usize]) -> usize {
    [4, 3, 2, 1]
        .into_iter()
        .find(|k| m.iter().all(|c| c % k == 0))
        .unwrap_or(1)
}

/// A design resolved against the device: how map cells fall into design
/// cells, the bounds and start, and how values go into the device document.
struct Knobs {
    /// Design cells along the map's u and v.
    cells: [usize; 2],
    /// Map cells per design cell along u and v.
    per: [usize; 2],
    bounds: (f64, f64),
    start: Vec<f64>,
    /// A profile's axis and extent (world mm).
    profile: Option<(usize, f64, f64)>,
    /// Puts values into a copy of the base document.
    put: Box<dyn Fn(&mut Value, &[f64])>,
}
pub fn optimize(device_path: &Path, o: &OptimizeOptions) -> Result<Outcome, Error> {
    let t0 = Instant::now();
    let file = device_path.display().to_string();
    let dir = device_path.parent().unwrap_or(Path::new("."));
    let text = crate::device::Device::read_text(device_path)?;
    let mut base: Value = serde_json::from_str(&text).map_err(|e| Error::json(&file, e))?;
    let bad = |m: String| Error::option("optimize", m);
    for a in &o.sets {
        let [v] = a.values.as_slice() else {
            return Err(bad(format!("--set {}: give one value", a.name())));
        };
        crate::sweep::set_path(&mut base, &a.path, v.clone())
            .map_err(|e| bad(format!("--set {}: {e}", a.name())))?;
    }
    let device = Device::from_json(&base.to_string(), &file, dir)?;
    let map_index = match &o.map {
        Some(n) => device
            .luminance_maps
            .iter()
            .position(|m| &m.name == n)
            .ok_or_else(|| bad(format!("no luminance map named {n:?}")))?,
        None => {
            if device.luminance_maps.is_empty() {
                return Err(bad("the device has no luminance map to flatten".into()));
            }
            0
        }
    };
    let map = &device.luminance_maps[map_index];
    let crate::device::Shape::Box(map_box) = &device.bodies[map.face.body].shape else {
        return Err(bad("the map must lie on a box face".into()));
    };
    let (_, fu, fv) = map_box.face_frame(map.face.local);
    let mc = map.cells;
    // The map's queries, raised for every run of the optimizer (before/after too).
    let raw_map = base["observers"]
        .as_array()
        .and_then(|a| {
            a.iter()
                .position(|x| x["type"] == "luminance_map" && x["name"] == map.name.as_str())
        })
        .ok_or_else(|| bad("map not found in the file".into()))?;
    let queries = o.queries_per_cell.max(map.queries_per_cell);
    base["observers"][raw_map]["queries_per_cell"] = json!(queries);
    let knobs = resolve(&device, &base, map, mc, &o.design).map_err(bad)?;
    let base = base;
    let with = |c: &[f64]| -> Value {
        let mut doc = base.clone();
        (knobs.put)(&mut doc, c);
        doc
    };
    let [pu, pv] = knobs.cells;
    let seed0 = o.seed.unwrap_or(device.simulation.seed);
    let n = pu * pv;
    let mut c = knobs.start.clone();
    let mut history = Vec::new();
    for k in 0..o.iterations.max(1) {
        let ev = run_doc(
            &with(&c),
            &file,
            dir,
            map_index,
            o.rays,
            seed0.wrapping_add(1 + k as u64),
            o.threads,
        )?;
        let r = &ev.result;
        let u = ev.uniformity.clone();
        let (l, se2) = design_cell_means(r, map_index, mc, &knobs);
        let mean = l.iter().sum::<f64>() / n as f64;
        let design_cv =
            (l.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0).max(1.0)).sqrt()
                / mean;
        history.push(Iteration {
            k,
            values: c.clone(),
            uniformity: u.clone(),
            design_cv,
            wall_s: r.wall_s,
            elapsed_s: t0.elapsed().as_secs_f64(),
        });
        if o.progress {
            eprintln!(
                "  iteration {k}: 9-point {:.3} ± {:.3}, 13-point {:.3}, Lmin/Lavg {:.3}, CV {:.3} (design cells {design_cv:.3}), mean value {:.3}  ({:.0} s)",
                u.vesa_9_point.mean,
                u.vesa_9_point.std_err,
                u.vesa_13_point.mean,
                u.min_over_avg.mean,
                u.cv.mean,
                c.iter().sum::<f64>() / n as f64,
                t0.elapsed().as_secs_f64()
            );
        }
        if o.time_limit_s
            .is_some_and(|t| t0.elapsed().as_secs_f64() >= t)
        {
            break;
        }
        update(&mut c, &l, &se2, mean, knobs.bounds, o.gain);
    }
    let best = (0..history.len())
        .min_by(|&a, &b| history[a].design_cv.total_cmp(&history[b].design_cv))
        .unwrap_or(0);
    let final_seed = seed0.wrapping_add(1_000_003);
    let eval = |doc: &Value| {
        run_doc(
            doc,
            &file,
            dir,
            map_index,
            o.final_rays,
            final_seed,
            o.threads,
        )
    };
    let before = eval(&base)?;
    let start = match o.design {
        Design::Dots { .. } => Some(eval(&with(&knobs.start))?),
        Design::Concentration { .. } => None,
    };
    let optimized_json = with(&history[best].values);
    let after = eval(&optimized_json)?;
    Ok(Outcome {
        pattern_cells: knobs.cells,
        history,
        best,
        before,
        start,
        after,
        optimized_json,
        face_size_mm: [fu.length(), fv.length()],
        profile_axis: knobs.profile,
        map: map_index,
    })
}

/// The map averaged over each design cell (lm/(mm² sr)) and the variance of
/// that average (cells' SEs combined as independent).
fn design_cell_means(
    r: &RunResult,
    map_index: usize,
    mc: [usize; 2],
    knobs: &Knobs,
) -> (Vec<f64>, Vec<f64>) {
    let [pu, pv] = knobs.cells;
    let [ku, kv] = knobs.per;
    let n = pu * pv;
    let e = r.maps[map_index].estimators.primary();
    let mut l = vec![0.0; n];
    let mut se2 = vec![0.0; n];
    let w = (ku * kv) as f64;
    for j in 0..mc[1] {
        for i in 0..mc[0] {
            let x = r
                .stats
                .get(r.layout.map(map_index, e, Unit::Lm, j * mc[0] + i));
            let p = (j / kv) * pu + i / ku;
            l[p] += x.mean / w;
            se2[p] += x.std_err.powi(2) / (w * w);
        }
    }
    (l, se2)
}

/// One update c ← c (L̄/L)^γ per design cell, γ lowered where the cell's
/// relative SE is large (a noisy reading moves its cell less); a dark cell
/// doubles; values stay within `bounds`.
fn update(c: &mut [f64], l: &[f64], se2: &[f64], mean: f64, bounds: (f64, f64), gain: f64) {
    let (lo, hi) = bounds;
    for p in 0..c.len() {
        if !(l[p] > 0.0) {
            c[p] = (c[p] * 2.0).min(hi);
            continue;
        }
        let rel = se2[p].sqrt() / l[p];
        let gamma = gain / (1.0 + (rel / 0.1).powi(2));
        c[p] = (c[p] * (mean / l[p]).powf(gamma)).clamp(lo, hi);
    }
}

/// Resolve a design against the device and its document.
fn resolve(
    device: &Device,
    base: &Value,
    map: &crate::device::LuminanceMapDef,
    mc: [usize; 2],
    design: &Design,
) -> Result<Knobs, String> {
    let map_body = &device.bodies[map.face.body];
    let crate::device::Shape::Box(map_box) = &map_body.shape else {
        return Err("the map must lie on a box face".into());
    };
    match design {
        Design::Dots {
            face,
            reflectance,
            start,
            cells,
        } => {
            let (body_name, face_name) = face
                .split_once('.')
                .ok_or_else(|| format!("--face {face:?}: use <body>.<face>, e.g. guide.-z"))?;
            let body = device
                .bodies
                .iter()
                .position(|b| b.name == body_name)
                .ok_or_else(|| format!("--face: no body named {body_name:?}"))?;
            let local = crate::geometry::BoxFace::from_name(face_name)
                .ok_or_else(|| format!("--face: {face_name:?} is not a box face (+x … -z)"))?
                as usize;
            if map.face.body != body || map.face.local / 2 != local / 2 {
                return Err(format!(
                    "the dots face {face} must be parallel to the map's face, on the same body"
                ));
            }
            let pc = match cells {
                Some(p) => *p,
                None => {
                    let k = default_cells(&mc);
                    [mc[0] / k, mc[1] / k]
                }
            };
            if pc[0] == 0 || pc[1] == 0 || mc[0] % pc[0] != 0 || mc[1] % pc[1] != 0 {
                return Err(format!(
                    "pattern cells {}×{} must divide the map's {}×{}",
                    pc[0], pc[1], mc[0], mc[1]
                ));
            }
            let raw_body = base["bodies"]
                .as_array()
                .and_then(|a| a.iter().position(|b| b["name"] == body_name))
                .ok_or("body not found in the file")?;
            let (face_name, reflectance) = (face_name.to_string(), *reflectance);
            Ok(Knobs {
                cells: pc,
                per: [mc[0] / pc[0], mc[1] / pc[1]],
                bounds: COVERAGE,
                start: vec![start.clamp(COVERAGE.0, COVERAGE.1); pc[0] * pc[1]],
                profile: None,
                put: Box::new(move |doc, c| {
                    let b = &mut doc["bodies"][raw_body];
                    if !b["faces"].is_object() {
                        b["faces"] = json!({});
                    }
                    b["faces"][face_name.as_str()] = dots_json(reflectance, pc, c);
                }),
            })
        }
        Design::Concentration {
            medium,
            axis,
            cells,
        } => {
            let axis = *axis;
            let name = ["x", "y", "z"]
                .get(axis)
                .ok_or("--axis: use x, y or z")?
                .to_string();
            if !base["media"][medium.as_str()].is_object() {
                return Err(format!(
                    "--medium: the device has no medium named {medium:?}"
                ));
            }
            let held = base["bodies"]
                .as_array()
                .and_then(|a| a.iter().find(|b| b["name"] == map_body.name.as_str()))
                .and_then(|b| b["medium"].as_str());
            if held != Some(medium.as_str()) {
                return Err(format!(
                    "--medium {medium}: the map's body {} holds {}",
                    map_body.name,
                    held.map_or("no medium".to_string(), |m| format!("medium {m:?}"))
                ));
            }
            // The map face's u and v axes (face_frame: the lower world axis first).
            let n_axis = map.face.local / 2;
            let [a0, a1] = crate::geometry::aabox::AaBox::tangent_axes(n_axis);
            let along_u = if axis == a0 {
                true
            } else if axis == a1 {
                false
            } else {
                return Err(format!(
                    "--axis {name}: must lie in the plane of the map's face (axis {} or {})",
                    ["x", "y", "z"][a0],
                    ["x", "y", "z"][a1]
                ));
            };
            let m_along = if along_u { mc[0] } else { mc[1] };
            let n = match cells {
                Some(n) => *n,
                None => m_along / default_cells(&mc),
            };
            if n == 0 || m_along % n != 0 {
                return Err(format!(
                    "profile cells {n} must divide the map's {m_along} cells along {name}"
                ));
            }
            let (lo, hi) = (map_box.min[axis], map_box.max[axis]);
            let medium = medium.clone();
            Ok(Knobs {
                cells: if along_u { [n, 1] } else { [1, n] },
                per: if along_u {
                    [mc[0] / n, mc[1]]
                } else {
                    [mc[0], mc[1] / n]
                },
                bounds: MULTIPLIER,
                start: vec![1.0; n],
                profile: Some((axis, lo, hi)),
                put: Box::new(move |doc, c| {
                    doc["media"][medium.as_str()]["profile"] =
                        json!({ "axis": name, "from_mm": lo, "to_mm": hi, "values": c });
                }),
            })
        }
    }
}

impl Outcome {
    /// The best design as a picture: the dot coverage over the face, or the
    /// profile's multipliers along its axis.
    pub fn design_png(&self) -> Result<Vec<u8>, Error> {
        let c = &self.history[self.best].values;
        match self.profile_axis {
            None => crate::report::luminance::grid_png(
                &format!(
                    "printed-dot coverage (iteration {}), mm from the face's minimum corner",
                    self.best
                ),
                "coverage",
                [0.0, 0.0],
                self.face_size_mm,
                self.pattern_cells,
                c,
                &crate::report::luminance::GridMarks::mm(),
            ),
            Some((axis, lo, hi)) => {
                let name = ["x", "y", "z"][axis];
                crate::report::xy_plot::xy_png(
                    &format!("concentration multipliers (iteration {})", self.best),
                    &format!("{name} (mm)"),
                    "multiplier of sigma_s, sigma_a",
                    false,
                    &[crate::report::xy_plot::XySeries {
                        name: "profile".into(),
                        points: c
                            .iter()
                            .enumerate()
                            .map(|(i, &v)| {
                                (
                                    lo + (i as f64 + 0.5) * (hi - lo) / c.len() as f64,
                                    v,
                                    f64::NAN,
                                )
                            })
                            .collect(),
                    }],
                )
            }
        }
    }

    /// The map averaged across v (a profile along u) or across u, relative
    /// to its mean, for the device as given, the start and the result (± SE).
    pub fn profiles_png(&self, along_u: bool) -> Result<Vec<u8>, Error> {
        let mut series = Vec::new();
        let mut add = |name: &str, ev: &Evaluation| {
            let g = &ev.result.maps[self.map];
            series.push(crate::report::xy_plot::XySeries {
                name: name.into(),
                points: crate::results::axis_profile(g, &ev.result, self.map, along_u),
            });
        };
        add("as given", &self.before);
        if let Some(st) = &self.start {
            add("start", st);
        }
        add("optimized", &self.after);
        let (axis, across) = if along_u { ("u", "v") } else { ("v", "u") };
        crate::report::xy_plot::xy_png(
            &format!("luminance averaged over {across}, relative to the map mean (± SE)"),
            &format!("{axis} (mm from the face's minimum corner)"),
            "L / L_mean",
            false,
            &series,
        )
    }

    /// The design as CSV: a pattern's cells with their centres (face mm)
    /// and coverage, or a profile's cells with their centres (world mm) and
    /// multipliers.
    pub fn pattern_csv(&self) -> Vec<u8> {
        let [nu, nv] = self.pattern_cells;
        let c = &self.history[self.best].values;
        if let Some((axis, lo, hi)) = self.profile_axis {
            let name = ["x", "y", "z"][axis];
            let mut s = format!(
                "# concentration multipliers of sigma_s and sigma_a along {name}, equal cells from {lo} to {hi} mm\ni,{name}_mm,multiplier\n"
            );
            for (i, v) in c.iter().enumerate() {
                s.push_str(&format!(
                    "{i},{:.3},{v:.5}\n",
                    lo + (i as f64 + 0.5) * (hi - lo) / c.len() as f64
                ));
            }
            return s.into_bytes();
        }
        let mut s = String::from(
            "# printed-dot coverage, first index along the face's u axis; centres in mm from the face's minimum corner\ni,j,u_mm,v_mm,coverage\n",
        );
        for j in 0..nv {
            for i in 0..nu {
                s.push_str(&format!(
                    "{i},{j},{:.3},{:.3},{:.5}\n",
                    (i as f64 + 0.5) * self.face_size_mm[0] / nu as f64,
                    (j as f64 + 0.5) * self.face_size_mm[1] / nv as f64,
                    c[j * nu + i]
                ));
            }
        }
        s.into_bytes()
    }

    pub fn history_csv(&self) -> Vec<u8> {
        let mean = match self.profile_axis {
            None => "mean_coverage",
            Some(_) => "mean_multiplier",
        };
        let mut s = format!(
            "iteration,vesa_9_point,vesa_9_point_se,vesa_13_point,vesa_13_point_se,min_over_avg,min_over_avg_se,cv,cv_se,mean_luminance_cd_m2,design_cell_cv,{mean},wall_s,elapsed_s\n",
        );
        for h in &self.history {
            let u = &h.uniformity;
            let f = |e: Estimate| format!("{:.5},{:.5}", e.mean, e.std_err);
            s.push_str(&format!(
                "{},{},{},{},{},{:.3},{:.5},{:.5},{:.2},{:.1}\n",
                h.k,
                f(u.vesa_9_point),
                f(u.vesa_13_point),
                f(u.min_over_avg),
                f(u.cv),
                u.mean_luminance_cd_m2.mean,
                h.design_cv,
                h.values.iter().sum::<f64>() / h.values.len() as f64,
                h.wall_s,
                h.elapsed_s
            ));
        }
        s.into_bytes()
    }
}
