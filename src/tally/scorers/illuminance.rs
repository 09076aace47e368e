//! Illuminance deposits (tally/illuminance.rs): the flux of a ray arriving
//! in a cell of an illuminance map, counted once per arrival.

use glam::DVec3;

use crate::tally::illuminance::IlluminanceTarget;
use crate::tally::ray::RayTally;
use crate::tally::{Layout, Unit};

/// A path piece crossing a free rectangle onto its lit side.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn crossing(
    l: &Layout,
    k: usize,
    target: &IlluminanceTarget,
    t: &mut RayTally,
    pos: DVec3,
    dir: DVec3,
    len: f64,
    w: f64,
) {
    if let Some(cell) = target.crossing(pos, dir, len) {
        t.add(l.illuminance(k, Unit::W, cell), target.n_cells(), w);
    }
}

/// A ray meeting the map's box face from outside, at `pos` on it.
#[inline]
pub(super) fn arrival(
    l: &Layout,
    k: usize,
    target: &IlluminanceTarget,
    t: &mut RayTally,
    pos: DVec3,
    w: f64,
) {
    if let Some(cell) = target.cell_at(pos) {
        t.add(l.illuminance(k, Unit::W, cell), target.n_cells(), w);
    }
}
