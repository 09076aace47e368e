//! Ray estimator (docs/method.md §3, eq. 3b; tally/ray_queries.rs): a forward
//! collision at y deposits β e^(−σ_t M(t)) (σ_s m(x(t)) / σ_t m(y)) p(wi→wo)
//! Φ / A(y) into every observer ray passing within R of it, t its projection
//! on the ray, x(t) that point of the ray, m the concentration profile.

use super::Collision;
use crate::scene::Scene;
use crate::tally::ray::RayTally;
use crate::tally::visibility::VisibilityMap;
use crate::tally::{Estimator, Layout, Unit};

#[inline]
pub(super) fn score(
    l: &Layout,
    m: usize,
    vis: &VisibilityMap,
    scene: &Scene,
    t: &mut RayTally,
    e: &Collision,
    phase: &impl super::Phase,
) {
    let cells = l.map_cells[m];
    vis.rays.for_point(e.pos, e.region, |q, s, inv_a| {
        t.deposits += 1;
        let k = q.medium as usize;
        let profile = scene.media[k].profile.as_ref();
        // The column from the stretch's start to the projection x(t) and the
        // concentration m there (1 and M = t without a profile): the ray
        // scatters with σ_s m(x(t)), the photon collided with σ_t m(y), so
        // only the fluence is smoothed across the ray, not a jump in m.
        let (column, m_ray) = profile.map_or((s, 1.0), |p| {
            (p.column(q.origin, q.dir, s), p.mult(q.origin + s * q.dir))
        });
        // weight() holds β e^(−σ_t M_start) σ_s (unit concentration) at the
        // photon's λ; e.sigma_t is σ_t m(y) where it collided.
        let c = vis.weight(&q.beta, q.col, q.medium, e.at)
            * (-e.at.sigma_t[k] * column).exp()
            * m_ray
            * phase(q.wo(), vis.row(q.row))
            * e.w
            * inv_a
            / e.sigma_t;
        t.add(l.map(m, Estimator::Ray, Unit::W, q.cell as usize), cells, c);
    });
}
