//! The scene built from a validated device: bodies with their regions
//! (interior, parent), global face ids, and where each source starts.
//!
//! Regions: region 0 is the ambient; region b+1 is the interior of body b.
//! Bodies may nest (a body inside another) but not partially overlap.
//! Touching bodies are separated by an infinitesimal ambient gap (no optical
//! contact), which is what an air gap or a reflector sheet laid on a guide is.

use glam::DVec3;

mod build;
mod cache;
mod column;
mod media;
mod meshes;
mod parts;
mod plain_box;
mod ray_fit;
mod shapes;

pub use media::build_media;
pub use parts::{AMBIENT, Body, BodyShape, Face, Hit, Region, RegionAt, Scene, SceneSource, Skip};
pub use plain_box::PlainBox;
use shapes::{shape_contains_point, shape_volume};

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
