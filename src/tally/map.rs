//! An observer that needs query points — a face's luminance map or a camera —
//! resolved for the passes: grid, kernel schedule, which estimators run, and
//! the estimator blocks of its tally (tally/layout.rs `map`).

use glam::DVec3;

use crate::tally::estimator::EstimatorSet;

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
    Face(FaceGrid),
    Camera(Pinhole),
}

/// A face map's grid: the face's minimum corner, its axes u and v scaled to
/// the full extent (mm), the outward normal, and the direction it is seen from.
#[derive(Clone, Debug)]
pub struct FaceGrid {
    pub body: usize,
    /// The face within its body (box face 0..6, 0 for a mesh).
    pub local: usize,
    pub origin: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub normal: DVec3,
    pub view: DVec3,
}

/// A pinhole camera: pixel (i, j) (j = 0 at the top) looks along forward +
/// (2(i+½)/w − 1)·tan(fov/2)·aspect·right + (1 − 2(j+½)/h)·tan(fov/2)·up.
#[derive(Clone, Debug)]
pub struct Pinhole {
    pub position: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub tan_half_fov: f64,
    pub resolution: [usize; 2],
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

    /// The face grid of a face map (None for a camera).
    pub fn face_grid(&self) -> Option<&FaceGrid> {
        match &self.view {
            View::Face(d) => Some(d),
            View::Camera(_) => None,
        }
    }
}
