//! Shape tests used while the scene is built: volumes, containment,
//! overlap and contact between boxes and meshes.

use glam::DVec3;

use super::BodyShape;
use crate::geometry::AaBox;

pub(super) fn shape_volume(s: &BodyShape) -> f64 {
    match s {
        BodyShape::Box(b) => b.volume(),
        BodyShape::Mesh(m) => m.volume(),
    }
}

pub(super) fn shape_contains_point(s: &BodyShape, p: DVec3) -> bool {
    match s {
        BodyShape::Box(b) => b.contains(p),
        BodyShape::Mesh(m) => m.contains(p),
    }
}

pub(super) fn shape_points(s: &BodyShape) -> Vec<DVec3> {
    match s {
        BodyShape::Box(b) => (0..8)
            .map(|k| {
                DVec3::new(
                    if k & 1 == 0 { b.min.x } else { b.max.x },
                    if k & 2 == 0 { b.min.y } else { b.max.y },
                    if k & 4 == 0 { b.min.z } else { b.max.z },
                )
            })
            .collect(),
        BodyShape::Mesh(m) => m.vertices().collect(),
    }
}

pub(super) fn bounds(s: &BodyShape) -> AaBox {
    match s {
        BodyShape::Box(b) => *b,
        BodyShape::Mesh(m) => AaBox {
            min: m.min,
            max: m.max,
        },
    }
}

/// Does `outer` contain all of `inner`?
pub(super) fn contains_body(outer: &BodyShape, inner: &BodyShape) -> bool {
    match (outer, inner) {
        (BodyShape::Box(a), _) => a.contains_box(&bounds(inner)),
        (BodyShape::Mesh(m), _) => {
            bounds(outer).contains_box(&bounds(inner))
                && shape_points(inner).iter().all(|&p| m.contains(p))
        }
    }
}

/// Do the two solids share interior volume without one containing the other?
pub(super) fn partially_overlap(a: &BodyShape, b: &BodyShape) -> bool {
    if !bounds(a).overlaps(&bounds(b)) {
        return false;
    }
    match (a, b) {
        (BodyShape::Box(_), BodyShape::Box(_)) => true,
        _ => {
            let strictly_inside = |s: &BodyShape, p: DVec3| {
                let bb = bounds(s);
                p.cmpgt(bb.min).all() && p.cmplt(bb.max).all() && shape_contains_point(s, p)
            };
            shape_points(a).iter().any(|&p| strictly_inside(b, p))
                || shape_points(b).iter().any(|&p| strictly_inside(a, p))
        }
    }
}

/// Where the segment p→q (length > 0) crosses the surface of `b` strictly
/// between its ends (margin `eps` at each end)?
pub(super) fn segment_crosses(b: &BodyShape, p: DVec3, q: DVec3, eps: f64) -> bool {
    let len = (q - p).length();
    if len <= 2.0 * eps {
        return false;
    }
    let d = (q - p) / len;
    match b {
        BodyShape::Mesh(m) => m
            .intersect(p, d, len - eps, None)
            .is_some_and(|h| h.t > eps),
        BodyShape::Box(bx) => {
            // The line's interval inside the box (slabs); a crossing is an end of it within the segment.
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for a in 0..3 {
                if d[a] == 0.0 {
                    if p[a] < bx.min[a] || p[a] > bx.max[a] {
                        return false;
                    }
                    continue;
                }
                let (u, v) = ((bx.min[a] - p[a]) / d[a], (bx.max[a] - p[a]) / d[a]);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
            t0 <= t1 && [t0, t1].iter().any(|&t| t > eps && t < len - eps)
        }
    }
}

/// The edges of a body's surface (a box's twelve, a mesh's triangles').
pub(super) fn shape_edges(s: &BodyShape) -> Vec<(DVec3, DVec3)> {
    match s {
        BodyShape::Box(_) => {
            let c = shape_points(s);
            let mut out = Vec::new();
            for i in 0..8usize {
                for bit in [1usize, 2, 4] {
                    if i & bit == 0 {
                        out.push((c[i], c[i | bit]));
                    }
                }
            }
            out
        }
        BodyShape::Mesh(m) => m.edges().collect(),
    }
}

/// Distance from p to the surface of `b` is below `tol`.
pub(super) fn on_surface(b: &BodyShape, p: DVec3, tol: f64) -> bool {
    match b {
        BodyShape::Mesh(m) => m.any_within(p, tol),
        BodyShape::Box(bx) => {
            if bx.contains(p) {
                (p - bx.min).min(bx.max - p).min_element() < tol
            } else {
                bx.distance(p) < tol
            }
        }
    }
}

/// How two bodies of which one is a mesh may not meet: their surfaces cross
/// (neither inside the other nor apart), or they touch or coincide (a
/// shared wall: rays leak between the two meshes' rounding).
pub(super) fn mesh_contact(a: &BodyShape, b: &BodyShape) -> Option<&'static str> {
    let (ba, bb) = (bounds(a), bounds(b));
    let scale = (ba.max - ba.min)
        .max_element()
        .max((bb.max - bb.min).max_element());
    let tol = 1e-7 * scale;
    let grown = AaBox {
        min: bb.min - DVec3::splat(tol),
        max: bb.max + DVec3::splat(tol),
    };
    if !ba.overlaps(&grown) {
        return None;
    }
    let eps = 1e-9 * scale;
    let crosses = |x: &BodyShape, y: &BodyShape| {
        shape_edges(x)
            .iter()
            .any(|&(p, q)| segment_crosses(y, p, q, eps))
    };
    if crosses(a, b) || crosses(b, a) {
        return Some("its surface crosses");
    }
    let touches =
        |x: &BodyShape, y: &BodyShape| shape_points(x).iter().any(|&p| on_surface(y, p, tol));
    if touches(a, b) || touches(b, a) {
        return Some("it touches or coincides with");
    }
    None
}
