//! Where a surface kernel stops on a box face: the outline of a box standing
//! over it (docs/method.md §2, surface estimator).

use glam::DVec3;

use super::aabox::AaBox;

/// The outline of a box standing over a box face within the kernel radius
/// (a guide 0.1 mm above its reflector sheet): the irradiance of the face
/// jumps across it — under the box the face sees the box's near face, beside
/// it open space and the box's sides — so a surface kernel straddling it
/// averages two different irradiances (a sheet 2 mm larger than its guide
/// read the map's far-edge column +22 %, its lit edge +13 %, against the
/// forward-only estimate). The kernel keeps the side of the outline its
/// query lies on: its area is counted there, and only arrivals there score.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// The face's two tangent axes (`AaBox::tangent_axes`).
    pub axes: [u8; 2],
    /// The box's extent along each of them.
    pub lo: [f64; 2],
    pub hi: [f64; 2],
    /// Whether the query lies under the box.
    pub inside: bool,
}

impl Footprint {
    /// The outline of `bx` across a face with normal along `axis`, seen from
    /// the query at `at`.
    pub fn of(bx: &AaBox, axis: usize, at: DVec3) -> Footprint {
        let axes = AaBox::tangent_axes(axis);
        let f = Footprint {
            axes: axes.map(|a| a as u8),
            lo: axes.map(|a| bx.min[a]),
            hi: axes.map(|a| bx.max[a]),
            inside: false,
        };
        Footprint {
            inside: f.covers(at),
            ..f
        }
    }

    #[inline]
    pub fn covers(&self, x: DVec3) -> bool {
        (0..2).all(|k| {
            let c = x[self.axes[k] as usize];
            c >= self.lo[k] && c <= self.hi[k]
        })
    }

    /// Does an arrival at x lie on the query's side of the outline?
    #[inline]
    pub fn same_side(&self, x: DVec3) -> bool {
        self.covers(x) == self.inside
    }

    /// Does the outline cross the disc of radius r about p (in the face's
    /// plane: the disc neither wholly inside the rectangle nor wholly out)?
    pub fn crosses_disc(&self, p: DVec3, r: f64) -> bool {
        let c = self.axes.map(|a| p[a as usize]);
        let outside2: f64 = (0..2)
            .map(|k| (self.lo[k] - c[k]).max(c[k] - self.hi[k]).max(0.0).powi(2))
            .sum();
        let margin = (0..2)
            .map(|k| (c[k] - self.lo[k]).min(self.hi[k] - c[k]))
            .fold(f64::INFINITY, f64::min);
        outside2 < r * r && margin < r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_guide_over_a_sheet_cuts_the_discs_by_its_edges_only() {
        let guide = AaBox::from_center_size(DVec3::ZERO, DVec3::new(100.0, 60.0, 4.0));
        let f = |x: f64| Footprint::of(&guide, 2, DVec3::new(x, 0.0, -2.1));
        // Under the guide, 1 mm from its edge: inside, cut by an R of 2.5.
        assert!(f(49.0).inside && f(49.0).crosses_disc(DVec3::new(49.0, 0.0, -2.1), 2.5));
        // Beside it, and deep under it: the outline misses the disc.
        assert!(!f(53.0).inside && !f(53.0).crosses_disc(DVec3::new(53.0, 0.0, -2.1), 2.5));
        assert!(!f(0.0).crosses_disc(DVec3::new(0.0, 0.0, -2.1), 2.5));
        // Arrivals: the query's side only.
        let q = f(49.0);
        assert!(q.same_side(DVec3::new(49.9, 5.0, -2.1)));
        assert!(!q.same_side(DVec3::new(50.1, 5.0, -2.1)));
    }
}
