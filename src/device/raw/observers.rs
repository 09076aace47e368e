//! Observers (maps, cameras, far fields, meters) and their estimators as a device file writes them.
//! Nothing here is checked beyond types (device/validate/).

use schemars::JsonSchema;
use serde::Deserialize;

use crate::device::estimator_choice::EstimatorChoice;

use super::geometry::{RawRectangle, Vec3};

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawObserver {
    /// A perspective pinhole camera rendering the device (bidirectional estimators).
    Camera {
        name: String,
        position: Vec3,
        look_at: Vec3,
        #[serde(default)]
        up: Option<Vec3>,
        /// Vertical field of view, degrees.
        fov_deg: f64,
        /// Width and height in pixels.
        resolution: [u32; 2],
        #[serde(default)]
        radius_mm: Option<f64>,
        #[serde(default)]
        queries_per_pixel: Option<u32>,
        /// Progressive radius: R^d_{b+1} = R^d_b (b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (default 0.7; 1 = fixed).
        #[serde(default)]
        progressive_alpha: Option<f64>,
        #[serde(default)]
        #[schemars(with = "Option<EstimatorChoice>")]
        estimator: Option<String>,
        #[serde(default)]
        surface_depth: Option<u32>,
    },
    /// Luminance of a box face seen from a direction, on a grid of cells
    /// (the bidirectional estimators, docs/method.md §3).
    LuminanceMap {
        name: String,
        /// "<body>.<face>" of a box.
        face: String,
        /// Direction toward the observer (default: the face's outward normal).
        #[serde(default)]
        view: Option<Vec3>,
        /// Cells along the face's first and second axis (see devices/README.md).
        cells: [u32; 2],
        /// Query-sphere radius in mm (default: half the smaller cell pitch).
        #[serde(default)]
        radius_mm: Option<f64>,
        /// Backward rays per cell per batch (default 4).
        #[serde(default)]
        queries_per_cell: Option<u32>,
        /// Progressive radius: R^d_{b+1} = R^d_b (b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (default 0.7; 1 = fixed).
        #[serde(default)]
        progressive_alpha: Option<f64>,
        /// "auto", "point", "beam", "both", "forward" or "column".
        #[serde(default)]
        #[schemars(with = "Option<EstimatorChoice>")]
        estimator: Option<String>,
        /// Half-angle of the forward-only cross-check cone (default 10°; 0: off).
        #[serde(default)]
        forward_cone_deg: Option<f64>,
        /// Backward bounces off diffuse (Lambertian) surfaces before the surface query (default 0).
        #[serde(default)]
        surface_depth: Option<u32>,
    },
    /// Illuminance and irradiance on a rectangle, from the light arriving
    /// at it (forward rays crossing it: kernel-free).
    IlluminanceMap {
        name: String,
        /// "<body>.<face>" of a box: the light arriving at the face from outside.
        #[serde(default)]
        face: Option<String>,
        /// Or a free rectangle anywhere: the light crossing it toward −normal.
        #[serde(default)]
        rectangle: Option<RawRectangle>,
        /// Cells along the rectangle's first (u) and second axis.
        cells: [u32; 2],
    },
    FarField {
        name: String,
        #[serde(default)]
        axis: Option<Vec3>,
        #[serde(default)]
        phi_zero: Option<Vec3>,
        #[serde(default)]
        theta_step_deg: Option<f64>,
        #[serde(default)]
        phi_step_deg: Option<f64>,
        /// Ideal linear analysers: transmission-axis angles (degrees) in the
        /// plane ⊥ axis, from phi_zero toward axis × phi_zero.
        #[serde(default)]
        analysers_deg: Vec<f64>,
        /// Only light leaving through this box face ("body.+z"): its
        /// luminance against viewing angle in the plane of phi_zero
        /// ("horizontal") and the plane ⊥ it ("vertical"). The axis is then
        /// the face's outward normal.
        #[serde(default)]
        face: Option<String>,
        /// With `face`: only light leaving through a disc of the face, centre
        /// at face fractions `uv` (0..1 along its u, v axes), `radius_mm`
        /// (a luminance meter's spot: viewing angle at one point, e.g. a
        /// VESA point).
        #[serde(default)]
        spot: Option<RawSpot>,
        /// With `face`: also the whole conoscope — luminance and colour in
        /// every far-field bin out to θ = 80°, as a CSV and a polar picture.
        #[serde(default)]
        conoscope: bool,
    },
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSpot {
    pub uv: [f64; 2],
    pub radius_mm: f64,
}
