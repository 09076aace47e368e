//! Column estimator (kernel-free, docs/method.md §3): a face map of a box
//! body holding a medium, seen along one direction v (orthographic). The
//! radiance leaving the face toward v at a point is the light arriving there
//! inside along the one direction u that refracts into v; integrated over a
//! cell, the light scattered at y reaches the cell along a specular chain:
//! from y along w₀ (u with some of its components reversed), reflected at the
//! box's faces (each reflection reverses one component), until it meets the
//! map face travelling along u, where T leaves. Planar mirrors keep the
//! flux tube's cross-section, so with dV = |u·N| dA ds the cell average is
//!
//!   L̄ = (1/A) Σ_collisions Φ (σ_s/σ_t) p(wi → w₀) e^(−σ_t(λ) M) Π R_k
//!                          · T (n_out/n_in)² / |u·N|,
//!
//! M the medium's column along the chain, R_k its reflectances (Fresnel at
//! each face, TIR included, or a mirror's), everything at the photon's own
//! wavelength (u too, when the index disperses). Each arrival at the map
//! face along u is one path; the part reflected there goes on. A chain stops
//! when its weight falls below 1e-7 of its start or after 64 reflections
//! (bias < 1e-7 relative). Under the polarized plan the chain's Mueller row
//! is built back from the observer and the deposit is D·P(wi → w₀)·S.
//!
//! It sees scattered light only: unscattered source light leaving along v and
//! diffuse faces are not in it, so the plan allows it only on a box with a
//! medium, no body inside and no diffuse face (plan::column_view).

use glam::DVec3;

use super::Collision;
use crate::geometry::aabox::BoxFace;
use crate::optics::fresnel::{inner_view, reflection_amplitudes};
use crate::optics::{Finish, fresnel};
use crate::polarization::{ObserverRow, PlaneMueller};
use crate::scene::Scene;
use crate::tally::estimator::ColumnView;
use crate::tally::map::{FaceGrid, MapGeom};
use crate::tally::ray::RayTally;
use crate::tally::{Estimator, Layout, Unit};

const MAX_REFLECTIONS: usize = 64;
const NEGLIGIBLE: f64 = 1e-7;

/// One reflection of a chain inside the box: which face, and the reflectance
/// (M11 of the Mueller matrix) — or None where the light ends (an absorber).
fn reflect_at(
    scene: &Scene,
    cv: &ColumnView,
    face: BoxFace,
    d: DVec3,
    n_in: f64,
    n_out: f64,
    lambda: f64,
) -> Option<(f64, PlaneMueller)> {
    let cos_i = d.dot(face.normal()).abs();
    match scene.faces[(cv.face_base + face as u32) as usize].finish {
        Finish::Fresnel => {
            let f = fresnel(cos_i, n_in, n_out);
            let (rp, rs) = reflection_amplitudes(cos_i, n_in, n_out, &f);
            let m = PlaneMueller::from_amplitudes(rp, rs);
            Some((m.m11, m))
        }
        Finish::Mirror { reflectance } => Some((
            reflectance.at(&scene.reflectances, lambda),
            PlaneMueller::MIRROR,
        )),
        _ => None,
    }
}

/// What one map's chains are at one wavelength: the inner view direction u,
/// the exit's transmission and Mueller matrix, and each face's reflectance
/// (a chain meets every face at the same |cos| = |u_a|: its direction is u
/// with some components reversed). A photon's λ is kept for its whole path
/// and most sources are narrow, so this is made once per λ, not per
/// collision (Scorers keeps the last one per map).
#[derive(Clone, Copy, Debug)]
pub struct Chains {
    pub lambda: f64,
    /// None: no light leaves toward the view at this λ (u would be beyond
    /// the critical angle).
    view: Option<ChainView>,
}

#[derive(Clone, Copy, Debug)]
struct ChainView {
    u: DVec3,
    n_in: f64,
    n_out: f64,
    m_exit: PlaneMueller,
    /// T (n_out/n_in)² / (|u·N| A): the deposit per unit of the chain's weight.
    scale: f64,
    /// Per face (BoxFace order): its reflectance, None where light ends there.
    reflectance: [Option<f64>; 6],
    /// Some(a) when u lies along axis a (the view along the face normal, the
    /// default): the chains are then summed in closed form (`axis_series`).
    axis: Option<usize>,
}

impl Chains {
    pub fn at(scene: &Scene, g: &MapGeom, cv: &ColumnView, lambda: f64) -> Chains {
        let view = g.face_grid().and_then(|def| {
            let (n_in, n_out) = (
                scene.index_at(cv.region, lambda),
                scene.index_at(cv.outside, lambda),
            );
            // The inner direction u that refracts into v (at this λ).
            let u = inner_view(def.view, def.normal, n_in, n_out)?;
            let cos_u = u.dot(def.normal);
            let exit = fresnel(cos_u, n_in, n_out);
            let t_exit = 1.0 - exit.r_unpolarized();
            // The masks' rule: a component under 1e-12 is not reversed.
            let mut along = (0..3).filter(|&a| u[a].abs() >= 1e-12);
            let axis = match (along.next(), along.next()) {
                (Some(a), None) => Some(a),
                _ => None,
            };
            Some(ChainView {
                axis,
                u,
                n_in,
                n_out,
                m_exit: PlaneMueller::from_amplitudes(exit.tp.into(), exit.ts.into()),
                scale: t_exit * (n_out / n_in).powi(2) / (cos_u * g.cell_area),
                reflectance: BoxFace::ALL
                    .map(|f| reflect_at(scene, cv, f, u, n_in, n_out, lambda).map(|(r, _)| r)),
            })
        });
        Chains { lambda, view }
    }
}

// Not inlined: a chain walk is long beside a call, and inlined into the
// forward loop it slowed the passes that never score it (−6 % on a
// forward-cone-only map, measured).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn score(
    l: &Layout,
    m: usize,
    g: &MapGeom,
    cv: &ColumnView,
    chains: &Chains,
    scene: &Scene,
    polarized: bool,
    t: &mut RayTally,
    e: &Collision,
    phase: &impl super::Phase,
) {
    let Some(def) = g.face_grid() else { return };
    let map_face = scene.faces[(cv.face_base + cv.face as u32) as usize].finish;
    if e.region != cv.region || !matches!(map_face, Finish::Fresnel) {
        // Light leaves toward the observer only through a bare (Fresnel) face.
        return;
    }
    let k = cv.medium;
    let (sigma_t, sigma_s) = (e.at.sigma_t[k], e.at.sigma_s[k]);
    if !(sigma_t > 0.0) {
        return;
    }
    let Some(ChainView {
        u,
        n_in,
        n_out,
        m_exit,
        scale,
        reflectance,
        axis,
    }) = chains.view
    else {
        return;
    };
    let k0 = e.w * (sigma_s / sigma_t) * scale;
    let profile = scene.media[k].profile.as_ref();
    let [nu, nv] = g.cells;
    let column = |p: DVec3, d: DVec3, s: f64| profile.map_or(s, |pr| pr.column(p, d, s));
    if let (Some(_), false) = (axis, polarized) {
        // u along an axis: the two chains (toward the map face and away from
        // it) stay on the line through the collision, summed in closed form.
        let (s_near, near) = cv.bx.exit(e.pos, u);
        let (s_far, far) = cv.bx.exit(e.pos, -u);
        let (Some(r_near), r_far) = (reflectance[near as usize], reflectance[far as usize]) else {
            return;
        };
        let at_face = e.pos + s_near * u;
        let Some(cell) = cell_of(def, nu, nv, at_face) else {
            return;
        };
        let e_near = (-sigma_t * column(e.pos, u, s_near)).exp();
        let e_far = (-sigma_t * column(e.pos, -u, s_far)).exp();
        let [toward, away] = axis_series(e_near, e_far, r_near, r_far.unwrap_or(0.0));
        let c = k0 * (toward * phase(u, None) + away * phase(-u, None));
        t.add(
            l.map(m, Estimator::Column, Unit::W, cell),
            l.map_cells[m],
            c,
        );
        return;
    }
    for mask in 0..8u32 {
        // w₀: u with the components of `mask` reversed (each distinct once).
        if (0..3).any(|a| mask & (1 << a) != 0 && u[a].abs() < 1e-12) {
            continue;
        }
        let flip = |d: DVec3| {
            DVec3::new(
                if mask & 1 != 0 { -d.x } else { d.x },
                if mask & 2 != 0 { -d.y } else { d.y },
                if mask & 4 != 0 { -d.z } else { d.z },
            )
        };
        let w0 = flip(u);
        let (mut p, mut d) = (e.pos, w0);
        let (mut col, mut refl) = (0.0, 1.0);
        for bounce in 0..=MAX_REFLECTIONS {
            let (s, face) = cv.bx.exit(p, d);
            col += column(p, d, s);
            p += s * d;
            let weight = refl * (-sigma_t * col).exp();
            if weight < NEGLIGIBLE || bounce == MAX_REFLECTIONS {
                break;
            }
            if face == cv.face && d.dot(u) > 1.0 - 1e-12 {
                // Leaves toward the observer from the cell holding p.
                if let Some(cell) = cell_of(def, nu, nv, p) {
                    let row =
                        polarized.then(|| chain_row(scene, cv, p, u, bounce, m_exit, n_in, n_out));
                    let c = k0 * weight * phase(w0, row.as_ref());
                    t.add(
                        l.map(m, Estimator::Column, Unit::W, cell),
                        l.map_cells[m],
                        c,
                    );
                }
            }
            let Some(r) = reflectance[face as usize] else {
                break;
            };
            refl *= r;
            d -= 2.0 * d.dot(face.normal()) * face.normal();
        }
    }
}

/// The map cell holding a point p of its face (None: outside the map).
#[inline]
fn cell_of(def: &FaceGrid, nu: usize, nv: usize, p: DVec3) -> Option<usize> {
    let rel = p - def.origin;
    let a = rel.dot(def.u) / def.u.length_squared() * nu as f64;
    let b = rel.dot(def.v) / def.v.length_squared() * nv as f64;
    // Truncation is floor here (a, b ≥ 0), and needs no libm call.
    (a >= 0.0 && b >= 0.0 && (a as usize) < nu && (b as usize) < nv)
        .then(|| b as usize * nu + a as usize)
}

/// The weights of the two chains on one axis, summed over their bounces:
/// toward the map face (e_n, then once more for every round trip) and away
/// from it (reflected at the far face first). With e_n, e_f the
/// transmissions e^(−σ_t M) from the collision to the near and far faces and
/// R_n, R_f their reflectances, a round trip weighs q = R_n R_f (e_n e_f)²
/// and the geometric series gives
///
///   toward = e_n / (1 − q),   away = R_f e_f² e_n / (1 − q),
///
/// what the bounce-by-bounce walk adds up (unit test), without its 1e-7 cut.
#[inline]
fn axis_series(e_near: f64, e_far: f64, r_near: f64, r_far: f64) -> [f64; 2] {
    let trip = e_near * e_far;
    let q = r_near * r_far * trip * trip;
    let sum = 1.0 / (1.0 - q);
    [e_near * sum, r_far * e_far * trip * sum]
}

/// The observer's row of the chain that leaves the map face at `exit`
/// along u after `reflections` reflections, referred to a frame ⊥ w₀ at its
/// start: walked back from the observer (D = (1, 0, 0, 0)), each Mueller
/// matrix normalized by its M11 (the scalar weight holds those).
#[allow(clippy::too_many_arguments)]
fn chain_row(
    scene: &Scene,
    cv: &ColumnView,
    exit: DVec3,
    u: DVec3,
    reflections: usize,
    m_exit: PlaneMueller,
    n_in: f64,
    n_out: f64,
) -> ObserverRow {
    let nrm = cv.face.normal();
    let mut row = ObserverRow::unpolarized(u);
    // The exit: light inside along u leaves along v (its frame's e⊥ from the face).
    let plane = |d: DVec3, n: DVec3, row: &ObserverRow| {
        let c = d.cross(n);
        if c.length_squared() > 1e-20 {
            c.normalize()
        } else {
            row.perp(d)
        }
    };
    let perp = plane(u, nrm, &row);
    let v_out = u; // the frame after exit is irrelevant: D starts unpolarized
    row.back_through(&m_exit.normalized(), perp, v_out, u);
    // Walk back along −u through the reflections, latest first.
    let (mut p, mut d) = (exit, -u);
    for _ in 0..reflections {
        let (s, face) = cv.bx.exit(p, d);
        p += s * d;
        // The light arrived along −d_new and left along −d (reversed walk).
        let d_new = d - 2.0 * d.dot(face.normal()) * face.normal();
        let (light_out, light_in) = (-d, -d_new);
        // Only the Mueller matrix is read: a mirror's does not depend on λ.
        let m = reflect_at(
            scene,
            cv,
            face,
            light_in,
            n_in,
            n_out,
            crate::spectral::LAMBDA_REF,
        )
        .map_or(PlaneMueller::MIRROR, |(_, m)| m);
        let perp = plane(light_in, face.normal(), &row);
        row.back_through(&m.normalized(), perp, light_out, light_in);
        d = d_new;
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed form against the bounces walked one by one: a chain from
    /// depth z in a slab of thickness h toward the map face at z = h
    /// deposits there each time it arrives going up.
    #[test]
    fn the_axis_series_is_the_sum_of_the_bounces() {
        for (z, h, sigma, r_near, r_far) in [
            (1.0, 4.0, 0.3, 0.0387, 0.0387),
            (3.9, 4.0, 0.01, 0.5, 0.9),
            (0.5, 2.0, 2.0, 0.2, 1.0),
            (2.0, 4.0, 0.001, 0.99, 0.0),
        ] {
            let t = |s: f64| (-sigma * s).exp();
            let walk = |up: bool| {
                let (mut zz, mut going_up, mut w, mut sum) = (z, up, 1.0, 0.0);
                for _ in 0..100_000 {
                    if going_up {
                        w *= t(h - zz);
                        zz = h;
                        sum += w;
                        w *= r_near;
                    } else {
                        w *= t(zz);
                        zz = 0.0;
                        w *= r_far;
                    }
                    going_up = !going_up;
                    if w < 1e-300 {
                        break;
                    }
                }
                sum
            };
            let [toward, away] = axis_series(t(h - z), t(z), r_near, r_far);
            for (closed, walked) in [(toward, walk(true)), (away, walk(false))] {
                assert!(
                    (closed - walked).abs() <= 1e-12 * walked.max(1e-300),
                    "z {z}: closed {closed}, walked {walked}"
                );
            }
        }
    }
}
