//! Where the column estimator (tally/scorers/column.rs) can see all of a
//! map's light, and the refusal of a map that asks for it elsewhere.

use glam::DVec3;

use super::build::Refusal;
use super::{BodyShape, Scene};
use crate::device::Device;
use crate::optics::Finish;

impl Scene {
    /// Why the column estimator (tally/scorers/column.rs), which joins
    /// collisions to a map along specular chains inside one box, cannot see
    /// all the light of a map of body `b` seen along `view` (outward face
    /// normal `normal`); None: it can. Only light scattered inside the box
    /// is in it, so: a box with a medium, the only body, in a clear ambient,
    /// no diffuse face, no source inside, and no source in front of a face
    /// through which its unscattered light could refract onto a chain
    /// direction (|u·n_F| ≥ cos θ_c for a face F the source faces, u the
    /// inner view direction at 555 nm, with a 0.01 margin for dispersion).
    pub fn column_unfit(&self, b: usize, view: DVec3, normal: DVec3) -> Option<String> {
        let body = &self.bodies[b];
        let region = &self.regions[body.region as usize];
        let BodyShape::Box(bx) = &body.shape else {
            return Some("needs a box body".to_string());
        };
        if let Some(other) = self.bodies.iter().find(|o| o.name != body.name) {
            return Some(format!(
                "sees light scattered inside one box only, and body {:?} could send light into {:?}",
                other.name, body.name
            ));
        }
        if self.regions[body.parent as usize].medium.is_some() {
            return Some(format!(
                "sees light scattered inside {:?} only, and the medium around it scatters too",
                body.name
            ));
        }
        if region.medium.is_none() {
            return Some(format!("needs a medium in body {:?}", body.name));
        }
        if let Some(&c) = region.children.first() {
            return Some(format!(
                "needs body {:?} to hold no other body (it holds {:?})",
                body.name, self.bodies[c as usize].name
            ));
        }
        if let Some(f) = (0..6)
            .map(|k| &self.faces[(body.face_base + k) as usize])
            .find(|f| {
                matches!(
                    f.finish,
                    Finish::Lambertian { .. } | Finish::Dots { .. } | Finish::Scatter { .. }
                )
            })
        {
            return Some(format!(
                "sees specular chains only, and face {:?} is diffuse; use \"point\" or \"beam\"",
                f.name
            ));
        }
        if let Some(f) = (0..6)
            .map(|k| &self.faces[(body.face_base + k) as usize])
            .find(|f| matches!(f.finish, Finish::Filmed { .. }))
        {
            return Some(format!(
                "sees the box's faces bare, and face {:?} is under a film stack; use \"point\", \"beam\" or \"ray\"",
                f.name
            ));
        }
        if let Some(s) = self
            .sources
            .iter()
            .find(|s| s.regions.contains(&body.region))
        {
            return Some(format!(
                "sees scattered light only, and source {:?} shines inside body {:?}",
                s.source.name, body.name
            ));
        }
        let lambda = crate::spectral::LAMBDA_REF;
        let (n_in, n_out) = (
            self.index_at(body.region, lambda),
            self.index_at(body.parent, lambda),
        );
        let Some(u) = crate::optics::fresnel::inner_view(view, normal, n_in, n_out) else {
            return Some("sees no light leaving toward this view".to_string());
        };
        let cos_c = (1.0 - (n_out / n_in).powi(2).min(1.0)).sqrt();
        for s in &self.sources {
            for &c in &s.source.centers {
                for face in crate::geometry::aabox::BoxFace::ALL {
                    let nf = face.normal();
                    let on_plane = if nf.max_element() > 0.0 {
                        bx.max
                    } else {
                        bx.min
                    };
                    let in_front = (c - on_plane).dot(nf) > 0.0;
                    if in_front && u.dot(nf).abs() + 0.01 >= cos_c {
                        return Some(format!(
                            "sees scattered light only, and source {:?} faces {}.{}, through which its unscattered light could leave toward the observer",
                            s.source.name,
                            body.name,
                            face.name()
                        ));
                    }
                }
            }
        }
        None
    }

    /// Refuse a map that asks for the column estimator where it cannot see.
    pub(super) fn check_column_maps(&self, device: &Device) -> Result<(), Refusal> {
        for def in &device.luminance_maps {
            if def.estimator != crate::device::EstimatorChoice::Column {
                continue;
            }
            if let Some(why) = self.column_unfit(def.face.body, def.view, def.normal) {
                return Err((
                    format!("{}.estimator", def.path),
                    format!("\"column\" {why}"),
                ));
            }
        }
        Ok(())
    }
}
