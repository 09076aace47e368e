//! Where a query's kernel lies in the medium: the volume estimators
//! (docs/method.md eqs. 3–4) divide by the part of the query sphere inside the
//! query's region, and the surface estimator (eq. 2) by the part of the query
//! disc on its face.
//! A kernel cut by a boundary but divided by its whole size would read low
//! within R of every wall.
//!
//! - A box region with no child body within R: the exact sphere ∩ box
//!   volume (tally/visibility.rs).
//! - A mesh region with no child within R and only one plane of its surface
//!   within R (a wall, away from its edges): the sphere less that cap, exactly.
//! - Otherwise, when a boundary (a mesh edge, a child body) comes within R:
//!   the ball's part visible from its centre, V = ∫ min(t(ω), R)³/3 dΩ
//!   (t: distance to the region's boundary along ω), by a 512-point
//!   Fibonacci-sphere rule — exact for a star-shaped region about the centre
//!   (any convex one), within 0.4 % of the cap formula for a wall through
//!   the centre and closer elsewhere (unit test).
//! - No boundary within R: the whole sphere, 4πR³/3.

use std::sync::OnceLock;

use glam::DVec3;

use crate::geometry::mesh::Near;
use crate::scene::{BodyShape, Scene, Skip};
use crate::tally::visibility::{disc_area_in_rect, sphere_volume_in_box};

/// Directions of the Fibonacci-sphere rule (equal weights 4π/N).
const DIRECTIONS: usize = 512;

fn directions() -> &'static [DVec3] {
    static D: OnceLock<Vec<DVec3>> = OnceLock::new();
    D.get_or_init(|| {
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..DIRECTIONS)
            .map(|i| {
                let z = 1.0 - (2 * i + 1) as f64 / DIRECTIONS as f64;
                let rho = (1.0 - z * z).max(0.0).sqrt();
                let phi = golden * i as f64;
                DVec3::new(rho * phi.cos(), rho * phi.sin(), z)
            })
            .collect()
    })
}

/// ∫ min(t(ω), r)³/3 dΩ over the sphere of directions; `t` gives the
/// distance to the boundary along a unit direction (None: none within reach).
pub fn visible_ball_volume(r: f64, mut t: impl FnMut(DVec3) -> Option<f64>) -> f64 {
    let d = directions();
    let sum: f64 = d
        .iter()
        .map(|&w| t(w).map_or(r, |t| t.clamp(0.0, r)).powi(3))
        .sum();
    4.0 * std::f64::consts::PI / (3.0 * d.len() as f64) * sum
}

fn shape_within(shape: &BodyShape, p: DVec3, r: f64) -> bool {
    match shape {
        BodyShape::Box(b) => b.distance(p) < r,
        BodyShape::Mesh(m) => m.any_within(p, r),
    }
}

/// The volume of the query sphere (centre `pos`, radius `r`) inside `region`.
pub fn query_volume(scene: &Scene, region: u32, pos: DVec3, r: f64) -> f64 {
    let reg = &scene.regions[region as usize];
    let child_near = reg
        .children
        .iter()
        .any(|&c| shape_within(&scene.bodies[c as usize].shape, pos, r));
    let own = reg.body.map(|b| &scene.bodies[b as usize].shape);
    match own {
        Some(BodyShape::Box(bx)) if !child_near => sphere_volume_in_box(pos, r, bx.min, bx.max),
        Some(BodyShape::Mesh(m)) if !child_near => match m.near(pos, r) {
            Near::Clear => 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
            // Sphere less the cap beyond one wall at distance d: πh²(3r − h)/3, h = r − d.
            Near::Plane(d) => {
                let h = (r - d).max(0.0);
                std::f64::consts::PI * (4.0 / 3.0 * r.powi(3) - h * h * (3.0 * r - h) / 3.0)
            }
            Near::Complex => visible_ball(scene, region, pos, r),
        },
        None if !child_near => 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
        _ => visible_ball(scene, region, pos, r),
    }
}

/// The ball's part visible from its centre within `region` (the rule above).
fn visible_ball(scene: &Scene, region: u32, pos: DVec3, r: f64) -> f64 {
    visible_ball_volume(r, |w| {
        scene.intersect(region, pos, w, Skip::NONE).map(|h| h.t)
    })
}

/// The surface estimator's kernel area (eq. 2): the part of the disc πR² on
/// the face — a box face's rectangle, or the whole disc on a mesh (a mesh
/// face's disc is not cut at the mesh's edges: left as is).
pub fn surface_kernel_area(shape: &BodyShape, local_face: u32, pos: DVec3, r: f64) -> f64 {
    match shape {
        BodyShape::Box(bx) => {
            let (o, u, v) = bx.face_frame(local_face as usize);
            disc_area_in_rect(pos, r, o, u, v)
        }
        BodyShape::Mesh(_) => std::f64::consts::PI * r * r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule against the exact sphere ∩ box volume: a wall through the
    /// centre, walls at fractions of R, an edge and a corner.
    #[test]
    fn visible_ball_volume_matches_the_box_formula() {
        let (min, max) = (DVec3::ZERO, DVec3::new(10.0, 8.0, 6.0));
        let r = 1.5;
        let exit = |p: DVec3, w: DVec3| {
            let mut t = f64::INFINITY;
            for a in 0..3 {
                if w[a] > 0.0 {
                    t = t.min((max[a] - p[a]) / w[a]);
                } else if w[a] < 0.0 {
                    t = t.min((min[a] - p[a]) / w[a]);
                }
            }
            Some(t)
        };
        // Tolerances ~3× the errors measured (axis-aligned walls are all but
        // exact: the rule's z-levels are symmetric; oblique walls below).
        for (p, tol) in [
            (DVec3::new(5.0, 4.0, 3.0), 1e-12),
            (DVec3::new(5.0, 4.0, 0.0), 1e-5),
            (DVec3::new(5.0, 4.0, 0.3), 1e-5),
            (DVec3::new(5.0, 4.0, 0.75), 1e-5),
            (DVec3::new(5.0, 4.0, 1.2), 1e-5),
            (DVec3::new(0.2, 4.0, 0.4), 1e-3),
            (DVec3::new(0.2, 0.5, 0.4), 0.01),
            (DVec3::new(0.0, 0.0, 0.0), 0.002),
        ] {
            let exact = sphere_volume_in_box(p, r, min, max);
            let rule = visible_ball_volume(r, |w| exit(p, w));
            assert!(
                (rule / exact - 1.0).abs() <= tol,
                "at {p}: rule {rule}, exact {exact}"
            );
        }
        // An oblique wall at distance d: the sphere less the cap πh²(3r − h)/3.
        let n = DVec3::new(0.3, 0.5, 0.81).normalize();
        for d in [0.0, 0.3 * r, 0.7 * r, 0.95 * r] {
            let h = r - d;
            let exact =
                std::f64::consts::PI * (4.0 / 3.0 * r.powi(3) - h * h * (3.0 * r - h) / 3.0);
            let rule = visible_ball_volume(r, |w| (w.dot(n) > 0.0).then(|| d / w.dot(n)));
            assert!(
                (rule / exact - 1.0).abs() <= 0.005,
                "oblique wall at {d}: rule {rule}, exact {exact}"
            );
        }
    }
}
