//! The area of a triangle inside a disc, exactly: the sum over its edges of
//! the signed area of disc ∩ triangle (centre, a, b), each a fan of straight
//! pieces (inside the circle) and circular sectors (outside it). The surface
//! estimator's kernel on a mesh (transport/kernel.rs) sums it over the
//! triangles within R; the ray estimator's kernel (geometry/section.rs) the
//! polygon a box's section makes.

use glam::DVec2;

/// Area of the triangle `t` (2-D, coordinates relative to the disc's centre)
/// inside the disc of radius r.
pub fn triangle_in_disc(t: [DVec2; 3], r: f64) -> f64 {
    (edge_fan(t[0], t[1], r) + edge_fan(t[1], t[2], r) + edge_fan(t[2], t[0], r)).abs()
}

/// Area of a simple polygon (2-D, vertices in order, relative to the disc's
/// centre) inside the disc of radius r: the same sum of edge fans.
pub fn polygon_in_disc(poly: &[DVec2], r: f64) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| edge_fan(poly[i], poly[(i + 1) % n], r))
        .sum::<f64>()
        .abs()
}

/// Area of the axis-aligned rectangle [lo, hi] inside the disc of radius r
/// about c, exactly: the whole disc, nothing, or the rectangle's polygon
/// clipped by its edge fans.
pub fn rect_in_disc(lo: DVec2, hi: DVec2, c: DVec2, r: f64) -> f64 {
    if hi.x <= lo.x || hi.y <= lo.y {
        return 0.0;
    }
    if c.x - r >= lo.x && c.x + r <= hi.x && c.y - r >= lo.y && c.y + r <= hi.y {
        return std::f64::consts::PI * r * r;
    }
    let (dx, dy) = ((lo.x - c.x).max(c.x - hi.x), (lo.y - c.y).max(c.y - hi.y));
    if dx.max(0.0).powi(2) + dy.max(0.0).powi(2) >= r * r {
        return 0.0;
    }
    let corners = [
        DVec2::new(lo.x, lo.y) - c,
        DVec2::new(hi.x, lo.y) - c,
        DVec2::new(hi.x, hi.y) - c,
        DVec2::new(lo.x, hi.y) - c,
    ];
    polygon_in_disc(&corners, r)
}

/// Signed area of disc(0, r) ∩ triangle (0, p, q).
fn edge_fan(p: DVec2, q: DVec2, r: f64) -> f64 {
    let sector = |u: DVec2, v: DVec2| 0.5 * r * r * u.perp_dot(v).atan2(u.dot(v));
    let straight = |u: DVec2, v: DVec2| 0.5 * u.perp_dot(v);
    let d = q - p;
    let a = d.length_squared();
    if a == 0.0 {
        return 0.0;
    }
    // |p + t d|² = r²: t = (−b ± √(b² − a c))/a.
    let b = p.dot(d);
    let c = p.length_squared() - r * r;
    let disc = b * b - a * c;
    if disc <= 0.0 {
        return sector(p, q);
    }
    let s = disc.sqrt();
    let (t0, t1) = (((-b - s) / a).max(0.0), ((-b + s) / a).min(1.0));
    if t0 >= t1 {
        return sector(p, q);
    }
    let (u, v) = (p + t0 * d, p + t1 * d);
    sector(p, u) + straight(u, v) + sector(v, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rectangle's part of a disc: the whole disc inside, half on an edge,
    /// a quarter in a corner, the rectangle when it lies inside the disc,
    /// nothing beyond, and a grid count where the circle cuts two edges.
    #[test]
    fn rectangle_areas_inside_a_disc() {
        let pi = std::f64::consts::PI;
        let (lo, hi) = (DVec2::ZERO, DVec2::new(10.0, 6.0));
        let at = |x: f64, y: f64, r: f64| rect_in_disc(lo, hi, DVec2::new(x, y), r);
        assert_eq!(at(5.0, 3.0, 1.0), pi);
        assert!((at(5.0, 0.0, 1.0) - pi / 2.0).abs() < 1e-12);
        assert!((at(10.0, 6.0, 1.0) - pi / 4.0).abs() < 1e-12);
        assert!((at(5.0, 3.0, 50.0) - 60.0).abs() < 1e-9);
        assert_eq!(at(12.0, 3.0, 1.0), 0.0);
        let (c, r) = (DVec2::new(9.4, 5.7), 1.3);
        // The count's own error: up to half a grid step times the straight
        // edges' length inside the disc, ≈ 5e-4 of the area here (a 1-D
        // midpoint rule of 2e6 slices agrees with the exact area to 1e-10).
        let n = 2001;
        let mut count = 0usize;
        for i in 0..n {
            for j in 0..n {
                let p = c + r * DVec2::new(
                    -1.0 + 2.0 * (i as f64 + 0.5) / n as f64,
                    -1.0 + 2.0 * (j as f64 + 0.5) / n as f64,
                );
                if (p - c).length_squared() < r * r && p.cmpge(lo).all() && p.cmple(hi).all() {
                    count += 1;
                }
            }
        }
        let grid = count as f64 * (2.0 * r / n as f64).powi(2);
        let exact = rect_in_disc(lo, hi, c, r);
        assert!((exact / grid - 1.0).abs() < 1e-3, "{exact} vs {grid}");
        assert!((exact - 2.645_180_743_2).abs() < 1e-9, "{exact}");
    }

    #[test]
    fn triangle_areas_inside_a_disc() {
        let pi = std::f64::consts::PI;
        let tri = [
            DVec2::new(-0.3, -0.2),
            DVec2::new(0.4, -0.1),
            DVec2::new(0.0, 0.5),
        ];
        let area = 0.5 * (tri[1] - tri[0]).perp_dot(tri[2] - tri[0]).abs();
        // Wholly inside: the triangle; a huge triangle about the disc: the disc.
        assert!((triangle_in_disc(tri, 1.0) - area).abs() < 1e-14);
        let big = [
            DVec2::new(-10.0, -10.0),
            DVec2::new(10.0, -10.0),
            DVec2::new(0.0, 20.0),
        ];
        assert!((triangle_in_disc(big, 1.0) - pi).abs() < 1e-12);
        // A right triangle with its corner at the centre and legs longer than
        // r: a quarter disc.
        let corner = [DVec2::ZERO, DVec2::new(5.0, 0.0), DVec2::new(0.0, 5.0)];
        assert!((triangle_in_disc(corner, 1.0) - pi / 4.0).abs() < 1e-12);
        // Against a fine grid count for a triangle crossing the circle.
        let t = [
            DVec2::new(-0.2, -1.5),
            DVec2::new(1.4, 0.3),
            DVec2::new(-0.9, 0.8),
        ];
        let inside = |p: DVec2| {
            let s = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
            let (s0, s1, s2) = (s(t[0], t[1]), s(t[1], t[2]), s(t[2], t[0]));
            (s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) || (s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0)
        };
        let n = 2000;
        let h = 4.0 / n as f64;
        let mut count = 0usize;
        for i in 0..n {
            for j in 0..n {
                let p = DVec2::new(-2.0 + (i as f64 + 0.5) * h, -2.0 + (j as f64 + 0.5) * h);
                if p.length_squared() < 1.0 && inside(p) {
                    count += 1;
                }
            }
        }
        let grid = count as f64 * h * h;
        assert!(
            (triangle_in_disc(t, 1.0) - grid).abs() < 2e-4,
            "{} vs {grid}",
            triangle_in_disc(t, 1.0)
        );
    }
}
