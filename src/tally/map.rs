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
    /// Progressive schedule: each kernel's measure shrinks by (b + α)/(b + 1)
    /// from batch b to b + 1 (1: fixed radius).
    pub progressive_alpha: f64,
    /// Backward rays per cell per batch.
    pub queries: u32,
    /// Whether the device gave `queries` (else a target run's pilot may
    /// choose it, run/pilot.rs).
    pub queries_given: bool,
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

/// What a kernel's size is measured by: the volume of the query sphere
/// (point–point, eq. 3: a 3-D density) or an area (point–beam, eq. 4, whose
/// chord/V averages over the beam's 2-D cross-section; the surface
/// estimator's disc, eq. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    Volume,
    Area,
}

impl Kernel {
    /// The dimension d of the measure R^d.
    pub fn dim(self) -> u32 {
        match self {
            Kernel::Volume => 3,
            Kernel::Area => 2,
        }
    }
}

/// One batch's kernel radii, mm: the volume kernel's and the area kernels'.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radii {
    pub volume: f64,
    pub area: f64,
}

impl Radii {
    pub fn max(&self) -> f64 {
        self.volume.max(self.area)
    }
}

impl MapGeom {
    /// Query radius of batch b for a kernel of dimension d (progressive
    /// photon mapping, Hachisuka & Jensen 2009, eq. 6; in d dimensions as
    /// Knaus & Zwicker 2011, §4.3): R^d_{b+1} = R^d_b (b + α)/(b + 1), so
    /// R_b = R_0 (Π_{k<b} (k + α)/(k + 1))^{1/d}. Batch b's variance then
    /// grows as 1/R_b^d ∝ b^{1−α} and the mean of N batches converges (its
    /// variance ∝ N^{−α}) for every α in (0, 1], while the smoothing bias
    /// (∝ R²) fades for α < 1. The 2-D rule applied to a 3-D kernel let the
    /// variance grow as b^{3(1−α)/2}: divergent for α ≤ 1/3. R depends only
    /// on b (reproducible).
    pub fn radius_at(&self, batch: u64, kernel: Kernel) -> f64 {
        let mut f = 1.0;
        for k in 0..batch {
            f *= (k as f64 + self.progressive_alpha) / (k as f64 + 1.0);
        }
        self.radius_mm * f.powf(1.0 / kernel.dim() as f64)
    }

    /// Both kernels' radii in batch b.
    pub fn radii_at(&self, batch: u64) -> Radii {
        Radii {
            volume: self.radius_at(batch, Kernel::Volume),
            area: self.radius_at(batch, Kernel::Area),
        }
    }

    /// The face grid of a face map (None for a camera).
    pub fn face_grid(&self) -> Option<&FaceGrid> {
        match &self.view {
            View::Face(d) => Some(d),
            View::Camera(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tally::estimator::EstimatorSet;

    fn map(alpha: f64) -> MapGeom {
        MapGeom {
            view: View::Camera(Pinhole {
                position: DVec3::ZERO,
                forward: DVec3::Z,
                right: DVec3::X,
                up: DVec3::Y,
                tan_half_fov: 1.0,
                resolution: [1, 1],
            }),
            name: "m".into(),
            cells: [1, 1],
            radius_mm: 2.0,
            progressive_alpha: alpha,
            queries: 1,
            queries_given: true,
            surface_depth: 0,
            start_region: 0,
            face: u32::MAX,
            estimators: EstimatorSet {
                point: true,
                beam: true,
                ray: false,
                forward: None,
                column: None,
            },
            cell_area: 0.0,
        }
    }

    /// Variance of the mean of n batches relative to n batches at the first
    /// radius: (1/n) Σ_b (R_0/R_b)^d (batch b's variance ∝ 1/R_b^d).
    fn variance_factor(g: &MapGeom, n: u64, k: Kernel) -> f64 {
        let d = k.dim() as i32;
        (0..n)
            .map(|b| (g.radius_mm / g.radius_at(b, k)).powi(d))
            .sum::<f64>()
            / n as f64
    }

    /// Each kernel's own measure shrinks by (b + α)/(b + 1) per batch, and
    /// the mean of the batches converges for small α too: its variance,
    /// (1/n²) Σ_b 1/R_b^d, falls as batches are added. (The 2-D rule on the
    /// 3-D kernel made it grow for α ≤ 1/3.)
    #[test]
    fn each_kernel_shrinks_its_own_measure_and_the_mean_converges() {
        let g = map(0.7);
        for b in 0..30u64 {
            let f = (b as f64 + 0.7) / (b as f64 + 1.0);
            for k in [Kernel::Volume, Kernel::Area] {
                let d = k.dim() as i32;
                let ratio = (g.radius_at(b + 1, k) / g.radius_at(b, k)).powi(d);
                assert!((ratio - f).abs() < 1e-12, "{k:?} batch {b}: {ratio} vs {f}");
            }
        }
        assert_eq!(g.radius_at(0, Kernel::Volume), 2.0);
        for alpha in [0.1, 0.2, 1.0 / 3.0, 0.7] {
            let g = map(alpha);
            for k in [Kernel::Volume, Kernel::Area] {
                let var = |n: u64| variance_factor(&g, n, k) / n as f64;
                assert!(
                    var(4000) < var(400) && var(400) < var(40),
                    "α {alpha} {k:?}: {} {} {}",
                    var(40),
                    var(400),
                    var(4000)
                );
            }
        }
        // The variance cost of the default schedule over 20 batches against
        // a fixed radius, volume kernel: (1/20) Σ_b Π_{k<b} (k+1)/(k+α) =
        // 2.440 (the old rule's (…)^{3/2}: 3.897).
        let cost = variance_factor(&map(0.7), 20, Kernel::Volume);
        assert!((cost - 2.4402).abs() < 1e-3, "{cost}");
    }
}
