//! A prism film (optics/film.rs `Prisms`) traced as exact geometry in one
//! period of its cross-section: straight prisms are extruded along their
//! grooves, so only the position x across the grooves (0 ≤ x < p) and the
//! height z above the substrate's top matter; leaving the period through
//! x = 0 or x = p re-enters it at the other side (the film repeats), so a
//! 200 mm film of 50 µm prisms costs what one prism does. A ray from below
//! enters the flat bottom (z = −s) at x uniform over the period; one from
//! above crosses the apex plane (z = h) at x uniform: at the scale of the
//! device a ray's position within a period is random. The lateral offset
//! inside the film (a few pitches) is neglected, as for every film.
//!
//! Cross-section (half apex α, h = (p/2) cot α): the prism's faces are the
//! planes n_L·(x, z) = 0 with n_L = (−cos α, sin α) through (0, 0) and
//! n_R·(x − p, z) = 0 with n_R = (cos α, sin α) through (p, 0), outward
//! normals; inside the film is below both and above z = −s, a convex set,
//! so the first plane a ray inside meets is the surface; a ray in the air of
//! a groove meets a face within its segment (0 ≤ x ≤ p/2 left, p/2 ≤ x ≤ p
//! right), or leaves upward above z = h.

use glam::DVec3;

use super::films::{Exit, Ior, Walker};
use crate::optics::film::Prisms;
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
    let mut x = p * rng.uniform();
    let (mut z, mut side) = if w.dir().dot(normal) > 0.0 {
        if w.fresnel(-normal, gap, film, rng) {
            return Exit::Down;
        }
        (-s, Side::Inside)
    } else {
        (h, Side::Groove)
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
                let tl = if vl > 0.0 { -left / vl } else { f64::INFINITY };
                let tr = if vr > 0.0 { -right / vr } else { f64::INFINITY };
                let tb = if dz < 0.0 {
                    (-s - z) / dz
                } else {
                    f64::INFINITY
                };
                let t = tl.min(tr).min(tb).max(0.0);
                if to_wall < t {
                    (x, z) = (if dx > 0.0 { 0.0 } else { p }, z + to_wall * dz);
                    continue;
                }
                x += t * dx;
                z += t * dz;
                if tb <= tl.min(tr) {
                    z = -s;
                    if !w.fresnel(normal, film, gap, rng) {
                        return Exit::Down;
                    }
                } else {
                    let n_out = if tl <= tr { n_l } else { n_r };
                    if !w.fresnel(-n_out, film, gap, rng) {
                        side = Side::Groove;
                    }
                }
            }
            Side::Groove => {
                if dz > 0.0 && z >= h {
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
                let tl = seg(left, vl, 0.0, 0.5 * p);
                let tr = seg(right, vr, 0.5 * p, p);
                let t_top = if dz > 0.0 {
                    (h - z) / dz
                } else {
                    f64::INFINITY
                };
                let t = tl.min(tr);
                if t_top < t.min(to_wall) {
                    return Exit::Up;
                }
                if to_wall < t {
                    (x, z) = (if dx > 0.0 { 0.0 } else { p }, z + to_wall * dz);
                    continue;
                }
                x += t * dx;
                z += t * dz;
                let n_out = if tl <= tr { n_l } else { n_r };
                if !w.fresnel(n_out, gap, film, rng) {
                    side = Side::Inside;
                }
            }
        }
    }
    Exit::Truncated
}
