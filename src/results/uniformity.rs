//! The uniformity figures a backlight engineer quotes, from a map's batches:
//! L_min/L_max, L_min/L_avg, CV and the 9- and 13-point sampled uniformity,
//! each with a jackknife standard error over batches, and beside them the
//! same figures corrected for the bias that cell noise gives an extreme
//! (bootstrap over batches); and axis profiles.

use serde::{Deserialize, Serialize};

use crate::run::RunResult;
use crate::sampling::Rng;
pub use crate::stats::sample_points::{sample_cells, sample_points, sampled_min_over_max};
use crate::tally::map::MapGeom;
use crate::tally::resample::{BOOTSTRAP_RESAMPLES, EXTREME, over_batches};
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
    /// The figures less the bias their cells' noise gives them.
    pub bias_corrected: BiasCorrected,
}

/// Noise in the cells biases a figure picked from them: the minimum of noisy
/// cells reads low, the maximum high, CV high. The bootstrap over batches
/// measures that bias: resample the b batches with replacement B times and
/// form each resample's map and figure θ*. A resample carries the estimate's
/// noise on top of the estimate's own, so mean θ* − θ̂ is the bias of noise σ
/// added to a map already noisy by σ:
/// - an extreme (min/max, min/avg, the 9- and 13-point figures) has a bias
///   that grows with the noise, at most in proportion (∝ σ exactly when many
///   cells compete for the minimum; less when one cell is clearly lowest),
///   and the resample's noise is √2 σ, so bias ≈ (mean θ* − θ̂)/(√2 − 1);
/// - CV² is biased by the cells' variance, which adds: bias ≈ mean θ* − θ̂.
///
/// θ_c = θ̂ − bias. The correction is exact for a flat map and over-corrects
/// where few cells compete, by less than its own size, so the error bar adds
/// the correction to the bootstrap's SD in quadrature: SE_c = √(SD*² + bias²).
/// Measured on synthetic maps (10 × 6 cells, 20 batches, 10 % noise per
/// batch and cell, 100 runs each; the unit test below): on a flat map the
/// raw L_min/L_avg reads 0.053 low and its jackknife bar covers the truth at
/// 2 SE in 3 runs of 100, the corrected one 0.006 low, covered in 96; with
/// five cells 1 SE below the rest, raw −0.034 (72 covered), corrected +0.014
/// (98); with one clearly dim corner neither is biased (93 covered).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BiasCorrected {
    pub min_over_max: Estimate,
    pub min_over_avg: Estimate,
    pub cv: Estimate,
    pub vesa_9_point: Estimate,
    pub vesa_13_point: Estimate,
    pub method: String,
}

impl BiasCorrected {
    /// The figures under their summary.json names, in report order (the
    /// mean luminance, a linear figure, has no such bias).
    pub fn named(&self) -> [(&'static str, Estimate); 5] {
        [
            ("min_over_max", self.min_over_max),
            ("min_over_avg", self.min_over_avg),
            ("cv", self.cv),
            ("vesa_9_point", self.vesa_9_point),
            ("vesa_13_point", self.vesa_13_point),
        ]
    }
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

/// Uniformity figures of map `m` with jackknife standard errors over the
/// batches, and their bias-corrected values. The bootstrap draws from the
/// stream (seed, u64::MAX − m, 0): the same seed gives the same bits, and a
/// merged run the same as a single one.
pub fn uniformity(g: &MapGeom, r: &RunResult, m: usize) -> Uniformity {
    let mut rng = Rng::stream(r.seed, u64::MAX - m as u64, 0);
    let (raw, bias_corrected) =
        figures_with_errors(&r.map_batches[m], g.cells[0], g.cells[1], &mut rng);
    Uniformity {
        estimator: g.estimators.primary(),
        mean_luminance_cd_m2: raw[0],
        min_over_max: raw[1],
        min_over_avg: raw[2],
        cv: raw[3],
        vesa_9_point: raw[4],
        vesa_13_point: raw[5],
        sample_points_uv: SamplePoints {
            nine: sample_points(9),
            thirteen: sample_points(13),
        },
        error_method: "jackknife over batches".into(),
        bias_corrected,
    }
}

impl Figures {
    /// mean, min/max, min/avg, CV, 9-point, 13-point.
    fn all(&self) -> [f64; 6] {
        [
            self.mean,
            self.min_over_max,
            self.min_over_avg,
            self.cv,
            self.vesa_9,
            self.vesa_13,
        ]
    }
}

/// The six figures of the batches' mean map (each batch a map in lm/(mm² sr)
/// per cell, or lm/mm² for an illuminance map: ×1e6 to cd/m² or lx) with
/// jackknife SEs, and the five non-linear ones bias-corrected.
pub(crate) fn figures_with_errors(
    batches: &[Vec<f64>],
    nu: usize,
    nv: usize,
    rng: &mut Rng,
) -> ([Estimate; 6], BiasCorrected) {
    let cd_m2: Vec<Vec<f64>> = batches
        .iter()
        .map(|v| v.iter().map(|x| x * PER_MM2_TO_PER_M2).collect())
        .collect();
    let r = over_batches(&cd_m2, |map| figures(map, nu, nv).all().to_vec(), Some(rng));
    let raw: [Estimate; 6] = std::array::from_fn(|k| r.raw(k));
    let bc = BiasCorrected {
        min_over_max: r.corrected(1, EXTREME),
        min_over_avg: r.corrected(2, EXTREME),
        cv: r.corrected(3, 1.0),
        vesa_9_point: r.corrected(4, EXTREME),
        vesa_13_point: r.corrected(5, EXTREME),
        method: format!(
            "bootstrap over batches ({BOOTSTRAP_RESAMPLES} resamples): raw − bias, bias = \
             (mean of resamples − raw)/(√2 − 1) for the extremes, (mean − raw) for CV; \
             SE = √(SD of resamples² + bias²)"
        ),
    };
    (raw, bc)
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

    /// Batches of a map with true cell values `truth` (cd/m²) and relative
    /// noise `rel` per batch (Gaussian by Box–Muller), in lm/(mm² sr).
    fn noisy_batches(truth: &[f64], rel: f64, b: usize, rng: &mut Rng) -> Vec<Vec<f64>> {
        (0..b)
            .map(|_| {
                truth
                    .iter()
                    .map(|t| {
                        let z = (-2.0 * rng.uniform_open0().ln()).sqrt()
                            * (2.0 * std::f64::consts::PI * rng.uniform()).cos();
                        t * (1.0 + rel * z) / PER_MM2_TO_PER_M2
                    })
                    .collect()
            })
            .collect()
    }

    /// On maps whose true L_min/L_avg is known, the raw figure reads low,
    /// its jackknife bar missing the truth; the bias-corrected figure is
    /// closer and its bar covers the truth: on a flat map (the worst case,
    /// every cell competes for the minimum), on one with a few cells a little
    /// below the rest, and on one with a single dim corner.
    #[test]
    fn bias_corrected_extremes_cover_the_truth_where_the_raw_ones_miss() {
        let (nu, nv, b) = (10, 6, 20);
        let flat = vec![100.0; nu * nv];
        let mut few = flat.clone();
        few[..5].fill(97.8);
        let mut corner = flat.clone();
        corner[0] = 60.0;
        let mut rng = Rng::stream(3, 0, 0);
        for (truth, name) in [(&flat, "flat"), (&few, "few"), (&corner, "corner")] {
            let want = truth.iter().cloned().fold(f64::INFINITY, f64::min)
                / (truth.iter().sum::<f64>() / truth.len() as f64);
            let reps = 100;
            let (mut raw_err, mut c_err, mut raw_miss, mut c_miss) = (0.0, 0.0, 0, 0);
            for _ in 0..reps {
                let batches = noisy_batches(truth, 0.1, b, &mut rng);
                let (raw, bc) = figures_with_errors(&batches, nu, nv, &mut rng);
                let (r, c) = (raw[2], bc.min_over_avg);
                raw_err += (r.mean - want) / reps as f64;
                c_err += (c.mean - want) / reps as f64;
                raw_miss += usize::from((r.mean - want).abs() > 2.0 * r.std_err);
                c_miss += usize::from((c.mean - want).abs() > 2.0 * c.std_err);
            }
            eprintln!(
                "{name}: raw bias {raw_err:+.4} ({raw_miss}/{reps} outside 2 SE), \
                 corrected {c_err:+.4} ({c_miss}/{reps})"
            );
            assert!(c_miss <= reps / 8, "{name}: {c_miss}/{reps} outside 2 SE");
            if name != "corner" {
                assert!(c_err.abs() < 0.5 * raw_err.abs(), "{name}");
                assert!(
                    raw_miss > reps / 4,
                    "{name}: the raw figure misses: {raw_miss}"
                );
            }
        }
    }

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
