//! Where a surface kernel stops on a box face: the outline of a box standing
//! over it (docs/method.md §3, surface estimator).

use glam::DVec3;

/// The outline of a box standing over a box face within the kernel radius
/// (a guide 0.1 mm above its reflector sheet): the irradiance of the face
/// jumps across it — under the box the face sees the box's near face, beside
/// it open space and the box's sides — so a surface kernel straddling it
/// averages two different irradiances (a sheet a little larger than its
/// guide read the map's far-edge column +22 %, its lit edge +13 %, against
/// the forward-only estimate). The kernel keeps the side of the outline its
/// query lies on: its area is counted there, and only arrivals there score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// The box's extent across the face (the face's normal axis unbounded).
    pub min: DVec3,
    pub max: DVec3,
    /// The face's two tangent axes.
    pub axes: [u8; 2],
    /// Whether the query lies under the box.
    pub inside: bool,
}

impl Footprint {
    #[inline]
    pub fn covers(&self, x: DVec3) -> bool {
        self.axes.iter().all(|&a| {
            let a = a as usize;
            x[a] >= self.min[a] && x[a] <= self.max[a]
        })
    }

    /// Does an arrival at x lie on the query's side of the outline?
    #[inline]
    pub fn same_side(&self, x: DVec3) -> bool {
        self.covers(x) == self.inside
    }
}
