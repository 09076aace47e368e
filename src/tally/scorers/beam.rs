//! Point–beam estimator (docs/method.md §3, eq. 4): a forward segment deposits
//! β p(wi→wo) Φ ℓ / V into every volume query whose sphere it crosses, ℓ the chord.

use super::Segment;
use crate::tally::ray::RayTally;
use crate::tally::visibility::VisibilityMap;
use crate::tally::{Estimator, Layout, Unit};

#[inline]
pub(super) fn score(
    l: &Layout,
    m: usize,
    vis: &VisibilityMap,
    t: &mut RayTally,
    e: &Segment,
    phase: &impl super::Phase,
) {
    let cells = l.map_cells[m];
    vis.for_segment(e.pos, e.dir, e.len, e.region, |q, chord_over_v| {
        t.deposits += 1;
        let c = vis.weight(&q.beta, q.col, q.medium, e.at)
            * phase(q.wo, vis.row(q.row))
            * e.w
            * chord_over_v;
        t.add(
            l.map(m, Estimator::Beam, Unit::W, q.cell as usize),
            cells,
            c,
        );
    });
}
