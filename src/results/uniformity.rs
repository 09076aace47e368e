//! The uniformity figures a backlight engineer quotes, from a map's batches:
//! L_min/L_max, L_min/L_avg, CV and the 9- and 13-point sampled uniformity,
//! each with a jackknife standard error over batches; and axis profiles.

use serde::{Deserialize, Serialize};

use crate::run::RunResult;
use crate::tally::map::MapGeom;
use crate::tally::{Estimate, Estimator};

/// W/(mm² sr) → W/(m² sr); lm/(mm² sr) → cd/m².
pub const PER_MM2_TO_PER_M2: f64 = 1e6;

/// A map's uniformity figures (summary.json `luminance_maps[].uniformity`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Uniformity {
    /// The estimator whose map the figures are of.
    pub estimator: Estimator,
    pub mean_luminance_cd_m2: Estimate,
    pub min_over_max: Estimate,
    pub min_over_avg: Estimate,
    pub cv: Estimate,
    pub vesa_9_point: Estimate,
    pub vesa_13_point: Estimate,
    pub sample_points_uv: SamplePoints,
    pub error_method: String,
}

impl Uniformity {
    /// The figures under their summary.json names, in report order.
    pub fn named(&self) -> [(&'static str, Estimate); 6] {
        [
            ("mean_luminance_cd_m2", self.mean_luminance_cd_m2),
            ("min_over_max", self.min_over_max),
            ("min_over_avg", self.min_over_avg),
            ("cv", self.cv),
            ("vesa_9_point", self.vesa_9_point),
            ("vesa_13_point", self.vesa_13_point),
        ]
    }
}

/// The sampled-uniformity points as (u, v) fractions of the face.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SamplePoints {
    #[serde(rename = "9")]
    pub nine: Vec<[f64; 2]>,
    #[serde(rename = "13")]
    pub thirteen: Vec<[f64; 2]>,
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

/// The figures of one map (cd/m²).
struct Figures {
    min_over_max: f64,
    min_over_avg: f64,
    cv: f64,
    vesa_9: f64,
    mean: f64,
    vesa_13: f64,
}

fn figures(map: &[f64], nu: usize, nv: usize) -> Figures {
    let n = map.len() as f64;
    let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
    for &v in map {
        lo = lo.min(v);
        hi = hi.max(v);
        sum += v;
    }
    let mean = sum / n;
    let var = map.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Figures {
        min_over_max: lo / hi,
        min_over_avg: lo / mean,
        cv: var.sqrt() / mean,
        vesa_9: sampled_min_over_max(map, nu, nv, 9),
        mean,
        vesa_13: sampled_min_over_max(map, nu, nv, 13),
    }
}

/// Uniformity figures of map `m` with jackknife standard errors over the batches.
pub fn uniformity(g: &MapGeom, r: &RunResult, m: usize) -> Uniformity {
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
    // The jackknife over leave-one-batch-out maps.
    let est = |f: fn(&Figures) -> f64| {
        let avg = loo.iter().map(f).sum::<f64>() / b as f64;
        let se = ((b - 1) as f64 / b as f64
            * loo.iter().map(|x| (f(x) - avg).powi(2)).sum::<f64>())
        .sqrt();
        Estimate {
            mean: f(&full),
            std_err: se,
        }
    };
    Uniformity {
        estimator: g.estimators.primary(),
        mean_luminance_cd_m2: est(|f| f.mean),
        min_over_max: est(|f| f.min_over_max),
        min_over_avg: est(|f| f.min_over_avg),
        cv: est(|f| f.cv),
        vesa_9_point: est(|f| f.vesa_9),
        vesa_13_point: est(|f| f.vesa_13),
        sample_points_uv: SamplePoints {
            nine: sample_points(9),
            thirteen: sample_points(13),
        },
        error_method: "jackknife over batches".into(),
    }
}

/// The map averaged across one axis, relative to the map's mean: per cell
/// along u (`along_u`) or v, (centre in face mm from the face's minimum
/// corner, mean ratio, SE). The ratio is formed per batch and its SE taken
/// over batches, so the cells' correlation within a batch is accounted for.
pub fn axis_profile(g: &MapGeom, r: &RunResult, m: usize, along_u: bool) -> Vec<(f64, f64, f64)> {
    let batches = &r.map_batches[m];
    let [nu, nv] = g.cells;
    let (n, across) = if along_u { (nu, nv) } else { (nv, nu) };
    let len = g.face_grid().map_or(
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
        assert!((f.vesa_9 - want).abs() < 1e-12, "{}", f.vesa_9);
        assert!((f.vesa_13 - want).abs() < 1e-12, "{}", f.vesa_13);
        // A dip seen only by a 13-point spot (u = v = 1/4: cell (3, 1)).
        let mut dip = map.clone();
        dip[nu + 3] = 0.5;
        let f = figures(&dip, nu, nv);
        assert!((f.vesa_9 - want).abs() < 1e-12);
        assert!((f.vesa_13 - 0.5 / (1.0 + 10.5 / 12.0)).abs() < 1e-12);
    }
}
