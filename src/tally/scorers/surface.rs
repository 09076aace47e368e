//! Surface estimator (docs/method.md §2, eq. 2): a forward ray arriving at a
//! diffuse point gives its flux to every surface query of that face within R
//! on the arrival side, divided by the kernel's area — on a box face its own
//! disc's part of the query's support, on a mesh the query's (already in its
//! weight).

use super::Arrival;
use crate::geometry::face_support::FaceSupport;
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
    let r = vis.radii.area;
    // 1/A of the arrival's own disc, made once per support it meets.
    let mut last: Option<(FaceSupport, f64)> = None;
    vis.for_surface(e.pos, e.face, e.region, e.normal, |q| {
        let inv_a = match q.support {
            None => 1.0,
            Some(s) => match last {
                Some((ls, inv)) if ls == s => inv,
                _ => {
                    let inv = 1.0 / s.disc_area(e.pos, r);
                    last = Some((s, inv));
                    inv
                }
            },
        };
        if !inv_a.is_finite() {
            return;
        }
        t.deposits += 1;
        let c = vis.weight(&q.beta, q.col, NO_MEDIUM, e.at) * e.w * inv_a;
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
