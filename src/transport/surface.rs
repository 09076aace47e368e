//! A surface event as both passes see it: which face was met, its normal on
//! the arrival side, the region across it, the finish (printed dots resolved
//! to their local coverage), and the self-intersection skip afterwards.

use glam::DVec3;

use crate::optics::Finish;
use crate::scene::{Body, BodyShape, Hit, Scene, Skip};

pub struct Site<'s> {
    pub hit: Hit,
    pub body: &'s Body,
    /// Global face id.
    pub face: u32,
    /// The normal on the side the ray arrives from.
    pub n_facing: DVec3,
    /// The region on the far side (where a refracted ray goes).
    pub other: u32,
    pub finish: Finish,
    is_mesh: bool,
}

/// Printed dots met at a point: their reflectance and the local coverage.
pub struct Dots {
    pub reflectance: crate::optics::Reflectance,
    pub coverage: f64,
}

impl<'s> Site<'s> {
    /// The event at hit `h` of a ray travelling along `d`.
    #[inline]
    pub fn at(scene: &'s Scene, h: Hit, d: DVec3) -> Site<'s> {
        let body = &scene.bodies[h.body as usize];
        let face = body.face_base + h.local_face;
        let n_facing = if d.dot(h.normal) < 0.0 {
            h.normal
        } else {
            -h.normal
        };
        Site {
            hit: h,
            body,
            face,
            n_facing,
            other: if h.exiting { body.parent } else { body.region },
            finish: scene.faces[face as usize].finish,
            is_mesh: matches!(body.shape, BodyShape::Mesh(_)),
        }
    }

    /// The dots' reflectance and coverage at `pos` when the face is printed.
    #[inline]
    pub fn dots(&self, scene: &Scene, pos: DVec3) -> Option<Dots> {
        match self.finish {
            Finish::Dots {
                reflectance,
                pattern,
            } => Some(Dots {
                reflectance,
                coverage: scene.patterns[pattern as usize].at(pos),
            }),
            _ => None,
        }
    }

    /// Whether a ray that stays on its side (reflected) is inside the body.
    #[inline]
    pub fn inside_if_reflected(&self) -> bool {
        self.hit.exiting
    }

    /// The skip for the next intersection: the same face, given which side
    /// of the body the ray is on now.
    #[inline]
    pub fn skip(&self, inside_after: bool) -> Skip {
        Skip::after(&self.hit, self.is_mesh, inside_after)
    }
}
