//! Point–point estimator (docs/method.md §3, eq. 3): a forward collision at x
//! deposits β p(wi→wo) Φ / (σ_t V) into every volume query whose sphere holds x.

use super::Collision;
use crate::tally::ray::RayTally;
use crate::tally::visibility::VisibilityMap;
use crate::tally::{Estimator, Layout, Unit};

#[inline]
pub(super) fn score(
    l: &Layout,
    m: usize,
    vis: &VisibilityMap,
    t: &mut RayTally,
    e: &Collision,
    phase: &impl super::Phase,
) {
    let cells = l.map_cells[m];
    vis.for_point(e.pos, e.region, |q, inv_v| {
        t.deposits += 1;
        let c =
            vis.weight(&q.beta, q.col, q.medium, e.at) * phase(q.wo, vis.row(q.row)) * e.w * inv_v
                / e.sigma_t;
        t.add(
            l.map(m, Estimator::Point, Unit::W, q.cell as usize),
            cells,
            c,
        );
    });
}
