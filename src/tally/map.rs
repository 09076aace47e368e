//! An observer that needs query points — a face's luminance map or a camera —
//! resolved for the passes: grid, kernel schedule, which estimators run, and
//! the estimator blocks of its tally (tally/layout.rs `map`).

use crate::device::{CameraDef, LuminanceMapDef};
use crate::tally::estimator::{Estimator, EstimatorSet};

/// A luminance map or camera as the passes see it, estimators resolved (by
/// the plan, `plan::map_geometry`).
#[derive(Clone, Debug)]
pub struct MapGeom {
    pub view: View,
    pub name: String,
    /// Cells (a face map) or pixels (a camera), first count fastest.
    pub cells: [usize; 2],
    /// Radius of the first batch; later batches shrink it (`radius_at`).
    pub radius_mm: f64,
    /// Progressive radius schedule R²_{b+1} = R²_b (b + α)/(b + 1) (1: fixed).
    pub progressive_alpha: f64,
    /// Backward rays per cell per batch.
    pub queries: u32,
    pub surface_depth: u32,
    /// Region the backward rays start in (the camera's; a face map's outside).
    pub start_region: u32,
    /// Global id of the map's face (u32::MAX for a camera).
    pub face: u32,
    /// The estimators it runs (the plan's rule).
    pub estimators: EstimatorSet,
    /// Area of one cell, mm² (0 for a camera).
    pub cell_area: f64,
}

/// What a map looks at.
#[derive(Clone, Debug)]
pub enum View {
    Face(LuminanceMapDef),
    Camera(CameraDef),
}

impl MapGeom {
    /// Query radius of batch b (progressive photon mapping, Hachisuka &
    /// Jensen 2009: R²_{b+1} = R²_b (b + α)/(b + 1)). Batches are independent
    /// estimates with a shrinking kernel, so the mean's smoothing bias fades
    /// as batches are added; R depends only on b (reproducible).
    pub fn radius_at(&self, batch: u64) -> f64 {
        let mut r2 = self.radius_mm * self.radius_mm;
        for k in 0..batch {
            r2 *= (k as f64 + self.progressive_alpha) / (k as f64 + 1.0);
        }
        r2.sqrt()
    }

    pub fn face_def(&self) -> Option<&LuminanceMapDef> {
        match &self.view {
            View::Face(d) => Some(d),
            View::Camera(_) => None,
        }
    }
}

/// The estimator whose map the uniformity figures use (`EstimatorSet::primary`).
pub fn primary_estimator(g: &MapGeom) -> Estimator {
    g.estimators.primary()
}
