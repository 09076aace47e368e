//! Closed triangle meshes (from OBJ via tobj) behind an obvhs BVH. The BVH is
//! built and traversed in f32 in the mesh's own local frame (relative to its
//! centre, so f32 precision scales with the mesh, not its distance from the
//! origin); every candidate hit is re-solved in f64 (Möller–Trumbore).

use std::time::Duration;

use glam::DVec3;
use obvhs::{
    BvhBuildParams, aabb::Aabb, bvh2::Bvh2, bvh2::builder::build_bvh2_from_tris, ray::Ray,
    ray::RayHit, triangle::Triangle,
};

use super::rounding::rounding_bound;

pub struct Mesh {
    pub(super) center: DVec3,
    /// Triangles in local f64 coordinates, in BVH primitive order.
    pub(super) tris: Vec<[DVec3; 3]>,
    /// Index of each BVH-ordered triangle in the source file's order.
    source_index: Vec<u32>,
    bvh: Bvh2,
    pub min: DVec3,
    pub max: DVec3,
    /// Per BVH-ordered triangle: +1 where its winding normal (v1 − v0) ×
    /// (v2 − v0) points out of the solid, −1 where it points in
    /// (`orient_outward`).
    pub(super) outward: Vec<f64>,
    /// Triangles dropped at load because they have zero area.
    pub degenerate: usize,
    /// Hits closer than this (mm) to the ray origin are rounding, not geometry.
    t_min: f64,
}

impl std::fmt::Debug for Mesh {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Mesh")
            .field("triangles", &self.tris.len())
            .field("min", &self.min)
            .field("max", &self.max)
            .finish()
    }
}

/// The surface near a point (`Mesh::near`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Near {
    /// No triangle within the radius.
    Clear,
    /// Only triangles of one plane, at this distance from the point.
    Plane(f64),
    /// Triangles of more than one plane (an edge or corner of the mesh).
    Complex,
}

#[derive(Clone, Copy, Debug)]
pub struct MeshHit {
    pub t: f64,
    pub prim: u32,
    /// Unit geometric normal (winding-dependent sign; callers orient it).
    pub normal: DVec3,
}

/// The point of triangle v closest to p (Ericson, Real-Time Collision
/// Detection, §5.1.5: Voronoi regions of the vertices, edges and face).
fn closest_on_triangle(p: DVec3, v: &[DVec3; 3]) -> DVec3 {
    let (a, b, c) = (v[0], v[1], v[2]);
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Möller–Trumbore ray–triangle intersection in f64; returns t.
#[inline]
fn intersect_tri(o: DVec3, d: DVec3, v: &[DVec3; 3]) -> Option<f64> {
    let e1 = v[1] - v[0];
    let e2 = v[2] - v[0];
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - v[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let w = d.dot(q) * inv;
    if w < 0.0 || u + w > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

impl Mesh {
    /// Build from world-space triangles. Zero-area triangles are dropped.
    pub fn new(world_tris: Vec<[DVec3; 3]>) -> Option<Mesh> {
        let mut min = DVec3::splat(f64::INFINITY);
        let mut max = DVec3::splat(f64::NEG_INFINITY);
        for t in &world_tris {
            for v in t {
                min = min.min(*v);
                max = max.max(*v);
            }
        }
        let center = 0.5 * (min + max);
        let mut local = Vec::with_capacity(world_tris.len());
        let mut source = Vec::with_capacity(world_tris.len());
        let mut degenerate = 0;
        for (i, t) in world_tris.iter().enumerate() {
            let l = [t[0] - center, t[1] - center, t[2] - center];
            if (l[1] - l[0]).cross(l[2] - l[0]).length_squared() > 0.0 {
                local.push(l);
                source.push(i as u32);
            } else {
                degenerate += 1;
            }
        }
        if local.is_empty() {
            return None;
        }
        let f32_tris: Vec<Triangle> = local
            .iter()
            .map(|t| Triangle {
                v0: t[0].as_vec3a(),
                v1: t[1].as_vec3a(),
                v2: t[2].as_vec3a(),
            })
            .collect();
        let bvh = build_bvh2_from_tris(
            &f32_tris,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let tris = bvh
            .primitive_indices
            .iter()
            .map(|&i| local[i as usize])
            .collect();
        let source_index = bvh
            .primitive_indices
            .iter()
            .map(|&i| source[i as usize])
            .collect();
        let extent = (max - min).max_element();
        let mut mesh = Mesh {
            center,
            tris,
            source_index,
            bvh,
            outward: Vec::new(),
            min,
            max,
            degenerate,
            t_min: rounding_bound(extent),
        };
        mesh.outward = mesh.orient_outward();
        Some(mesh)
    }

    pub fn triangle_count(&self) -> usize {
        self.tris.len()
    }

    pub fn source_triangle(&self, prim: u32) -> u32 {
        self.source_index[prim as usize]
    }

    /// Nearest hit along o + t d, t > rounding bound, skipping `skip_prim`
    /// (the triangle the ray starts on).
    pub fn intersect(
        &self,
        o: DVec3,
        d: DVec3,
        t_max: f64,
        skip_prim: Option<u32>,
    ) -> Option<MeshHit> {
        let lo = o - self.center;
        let ray = Ray::new(lo.as_vec3a(), d.as_vec3a(), 0.0, f32::INFINITY);
        let mut best_t = t_max;
        let mut best_prim = u32::MAX;
        let mut hit = RayHit::none();
        let t_min = self.t_min;
        self.bvh.ray_traverse(ray, &mut hit, |_r, id| {
            if skip_prim == Some(id as u32) {
                return f32::INFINITY;
            }
            match intersect_tri(lo, d, &self.tris[id]) {
                Some(t) if t > t_min && t < best_t => {
                    best_t = t;
                    best_prim = id as u32;
                    // Round up so f32 pruning never discards a closer f64 hit.
                    (t as f32).next_up()
                }
                _ => f32::INFINITY,
            }
        });
        if best_prim == u32::MAX {
            return None;
        }
        let v = &self.tris[best_prim as usize];
        let normal = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
        Some(MeshHit {
            t: best_t,
            prim: best_prim,
            normal,
        })
    }

    /// Does any triangle come closer than `r` to `p` (world)?
    pub fn any_within(&self, p: DVec3, r: f64) -> bool {
        !matches!(self.near(p, r), Near::Clear)
    }

    /// What of the surface lies within `r` of `p` (world): nothing, one
    /// plane only, or more. BVH nodes whose (f32, padded) boxes meet the
    /// cube about p are searched; candidates are measured exactly in f64.
    /// In a closed mesh, triangles within r that are all coplanar mean the
    /// surface inside the ball is that plane alone (an edge of it inside the
    /// ball would bring the next triangle within r).
    pub fn near(&self, p: DVec3, r: f64) -> Near {
        let lo = p - self.center;
        // f32 node boxes: pad by their rounding, relative to the mesh's size.
        let size = (self.max - self.min).max_element();
        let pad = DVec3::splat(r + 1e-6 * size);
        let query = Aabb::new((lo - pad).as_vec3a(), (lo + pad).as_vec3a());
        let tol = 1e-9 * size.max(r);
        let mut plane: Option<(DVec3, f64)> = None;
        let mut out = Near::Clear;
        self.bvh.aabb_traverse(query, |bvh, node| {
            let n = &bvh.nodes[node as usize];
            for id in n.first_index..n.first_index + n.prim_count {
                let v = &self.tris[id as usize];
                if (closest_on_triangle(lo, v) - lo).length_squared() >= r * r {
                    continue;
                }
                let normal = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
                let offset = normal.dot(v[0]);
                match plane {
                    None => {
                        plane = Some((normal, offset));
                        out = Near::Plane((normal.dot(lo) - offset).abs());
                    }
                    Some((n0, o0)) => {
                        let same = (n0.dot(normal) > 1.0 - 1e-12 && (offset - o0).abs() <= tol)
                            || (n0.dot(normal) < -1.0 + 1e-12 && (offset + o0).abs() <= tol);
                        if !same {
                            out = Near::Complex;
                            return false;
                        }
                    }
                }
            }
            true
        });
        out
    }

    /// Area of the surface within `r` of `p` (world) that faces the way
    /// `facing` does: over the triangles within r whose normal on the side
    /// `facing` lies on (`inside`: the solid's side) has a positive
    /// component along it, each one's part inside the disc its plane cuts
    /// from the ball (radius √(r² − h²) about p's projection, h its
    /// distance), exactly. The far side of a plate thinner than r, or a
    /// wall meeting the surface at a right angle, faces away and is not
    /// counted: light from `facing`'s side does not arrive there.
    pub fn area_within(&self, p: DVec3, r: f64, facing: DVec3, inside: bool) -> f64 {
        let side = if inside { -1.0 } else { 1.0 };
        let lo = p - self.center;
        let size = (self.max - self.min).max_element();
        let pad = DVec3::splat(r + 1e-6 * size);
        let query = Aabb::new((lo - pad).as_vec3a(), (lo + pad).as_vec3a());
        let mut area = 0.0;
        self.bvh.aabb_traverse(query, |bvh, node| {
            let n = &bvh.nodes[node as usize];
            for id in n.first_index..n.first_index + n.prim_count {
                let v = &self.tris[id as usize];
                let normal = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
                let h = normal.dot(lo - v[0]);
                if h.abs() >= r {
                    continue;
                }
                if side * self.outward[id as usize] * normal.dot(facing) <= 0.0 {
                    continue;
                }
                let c = lo - h * normal;
                let e1 = (v[1] - v[0]).normalize();
                let e2 = normal.cross(e1);
                let flat = v.map(|x| glam::DVec2::new((x - c).dot(e1), (x - c).dot(e2)));
                area += super::disc::triangle_in_disc(flat, (r * r - h * h).sqrt());
            }
            true
        });
        area
    }

    /// Point-in-solid by ray parity along a fixed skew direction (load time).
    pub fn contains(&self, p: DVec3) -> bool {
        if !(p.cmpge(self.min).all() && p.cmple(self.max).all()) {
            return false;
        }
        let d = DVec3::new(0.577_215_664_9, 0.618_033_988_7, 0.533_791_224_5).normalize();
        let lo = p - self.center;
        let crossings = self
            .tris
            .iter()
            .filter(|t| intersect_tri(lo, d, t).is_some_and(|t| t > 0.0))
            .count();
        crossings % 2 == 1
    }

    /// Every triangle's three edges (world coordinates; shared edges twice).
    pub fn edges(&self) -> impl Iterator<Item = (DVec3, DVec3)> + '_ {
        self.tris.iter().flat_map(move |t| {
            let c = self.center;
            [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
                .into_iter()
                .map(move |(a, b)| (a + c, b + c))
        })
    }

    /// Every vertex (world coordinates).
    pub fn vertices(&self) -> impl Iterator<Item = DVec3> + '_ {
        self.tris
            .iter()
            .flat_map(move |t| t.iter().map(move |v| *v + self.center))
    }

    /// Enclosed volume by the divergence theorem (|Σ v0·(v1×v2)|/6).
    pub fn volume(&self) -> f64 {
        (self
            .tris
            .iter()
            .map(|t| t[0].dot(t[1].cross(t[2])))
            .sum::<f64>()
            / 6.0)
            .abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Closed unit cube as 12 triangles, offset by `o`, scaled by `s`.
    pub fn cube(o: DVec3, s: f64) -> Vec<[DVec3; 3]> {
        let v = |x: f64, y: f64, z: f64| o + s * DVec3::new(x, y, z);
        let q = |a, b, c, d| [[a, b, c], [a, c, d]];
        let p = [
            v(0., 0., 0.),
            v(1., 0., 0.),
            v(1., 1., 0.),
            v(0., 1., 0.),
            v(0., 0., 1.),
            v(1., 0., 1.),
            v(1., 1., 1.),
            v(0., 1., 1.),
        ];
        let mut t = Vec::new();
        for f in [
            q(p[0], p[3], p[2], p[1]),
            q(p[4], p[5], p[6], p[7]),
            q(p[0], p[1], p[5], p[4]),
            q(p[2], p[3], p[7], p[6]),
            q(p[1], p[2], p[6], p[5]),
            q(p[0], p[4], p[7], p[3]),
        ] {
            t.extend(f);
        }
        t
    }

    /// Area of `tris` within r of p on the triangles whose outward normal
    /// faces along `facing`, by a count of points spread evenly over them
    /// (R2 low-discrepancy points, each triangle weighted by its area):
    /// (estimate, binomial SE).
    fn facing_area_by_points(
        tris: &[[DVec3; 3]],
        outward: impl Fn(&[DVec3; 3]) -> DVec3,
        p: DVec3,
        r: f64,
        facing: DVec3,
    ) -> (f64, f64) {
        let mut est = 0.0;
        let mut var = 0.0;
        for t in tris.iter().filter(|t| outward(t).dot(facing) > 0.0) {
            let area = 0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length();
            let n = 40_000;
            let mut inside = 0usize;
            for j in 0..n {
                let j = j as f64;
                let (a, b) = (
                    (0.5 + j * 0.754_877_666_2).fract(),
                    (0.5 + j * 0.569_840_291).fract(),
                );
                let (a, b) = if a + b > 1.0 {
                    (1.0 - a, 1.0 - b)
                } else {
                    (a, b)
                };
                let x = t[0] + a * (t[1] - t[0]) + b * (t[2] - t[0]);
                if (x - p).length_squared() < r * r {
                    inside += 1;
                }
            }
            let f = inside as f64 / n as f64;
            est += area * f;
            var += area * area * f * (1.0 - f) / n as f64;
        }
        (est, var.sqrt())
    }

    /// The surface within r of a point on a cube's face that faces the way
    /// the face does: the whole disc away from the edges; by an edge and a
    /// corner only the face's own part (the sides meet it at right angles),
    /// against a count of points over the facing facets.
    #[test]
    fn area_within_counts_the_facing_surface_inside_the_ball() {
        let tris = cube(DVec3::ZERO, 10.0);
        let m = Mesh::new(tris.clone()).unwrap();
        let r = 1.5;
        let pi = std::f64::consts::PI;
        let up = DVec3::Z;
        let c = DVec3::splat(5.0);
        let out = |t: &[DVec3; 3]| {
            let n = (t[1] - t[0]).cross(t[2] - t[0]).normalize();
            if n.dot((t[0] + t[1] + t[2]) / 3.0 - c) > 0.0 {
                n
            } else {
                -n
            }
        };
        assert!(
            (m.area_within(DVec3::new(5.0, 5.0, 10.0), r, up, false) - pi * r * r).abs() < 1e-9
        );
        for p in [
            DVec3::new(9.4, 5.0, 10.0),
            DVec3::new(10.0, 5.0, 10.0),
            DVec3::new(9.2, 9.6, 10.0),
        ] {
            let (mc, se) = facing_area_by_points(&tris, out, p, r, up);
            let got = m.area_within(p, r, up, false);
            assert!(
                (got - mc).abs() <= 4.0 * se + 1e-9,
                "at {p}: {got} vs {mc} ± {se}"
            );
        }
        // Seen from inside the solid (a room's floor): the inward side.
        let floor = DVec3::new(9.4, 5.0, 0.0);
        let (mc, se) = facing_area_by_points(&tris, |t| -out(t), floor, r, up);
        let got = m.area_within(floor, r, up, true);
        assert!(
            (got - mc).abs() <= 4.0 * se + 1e-9,
            "floor: {got} vs {mc} ± {se}"
        );
        // A shallow roof (a ridge at 10° on the cube's top): both slopes face
        // up, so by the ridge the far slope counts too.
        let mut roof = Vec::new();
        let h = 5.0 * 10f64.to_radians().tan();
        let v = |x: f64, y: f64, z: f64| DVec3::new(x, y, z);
        let (a, b, e, f) = (
            v(0., 0., 10.),
            v(10., 0., 10.),
            v(10., 10., 10.),
            v(0., 10., 10.),
        );
        let (r0, r1) = (v(5., 0., 10. + h), v(5., 10., 10. + h));
        for t in [
            [a, r0, r1],
            [a, r1, f],
            [r0, b, e],
            [r0, e, r1], // slopes
            [a, b, r0],
            [f, r1, e], // gables
        ] {
            roof.push(t);
        }
        let cube_sides: Vec<_> = cube(DVec3::ZERO, 10.0)
            .into_iter()
            .filter(|t| t.iter().any(|p| p.z < 5.0))
            .collect();
        roof.extend(cube_sides);
        let rm = Mesh::new(roof.clone()).unwrap();
        assert_eq!(rm.edge_check().open, 0);
        let p = v(4.6, 5.0, 10.0 + h * 4.6 / 5.0);
        let facing = (r1 - a).cross(r0 - a).normalize();
        let facing = if facing.z > 0.0 { facing } else { -facing };
        let (mc, se) = facing_area_by_points(&roof, out, p, r, facing);
        let got = rm.area_within(p, r, facing, false);
        assert!(got > 1.01 * pi * r * r * 0.5, "{got}");
        assert!(
            (got - mc).abs() <= 4.0 * se + 1e-9,
            "ridge: {got} vs {mc} ± {se}"
        );
    }

    /// A plate thinner than the radius: its far side is inside the ball but
    /// faces away, so a point on its top counts the top's disc alone.
    #[test]
    fn area_within_leaves_out_the_far_side_of_a_thin_plate() {
        let mut plate = cube(DVec3::ZERO, 1.0);
        for t in plate.iter_mut() {
            for p in t.iter_mut() {
                *p *= DVec3::new(1000.0, 800.0, 40.0);
            }
        }
        let m = Mesh::new(plate).unwrap();
        let r = 66.0;
        let got = m.area_within(DVec3::new(500.0, 400.0, 40.0), r, DVec3::Z, false);
        let pi = std::f64::consts::PI;
        assert!(
            (got / (pi * r * r) - 1.0).abs() < 1e-9,
            "{got} vs {}",
            pi * r * r
        );
    }

    /// Every triangle's outward normal points out of the solid, whatever the
    /// file's windings (here half the cube's faces wound the other way).
    #[test]
    fn outward_normals_point_out_whatever_the_winding() {
        let mut tris = cube(DVec3::splat(-3.0), 2.0);
        for (i, t) in tris.iter_mut().enumerate() {
            if (i / 2) % 2 == 0 {
                t.swap(1, 2);
            }
        }
        let m = Mesh::new(tris).unwrap();
        let c = DVec3::splat(-2.0);
        for prim in 0..m.triangle_count() as u32 {
            let v = m.tris[prim as usize];
            let centroid = (v[0] + v[1] + v[2]) / 3.0 + m.center;
            let n = m.outward_normal(prim);
            assert!(
                n.dot(centroid - c) > 0.5 * (centroid - c).length(),
                "{prim}: {n}"
            );
        }
    }

    #[test]
    fn cube_mesh_hits_contains_and_volume() {
        for (o, s) in [
            (DVec3::ZERO, 1.0),
            (DVec3::splat(1e4), 1e-3),
            (DVec3::splat(-5e3), 1e4),
        ] {
            let m = Mesh::new(cube(o, s)).unwrap();
            let c = o + DVec3::splat(0.5 * s);
            assert!(m.contains(c));
            assert!(!m.contains(c + DVec3::splat(s)));
            assert!((m.volume() - s * s * s).abs() < 1e-9 * s * s * s);
            // From the centre outward: exit at half the size.
            let h = m.intersect(c, DVec3::Z, f64::INFINITY, None).unwrap();
            assert!((h.t - 0.5 * s).abs() < 1e-9 * s, "{} vs {}", h.t, 0.5 * s);
            // Continue from that point, skipping the hit triangle: no more hits.
            let p = c + h.t * DVec3::Z;
            assert!(
                m.intersect(p, DVec3::Z, f64::INFINITY, Some(h.prim))
                    .is_none()
            );
            // Reflected back down from it: the opposite face at distance s.
            let h2 = m
                .intersect(p, -DVec3::Z, f64::INFINITY, Some(h.prim))
                .unwrap();
            assert!((h2.t - s).abs() < 1e-9 * s);
        }
    }

    #[test]
    fn proximity_to_a_cube_mesh_is_its_box_distance() {
        let m = Mesh::new(cube(DVec3::new(10.0, -5.0, 3.0), 4.0)).unwrap();
        let bx = crate::geometry::AaBox {
            min: DVec3::new(10.0, -5.0, 3.0),
            max: DVec3::new(14.0, -1.0, 7.0),
        };
        // Distance to the surface: inside, the nearest face; outside, the box.
        let dist = |p: DVec3| {
            if bx.contains(p) {
                (p - bx.min).min(bx.max - p).min_element()
            } else {
                (bx.min - p).max(p - bx.max).max(DVec3::ZERO).length()
            }
        };
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut u = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let p = DVec3::new(8.0 + 8.0 * u(), -7.0 + 8.0 * u(), 1.0 + 8.0 * u());
            let d = dist(p);
            for r in [0.5 * d, 0.999 * d, 1.001 * d, 2.0 * d + 0.1] {
                assert_eq!(m.any_within(p, r), d < r, "p {p}, d {d}, r {r}");
            }
            // Inside, with one face within r and no other: that plane.
            if bx.contains(p) {
                let r = 1.001 * d;
                let mut gaps: Vec<f64> = (0..3)
                    .flat_map(|a| [p[a] - bx.min[a], bx.max[a] - p[a]])
                    .collect();
                gaps.sort_by(f64::total_cmp);
                if gaps[1] > r {
                    match m.near(p, r) {
                        Near::Plane(x) => assert!((x - d).abs() < 1e-9, "{x} vs {d}"),
                        other => panic!("p {p}: {other:?}"),
                    }
                } else if gaps[1] < 0.999 * r {
                    assert_eq!(m.near(p, r), Near::Complex, "p {p}");
                }
            }
        }
    }

    #[test]
    fn degenerate_triangles_are_dropped() {
        let mut t = cube(DVec3::ZERO, 1.0);
        t.push([DVec3::ZERO, DVec3::X, DVec3::X * 2.0]);
        let m = Mesh::new(t).unwrap();
        assert_eq!(m.degenerate, 1);
        assert_eq!(m.triangle_count(), 12);
        assert!(Mesh::new(vec![[DVec3::ZERO, DVec3::ZERO, DVec3::X]]).is_none());
    }
}
