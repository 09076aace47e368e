//! A box cut by a plane, and the area of a disc in that plane inside the box:
//! the ray estimator's kernel (tally/ray_queries.rs) is the disc of radius R
//! about a photon, perpendicular to the observer's ray, and it divides by the
//! part of that disc inside the query's box.

use glam::{DVec2, DVec3};

use super::aabox::AaBox;
use super::disc::polygon_in_disc;
use super::frame::Frame;

impl AaBox {
    /// Area of the disc of radius r about c, perpendicular to the unit vector
    /// n, inside the box (c inside it): πr² when the disc's extent along each
    /// axis (r √(1 − n_a²)) stays inside; the disc less its circular segments
    /// where the faces of one axis only cut it; else exactly, the box's
    /// section by the disc's plane (a convex polygon) cut by the disc.
    pub fn disc_area(&self, c: DVec3, n: DVec3, r: f64) -> f64 {
        let full = std::f64::consts::PI * r * r;
        let reach = (DVec3::ONE - n * n)
            .max(DVec3::ZERO)
            .to_array()
            .map(f64::sqrt);
        let inside = (0..3).all(|a| {
            let e = r * reach[a];
            c[a] - e >= self.min[a] && c[a] + e <= self.max[a]
        });
        if inside {
            return full;
        }
        // The face planes that cut the disc: x_a = bound meets the disc's
        // plane in a chord at distance h = |bound − c_a| / √(1 − n_a²) from c.
        // Chords of one axis are parallel and never overlap inside the disc
        // (c lies between them): the disc less their circular segments.
        let mut cut_axes = 0;
        let mut less = 0.0;
        for a in 0..3 {
            let e = r * reach[a];
            let mut cut = false;
            for d in [c[a] - self.min[a], self.max[a] - c[a]] {
                if d < e {
                    let h = d.max(0.0) / reach[a];
                    less += r * r * (h / r).min(1.0).acos() - h * (r * r - h * h).max(0.0).sqrt();
                    cut = true;
                }
            }
            cut_axes += usize::from(cut);
        }
        if cut_axes == 1 {
            return (full - less).max(0.0);
        }
        self.polygon_disc_area(c, n, r)
    }

    /// The disc's area inside the box by its section polygon, exactly.
    fn polygon_disc_area(&self, c: DVec3, n: DVec3, r: f64) -> f64 {
        let frame = Frame::from_normal(n);
        let poly: Vec<DVec2> = self
            .section(c, n)
            .into_iter()
            .map(|p| {
                let d = p - c;
                DVec2::new(d.dot(frame.s), d.dot(frame.t))
            })
            .collect();
        if poly.len() < 3 {
            return 0.0;
        }
        polygon_in_disc(&poly, r).min(std::f64::consts::PI * r * r)
    }

    /// The polygon where the plane through c with normal n cuts the box:
    /// where it crosses the box's 12 edges, in angular order about their
    /// mean (empty where the plane misses the box).
    pub fn section(&self, c: DVec3, n: DVec3) -> Vec<DVec3> {
        let corner = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        };
        let mut pts: Vec<DVec3> = Vec::with_capacity(6);
        for i in 0..8usize {
            for bit in [1usize, 2, 4] {
                let j = i | bit;
                if j == i {
                    continue;
                }
                let (a, b) = (corner(i), corner(j));
                let (da, db) = ((a - c).dot(n), (b - c).dot(n));
                // The edge crosses the plane (a vertex on it counts once:
                // from the side where its own distance is 0 and the other's > 0).
                if (da < 0.0 && db >= 0.0) || (da >= 0.0 && db < 0.0) {
                    let t = da / (da - db);
                    pts.push(a + t * (b - a));
                } else if da == 0.0 && db == 0.0 {
                    pts.push(a);
                    pts.push(b);
                }
            }
        }
        if pts.is_empty() {
            return pts;
        }
        let mid = pts.iter().copied().sum::<DVec3>() / pts.len() as f64;
        let frame = Frame::from_normal(n);
        let angle = |p: &DVec3| {
            let d = *p - mid;
            d.dot(frame.t).atan2(d.dot(frame.s))
        };
        pts.sort_by(|p, q| angle(p).total_cmp(&angle(q)));
        pts.dedup_by(|p, q| (*p - *q).length_squared() < 1e-24);
        pts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slab() -> AaBox {
        AaBox::from_center_size(DVec3::ZERO, DVec3::new(100.0, 60.0, 4.0))
    }

    /// A fine grid count (1200 × 1200 midpoints) of the disc's points inside the box.
    fn counted(bx: &AaBox, c: DVec3, n: DVec3, r: f64) -> f64 {
        let f = Frame::from_normal(n);
        let k = 1200;
        let h = 2.0 / k as f64;
        let mut hit = 0usize;
        for i in 0..k {
            for j in 0..k {
                let (u, v) = (-1.0 + (i as f64 + 0.5) * h, -1.0 + (j as f64 + 0.5) * h);
                if u * u + v * v < 1.0 && bx.contains(c + r * (u * f.s + v * f.t)) {
                    hit += 1;
                }
            }
        }
        (r * h).powi(2) * hit as f64
    }

    #[test]
    fn a_disc_inside_is_whole_and_on_a_wall_half() {
        let pi = std::f64::consts::PI;
        let bx = slab();
        assert_eq!(bx.disc_area(DVec3::ZERO, DVec3::Z, 1.5), pi * 2.25);
        // Perpendicular to z, centre on the −x wall: half; in a corner: a quarter.
        let a = bx.disc_area(DVec3::new(-50.0, 0.0, 0.0), DVec3::Z, 1.5);
        assert!((a / (pi * 2.25 / 2.0) - 1.0).abs() < 1e-12, "{a}");
        let a = bx.disc_area(DVec3::new(-50.0, -30.0, 1.0), DVec3::Z, 1.5);
        assert!((a / (pi * 2.25 / 4.0) - 1.0).abs() < 1e-12, "{a}");
        // Perpendicular to x in the 4 mm slab with r = 2.5: a band 4 mm tall.
        let a = bx.disc_area(DVec3::new(10.0, 0.0, 0.5), DVec3::X, 2.5);
        let seg = |h: f64| 2.5f64.powi(2) * (h / 2.5).acos() - h * (2.5f64.powi(2) - h * h).sqrt();
        // The +z face 1.5 from the centre cuts a segment; the −z face is 2.5 away.
        let want = pi * 6.25 - seg(1.5);
        assert!((a - want).abs() < 1e-9, "{a} {want}");
    }

    /// Cut by the two z faces only: the segments' formula is the polygon's.
    #[test]
    fn parallel_chords_take_the_segments_formula() {
        let bx = slab();
        for (c, n, r) in [
            (DVec3::new(0.0, 0.0, 0.5), DVec3::new(0.6, 0.3, 0.74), 3.0),
            (
                DVec3::new(10.0, -5.0, -1.9),
                DVec3::new(-0.2, 0.5, 0.3),
                2.0,
            ),
            (DVec3::new(0.0, 0.0, 1.99), DVec3::new(0.0, 1.0, 0.0), 2.5),
        ] {
            let n = n.normalize();
            let (a, p) = (bx.disc_area(c, n, r), bx.polygon_disc_area(c, n, r));
            assert!((a - p).abs() < 1e-9 * p, "{c} {n}: {a} vs {p}");
            assert!(a < std::f64::consts::PI * r * r);
        }
    }

    #[test]
    fn oblique_discs_match_a_grid_count() {
        let bx = slab();
        for (c, n, r) in [
            (DVec3::new(-49.0, 3.0, 1.2), DVec3::new(0.5, 0.2, 0.9), 2.5),
            (
                DVec3::new(49.5, 29.0, -1.9),
                DVec3::new(-0.3, 0.7, 0.6),
                1.0,
            ),
            (DVec3::new(0.0, 0.0, 0.0), DVec3::new(1.0, 1.0, 0.2), 3.0),
        ] {
            let n = n.normalize();
            let (a, mc) = (bx.disc_area(c, n, r), counted(&bx, c, n, r));
            assert!((a - mc).abs() < 0.003 * mc, "{c} {n}: {a} vs {mc}");
        }
    }
}
