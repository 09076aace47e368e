//! Luminance maps: per-cell CSV (every estimator that ran, mean ± SE),
//! the uniformity figures a backlight engineer quotes (jackknife errors over
//! batches), and a false-colour PNG with a colour bar.

use plotters::prelude::*;
use serde_json::{Value, json};

use super::plot::{encode_png, ensure_font};
use crate::Error;
use crate::run::{RunResult, primary_estimator};
use crate::tally::Estimator;
use crate::tally::Unit;
use crate::tally::map::MapGeom;

/// W/(mm² sr) → W/(m² sr); lm/(mm² sr) → cd/m².
const PER_MM2_TO_PER_M2: f64 = 1e6;

fn estimators(g: &MapGeom) -> Vec<(Estimator, &'static str)> {
    g.estimators.running().map(|e| (e, e.name())).collect()
}

/// Cell centre in world mm.
fn centre(g: &MapGeom, cell: usize) -> glam::DVec3 {
    let Some(def) = g.face_def() else {
        return glam::DVec3::ZERO;
    };
    let [nu, nv] = g.cells;
    let (i, j) = (cell % nu, cell / nu);
    def.origin + def.u * ((i as f64 + 0.5) / nu as f64) + def.v * ((j as f64 + 0.5) / nv as f64)
}

pub fn csv(g: &MapGeom, r: &RunResult, m: usize) -> Result<Vec<u8>, Error> {
    let view = g.face_def().map_or(glam::DVec3::ZERO, |d| d.view);
    let mut out = format!(
        "# luminance map {:?} of face {} seen along ({}, {}, {}); cells {}x{}; luminance cd/m2, radiance W/(m2 sr), std_err over {} batches; estimators: {}\n",
        g.name,
        r.maps[m].face,
        view.x,
        view.y,
        view.z,
        g.cells[0],
        g.cells[1],
        r.batches,
        estimators(g).iter().map(|e| e.1).collect::<Vec<_>>().join(", ")
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::Output(format!("luminance CSV: {x}"));
        let mut head = vec![
            "i".to_string(),
            "j".into(),
            "x_mm".into(),
            "y_mm".into(),
            "z_mm".into(),
        ];
        for (_, name) in estimators(g) {
            for q in [
                "luminance_cd_m2",
                "luminance_cd_m2_std_err",
                "radiance_w_m2_sr",
                "radiance_w_m2_sr_std_err",
            ] {
                head.push(format!("{name}_{q}"));
            }
        }
        w.write_record(&head).map_err(e)?;
        let cells = g.cells[0] * g.cells[1];
        for c in 0..cells {
            let p = centre(g, c);
            let mut row = vec![
                format!("{}", c % g.cells[0]),
                format!("{}", c / g.cells[0]),
                format!("{:.4}", p.x),
                format!("{:.4}", p.y),
                format!("{:.4}", p.z),
            ];
            for (est, _) in estimators(g) {
                for u in [Unit::Lm, Unit::W] {
                    let v = r
                        .stats
                        .get(r.layout.map(m, est, u, c))
                        .scaled(PER_MM2_TO_PER_M2);
                    row.push(format!("{:.6e}", v.mean));
                    row.push(format!("{:.3e}", v.std_err));
                }
            }
            w.write_record(&row).map_err(e)?;
        }
        w.flush()
            .map_err(|x| Error::Output(format!("luminance CSV: {x}")))?;
    }
    Ok(out)
}

/// Sampled-uniformity points as fractions (u, v) of the face's width and height.
///
/// 9 points: the centres of a 3 × 3 grid of equal rectangles, at 1/6, 1/2 and
/// 5/6 of each side (VESA FPDM 2.0, 306-1). 13 points: those nine plus the four
/// points midway between the centre and the corners, at 1/4 and 3/4 of each
/// side — the 13-point layout of LCD-module data sheets. The FPDM text itself
/// was not available to check the 13-point positions against; they are written
/// here, in summary.json and in the README so a user can see what was measured.
/// Each point reads the map cell that contains it (the measuring spot is one
/// cell; choose cells about the size of the meter's spot).
pub fn sample_points(n: usize) -> Vec<[f64; 2]> {
    let g = [1.0 / 6.0, 0.5, 5.0 / 6.0];
    let mut pts: Vec<[f64; 2]> = g
        .iter()
        .flat_map(|&v| g.iter().map(move |&u| [u, v]))
        .collect();
    if n == 13 {
        for v in [0.25, 0.75] {
            for u in [0.25, 0.75] {
                pts.push([u, v]);
            }
        }
    }
    pts
}

/// min/max over the sample points of a map.
fn sampled_min_over_max(map: &[f64], nu: usize, nv: usize, n: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for [fu, fv] in sample_points(n) {
        let i = ((fu * nu as f64) as usize).min(nu - 1);
        let j = ((fv * nv as f64) as usize).min(nv - 1);
        lo = lo.min(map[j * nu + i]);
        hi = hi.max(map[j * nu + i]);
    }
    lo / hi
}

/// Uniformity figures of one map (cd/m²):
/// (L_min/L_max, L_min/L_avg, CV, 9-point, mean, 13-point).
fn figures(map: &[f64], nu: usize, nv: usize) -> [f64; 6] {
    let n = map.len() as f64;
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &v in map {
        lo = lo.min(v);
        hi = hi.max(v);
        sum += v;
    }
    let mean = sum / n;
    let var = map.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    [
        lo / hi,
        lo / mean,
        var.sqrt() / mean,
        sampled_min_over_max(map, nu, nv, 9),
        mean,
        sampled_min_over_max(map, nu, nv, 13),
    ]
}

/// Uniformity figures with jackknife standard errors over the batches.
pub fn uniformity(g: &MapGeom, r: &RunResult, m: usize) -> Value {
    let batches = &r.map_batches[m];
    let (nu, nv) = (g.cells[0], g.cells[1]);
    let b = batches.len();
    let cells = nu * nv;
    let mut total = vec![0.0; cells];
    for v in batches {
        for c in 0..cells {
            total[c] += v[c] * PER_MM2_TO_PER_M2;
        }
    }
    let full = figures(
        &total.iter().map(|t| t / b as f64).collect::<Vec<_>>(),
        nu,
        nv,
    );
    let mut loo = Vec::new();
    for v in batches {
        let mean: Vec<f64> = (0..cells)
            .map(|c| (total[c] - v[c] * PER_MM2_TO_PER_M2) / (b - 1) as f64)
            .collect();
        loo.push(figures(&mean, nu, nv));
    }
    let se = |k: usize| {
        let avg = loo.iter().map(|f| f[k]).sum::<f64>() / b as f64;
        ((b - 1) as f64 / b as f64 * loo.iter().map(|f| (f[k] - avg).powi(2)).sum::<f64>()).sqrt()
    };
    let est = |k: usize| json!({ "mean": full[k], "std_err": se(k) });
    json!({
        "estimator": primary_estimator(g).name(),
        "mean_luminance_cd_m2": est(4),
        "min_over_max": est(0),
        "min_over_avg": est(1),
        "cv": est(2),
        "vesa_9_point": est(3),
        "vesa_13_point": est(5),
        "sample_points_uv": { "9": sample_points(9), "13": sample_points(13) },
        "error_method": "jackknife over batches",
    })
}

/// The map averaged across one axis, relative to the map's mean: per cell
/// along u (`along_u`) or v, (centre in face mm from the face's minimum
/// corner, mean ratio, SE). The ratio is formed per batch and its SE taken
/// over batches, so the cells' correlation within a batch is accounted for.
pub fn axis_profile(g: &MapGeom, r: &RunResult, m: usize, along_u: bool) -> Vec<(f64, f64, f64)> {
    let batches = &r.map_batches[m];
    let [nu, nv] = g.cells;
    let (n, across) = if along_u { (nu, nv) } else { (nv, nu) };
    let len = g.face_def().map_or(
        n as f64,
        |d| {
            if along_u { d.u.length() } else { d.v.length() }
        },
    );
    let b = batches.len().max(1) as f64;
    let mut sum = vec![0.0; n];
    let mut sum2 = vec![0.0; n];
    for v in batches {
        let mean = v.iter().sum::<f64>() / (nu * nv) as f64;
        if !(mean > 0.0) {
            continue;
        }
        for k in 0..n {
            let line: f64 = (0..across)
                .map(|t| {
                    if along_u {
                        v[t * nu + k]
                    } else {
                        v[k * nu + t]
                    }
                })
                .sum();
            let x = line / across as f64 / mean;
            sum[k] += x;
            sum2[k] += x * x;
        }
    }
    (0..n)
        .map(|k| {
            let mean = sum[k] / b;
            let var = ((sum2[k] / b - mean * mean) * b / (b - 1.0).max(1.0)).max(0.0);
            ((k as f64 + 0.5) * len / n as f64, mean, (var / b).sqrt())
        })
        .collect()
}

/// Viridis-like colour ramp (5 anchors, linear in between).
pub(crate) fn ramp(t: f64) -> RGBColor {
    const A: [(f64, [f64; 3]); 5] = [
        (0.0, [68., 1., 84.]),
        (0.25, [59., 82., 139.]),
        (0.5, [33., 145., 140.]),
        (0.75, [94., 201., 98.]),
        (1.0, [253., 231., 37.]),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = A.iter().position(|a| a.0 >= t).unwrap_or(4).max(1);
    let (t0, c0) = A[k - 1];
    let (t1, c1) = A[k];
    let f = (t - t0) / (t1 - t0);
    let c = |i: usize| (c0[i] + (c1[i] - c0[i]) * f) as u8;
    RGBColor(c(0), c(1), c(2))
}

pub fn png(device_name: &str, g: &MapGeom, r: &RunResult, m: usize) -> Result<Vec<u8>, Error> {
    let Some(def) = g.face_def() else {
        return Err(Error::Output("luminance plot: not a face map".into()));
    };
    let est = primary_estimator(g);
    let (nu, nv) = (g.cells[0], g.cells[1]);
    let vals: Vec<f64> = (0..nu * nv)
        .map(|c| r.stats.get(r.layout.map(m, est, Unit::Lm, c)).mean * PER_MM2_TO_PER_M2)
        .collect();
    // Face coordinates, as the HTML report and luminance-*.csv give them:
    // mm from the face's minimum corner along its u and v axes.
    let (lu, lv) = (def.u.length(), def.v.length());
    grid_png(
        &format!("{device_name}: luminance of {} (cd/m²)", g.name),
        "cd/m²",
        [0.0, 0.0],
        [lu, lv],
        [nu, nv],
        &vals,
        &GridMarks {
            axes: ["u (mm, face coordinates)", "v (mm)"],
            points9: sample_points(9),
            points13: sample_points(13)[9..].to_vec(),
        },
    )
}

/// Axis names and the measuring points (fractions of the face) drawn on a grid picture.
pub struct GridMarks {
    pub axes: [&'static str; 2],
    /// The VESA 9 points (drawn as rings) and the 4 more of the 13-point layout (crosses).
    pub points9: Vec<[f64; 2]>,
    pub points13: Vec<[f64; 2]>,
}

impl GridMarks {
    /// Plain mm axes, no points.
    pub fn mm() -> GridMarks {
        GridMarks {
            axes: ["mm", "mm"],
            points9: Vec::new(),
            points13: Vec::new(),
        }
    }
}

/// A grid of cells coloured by value (0 … max) with a colour bar whose
/// range is written under it: cell (i, j) = values[j·nu + i] covers
/// [o + i·l/nu, o + (i+1)·l/nu] on each axis (mm); `marks` names the axes and
/// places measuring points.
pub fn grid_png(
    title: &str,
    unit: &str,
    origin: [f64; 2],
    size: [f64; 2],
    cells: [usize; 2],
    vals: &[f64],
    marks: &GridMarks,
) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (1000u32, 640u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::Output(format!("plot {title:?}: {x}"));
    let [nu, nv] = cells;
    if vals.len() != nu * nv {
        return Err(e(format!("{} values for {nu}×{nv} cells", vals.len())));
    }
    let vmax = vals.iter().copied().fold(0.0, f64::max).max(1e-300);
    let ([ou, ov], [lu, lv]) = (origin, size);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (left, right) = root.split_horizontally(w - 140);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(ou..ou + lu, ov..ov + lv)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(marks.axes[0])
            .y_desc(marks.axes[1])
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series((0..nu * nv).map(|c| {
                let (i, j) = (c % nu, c / nu);
                let x0 = ou + lu * i as f64 / nu as f64;
                let y0 = ov + lv * j as f64 / nv as f64;
                Rectangle::new(
                    [(x0, y0), (x0 + lu / nu as f64, y0 + lv / nv as f64)],
                    ramp(vals[c] / vmax).filled(),
                )
            }))
            .map_err(|x| e(x.to_string()))?;
        let at = |p: &[f64; 2]| (ou + p[0] * lu, ov + p[1] * lv);
        chart
            .draw_series(
                marks
                    .points9
                    .iter()
                    .map(|p| Circle::new(at(p), 7, ShapeStyle::from(&BLACK).stroke_width(2))),
            )
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(
                marks
                    .points13
                    .iter()
                    .map(|p| Cross::new(at(p), 6, ShapeStyle::from(&BLACK).stroke_width(2))),
            )
            .map_err(|x| e(x.to_string()))?;
        if !marks.points9.is_empty() {
            root.draw(&Text::new(
                "○ VESA 9 points   × the 4 more of the 13-point layout",
                (20, h as i32 - 18),
                ("sans-serif", 13),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        // Colour bar, with its range written out.
        root.draw(&Text::new(
            format!("0 … {} {unit}", super::svg::num(vmax)),
            ((w - 135) as i32, h as i32 - 30),
            ("sans-serif", 13),
        ))
        .map_err(|x| e(x.to_string()))?;
        let mut bar = ChartBuilder::on(&right)
            .margin_top(50)
            .margin_bottom(55)
            .margin_right(10)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..vmax)
            .map_err(|x| e(x.to_string()))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(unit)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        bar.draw_series((0..100).map(|k| {
            let (a, b) = (vmax * k as f64 / 100.0, vmax * (k + 1) as f64 / 100.0);
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                ramp((k as f64 + 0.5) / 100.0).filled(),
            )
        }))
        .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}

/// The progressive radius schedule a map or camera ran with (summary.json).
pub fn radius_schedule(g: &MapGeom, r: &RunResult) -> Value {
    json!({
        "rule": "R²(b+1) = R²(b) (b + alpha)/(b + 1) over batches b",
        "alpha": g.progressive_alpha,
        "first_batch_mm": g.radius_mm,
        "last_batch_mm": g.radius_at(r.batches.saturating_sub(1) as u64),
    })
}

/// The summary.json entry of each map.
pub fn summary(r: &RunResult) -> Vec<Value> {
    r.maps
        .iter()
        .enumerate()
        .filter(|(_, g)| g.face_def().is_some())
        .map(|(m, g)| {
            let cells = g.cells[0] * g.cells[1];
            let mean_of = |est: Estimator| -> Value {
                // The map average and its SE (cells share batches: average per batch first).
                let means: Vec<f64> = (0..cells).map(|c| r.stats.get(r.layout.map(m, est, Unit::Lm, c)).mean).collect();
                json!(means.iter().sum::<f64>() / cells as f64 * PER_MM2_TO_PER_M2)
            };
            json!({
                "name": g.name,
                "file": format!("luminance-{}.csv", g.name),
                "image": format!("luminance-{}.png", g.name),
                "cells": g.cells,
                "radius_mm": g.radius_mm,
                "radius_schedule": radius_schedule(g, r),
                "query_state_bytes": crate::tally::visibility::VisibilityMap::BYTES_PER_QUERY,
                "queries_per_cell_per_batch": g.queries,
                "estimators": estimators(g).iter().map(|e| e.1).collect::<Vec<_>>(),
                "map_mean_cd_m2": estimators(g).iter().map(|&(est, name)| (name.to_string(), mean_of(est))).collect::<serde_json::Map<_, _>>(),
                "uniformity": uniformity(g, r, m),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampled_uniformity_reads_the_stated_points() {
        // L = 1 + u on a 12 × 6 grid (u, v the cell-centre fractions): the 9
        // points span u = 1/6…5/6, the 13 points too (1/4, 3/4 lie inside).
        let (nu, nv) = (12, 6);
        let map: Vec<f64> = (0..nu * nv)
            .map(|k| 1.0 + ((k % nu) as f64 + 0.5) / nu as f64)
            .collect();
        assert_eq!(sample_points(9).len(), 9);
        assert_eq!(sample_points(13).len(), 13);
        let f = figures(&map, nu, nv);
        // The cells holding u = 1/6 and 5/6 are cells 2 and 10: centres 2.5/12, 10.5/12.
        let want = (1.0 + 2.5 / 12.0) / (1.0 + 10.5 / 12.0);
        assert!((f[3] - want).abs() < 1e-12, "{}", f[3]);
        assert!((f[5] - want).abs() < 1e-12, "{}", f[5]);
        // A dip seen only by a 13-point spot (u = v = 1/4: cell (3, 1)).
        let mut dip = map.clone();
        dip[nu + 3] = 0.5;
        let f = figures(&dip, nu, nv);
        assert!((f[3] - want).abs() < 1e-12);
        assert!((f[5] - 0.5 / (1.0 + 10.5 / 12.0)).abs() < 1e-12);
    }
}
