//! A prism film (optics/film.rs `Prisms`) traced as exact geometry in one
//! period of its cross-section: straight prisms are extruded along their
//! grooves, so only the position x across the grooves (0 ≤ x < p) and the
//! height z above the substrate's top matter; leaving the period through
//! x = 0 or x = p re-enters it at the other side (the film repeats), so a
//! 200 mm film of 50 µm prisms costs what one prism does. A ray from below
//! enters the flat bottom (z = −s) at x uniform over the period; one from
//! above crosses the plane of the prisms' tops at x uniform: at the scale of
//! the device a ray's position within a period is random. The lateral offset
//! inside the film (a few pitches) is neglected, as for every film.
//!
//! Cross-section (half apex α, h = (p/2) cot α): the prism's faces are the
//! planes n_L·(x, z) = 0 with n_L = (−cos α, sin α) through (0, 0) and
//! n_R·(x − p, z) = 0 with n_R = (cos α, sin α) through (p, 0), outward
//! normals; inside the film is below both and above z = −s, a convex set,
//! so the first plane a ray inside meets is the surface; a ray in the air of
//! a groove meets a face within its segment (0 ≤ x ≤ p/2 left, p/2 ≤ x ≤ p
//! right), or leaves upward above z = h.
//!
//! A rounded apex (optics/film.rs `ApexArc`) is the arc of a circle of
//! radius ρ tangent to both faces, centred on the axis at z_c = h − ρ/sin α,
//! above the tangent height z_t = z_c + ρ sin α: the faces end at z_t, the
//! film's top is z_c + ρ, and the set inside stays convex, so a ray inside
//! leaves it at the nearest of the faces (below z_t), the circle's far
//! crossing (above z_t) and the bottom; one in the groove meets the faces'
//! segments or the circle's near crossing above z_t.

use glam::DVec3;

use super::walker::{Exit, Ior, Walker};
use crate::optics::film::{ApexArc, Prisms};
use crate::sampling::Rng;

/// Which side of the film's surface a ray is on.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Inside,
    Groove,
}

/// Prism film `pr` (across: the in-plane direction across its grooves;
/// normal: the stack's up) met by a walker in a gap of index `gap`.
pub(super) fn prism_film<W: Walker>(
    w: &mut W,
    pr: &Prisms,
    across: DVec3,
    normal: DVec3,
    gap: Ior,
    max_events: u32,
    rng: &mut Rng,
) -> Exit {
    let p = pr.pitch_mm;
    let h = pr.height_mm();
    let s = pr.substrate_mm;
    let film = Ior::Film(&pr.index);
    let half = 0.5 * pr.apex_deg.to_radians();
    let (ca, sa) = (half.cos(), half.sin());
    // Outward normals of the left and right faces, in the world.
    let n_l = -ca * across + sa * normal;
    let n_r = ca * across + sa * normal;
    let arc = pr.apex_arc();
    // The film's top, and where the faces end (the tangent points of a
    // rounded apex; the apex itself when sharp).
    let top = arc.map_or(h, |a| a.top());
    let (l_end, r_start) = arc.map_or((0.5 * p, 0.5 * p), |a| {
        (a.x_c - a.half_width, a.x_c + a.half_width)
    });
    let mut x = p * rng.uniform();
    let (mut z, mut side) = if w.dir().dot(normal) > 0.0 {
        if w.fresnel(-normal, gap, film, rng) {
            return Exit::Down;
        }
        (-s, Side::Inside)
    } else {
        (top, Side::Groove)
    };
    for _ in 0..max_events {
        let d = w.dir();
        let (dx, dz) = (d.dot(across), d.dot(normal));
        // Signed distances along the ray to each plane it approaches.
        let left = -ca * x + sa * z; // n_L·(x, z)
        let right = ca * (x - p) + sa * z; // n_R·(x − p, z)
        let (vl, vr) = (-ca * dx + sa * dz, ca * dx + sa * dz);
        let to_wall = if dx > 0.0 {
            (p - x) / dx
        } else if dx < 0.0 {
            -x / dx
        } else {
            f64::INFINITY
        };
        match side {
            Side::Inside => {
                let mut tl = if vl > 0.0 { -left / vl } else { f64::INFINITY };
                let mut tr = if vr > 0.0 { -right / vr } else { f64::INFINITY };
                let tb = if dz < 0.0 {
                    (-s - z) / dz
                } else {
                    f64::INFINITY
                };
                // A rounded apex: the faces end at the tangent height, and
                // the arc is left through the circle's far crossing.
                let ta = match &arc {
                    Some(a) => {
                        tl = below(tl, z, dz, a.z_tangent);
                        tr = below(tr, z, dz, a.z_tangent);
                        arc_crossing(a, x, z, dx, dz, true)
                    }
                    None => f64::INFINITY,
                };
                let t = tl.min(tr).min(tb).min(ta).max(0.0);
                if to_wall < t {
                    (x, z) = (if dx > 0.0 { 0.0 } else { p }, z + to_wall * dz);
                    continue;
                }
                x += t * dx;
                z += t * dz;
                if tb <= tl.min(tr).min(ta) {
                    z = -s;
                    if !w.fresnel(normal, film, gap, rng) {
                        return Exit::Down;
                    }
                } else {
                    let n_out = match &arc {
                        Some(a) if ta < tl.min(tr) => arc_normal(a, x, z, across, normal),
                        _ if tl <= tr => n_l,
                        _ => n_r,
                    };
                    if !w.fresnel(-n_out, film, gap, rng) {
                        side = Side::Groove;
                    }
                }
            }
            Side::Groove => {
                if dz > 0.0 && z >= top {
                    return Exit::Up;
                }
                // A face's plane, met within its segment.
                let seg = |dist: f64, v: f64, lo: f64, hi: f64| -> f64 {
                    if v < 0.0 {
                        let t = -dist / v;
                        let xh = x + t * dx;
                        if t >= 0.0 && (lo..=hi).contains(&xh) {
                            return t;
                        }
                    }
                    f64::INFINITY
                };
                let tl = seg(left, vl, 0.0, l_end);
                let tr = seg(right, vr, r_start, p);
                let ta = arc
                    .as_ref()
                    .map_or(f64::INFINITY, |a| arc_crossing(a, x, z, dx, dz, false));
                let t_top = if dz > 0.0 {
                    (top - z) / dz
                } else {
                    f64::INFINITY
                };
                let t = tl.min(tr).min(ta);
                if t_top < t.min(to_wall) {
                    return Exit::Up;
                }
                if to_wall < t {
                    (x, z) = (if dx > 0.0 { 0.0 } else { p }, z + to_wall * dz);
                    continue;
                }
                x += t * dx;
                z += t * dz;
                let n_out = match &arc {
                    Some(a) if ta < tl.min(tr) => arc_normal(a, x, z, across, normal),
                    _ if tl <= tr => n_l,
                    _ => n_r,
                };
                if !w.fresnel(n_out, gap, film, rng) {
                    side = Side::Inside;
                }
            }
        }
    }
    Exit::Truncated
}

/// A face's crossing at distance t kept only where it lies on the face,
/// below the rounded apex's tangent height.
#[inline]
fn below(t: f64, z: f64, dz: f64, z_tangent: f64) -> f64 {
    if t.is_finite() && z + t * dz <= z_tangent {
        t
    } else {
        f64::INFINITY
    }
}

/// Where the ray (x, z) + t (dx, dz) crosses the apex's arc (the circle
/// above its tangent height): from inside the film, the circle's far
/// crossing (it is leaving the disc); from the groove, the near one. A
/// crossing within a picometre of the start is the surface just met.
fn arc_crossing(a: &ApexArc, x: f64, z: f64, dx: f64, dz: f64, inside: bool) -> f64 {
    const EPS: f64 = 1e-9;
    let (ox, oz) = (x - a.x_c, z - a.z_c);
    let qa = dx * dx + dz * dz;
    if qa < 1e-18 {
        return f64::INFINITY;
    }
    let qb = ox * dx + oz * dz; // half the linear coefficient
    let qc = ox * ox + oz * oz - a.radius * a.radius;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let root = disc.sqrt();
    let t = if inside {
        (-qb + root) / qa
    } else {
        (-qb - root) / qa
    };
    if t > EPS && z + t * dz >= a.z_tangent {
        t
    } else {
        f64::INFINITY
    }
}

/// The arc's outward normal at (x, z), in the world.
fn arc_normal(a: &ApexArc, x: f64, z: f64, across: DVec3, normal: DVec3) -> DVec3 {
    let (nx, nz) = ((x - a.x_c) / a.radius, (z - a.z_c) / a.radius);
    (nx * across + nz * normal).normalize()
}
