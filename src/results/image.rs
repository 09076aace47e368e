//! A camera's image from its tallies: per pixel linear sRGB (Rec. 709
//! primaries, D65) in cd/m² scale from CIE X, Y, Z, the luminance and its
//! standard error, and the tone map's exposure (99.5th-percentile luminance to 1).

use crate::run::RunResult;
use crate::tally::Unit;
use crate::tally::map::MapGeom;

use super::uniformity::PER_MM2_TO_PER_M2;

pub struct Image {
    pub width: usize,
    pub height: usize,
    /// Linear sRGB in cd/m² scale, row 0 at the top.
    pub rgb: Vec<[f32; 3]>,
    /// Luminance cd/m² and its standard error per pixel.
    pub luminance: Vec<f64>,
    pub luminance_se: Vec<f64>,
    pub exposure: f64,
}

/// XYZ → linear sRGB (IEC 61966-2-1, D65).
fn xyz_to_rgb(x: f64, y: f64, z: f64) -> [f64; 3] {
    [
        3.2406 * x - 1.5372 * y - 0.4986 * z,
        -0.9689 * x + 1.8758 * y + 0.0415 * z,
        0.0557 * x - 0.2040 * y + 1.0570 * z,
    ]
}

impl Image {
    /// The image of camera `m` (its primary estimator).
    pub fn from_run(g: &MapGeom, r: &RunResult, m: usize) -> Image {
        let [w, h] = g.cells;
        let est = g.estimators.primary();
        let k = PER_MM2_TO_PER_M2;
        let get = |u: Unit, c: usize| r.stats.get(r.layout.map(m, est, u, c));
        let mut rgb = Vec::with_capacity(w * h);
        let mut lum = Vec::with_capacity(w * h);
        let mut lum_se = Vec::with_capacity(w * h);
        for c in 0..w * h {
            let (x, y, z) = (
                get(Unit::X, c).mean * k,
                get(Unit::Lm, c),
                get(Unit::Z, c).mean * k,
            );
            let v = xyz_to_rgb(x, y.mean * k, z);
            rgb.push([v[0] as f32, v[1] as f32, v[2] as f32]);
            lum.push(y.mean * k);
            lum_se.push(y.std_err * k);
        }
        let mut sorted: Vec<f64> = lum.iter().copied().filter(|v| v.is_finite()).collect();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let p = sorted
            .get(((sorted.len() as f64 * 0.995) as usize).min(sorted.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0);
        Image {
            width: w,
            height: h,
            rgb,
            luminance: lum,
            luminance_se: lum_se,
            exposure: if p > 0.0 { 1.0 / p } else { 1.0 },
        }
    }

    /// Mean luminance over the pixels, cd/m².
    pub fn mean_luminance(&self) -> f64 {
        self.luminance.iter().sum::<f64>() / self.luminance.len() as f64
    }

    /// Mean over the pixels of SE/L (dark pixels count as 0).
    pub fn mean_relative_std_err(&self) -> f64 {
        let n = self.luminance.len() as f64;
        self.luminance
            .iter()
            .zip(&self.luminance_se)
            .filter(|(l, _)| **l > 0.0)
            .map(|(l, s)| s / l)
            .sum::<f64>()
            / n
    }
}
