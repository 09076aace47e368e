//! Illuminance maps in summary.json (tally/illuminance.rs): the mean
//! illuminance and irradiance over the rectangle, the flux arriving on it,
//! and the uniformity figures of its cells (as a luminance map's: jackknife
//! over batches, and bias-corrected beside).

use serde::{Deserialize, Serialize};

use super::uniformity::{BiasCorrected, PER_MM2_TO_PER_M2, figures_with_errors};
use crate::run::RunResult;
use crate::sampling::Rng;
use crate::tally::Estimate;
use crate::tally::resample::over_batches;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IlluminanceSummary {
    pub name: String,
    /// "<body>.<face>" (light arriving from outside the body) or "rectangle"
    /// (light crossing it toward −normal).
    pub surface: String,
    pub normal: [f64; 3],
    pub size_mm: [f64; 2],
    pub cells: [usize; 2],
    pub csv: String,
    pub image: String,
    /// Over the whole rectangle: flux arriving / its area.
    pub mean_illuminance_lx: Estimate,
    pub mean_irradiance_w_m2: Estimate,
    pub flux_lm: Estimate,
    pub flux_w: Estimate,
    /// Of the cells' illuminance: min/max, min/avg, CV, 9- and 13-point.
    pub min_over_max: Estimate,
    pub min_over_avg: Estimate,
    pub cv: Estimate,
    pub vesa_9_point: Estimate,
    pub vesa_13_point: Estimate,
    pub bias_corrected: BiasCorrected,
    pub error_bar: String,
}

/// File names of illuminance map `name`'s outputs.
pub fn illuminance_files(name: &str) -> (String, String) {
    (
        format!("illuminance-{name}.csv"),
        format!("illuminance-{name}.png"),
    )
}

/// One summary per illuminance map.
pub fn illuminance_summaries(r: &RunResult) -> Vec<IlluminanceSummary> {
    r.illuminance
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let n = t.n_cells();
            let batches = &r.illuminance_batches[k];
            // The totals' SE from the batch sums (over_batches of a sum: the
            // batches' spread), not the cells' variances added: the cells of
            // one batch share rays (a ray may arrive twice).
            let totals = over_batches(
                batches,
                |v| vec![v[..n].iter().sum(), v[n..].iter().sum()],
                None,
            );
            let (flux_lm, flux_w) = (totals.raw(0), totals.raw(1));
            let area_m2 = t.size[0] * t.size[1] * 1e-6;
            let scale = |e: Estimate, k: f64| Estimate {
                mean: e.mean * k,
                std_err: e.std_err * k,
            };
            let mut rng = Rng::stream(r.seed, u64::MAX - 2048 - k as u64, 0);
            let per_cell_mm2: Vec<Vec<f64>> = batches
                .iter()
                .map(|b| b[..n].iter().map(|x| x / t.cell_area()).collect())
                .collect();
            let (raw, bias_corrected) =
                figures_with_errors(&per_cell_mm2, t.cells[0], t.cells[1], &mut rng);
            let (csv, image) = illuminance_files(&t.name);
            IlluminanceSummary {
                name: t.name.clone(),
                surface: t.surface.clone(),
                normal: t.normal.to_array(),
                size_mm: t.size,
                cells: t.cells,
                csv,
                image,
                mean_illuminance_lx: scale(flux_lm, 1.0 / area_m2),
                mean_irradiance_w_m2: scale(flux_w, 1.0 / area_m2),
                flux_lm,
                flux_w,
                min_over_max: raw[1],
                min_over_avg: raw[2],
                cv: raw[3],
                vesa_9_point: raw[4],
                vesa_13_point: raw[5],
                bias_corrected,
                error_bar: "standard error of the mean of independent batches; kernel-free \
                            (each arriving ray counted in the cell it arrives in): unbiased \
                            for the cell average"
                    .into(),
            }
        })
        .collect()
}

/// lx of a cell's mean flux (lm) over its area (mm²).
pub fn lux(flux_lm: f64, cell_area_mm2: f64) -> f64 {
    flux_lm / cell_area_mm2 * PER_MM2_TO_PER_M2
}
