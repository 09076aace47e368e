//! The inside of a box that holds no other body: a ray there can only leave
//! through one of its six faces, so the next surface is the box's exit,
//! found without the region's general search (its body and children), and
//! a smooth (Fresnel) face there needs none of the general surface event's
//! lookups (dots, films, the face's finish, which side the ray is on). The
//! forward pass asks `Scene::plain_boxes` once when it is set up, so a run
//! decides this at load (the plan's `box interiors` line) and the walk only
//! reads a table. (The backward pass keeps the general search: its events
//! are dominated by the queries it leaves, not by finding the next face.)

use glam::DVec3;

use super::{BodyShape, Hit, Scene};
use crate::geometry::AaBox;
use crate::optics::Finish;
use crate::spectral::LAMBDA_REF;

/// A box body with no body inside it, seen from its interior.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlainBox {
    pub bx: AaBox,
    pub body: u32,
    /// The region outside its faces (where a refracted ray goes).
    pub outside: u32,
    /// Global id of its face 0.
    pub face_base: u32,
    /// Bit k: local face k is smooth (a Fresnel interface, nothing on it).
    fresnel: u8,
    /// The outside's index where it does not disperse (what
    /// `Scene::index_at` gives at every λ); None: ask it per wavelength.
    outside_n: Option<f64>,
}

impl PlainBox {
    /// The box's exit along d from o inside it: what `Scene::intersect`
    /// returns there (the same hit, bit for bit).
    #[inline(always)]
    pub fn exit(&self, o: DVec3, d: DVec3) -> Hit {
        let (t, f) = self.bx.exit(o, d);
        Hit {
            t,
            body: self.body,
            local_face: f as u32,
            prim: u32::MAX,
            normal: f.normal(),
            exiting: true,
        }
    }

    /// The index outside at λ, as `Scene::index_at` gives it.
    #[inline(always)]
    pub fn outside_index(&self, scene: &Scene, lambda: f64) -> f64 {
        self.outside_n
            .unwrap_or_else(|| scene.index_at(self.outside, lambda))
    }

    /// Whether local face `k` is a bare Fresnel interface.
    #[inline(always)]
    pub fn smooth(&self, k: u32) -> bool {
        self.fresnel & (1 << k) != 0
    }
}

impl Scene {
    /// Region `region` as a plain box: the interior of a box body with no
    /// child body (None for the ambient, meshes, and boxes holding bodies).
    pub fn plain_box(&self, region: u32) -> Option<PlainBox> {
        let r = &self.regions[region as usize];
        let b = r.body?;
        let body = &self.bodies[b as usize];
        let BodyShape::Box(bx) = &body.shape else {
            return None;
        };
        if !r.children.is_empty() {
            return None;
        }
        let fresnel = (0..6u32)
            .filter(|&k| {
                matches!(
                    self.faces[(body.face_base + k) as usize].finish,
                    Finish::Fresnel
                )
            })
            .fold(0u8, |m, k| m | (1 << k));
        let disperses = self.regions[body.parent as usize]
            .index
            .as_ref()
            .is_some_and(|m| m.is_dispersive());
        let outside_n = (!disperses).then(|| self.index_at(body.parent, LAMBDA_REF));
        Some(PlainBox {
            bx: *bx,
            body: b,
            outside: body.parent,
            face_base: body.face_base,
            fresnel,
            outside_n,
        })
    }

    /// Every region's `plain_box`, indexed by region.
    pub fn plain_boxes(&self) -> Vec<Option<PlainBox>> {
        (0..self.regions.len() as u32)
            .map(|r| self.plain_box(r))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::Device;
    use crate::scene::Skip;

    /// The box's own exit is the general search's hit from anywhere inside,
    /// in every direction; a box holding another body is not plain.
    #[test]
    fn the_exit_is_the_general_search_hit() {
        let json = r#"{
          "name": "t", "ambient": "vacuum",
          "materials": { "n": { "type": "constant", "n": 1.5 } },
          "bodies": [
            { "name": "a", "shape": { "type": "box", "center": [0, 0, 0], "size": [10, 6, 2] }, "material": "n",
              "faces": { "-z": { "type": "mirror", "reflectance": 0.9 } } },
            { "name": "outer", "shape": { "type": "box", "center": [40, 0, 0], "size": [20, 20, 20] }, "material": "n" },
            { "name": "inner", "shape": { "type": "box", "center": [40, 0, 0], "size": [2, 2, 2] }, "material": "n" }
          ],
          "sources": [ { "type": "led", "name": "s", "position": [0, 0, 5], "direction": [0, 0, -1], "up": [0, 1, 0], "size": [1, 1],
                         "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ]
        }"#;
        let d = Device::from_json(json, "t.json", std::path::Path::new(".")).unwrap();
        let s = Scene::build(&d, "t.json").unwrap();
        let boxes = s.plain_boxes();
        let a = boxes[1].expect("a plain box");
        assert!(boxes[0].is_none() && boxes[2].is_none() && boxes[3].is_some());
        assert!(a.smooth(4) && !a.smooth(5));
        let mut rng = crate::sampling::Rng::stream(3, 0, 0);
        for _ in 0..2000 {
            let o = DVec3::new(
                (rng.uniform() - 0.5) * 10.0,
                (rng.uniform() - 0.5) * 6.0,
                (rng.uniform() - 0.5) * 2.0,
            );
            let d = crate::geometry::frame::Frame::from_normal(DVec3::Z).direction(
                1.0 - 2.0 * rng.uniform(),
                std::f64::consts::TAU * rng.uniform(),
            );
            let h = s.intersect(1, o, d, Skip::NONE).expect("inside a box");
            let p = a.exit(o, d);
            assert_eq!(
                (h.t, h.body, h.local_face, h.prim, h.normal, h.exiting),
                (p.t, p.body, p.local_face, p.prim, p.normal, p.exiting)
            );
        }
        for lambda in [400.0, 550.0, 700.0] {
            assert_eq!(a.outside_index(&s, lambda), s.index_at(0, lambda));
            let inner = boxes[3].unwrap();
            assert_eq!(inner.outside_index(&s, lambda), s.index_at(2, lambda));
        }
    }
}
