//! Illuminance maps in summary.json (tally/illuminance.rs): the mean
//! illuminance and irradiance over the rectangle, the flux arriving on it,
//! and the uniformity figures of its cells (as a luminance map's: jackknife
//! over batches, and bias-corrected beside).

use serde::{Deserialize, Serialize};

use super::uniformity::{BiasCorrected, PER_MM2_TO_PER_M2, figures_with_errors};
use crate::run::RunResult;
use crate::sampling::Rng;
use crate::tally::resample::over_batches;
use crate::tally::{Estimate, Unit};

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
    use super::files::{Output, file_name};
    (
        file_name(Output::Illuminance, name, "csv"),
        file_name(Output::Illuminance, name, "png"),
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

/// An illuminance map's cells, computed once from the tallies: each cell's
/// centre and its irradiance (W/m²) and illuminance (lx), ± SE.
/// illuminance-*.csv and its picture format it.
#[derive(Clone, Debug)]
pub struct IlluminanceTable {
    pub name: String,
    pub normal: glam::DVec3,
    pub cell_area_mm2: f64,
    pub size_mm: [f64; 2],
    pub cells: [usize; 2],
    pub batches: u32,
    /// Cell centres in world mm, cell c = j·nu + i.
    pub centres: Vec<glam::DVec3>,
    pub irradiance_w_m2: Vec<Estimate>,
    pub illuminance_lx: Vec<Estimate>,
}

impl IlluminanceTable {
    /// Illuminance map k of run `r`.
    pub fn of(r: &RunResult, k: usize) -> IlluminanceTable {
        let t = &r.illuminance[k];
        let a = t.cell_area();
        let [nu, nv] = t.cells;
        let centres = (0..nu * nv)
            .map(|c| {
                let (i, j) = (c % nu, c / nu);
                t.origin
                    + (i as f64 + 0.5) / nu as f64 * t.size[0] * t.u_hat
                    + (j as f64 + 0.5) / nv as f64 * t.size[1] * t.v_hat
            })
            .collect();
        let per_cell = |u: Unit| -> Vec<Estimate> {
            (0..nu * nv)
                .map(|c| {
                    let s = r.stats.get(r.layout.illuminance(k, u, c));
                    Estimate {
                        mean: lux(s.mean, a),
                        std_err: lux(s.std_err, a),
                    }
                })
                .collect()
        };
        IlluminanceTable {
            name: t.name.clone(),
            normal: t.normal,
            cell_area_mm2: a,
            size_mm: t.size,
            cells: t.cells,
            batches: r.batches,
            centres,
            irradiance_w_m2: per_cell(Unit::W),
            illuminance_lx: per_cell(Unit::Lm),
        }
    }
}
