//! Printed dots given one by one (a printer's layout, such as the one
//! `lightguide dots` writes): discs on a box face, traced as geometry — a
//! point of the face is printed where it lies inside a dot, bare elsewhere —
//! instead of the coverage table's average (coverage.rs). A uniform grid in
//! the face plane, of cells at least as wide as the largest dot and about
//! one per dot, lists the dots overlapping each cell, so a lookup tests the
//! few dots of one cell.

use glam::DVec3;

/// One dot: centre (u, v) in mm from the face's origin along its unit axes,
/// and radius in mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dot {
    pub u_mm: f64,
    pub v_mm: f64,
    pub radius_mm: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PrintedDots {
    /// The face rectangle: origin + a eu + b ev, a ∈ [0, size[0]], b ∈ [0, size[1]] mm.
    pub origin: DVec3,
    pub eu: DVec3,
    pub ev: DVec3,
    pub size_mm: [f64; 2],
    pub dots: Vec<Dot>,
    /// The file they came from (for the plan and reports).
    pub file: String,
    cell_mm: f64,
    grid: [usize; 2],
    /// Dots overlapping grid cell k: ids[starts[k]..starts[k + 1]].
    starts: Vec<u32>,
    ids: Vec<u32>,
}

impl PrintedDots {
    /// `u`, `v`: the face's edge vectors (their lengths are its size).
    pub fn new(origin: DVec3, u: DVec3, v: DVec3, dots: Vec<Dot>, file: String) -> PrintedDots {
        let size_mm = [u.length(), v.length()];
        let largest = dots.iter().map(|d| 2.0 * d.radius_mm).fold(0.0, f64::max);
        // Cells no smaller than the largest dot (a dot overlaps ≤ 4 cells)
        // and about one per dot: the index's size follows the file's, not
        // the face's over the smallest dot.
        let per_dot = (size_mm[0] * size_mm[1] / dots.len().max(1) as f64).sqrt();
        let cell_mm = largest.max(per_dot).max(1e-6);
        let grid = [
            ((size_mm[0] / cell_mm).ceil() as usize).max(1),
            ((size_mm[1] / cell_mm).ceil() as usize).max(1),
        ];
        let cell_of = |x: f64, n: usize| ((x / cell_mm).floor().max(0.0) as usize).min(n - 1);
        let cells_of = |d: &Dot| {
            let (i0, i1) = (
                cell_of(d.u_mm - d.radius_mm, grid[0]),
                cell_of(d.u_mm + d.radius_mm, grid[0]),
            );
            let (j0, j1) = (
                cell_of(d.v_mm - d.radius_mm, grid[1]),
                cell_of(d.v_mm + d.radius_mm, grid[1]),
            );
            (j0..=j1).flat_map(move |j| (i0..=i1).map(move |i| j * grid[0] + i))
        };
        // Counting sort into one id list per cell (ids[starts[k]..starts[k + 1]]).
        let mut starts = vec![0u32; grid[0] * grid[1] + 1];
        for d in &dots {
            for k in cells_of(d) {
                starts[k + 1] += 1;
            }
        }
        for k in 1..starts.len() {
            starts[k] += starts[k - 1];
        }
        let mut fill = starts.clone();
        let mut ids = vec![0u32; starts[starts.len() - 1] as usize];
        for (id, d) in dots.iter().enumerate() {
            for k in cells_of(d) {
                ids[fill[k] as usize] = id as u32;
                fill[k] += 1;
            }
        }
        PrintedDots {
            origin,
            eu: u.normalize(),
            ev: v.normalize(),
            size_mm,
            dots,
            file,
            cell_mm,
            grid,
            starts,
            ids,
        }
    }

    /// Whether the face point p (on or near the face) lies inside a dot.
    pub fn covers(&self, p: DVec3) -> bool {
        let d = p - self.origin;
        let (a, b) = (d.dot(self.eu), d.dot(self.ev));
        if !(a >= 0.0 && b >= 0.0 && a <= self.size_mm[0] && b <= self.size_mm[1]) {
            return false;
        }
        let i = ((a / self.cell_mm) as usize).min(self.grid[0] - 1);
        let j = ((b / self.cell_mm) as usize).min(self.grid[1] - 1);
        let k = j * self.grid[0] + i;
        self.ids[self.starts[k] as usize..self.starts[k + 1] as usize]
            .iter()
            .any(|&id| {
                let dot = &self.dots[id as usize];
                let (du, dv) = (a - dot.u_mm, b - dot.v_mm);
                du * du + dv * dv <= dot.radius_mm * dot.radius_mm
            })
    }

    /// The dots' summed area over the face's (overlaps counted twice).
    pub fn area_fraction(&self) -> f64 {
        let a: f64 = self
            .dots
            .iter()
            .map(|d| std::f64::consts::PI * d.radius_mm * d.radius_mm)
            .sum();
        a / (self.size_mm[0] * self.size_mm[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point is covered exactly where it lies within a dot's radius,
    /// whichever grid cell the dot's centre is in; the covered fraction of
    /// a fine sample of the face is the dots' area over the face's.
    #[test]
    fn a_point_is_printed_exactly_inside_a_dot() {
        let dots = vec![
            Dot {
                u_mm: 1.0,
                v_mm: 1.0,
                radius_mm: 0.5,
            },
            Dot {
                u_mm: 3.7,
                v_mm: 2.0,
                radius_mm: 0.25,
            },
        ];
        let p = PrintedDots::new(
            DVec3::new(-2.0, -1.5, 1.0),
            DVec3::new(4.0, 0.0, 0.0),
            DVec3::new(0.0, 3.0, 0.0),
            dots.clone(),
            "t.csv".into(),
        );
        let at = |a: f64, b: f64| p.covers(DVec3::new(-2.0 + a, -1.5 + b, 1.0));
        assert!(at(1.0, 1.0) && at(1.49, 1.0) && !at(1.51, 1.0));
        assert!(at(3.7, 2.24) && !at(3.7, 2.26) && at(3.46, 2.0));
        assert!(!at(2.5, 2.5) && !at(-0.1, 1.0));
        let n = 800;
        let mut hits = 0;
        for i in 0..n {
            for j in 0..n {
                if at(
                    4.0 * (i as f64 + 0.5) / n as f64,
                    3.0 * (j as f64 + 0.5) / n as f64,
                ) {
                    hits += 1;
                }
            }
        }
        let sampled = hits as f64 / (n * n) as f64;
        assert!((sampled - p.area_fraction()).abs() < 2e-4, "{sampled}");
    }
}
