//! Forward-only luminance: a ray escaping through the map's face within the
//! cone about its view direction scores L = dΦ / (dA cos θ dω) in the cell it
//! leaves from. No query points; biased by the cone's width (docs/method.md §3).

use super::Escape;
use crate::tally::estimator::Cone;
use crate::tally::map::MapGeom;
use crate::tally::ray::RayTally;
use crate::tally::{Estimator, Layout, Unit};

#[inline]
pub(super) fn score(l: &Layout, m: usize, g: &MapGeom, cone: Cone, t: &mut RayTally, e: &Escape) {
    let (Some(f), Some(def)) = (e.face, g.face_grid()) else {
        return;
    };
    if f != g.face || e.dir.dot(def.view) < cone.cos_half {
        return;
    }
    let rel = e.pos - def.origin;
    let a = rel.dot(def.u) / def.u.length_squared();
    let b = rel.dot(def.v) / def.v.length_squared();
    let [nu, nv] = g.cells;
    let (i, j) = ((a * nu as f64).floor(), (b * nv as f64).floor());
    if i >= 0.0 && j >= 0.0 && (i as usize) < nu && (j as usize) < nv {
        let cell = j as usize * nu + i as usize;
        let c = e.w / (e.dir.dot(def.normal) * g.cell_area * cone.omega_sr);
        t.add(
            l.map(m, Estimator::Forward, Unit::W, cell),
            l.map_cells[m],
            c,
        );
    }
}
