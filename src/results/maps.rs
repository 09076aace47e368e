//! What summary.json says of each luminance map and camera: files, grid,
//! kernel schedule, estimators, map means and the uniformity figures.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::colour::{MapColour, map_colour};
use super::files::{Output, file_name};
use super::image::Image;
use super::uniformity::{PER_MM2_TO_PER_M2, Uniformity, uniformity};
use crate::run::RunResult;
use crate::tally::map::{Kernel, MapGeom, View};
use crate::tally::visibility::VisibilityMap;
use crate::tally::{Estimator, Unit};

/// The progressive radius schedule a map or camera ran with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RadiusSchedule {
    pub rule: String,
    pub alpha: f64,
    /// The point–point kernel (a sphere's volume, R³).
    pub volume_kernel: KernelRadii,
    /// The ray, point–beam and surface kernels (an area, R²).
    pub area_kernel: KernelRadii,
}

/// One kernel's radius in the first and the last batch a run holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KernelRadii {
    pub first_batch_mm: f64,
    pub last_batch_mm: f64,
}

impl RadiusSchedule {
    /// The radii of the first and last batch this run holds (a
    /// `--batches a..b` part: batches a and b − 1).
    pub fn of(g: &MapGeom, r: &RunResult) -> RadiusSchedule {
        let first = r.first_batch as u64;
        let last = first + r.batches.saturating_sub(1) as u64;
        let kernel = |k: Kernel| KernelRadii {
            first_batch_mm: g.radius_at(first, k),
            last_batch_mm: g.radius_at(last, k),
        };
        RadiusSchedule {
            rule: "R^d(b+1) = R^d(b) (b + alpha)/(b + 1) over batches b: d = 3 for the \
                   volume kernel (point), 2 for the area kernels (ray, beam, surface)"
                .into(),
            alpha: g.progressive_alpha,
            volume_kernel: kernel(Kernel::Volume),
            area_kernel: kernel(Kernel::Area),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapSummary {
    pub name: String,
    /// Its per-cell CSV and its PNG.
    pub file: String,
    pub image: String,
    pub cells: [usize; 2],
    pub radius_mm: f64,
    pub radius_schedule: RadiusSchedule,
    pub query_state_bytes: usize,
    pub queries_per_cell_per_batch: u32,
    pub estimators: Vec<Estimator>,
    /// Map average per estimator that ran, cd/m².
    pub map_mean_cd_m2: BTreeMap<Estimator, f64>,
    /// What each estimator's error bar holds and what it leaves out.
    pub error_bars: BTreeMap<Estimator, String>,
    pub uniformity: Uniformity,
    /// Colour of the cells and its uniformity (absent in files written
    /// before it was added).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub colour: Option<MapColour>,
}

/// What the standard error of estimator `e` covers on map or camera `g`:
/// the spread of the batch means always; the bias each method has, or not.
pub fn error_bar(g: &MapGeom, e: Estimator) -> String {
    let batches = "standard error of the mean of independent batches";
    match e {
        Estimator::Point | Estimator::Beam => format!(
            "{batches}; the kernel's smoothing bias (∝ R², largest where the luminance curves, \
             e.g. beside a bright edge) is not in it: it fades as the radius shrinks \
             (progressive, alpha {}; radius_schedule), and the column estimator, where it \
             runs, has none",
            g.progressive_alpha
        ),
        Estimator::Forward => format!(
            "{batches}; the average over the {}° cone about the view is not in it (a bias \
             where the luminance turns with angle)",
            g.estimators.forward.map_or(0.0, |c| c.half_angle_deg)
        ),
        Estimator::Ray => format!(
            "{batches}; smoothing across the view only (a disc of radius R about each \
             photon, perpendicular to the ray, cut to its box: no bias along the view, \
             none from the box's faces); the transverse smoothing bias (∝ R²/8 times the \
             luminance's curvature across the face, largest beside a bright edge) is not \
             in it and fades as the radius shrinks (progressive, alpha {}; radius_schedule)",
            g.progressive_alpha
        ),
        Estimator::Column => format!(
            "{batches}; kernel-free: unbiased for the cell average (specular chains followed \
             until their weight is below 1e-7 of its start)"
        ),
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraSummary {
    pub name: String,
    pub image: String,
    pub hdr: String,
    pub resolution: [usize; 2],
    pub position: [f64; 3],
    pub radius_mm: f64,
    pub radius_schedule: RadiusSchedule,
    pub estimators: Vec<Estimator>,
    /// What each estimator's error bar holds and what it leaves out.
    pub error_bars: BTreeMap<Estimator, String>,
    pub mean_luminance_cd_m2: f64,
    #[serde(deserialize_with = "crate::stats::nan_if_null")]
    pub mean_relative_std_err: f64,
    pub tone_map: String,
}

/// The file names of a face map's outputs.
pub fn map_files(g: &MapGeom) -> (String, String) {
    (
        file_name(Output::Luminance, &g.name, "csv"),
        file_name(Output::Luminance, &g.name, "png"),
    )
}

/// The entry of each face map.
pub fn map_summaries(r: &RunResult) -> Vec<MapSummary> {
    r.maps
        .iter()
        .enumerate()
        .filter(|(_, g)| g.face_grid().is_some())
        .map(|(m, g)| {
            let cells = g.cells[0] * g.cells[1];
            // The map average of one estimator.
            let mean_of = |est: Estimator| -> f64 {
                let means: Vec<f64> = (0..cells)
                    .map(|c| r.stats.get(r.layout.map(m, est, Unit::Lm, c)).mean)
                    .collect();
                means.iter().sum::<f64>() / cells as f64 * PER_MM2_TO_PER_M2
            };
            let (file, image) = map_files(g);
            MapSummary {
                name: g.name.clone(),
                file,
                image,
                cells: g.cells,
                radius_mm: g.radius_mm,
                radius_schedule: RadiusSchedule::of(g, r),
                query_state_bytes: VisibilityMap::BYTES_PER_QUERY,
                queries_per_cell_per_batch: g.queries,
                estimators: g.estimators.running().collect(),
                map_mean_cd_m2: g.estimators.running().map(|e| (e, mean_of(e))).collect(),
                error_bars: g
                    .estimators
                    .running()
                    .map(|e| (e, error_bar(g, e)))
                    .collect(),
                uniformity: uniformity(g, r, m),
                colour: r.plan.gives_colour().then(|| map_colour(g, r, m)),
            }
        })
        .collect()
}

/// The entry of each camera, from its image (`images[m]` for camera m).
pub fn camera_summaries(r: &RunResult, images: &[Option<&Image>]) -> Vec<CameraSummary> {
    r.maps
        .iter()
        .enumerate()
        .filter_map(|(m, g)| {
            let View::Camera(cam) = &g.view else { return None };
            let img = images[m]?;
            Some(CameraSummary {
                name: g.name.clone(),
                image: file_name(Output::Camera, &g.name, "png"),
                hdr: file_name(Output::Camera, &g.name, "exr"),
                resolution: cam.resolution,
                position: cam.position.to_array(),
                radius_mm: g.radius_mm,
                radius_schedule: RadiusSchedule::of(g, r),
                estimators: g.estimators.running().collect(),
                error_bars: g.estimators.running().map(|e| (e, error_bar(g, e))).collect(),
                mean_luminance_cd_m2: img.mean_luminance(),
                mean_relative_std_err: img.mean_relative_std_err(),
                tone_map: "linear exposure: 99.5th-percentile luminance to 1, clipped, sRGB transfer function".into(),
            })
        })
        .collect()
}
