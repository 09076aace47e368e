//! Where a surface kernel counts on a box face (docs/method.md §2, eq. 2):
//! the face's rectangle, cut at the outline of a box standing over the face
//! nearer than the kernel's radius. Each arrival divides by its own disc's
//! part of that support.

use glam::{DVec2, DVec3};

use super::aabox::AaBox;
use super::disc::rect_in_disc;

/// An axis-aligned rectangle in a face's two tangent axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub lo: DVec2,
    pub hi: DVec2,
}

impl Rect {
    fn holds(&self, c: DVec2) -> bool {
        c.cmpge(self.lo).all() && c.cmple(self.hi).all()
    }

    fn overlap(&self, o: &Rect) -> Rect {
        Rect {
            lo: self.lo.max(o.lo),
            hi: self.hi.min(o.hi),
        }
    }
}

/// The outline of a box standing over the face (a guide 0.1 mm above its
/// reflector sheet): the face's irradiance jumps across it — under the box
/// the face sees the box's near face, beside it open space and the box's
/// sides, lit by the light the box's edges throw out — so a kernel keeps to
/// one side of it (a sheet 2 mm larger than its guide read the map's
/// far-edge column +22 %, its lit edge +12 %, against the forward-only
/// estimate, when its discs straddled the outline).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cut {
    pub outline: Rect,
    /// Whether the query lies under the box.
    pub inside: bool,
}

/// A box face's kernel support: its rectangle, and the side of a box's
/// outline the query lies on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceSupport {
    /// The face's tangent axes (`AaBox::tangent_axes`).
    pub axes: [u8; 2],
    pub face: Rect,
    pub cut: Option<Cut>,
}

impl FaceSupport {
    /// Face `local` of `bx`, uncut.
    pub fn of_face(bx: &AaBox, local: usize) -> FaceSupport {
        let axes = AaBox::tangent_axes(local / 2);
        FaceSupport {
            axes: axes.map(|a| a as u8),
            face: Rect {
                lo: DVec2::new(bx.min[axes[0]], bx.min[axes[1]]),
                hi: DVec2::new(bx.max[axes[0]], bx.max[axes[1]]),
            },
            cut: None,
        }
    }

    /// A point's coordinates in the face's tangent axes.
    #[inline]
    pub fn coords(&self, x: DVec3) -> DVec2 {
        DVec2::new(x[self.axes[0] as usize], x[self.axes[1] as usize])
    }

    /// The outline of `other` across the face, the query at `at` keeping its
    /// side.
    pub fn cut_by(self, other: &AaBox, at: DVec3) -> FaceSupport {
        let outline = Rect {
            lo: self.coords(other.min),
            hi: self.coords(other.max),
        };
        FaceSupport {
            cut: Some(Cut {
                outline,
                inside: outline.holds(self.coords(at)),
            }),
            ..self
        }
    }

    /// Is the point's distance to the outline of `other` below `d` (in the
    /// face's plane)? Its disc of radius d then reaches across.
    pub fn outline_within(&self, other: &AaBox, x: DVec3, d: f64) -> bool {
        let (lo, hi, c) = (
            self.coords(other.min),
            self.coords(other.max),
            self.coords(x),
        );
        let out = (lo - c).max(c - hi).max(DVec2::ZERO);
        let margin = (c - lo).min(hi - c).min_element();
        out.length_squared() < d * d && margin < d
    }

    /// Does an arrival at x (on the face) count: is it on the query's side?
    #[inline]
    pub fn counts(&self, x: DVec3) -> bool {
        self.cut
            .is_none_or(|c| c.outline.holds(self.coords(x)) == c.inside)
    }

    /// The part of the disc of radius r about x (on the face) in the
    /// support, exactly: the face's rectangle, less (or only) its overlap
    /// with the outline.
    pub fn disc_area(&self, x: DVec3, r: f64) -> f64 {
        let c = self.coords(x);
        let whole = rect_in_disc(self.face.lo, self.face.hi, c, r);
        match self.cut {
            None => whole,
            Some(cut) => {
                let o = self.face.overlap(&cut.outline);
                let under = rect_in_disc(o.lo, o.hi, c, r);
                if cut.inside {
                    under
                } else {
                    (whole - under).max(0.0)
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sheet 104 × 64 mm under a 100 × 60 mm guide: a query by the
    /// guide's edge keeps to its side, arrivals and area alike, against a
    /// count of points over the disc.
    #[test]
    fn a_sheet_under_a_guide_keeps_each_kernel_to_its_side() {
        let sheet =
            AaBox::from_center_size(DVec3::new(0.0, 0.0, -2.6), DVec3::new(104.0, 64.0, 1.0));
        let guide = AaBox::from_center_size(DVec3::ZERO, DVec3::new(100.0, 60.0, 4.0));
        let top = FaceSupport::of_face(&sheet, 4);
        let z = -2.1;
        let p = |x: f64, y: f64| DVec3::new(x, y, z);
        let r = 2.5;
        assert!(top.outline_within(&guide, p(49.0, 0.0), r));
        assert!(top.outline_within(&guide, p(51.0, 0.0), r));
        assert!(!top.outline_within(&guide, p(0.0, 0.0), r));
        assert!(!top.outline_within(&guide, p(53.0, 0.0), r));
        for (x, y) in [
            (49.0, 0.0),
            (51.0, 0.0),
            (49.0, 29.0),
            (51.5, 31.5),
            (0.0, 0.0),
        ] {
            let s = top.cut_by(&guide, p(x, y));
            let mine = x.abs() <= 50.0 && y.abs() <= 30.0;
            assert_eq!(s.cut.unwrap().inside, mine);
            assert!(s.counts(p(x, y)));
            assert_eq!(s.counts(p(49.9, 5.0)), mine);
            assert_eq!(s.counts(p(50.1, 5.0)), !mine);
            let n = 1000;
            let mut count = 0usize;
            for i in 0..n {
                for j in 0..n {
                    let (px, py) = (
                        x - r + 2.0 * r * (i as f64 + 0.5) / n as f64,
                        y - r + 2.0 * r * (j as f64 + 0.5) / n as f64,
                    );
                    let on_sheet = px.abs() <= 52.0 && py.abs() <= 32.0;
                    let under = px.abs() <= 50.0 && py.abs() <= 30.0;
                    if (px - x).powi(2) + (py - y).powi(2) < r * r && on_sheet && under == mine {
                        count += 1;
                    }
                }
            }
            let grid = count as f64 * (2.0 * r / n as f64).powi(2);
            let area = s.disc_area(p(x, y), r);
            assert!(
                (area / grid - 1.0).abs() < 2e-3,
                "({x}, {y}): {area} vs {grid}"
            );
        }
    }
}
