//! A medium whose concentration varies along one axis: σ_s and σ_a are both
//! multiplied by m(x_axis), piecewise constant over equal cells between
//! `lo` and `hi` (held at the end values outside), so the albedo and the
//! phase function stay and only σ_t changes. Transport works in the column
//! M(t) = ∫₀ᵗ m ds along a ray: the optical depth is σ_t M, free paths are
//! sampled in M and inverted to t exactly, cell by cell.

use glam::DVec3;

#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    pub axis: usize,
    pub lo: f64,
    pub hi: f64,
    pub values: Vec<f64>,
}

impl Profile {
    fn cell(&self, x: f64) -> usize {
        let n = self.values.len();
        let f = (x - self.lo) / (self.hi - self.lo) * n as f64;
        if f.is_nan() || f < 0.0 {
            0
        } else {
            (f as usize).min(n - 1)
        }
    }

    /// m at a point.
    pub fn mult(&self, p: DVec3) -> f64 {
        self.values[self.cell(p[self.axis])]
    }

    /// Walk o + s d for s ∈ [0, t_max): calls f(s0, s1, m) per piece of
    /// constant m (cells are crossed in order); stops when f returns false.
    fn walk(&self, o: DVec3, d: DVec3, t_max: f64, mut f: impl FnMut(f64, f64, f64) -> bool) {
        let (x0, dx) = (o[self.axis], d[self.axis]);
        let n = self.values.len() as i64;
        let w = (self.hi - self.lo) / n as f64;
        let rel = (x0 - self.lo) / w;
        // The next cell edge the ray meets, and the step between edges.
        let (mut k, step) = if dx > 0.0 {
            ((rel.floor() as i64 + 1).max(0), 1)
        } else if dx < 0.0 {
            ((rel.ceil() as i64 - 1).min(n), -1)
        } else {
            (-1, 0)
        };
        let mut s = 0.0;
        loop {
            let s_edge = if step != 0 && (0..=n).contains(&k) {
                (self.lo + k as f64 * w - x0) / dx
            } else {
                f64::INFINITY
            };
            let s1 = s_edge.max(s).min(t_max);
            let probe = if s1.is_finite() {
                0.5 * (s + s1)
            } else {
                s + 1.0
            };
            let v = self.values[self.cell(x0 + probe * dx)];
            if !f(s, s1, v) || s1 >= t_max {
                return;
            }
            s = s1;
            k += step;
        }
    }

    /// M(t) = ∫₀ᵗ m(o + s d) ds.
    pub fn column(&self, o: DVec3, d: DVec3, t: f64) -> f64 {
        let mut m = 0.0;
        self.walk(o, d, t, |a, b, v| {
            m += v * (b - a);
            true
        });
        m
    }

    /// The t < t_max with M(t) = target, if the column reaches it.
    pub fn invert(&self, o: DVec3, d: DVec3, target: f64, t_max: f64) -> Option<f64> {
        self.invert_in_cell(o, d, target, t_max).map(|(t, _)| t)
    }

    /// `invert`, with m of the cell whose column reached the target: the
    /// density there (> 0), even where t lands on the edge of a zero cell
    /// and `mult` at o + t d would read the zero.
    pub fn invert_in_cell(
        &self,
        o: DVec3,
        d: DVec3,
        target: f64,
        t_max: f64,
    ) -> Option<(f64, f64)> {
        let mut m = 0.0;
        let mut out = None;
        self.walk(o, d, t_max, |a, b, v| {
            let dm = if v > 0.0 { v * (b - a) } else { 0.0 };
            if v > 0.0 && m + dm >= target {
                out = Some((a + (target - m) / v, v));
                return false;
            }
            m += dm;
            true
        });
        out.filter(|&(t, _)| t < t_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A collision whose column runs out exactly at the edge of a zero cell
    /// has the density of the cell it was in (m = 1), not the zero beyond
    /// (which made σ_t = 0 and the point–point score infinite).
    #[test]
    fn a_collision_on_the_edge_of_a_zero_cell_keeps_its_cells_density() {
        let p = Profile {
            axis: 0,
            lo: 0.0,
            hi: 2.0,
            values: vec![1.0, 0.0],
        };
        let (t, m) = p.invert_in_cell(DVec3::ZERO, DVec3::X, 1.0, 10.0).unwrap();
        assert_eq!((t, m), (1.0, 1.0));
        assert_eq!(p.mult(DVec3::new(t, 0.0, 0.0)), 0.0);
    }

    #[test]
    fn column_and_inverse_along_and_across_the_axis() {
        let p = Profile {
            axis: 2,
            lo: 0.0,
            hi: 3.0,
            values: vec![0.5, 2.0, 1.0],
        };
        let o = DVec3::new(0.0, 0.0, -1.0);
        // Along +z from −1: 1 mm below (0.5), then 0.5, 2, 1 per mm.
        assert!((p.column(o, DVec3::Z, 5.0) - (0.5 + 0.5 + 2.0 + 1.0 + 1.0)).abs() < 1e-12);
        assert!((p.column(o, DVec3::Z, 2.5) - (0.5 + 0.5 + 1.0)).abs() < 1e-12);
        let t = p.invert(o, DVec3::Z, 2.0, 10.0).unwrap();
        assert!((t - 2.5).abs() < 1e-12, "{t}");
        assert_eq!(p.invert(o, DVec3::Z, 100.0, 10.0), None);
        // Downward from z = 4 and across the axis.
        let o2 = DVec3::new(0.0, 0.0, 4.0);
        assert!((p.column(o2, -DVec3::Z, 4.0) - (1.0 + 1.0 + 2.0 + 0.5)).abs() < 1e-12);
        let d = DVec3::new(1.0, 1.0, 0.0).normalize();
        assert!((p.column(DVec3::new(0.0, 0.0, 1.5), d, 7.0) - 14.0).abs() < 1e-12);
        // Oblique: dz = 0.5 per unit t through all cells.
        let d = DVec3::new(0.0, 3f64.sqrt() / 2.0, 0.5);
        let m = p.column(DVec3::new(0.0, 0.0, 0.0), d, 6.0);
        assert!((m - 2.0 * (0.5 + 2.0 + 1.0)).abs() < 1e-9, "{m}");
        let t = p.invert(DVec3::ZERO, d, 1.0 + 2.0, 100.0).unwrap();
        assert!((t - 3.0).abs() < 1e-9, "{t}");
    }
}
