//! Where the ray estimator (tally/ray_queries.rs) holds: its kernel divides
//! by the part of a disc inside a box, which is the whole support of the
//! photons it counts only where each medium fills a box holding no other
//! body; and the refusal of an observer that asks for it elsewhere.

use super::build::Refusal;
use super::{BodyShape, Scene};
use crate::device::{Device, EstimatorChoice};

impl Scene {
    /// Why the ray estimator cannot run in this scene (None: it can): every
    /// region with a medium must be a box body's interior holding no other
    /// body (a medium in the ambient, a mesh, or a child would cut its
    /// kernel where the disc-in-box area does not).
    pub fn ray_unfit(&self) -> Option<String> {
        for r in self.regions.iter().filter(|r| r.medium.is_some()) {
            let Some(b) = r.body else {
                return Some("needs the media inside boxes, and the ambient scatters".into());
            };
            let body = &self.bodies[b as usize];
            if !matches!(body.shape, BodyShape::Box(_)) {
                return Some(format!(
                    "needs every medium inside a box, and body {:?} with a medium is a mesh",
                    body.name
                ));
            }
            if let Some(&c) = r.children.first() {
                return Some(format!(
                    "needs every body with a medium to hold no other body ({:?} holds {:?})",
                    body.name, self.bodies[c as usize].name
                ));
            }
        }
        None
    }

    /// Refuse a map or camera that asks for the ray estimator where it
    /// cannot run.
    pub(super) fn check_ray_observers(&self, device: &Device) -> Result<(), Refusal> {
        let asked = device
            .luminance_maps
            .iter()
            .map(|d| (d.estimator, d.path.clone()))
            .chain(device.cameras.iter().map(|c| (c.estimator, c.path.clone())));
        for (e, path) in asked {
            if e != EstimatorChoice::Ray {
                continue;
            }
            if let Some(why) = self.ray_unfit() {
                return Err((format!("{path}.estimator"), format!("\"ray\" {why}")));
            }
        }
        Ok(())
    }
}
