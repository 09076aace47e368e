//! Surface estimator (docs/method.md §3, eq. 2): a forward ray arriving at a
//! diffuse point gives its flux to every surface query of that face within R
//! on the arrival side (the query's weight already holds ρ/(π A)).

use super::Arrival;
use crate::tally::map::MapGeom;
use crate::tally::ray::RayTally;
use crate::tally::visibility::{NO_MEDIUM, VisibilityMap};
use crate::tally::{Estimator, Layout, Unit};

/// Surface queries score in whichever volume estimators the map runs, so
/// each block is a whole luminance estimate.
#[inline]
pub(super) fn score(
    l: &Layout,
    m: usize,
    g: &MapGeom,
    vis: &VisibilityMap,
    t: &mut RayTally,
    e: &Arrival,
) {
    let cells = l.map_cells[m];
    vis.for_surface(e.pos, e.face, e.region, e.normal, |q| {
        t.deposits += 1;
        let c = vis.weight(&q.beta, q.col, NO_MEDIUM, e.at) * e.w;
        for (on, est) in [
            (g.estimators.point, Estimator::Point),
            (g.estimators.beam, Estimator::Beam),
            (g.estimators.ray, Estimator::Ray),
        ] {
            if on {
                t.add(l.map(m, est, Unit::W, q.cell as usize), cells, c);
            }
        }
    });
}
