//! Printed-dot coverage over a box face: the fraction of the face covered by
//! white dots, tabulated on a grid of cells over the face rectangle and
//! interpolated bilinearly between cell centres (clamped at the edges), so a
//! coarse table describes a smooth printed gradient. Dots are far smaller
//! than the grid: a ray meets a dot with probability equal to the local
//! coverage.

use glam::DVec3;

/// A face's printed dots: a coverage table (dots far smaller than its
/// cells, met with the local coverage) or dots given one by one, traced as
/// geometry (optics/printed_dots.rs).
#[derive(Clone, Debug, PartialEq)]
pub enum Printing {
    Coverage(CoveragePattern),
    Dots(super::PrintedDots),
}

impl Printing {
    /// The chance that a ray meeting the face at p meets a dot: the local
    /// coverage, or 1 inside a given dot and 0 outside.
    #[inline]
    pub fn at(&self, p: DVec3) -> f64 {
        match self {
            Printing::Coverage(c) => c.at(p),
            Printing::Dots(d) => {
                if d.covers(p) {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CoveragePattern {
    /// The face rectangle: origin + s u + t v, s, t ∈ [0, 1].
    pub origin: DVec3,
    pub u: DVec3,
    pub v: DVec3,
    pub cells: [usize; 2],
    /// Coverage per cell, first index fastest, each in [0, 1].
    pub values: Vec<f64>,
}

impl CoveragePattern {
    /// Coverage at a point on (or near) the face.
    pub fn at(&self, p: DVec3) -> f64 {
        let d = p - self.origin;
        let s = d.dot(self.u) / self.u.length_squared();
        let t = d.dot(self.v) / self.v.length_squared();
        self.at_uv(s, t)
    }

    /// Coverage at face fractions (s, t).
    pub fn at_uv(&self, s: f64, t: f64) -> f64 {
        let [nu, nv] = self.cells;
        // Cell-centre coordinates: centre of cell i at (i + 0.5)/nu.
        let x = (s * nu as f64 - 0.5).clamp(0.0, (nu - 1) as f64);
        let y = (t * nv as f64 - 0.5).clamp(0.0, (nv - 1) as f64);
        let (i0, j0) = (x.floor() as usize, y.floor() as usize);
        let (i1, j1) = ((i0 + 1).min(nu - 1), (j0 + 1).min(nv - 1));
        let (fx, fy) = (x - i0 as f64, y - j0 as f64);
        let c = |i: usize, j: usize| self.values[j * nu + i];
        (c(i0, j0) * (1.0 - fx) + c(i1, j0) * fx) * (1.0 - fy)
            + (c(i0, j1) * (1.0 - fx) + c(i1, j1) * fx) * fy
    }

    /// Mean coverage over the face (the printed area fraction).
    pub fn mean(&self) -> f64 {
        // Bilinear interpolation integrates to the trapezoid-weighted mean;
        // sampled finely it is exact enough for a report figure.
        let n = 64;
        let mut sum = 0.0;
        for a in 0..n {
            for b in 0..n {
                sum += self.at_uv((a as f64 + 0.5) / n as f64, (b as f64 + 0.5) / n as f64);
            }
        }
        sum / (n * n) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_between_cell_centres_and_clamped() {
        let p = CoveragePattern {
            origin: DVec3::ZERO,
            u: DVec3::new(10.0, 0.0, 0.0),
            v: DVec3::new(0.0, 4.0, 0.0),
            cells: [2, 1],
            values: vec![0.2, 0.6],
        };
        // Centres at x = 2.5 and 7.5; clamped outside them.
        assert!((p.at(DVec3::new(1.0, 2.0, 0.0)) - 0.2).abs() < 1e-15);
        assert!((p.at(DVec3::new(2.5, 0.0, 0.0)) - 0.2).abs() < 1e-15);
        assert!((p.at(DVec3::new(5.0, 3.0, 0.0)) - 0.4).abs() < 1e-15);
        assert!((p.at(DVec3::new(9.9, 1.0, 0.0)) - 0.6).abs() < 1e-15);
        assert!((p.mean() - (0.25 * 0.2 + 0.5 * 0.4 + 0.25 * 0.6)).abs() < 1e-3);
    }
}
