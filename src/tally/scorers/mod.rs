//! The seam between transport and tallies: the forward pass reports path
//! events (a segment through a medium, a collision, an arrival at a diffuse
//! surface, an escape) and the scorers turn them into deposits, one file each.

mod beam;
pub mod column;
mod forward_cone;
mod illuminance;
mod point;
mod ray;
mod surface;

use std::cell::RefCell;

use glam::DVec3;

use super::illuminance::IlluminanceTarget;
use super::map::MapGeom;
use super::ray::RayTally;
use super::visibility::{AtLambda, VisibilityMap};
use super::{FarFieldBins, Layout};
use crate::polarization::{ObserverRow, Stokes};
use crate::scene::Scene;

/// A straight piece of a forward path inside a medium, from `pos` along
/// `dir` for `len` mm (to a collision, a surface or infinity).
pub struct Segment<'a> {
    pub pos: DVec3,
    pub dir: DVec3,
    pub len: f64,
    pub region: u32,
    /// The ray's wavelength and the media's coefficients there.
    pub at: &'a AtLambda,
    /// Flux carried, W.
    pub w: f64,
}

/// A forward collision, before absorption and scattering, arriving along `dir`.
pub struct Collision<'a> {
    pub pos: DVec3,
    pub dir: DVec3,
    pub region: u32,
    pub at: &'a AtLambda,
    pub w: f64,
    /// σ_t where the collision is, /mm.
    pub sigma_t: f64,
}

/// A forward ray arriving at a diffuse point of a face (printed dots or a
/// Lambertian finish), before it is reflected or absorbed.
pub struct Arrival<'a> {
    pub pos: DVec3,
    pub face: u32,
    /// The surface's unit normal on the side it arrives from.
    pub normal: DVec3,
    /// The region it arrives from.
    pub region: u32,
    pub at: &'a AtLambda,
    pub w: f64,
}

/// A forward ray leaving the device into the ambient, last through `face`.
pub struct Escape<'s> {
    pub pos: DVec3,
    pub dir: DVec3,
    pub face: Option<u32>,
    pub w: f64,
    /// Its Stokes vector when the plan traces them.
    pub stokes: Option<&'s Stokes>,
}

/// The path's phase weight toward a query: `phase(wo, row)` = D·P(dir → wo)·S
/// (transport/polarization.rs `phase_weight`).
pub trait Phase: Fn(DVec3, Option<&ObserverRow>) -> f64 {}
impl<F: Fn(DVec3, Option<&ObserverRow>) -> f64> Phase for F {}

/// Everything one batch scores into besides the balance terms: the maps and
/// cameras with this batch's query points, and the far fields.
pub struct Scorers<'a> {
    layout: &'a Layout,
    maps: &'a [MapGeom],
    /// Query points of each map (the backward pass of this batch).
    vis: &'a [VisibilityMap],
    far_fields: &'a [FarFieldBins],
    illuminance: &'a [IlluminanceTarget],
    /// Whether any illuminance map is a free rectangle (every path piece
    /// is then tested against it) or lies on a face.
    free_rectangles: bool,
    on_faces: bool,
    scene: &'a Scene,
    /// Whether the forward state is a Stokes vector (the column estimator
    /// then builds its chain's Mueller row).
    polarized: bool,
    /// Whether any map scores segments (point–beam) or collisions
    /// (point–point, ray, column).
    beam: bool,
    point: bool,
    /// Per map, the column estimator's chains at the last wavelength it
    /// scored (column::Chains; None: not yet, or no column estimator).
    chains: RefCell<Vec<Option<column::Chains>>>,
}

impl<'a> Scorers<'a> {
    pub fn new(
        layout: &'a Layout,
        maps: &'a [MapGeom],
        vis: &'a [VisibilityMap],
        far_fields: &'a [FarFieldBins],
        illuminance: &'a [IlluminanceTarget],
        scene: &'a Scene,
        polarized: bool,
    ) -> Scorers<'a> {
        Scorers {
            layout,
            maps,
            vis,
            far_fields,
            illuminance,
            free_rectangles: illuminance.iter().any(|t| t.face.is_none()),
            on_faces: illuminance.iter().any(|t| t.face.is_some()),
            scene,
            polarized,
            beam: maps.iter().any(|g| g.estimators.beam),
            point: maps
                .iter()
                .any(|g| g.estimators.point || g.estimators.ray || g.estimators.column.is_some()),
            chains: RefCell::new(vec![None; maps.len()]),
        }
    }

    /// Whether any map or camera scores (the ray's `AtLambda` is needed).
    #[inline]
    pub fn has_maps(&self) -> bool {
        !self.maps.is_empty()
    }

    /// Whether segments are scored: the caller may skip building them.
    #[inline]
    pub fn scores_segments(&self) -> bool {
        self.beam
    }

    /// Whether collisions are scored.
    #[inline]
    pub fn scores_collisions(&self) -> bool {
        self.point
    }

    /// Point–beam deposits along a segment; `phase(wo, row)` is what reaches
    /// the observer of the path scattered from `dir` toward `wo`, the query's
    /// observer row applied (polarized or not).
    #[inline]
    pub fn segment(&self, t: &mut RayTally, e: &Segment, phase: impl Phase) {
        for (m, g) in self.maps.iter().enumerate() {
            if g.estimators.beam {
                beam::score(self.layout, m, &self.vis[m], t, e, &phase);
            }
        }
    }

    /// Point–point, ray and column deposits at a collision.
    #[inline]
    pub fn collision(&self, t: &mut RayTally, e: &Collision, phase: impl Phase) {
        for (m, g) in self.maps.iter().enumerate() {
            if g.estimators.point {
                point::score(self.layout, m, &self.vis[m], t, e, &phase);
            }
            if g.estimators.ray {
                ray::score(self.layout, m, &self.vis[m], self.scene, t, e, &phase);
            }
            if let Some(cv) = &g.estimators.column {
                let mut chains = self.chains.borrow_mut();
                let lambda = e.at.lambda;
                let c = match &mut chains[m] {
                    Some(c) if c.lambda == lambda => c,
                    slot => slot.insert(column::Chains::at(self.scene, g, cv, lambda)),
                };
                column::score(
                    self.layout,
                    m,
                    g,
                    cv,
                    c,
                    self.scene,
                    self.polarized,
                    t,
                    e,
                    &phase,
                );
            }
        }
    }

    /// Surface-query deposits at a diffuse arrival.
    #[inline]
    pub fn arrival(&self, t: &mut RayTally, e: &Arrival) {
        for (m, g) in self.maps.iter().enumerate() {
            surface::score(self.layout, m, g, &self.vis[m], t, e);
        }
    }

    /// Whether path pieces must be tested against free rectangles.
    #[inline]
    pub fn has_free_rectangles(&self) -> bool {
        self.free_rectangles
    }

    /// Illuminance deposits where the path pos + s·dir, s ∈ (0, len],
    /// crosses a free rectangle onto its lit side.
    #[inline]
    pub fn crossings(&self, t: &mut RayTally, pos: DVec3, dir: DVec3, len: f64, w: f64) {
        for (k, target) in self.illuminance.iter().enumerate() {
            if target.face.is_none() {
                illuminance::crossing(self.layout, k, target, t, pos, dir, len, w);
            }
        }
    }

    /// Illuminance deposits where a ray meets `face` from outside its body.
    #[inline]
    pub fn face_arrival(&self, t: &mut RayTally, face: u32, pos: DVec3, w: f64) {
        if !self.on_faces {
            return;
        }
        for (k, target) in self.illuminance.iter().enumerate() {
            if target.face == Some(face) {
                illuminance::arrival(self.layout, k, target, t, pos, w);
            }
        }
    }

    /// The forward-only map estimate and the far fields at an escape.
    #[inline]
    pub fn escape(&self, t: &mut RayTally, e: &Escape) {
        for (m, g) in self.maps.iter().enumerate() {
            if let Some(cone) = g.estimators.forward {
                forward_cone::score(self.layout, m, g, cone, t, e);
            }
        }
        for (o, ff) in self.far_fields.iter().enumerate() {
            if ff.sees(e.face, e.pos) {
                ff.score(o, self.layout, t, e.dir, e.w, e.stokes);
            }
        }
    }
}
