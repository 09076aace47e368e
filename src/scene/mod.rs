//! The scene built from a validated device: bodies with their regions
//! (interior, parent), global face ids, and where each source starts.
//!
//! Regions: region 0 is the ambient; region b+1 is the interior of body b.
//! Bodies may nest (a body inside another) but not partially overlap.
//! Touching bodies are separated by an infinitesimal ambient gap (no optical
//! contact), which is what an air gap or a reflector sheet laid on a guide is.

use std::sync::Arc;

use glam::DVec3;

use crate::geometry::{AaBox, Mesh};
use crate::media::Medium;
use crate::media::medium::MediumAt;
use crate::optics::{Finish, IndexModel};
use crate::sources::Source;

mod build;
mod cache;
mod column;
mod media;
mod meshes;
mod plain_box;
mod ray_fit;
mod shapes;

pub use media::build_media;
pub use plain_box::PlainBox;
use shapes::{shape_contains_point, shape_volume};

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

impl Scene {
    /// The columns a backward path carries per query: one per medium (its
    /// column M_k, mm), then one per spectral reflectance table (bounces off
    /// it); a photon weighs them with `channel_depths` at its λ.
    pub fn channels(&self) -> usize {
        self.media.len() + self.reflectances.len()
    }

    /// Per channel, the depth per unit column at λ: σ_t,k(λ) for a medium,
    /// −ln ρ_j(λ) for a reflectance table (so that e^(−Σ depth·column) is
    /// the media's transmittance times Π ρ_j(λ)^bounces).
    pub fn channel_depths(&self, lambda_nm: f64) -> Vec<f64> {
        let mut d: Vec<f64> = self.media.iter().map(|m| m.at(lambda_nm).sigma_t).collect();
        d.extend(
            self.reflectances
                .iter()
                .map(|t| reflectance_depth(t, lambda_nm)),
        );
        d
    }

    /// A reflectance as a backward path takes it: (factor into β, None) for a
    /// constant, (1, Some(channel)) for a table, counted there.
    #[inline]
    pub fn reflectance_split(&self, r: crate::optics::Reflectance) -> (f64, Option<usize>) {
        if r.is_spectral() {
            (1.0, Some(self.media.len() + r.table as usize))
        } else {
            (r.value, None)
        }
    }
    /// The global id of a device face (a box's local face, a mesh's one).
    pub fn face_id(&self, f: crate::device::FaceRef) -> u32 {
        self.bodies[f.body].face_base + f.local as u32
    }

    /// Innermost region containing p (load time only). A point exactly on a
    /// surface counts as inside that body.
    pub fn region_of_point(&self, p: DVec3) -> u32 {
        let mut best: Option<(u32, f64)> = None;
        for b in &self.bodies {
            if shape_contains_point(&b.shape, p) {
                let v = shape_volume(&b.shape);
                if best.is_none_or(|(_, bv)| v < bv) {
                    best = Some((b.region, v));
                }
            }
        }
        best.map_or(AMBIENT, |(r, _)| r)
    }

    pub fn has_media(&self) -> bool {
        self.regions.iter().any(|r| r.medium.is_some())
    }

    pub fn has_meshes(&self) -> bool {
        self.bodies
            .iter()
            .any(|b| matches!(b.shape, BodyShape::Mesh(_)))
    }

    /// The refractive index of a region at λ (1 where it has none).
    #[inline]
    pub fn index_at(&self, region: u32, lambda_nm: f64) -> f64 {
        self.regions[region as usize]
            .index
            .as_ref()
            .map_or(1.0, |m| m.n(lambda_nm))
    }

    pub fn region_at(&self, region: u32, lambda_nm: f64) -> RegionAt {
        let r = &self.regions[region as usize];
        RegionAt {
            n: self.index_at(region, lambda_nm),
            medium: r.medium.map(|k| (k, self.media[k].at(lambda_nm))),
        }
    }

    #[inline]
    fn body_hit(
        &self,
        bi: u32,
        o: DVec3,
        d: DVec3,
        exiting: bool,
        skip: Skip,
        t_max: f64,
    ) -> Option<Hit> {
        let body = &self.bodies[bi as usize];
        match &body.shape {
            BodyShape::Box(b) => {
                if exiting {
                    let (t, f) = b.exit(o, d);
                    Some(Hit {
                        t,
                        body: bi,
                        local_face: f as u32,
                        prim: u32::MAX,
                        normal: f.normal(),
                        exiting,
                    })
                } else {
                    if skip.body == bi {
                        return None;
                    }
                    let (t, f) = b.entry(o, d)?;
                    (t < t_max).then_some(Hit {
                        t,
                        body: bi,
                        local_face: f as u32,
                        prim: u32::MAX,
                        normal: f.normal(),
                        exiting,
                    })
                }
            }
            BodyShape::Mesh(m) => {
                let sp = if skip.body == bi {
                    Some(skip.prim)
                } else {
                    None
                };
                let h = m.intersect(o, d, t_max, sp)?;
                Some(Hit {
                    t: h.t,
                    body: bi,
                    local_face: 0,
                    prim: h.prim,
                    normal: h.normal,
                    exiting,
                })
            }
        }
    }

    /// Nearest surface along o + t d from inside `region`: its own body's
    /// boundary (leaving) or a child body's (entering).
    #[inline]
    pub fn intersect(&self, region: u32, o: DVec3, d: DVec3, skip: Skip) -> Option<Hit> {
        let r = &self.regions[region as usize];
        let mut best: Option<Hit> = None;
        if let Some(b) = r.body {
            best = self.body_hit(b, o, d, true, skip, f64::INFINITY);
        }
        for &c in &r.children {
            let t_max = best.map_or(f64::INFINITY, |h| h.t);
            if let Some(h) = self.body_hit(c, o, d, false, skip, t_max) {
                if h.t < t_max {
                    best = Some(h);
                }
            }
        }
        best
    }
}

/// −ln ρ(λ) of a reflectance table, ρ floored at 1e-300 (a black band
/// weighs e^(−690) per bounce, not NaN).
#[inline]
pub fn reflectance_depth(table: &[(f64, f64)], lambda_nm: f64) -> f64 {
    -crate::spectral::table::interpolate(table, lambda_nm)
        .max(1e-300)
        .ln()
}
