//! Where a query's kernel lies in the medium: the volume estimators
//! (docs/method.md eqs. 3–4) divide by the part of the query sphere inside the
//! query's region, and the surface estimator (eq. 2) by the part of the query
//! disc on its face.
//! A kernel cut by a boundary but divided by its whole size would read low
//! within R of every wall.
//!
//! The scorers (tally/visibility.rs) count every photon inside the sphere and
//! in the query's region, so the volume divided by is exactly that support,
//! |sphere ∩ region| — the same rule on both sides:
//! - A box region with no child body within R: the exact sphere ∩ box
//!   volume (tally/visibility.rs).
//! - A mesh region with no child within R and only one plane of its surface
//!   within R (a wall, away from its edges): the sphere less that cap, exactly.
//! - Otherwise, when a boundary (a mesh edge, a child body) comes within R:
//!   V = ∫ dΩ ∫_0^R 1[x + rω ∈ region] r² dr, each direction walked through
//!   every boundary crossing within R (into a child and out again, out of a
//!   concave mesh and back in), by a 512-point Fibonacci-sphere rule: within
//!   0.4 % of the cap formula for a wall through the centre and closer
//!   elsewhere (unit test). (Dividing by the part visible from the centre
//!   instead, while scoring photons behind a thin child plate too, read the
//!   cells over such a plate +8 to +11 % high.)
//! - No boundary within R: the whole sphere, 4πR³/3.

use std::sync::OnceLock;

use glam::DVec3;

use crate::geometry::aabox::AaBox;
use crate::geometry::face_support::FaceSupport;
use crate::geometry::mesh::Near;
use crate::scene::{BodyShape, Scene, Skip};
use crate::tally::map::Radii;
use crate::tally::visibility::sphere_volume_in_box;
use crate::transport::surface::Site;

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
    let r = Radii { volume: r, area: r };
    ball_volumes(r, |w, add| add(0.0, t(w).unwrap_or(f64::INFINITY).max(0.0)))[0]
}

/// ∫ dΩ Σ (min(b, r)³ − min(a, r)³)/3 by the Fibonacci-sphere rule, for both
/// kernels' radii at once ([volume kernel's, area kernel's]): `inside(ω, add)`
/// calls `add(a, b)` for each interval [a, b] of distance from the centre
/// along ω that lies in the region.
fn ball_volumes(r: Radii, mut inside: impl FnMut(DVec3, &mut dyn FnMut(f64, f64))) -> [f64; 2] {
    let d = directions();
    let mut sum = [0.0; 2];
    for &w in d {
        inside(w, &mut |a, b| {
            for (s, rr) in sum.iter_mut().zip([r.volume, r.area]) {
                *s += b.min(rr).powi(3) - a.min(rr).powi(3);
            }
        });
    }
    let k = 4.0 * std::f64::consts::PI / (3.0 * d.len() as f64);
    [k * sum[0], k * sum[1]]
}

/// Boundary crossings followed along one direction of the rule (a child
/// body is two; more than this many within R is not a real device).
const MAX_CROSSINGS: usize = 32;

fn shape_within(shape: &BodyShape, p: DVec3, r: f64) -> bool {
    match shape {
        BodyShape::Box(b) => b.distance(p) < r,
        BodyShape::Mesh(m) => m.any_within(p, r),
    }
}

/// The volume of the query sphere (centre `pos`) inside `region` at each
/// kernel's radius: [volume kernel's (point–point), area kernel's (point–beam)].
pub fn query_volumes(scene: &Scene, region: u32, pos: DVec3, r: Radii) -> [f64; 2] {
    let reg = &scene.regions[region as usize];
    let reach = r.max();
    let child_near = reg
        .children
        .iter()
        .any(|&c| shape_within(&scene.bodies[c as usize].shape, pos, reach));
    let own = reg.body.map(|b| &scene.bodies[b as usize].shape);
    let ball = |r: f64| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let each = |f: &dyn Fn(f64) -> f64| [f(r.volume), f(r.area)];
    match own {
        Some(BodyShape::Box(bx)) if !child_near => {
            each(&|r| sphere_volume_in_box(pos, r, bx.min, bx.max))
        }
        Some(BodyShape::Mesh(m)) if !child_near => match m.near(pos, reach) {
            Near::Clear => each(&ball),
            // Sphere less the cap beyond one wall at distance d: πh²(3r − h)/3, h = r − d.
            Near::Plane(d) => each(&|r| {
                let h = (r - d).max(0.0);
                ball(r) - std::f64::consts::PI * h * h * (3.0 * r - h) / 3.0
            }),
            Near::Complex => region_ball(scene, region, pos, r),
        },
        None if !child_near => each(&ball),
        _ => region_ball(scene, region, pos, r),
    }
}

/// |ball ∩ region| by the rule above: each direction walked from the centre
/// through every boundary within reach, counting the stretches in `region`.
fn region_ball(scene: &Scene, region: u32, pos: DVec3, r: Radii) -> [f64; 2] {
    let reach = r.max();
    ball_volumes(r, |w, add| {
        let (mut cur, mut p, mut skip, mut t) = (region, pos, Skip::NONE, 0.0);
        let mut entered = Some(0.0);
        for _ in 0..MAX_CROSSINGS {
            let Some(h) = scene.intersect(cur, p, w, skip) else {
                break;
            };
            if t + h.t >= reach {
                break;
            }
            t += h.t;
            if let Some(a) = entered.take() {
                add(a, t);
            }
            let site = Site::at(scene, h, w);
            cur = site.other;
            p += h.t * w;
            skip = site.skip(!h.exiting);
            if cur == region {
                entered = Some(t);
            }
        }
        if let Some(a) = entered {
            add(a, reach);
        }
    })
}

/// The surface estimator's kernel (eq. 2) for a query on a diffuse face.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SurfaceKernel {
    /// A box face: each arrival divides by its own disc's part of the
    /// support (the ray estimator's normalization, eq. 3b: for queries
    /// spread evenly over the face each arrival's weights sum to its share,
    /// edges and outlines included, so light concentrated against an edge
    /// is not under-counted).
    Face(FaceSupport),
    /// A mesh: the query divides by the area of the facets within R that
    /// face its way (each cut exactly; a flat stretch πR²; past a convex
    /// edge the facets beyond it while they face the same way; never the
    /// underside of a plate thinner than R, nor a wall at a right angle —
    /// the arrivals counted are the same: `VisibilityMap::for_surface`).
    Mesh { area: f64 },
}

/// The kernel of a surface query at `pos` on face `local_face` of `body`;
/// `facing` is the surface's normal on the observer's side, `inside` says
/// that side is the body's.
pub fn surface_kernel(
    scene: &Scene,
    body: usize,
    local_face: u32,
    pos: DVec3,
    r: f64,
    facing: DVec3,
    inside: bool,
) -> SurfaceKernel {
    match &scene.bodies[body].shape {
        BodyShape::Box(bx) => SurfaceKernel::Face(face_support(
            scene,
            body,
            bx,
            local_face as usize,
            pos,
            r,
            facing,
        )),
        BodyShape::Mesh(m) => SurfaceKernel::Mesh {
            area: match m.near(pos, r) {
                Near::Clear | Near::Plane(_) => std::f64::consts::PI * r * r,
                Near::Complex => m.area_within(pos, r, facing, inside),
            },
        },
    }
}

/// A box face's support for a query at `pos`: the face, cut at the outline
/// of a box standing over it on the side `facing` points to, less than `r`
/// away along the normal (a box farther off casts a penumbra wider than the
/// kernel), whose outline comes within 2r of the query — so that every
/// arrival the query counts sees the same cut in its own disc. Of several,
/// the one over the query first (a sheet's query under its guide keeps to
/// the guide), then the nearest. Box bodies only: a mesh over a box face is
/// not looked for.
fn face_support(
    scene: &Scene,
    body: usize,
    bx: &AaBox,
    local_face: usize,
    pos: DVec3,
    r: f64,
    facing: DVec3,
) -> FaceSupport {
    let face = FaceSupport::of_face(bx, local_face);
    let axis = local_face / 2;
    let up = facing[axis] > 0.0;
    let mut best: Option<(f64, FaceSupport)> = None;
    for (b, other) in scene.bodies.iter().enumerate() {
        let BodyShape::Box(ob) = &other.shape else {
            continue;
        };
        // Its near face's height over the face, on the observer's side.
        let h = if up {
            ob.min[axis] - pos[axis]
        } else {
            pos[axis] - ob.max[axis]
        };
        if b == body || !(h > 0.0 && h < r) || !face.outline_within(ob, pos, 2.0 * r) {
            continue;
        }
        let cut = face.cut_by(ob, pos);
        let over = |s: &FaceSupport| s.cut.is_some_and(|c| c.inside);
        if best
            .as_ref()
            .is_none_or(|(hb, sb)| (over(&cut), -h) > (over(sb), -*hb))
        {
            best = Some((h, cut));
        }
    }
    best.map_or(face, |(_, s)| s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Which queries on a sheet 0.1 mm under a guide get the guide's outline
    /// as their cut: those within 2R of it, under it or beside it (by a
    /// corner too), not those farther in, nor any when the guide stands
    /// farther than R above (the areas on each side:
    /// geometry/face_support.rs).
    #[test]
    fn a_sheet_kernel_is_cut_by_the_guide_over_it() {
        let json = r#"{ "name": "t", "ambient": "air",
          "bodies": [
            { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "pmma" },
            { "name": "sheet", "shape": { "type": "box", "center": [0, 0, -2.6], "size": [104, 64, 1] },
              "finish": { "type": "lambertian", "reflectance": 0.9 } } ],
          "sources": [ { "type": "led", "name": "l", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1],
            "size": [1, 1], "pattern": { "type": "lambertian" }, "flux": { "w": 1 },
            "spectrum": { "type": "monochromatic", "wavelength_nm": 555 } } ] }"#;
        let cut_at = |json: &str, pos: DVec3| {
            let d = crate::device::Device::from_json(json, "t.json", std::path::Path::new("."))
                .unwrap();
            let scene = Scene::build(&d, "t.json").unwrap();
            let sheet = scene.bodies.iter().position(|b| b.name == "sheet").unwrap();
            // Face +z (BoxFace order ±x, ±y, ±z), R 2.5 mm.
            match surface_kernel(&scene, sheet, 4, pos, 2.5, DVec3::Z, false) {
                SurfaceKernel::Face(s) => s.cut.map(|c| c.inside),
                SurfaceKernel::Mesh { .. } => panic!("a box face's kernel"),
            }
        };
        for (x, y, cut) in [
            (49.0, 0.0, Some(true)),
            (51.0, 0.0, Some(false)),
            (49.0, 29.0, Some(true)),
            (51.5, 31.5, Some(false)),
            (46.0, 0.0, Some(true)),
            (44.0, 0.0, None),
            (0.0, 0.0, None),
        ] {
            assert_eq!(cut_at(json, DVec3::new(x, y, -2.1)), cut, "at ({x}, {y})");
        }
        // The guide 3 mm above instead: farther than R, no cut.
        let far = json.replace("[0, 0, -2.6]", "[0, 0, -5.5]");
        assert_eq!(cut_at(&far, DVec3::new(49.0, 0.0, -5.0)), None);
    }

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
