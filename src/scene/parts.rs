//! The scene's parts: bodies and their shapes, regions, faces, sources, and
//! what a ray's search returns (a hit, what the next search skips).

use std::sync::Arc;

use glam::DVec3;

use crate::geometry::{AaBox, Mesh};
use crate::media::Medium;
use crate::media::medium::MediumAt;
use crate::optics::{Finish, IndexModel};
use crate::sources::Source;

pub const AMBIENT: u32 = 0;

#[derive(Debug)]
pub enum BodyShape {
    Box(AaBox),
    Mesh(Arc<Mesh>),
}

#[derive(Debug)]
pub struct Body {
    pub name: String,
    pub shape: BodyShape,
    /// Region of the interior (body index + 1).
    pub region: u32,
    /// Region on the outside of its surface.
    pub parent: u32,
    /// Global id of its first face (box: 6 faces, mesh: 1).
    pub face_base: u32,
}

#[derive(Debug)]
pub struct Region {
    pub index: Option<IndexModel>,
    pub medium: Option<usize>,
    /// The body whose interior this is (None for the ambient).
    pub body: Option<u32>,
    /// Bodies directly inside this region.
    pub children: Vec<u32>,
}

#[derive(Debug)]
pub struct Face {
    pub name: String,
    pub body: u32,
    pub finish: Finish,
}

#[derive(Debug)]
pub struct SceneSource {
    pub source: Source,
    /// Start region of each copy.
    pub regions: Vec<u32>,
}

#[derive(Debug)]
pub struct Scene {
    pub bodies: Vec<Body>,
    pub regions: Vec<Region>,
    pub faces: Vec<Face>,
    pub media: Vec<Medium>,
    pub sources: Vec<SceneSource>,
    pub total_power_w: f64,
    /// Wavelength nodes over the sources' spectral range (the backward
    /// pass's dispersive factors sit there).
    pub nodes: crate::spectral::nodes::WavelengthNodes,
    /// Where the backward pass makes its choices (branches, forced-collision
    /// densities, geometry): 555 nm, the peak of V(λ), clamped into the
    /// sources' range, so that a monochromatic scene is traced at its own λ.
    pub lambda_ref: f64,
    /// Film stacks over faces (`Finish::Filmed` indexes them).
    pub stacks: Vec<crate::optics::film::FilmStack>,
    /// Printed-dot coverage patterns (`Finish::Dots` indexes them).
    pub patterns: Vec<crate::optics::Printing>,
    /// The finishes' spectral reflectance tables (`Reflectance::table`).
    pub reflectances: Vec<Vec<(f64, f64)>>,
    /// The finishes' scatter models (`Finish::Scatter`).
    pub scatter: Vec<crate::optics::scatter::Scatter>,
}

/// The ray's optical surroundings at its wavelength, cached until it changes region.
#[derive(Clone, Copy, Debug)]
pub struct RegionAt {
    pub n: f64,
    pub medium: Option<(usize, MediumAt)>,
}

#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub body: u32,
    /// Box face 0..6, or 0 for a mesh.
    pub local_face: u32,
    /// Mesh triangle (u32::MAX for a box).
    pub prim: u32,
    /// Unit normal (outward for a box; geometric for a mesh).
    pub normal: DVec3,
    /// True when the ray leaves the body's interior.
    pub exiting: bool,
}

/// What the next intersection query must ignore: the whole of a convex body
/// just left (prim = MAX), or the one mesh triangle the ray starts on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Skip {
    pub body: u32,
    pub prim: u32,
}

impl Skip {
    pub const NONE: Skip = Skip {
        body: u32::MAX,
        prim: u32::MAX,
    };

    /// What to skip after an interaction at `hit`: the triangle on a mesh;
    /// on a box, nothing when the ray is inside it afterwards (its exit picks
    /// planes by direction) and the whole convex box when it is outside.
    #[inline]
    pub fn after(hit: &Hit, is_mesh: bool, inside_after: bool) -> Skip {
        if is_mesh {
            Skip {
                body: hit.body,
                prim: hit.prim,
            }
        } else if inside_after {
            Skip::NONE
        } else {
            Skip {
                body: hit.body,
                prim: u32::MAX,
            }
        }
    }
}
