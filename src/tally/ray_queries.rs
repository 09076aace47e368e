//! Ray queries: the observer's ray through a medium as the query (docs/method.md
//! §3, eq. 3b), the beam radiance estimate of Jarosz, Zwicker & Jensen (2008,
//! eq. 14) with photon points. A backward ray's straight stretch through a box
//! of medium, from `origin` along `dir` for `len` mm, is one query; a forward
//! collision at y whose projection t = (y − origin)·dir falls on the stretch
//! and lies within R of it deposits
//!
//! ```text
//! β e^(−σ_t M(t)) (σ_s m(x(t)) / σ_t m(y)) p(wi → wo) Φ / A(y)       (3b)
//! ```
//!
//! with M(t) the column along the ray to the projection and A(y) the part of
//! the disc of radius R about y, perpendicular to the ray, inside the box.
//!
//! Why this kernel: the point–point sphere smooths the photons along the ray
//! too, where the transmittance e^(−σ_t t) varies within R (σ_t R = 0.75 on a
//! slab of σ_s 0.3/mm with R = 2.5 mm) and where the sphere is cut by the
//! entry and exit faces; normalized per query, that reads −2 % there. Here
//! the transmittance is exact at each photon's depth and only the transverse
//! smoothing remains (second order, R²/8 ∇²_⊥). The normalization is the
//! photon's: for the parallel rays of a face map, spread uniformly across
//! the view, the rays passing within R of y and holding its projection are
//! those through the points of the disc about y that lie in the box, so
//! dividing by A(y) makes each photon's weights over the rays sum to its
//! share of the cell — exactly, walls and corners included.
//!
//! Long stretches are cut into pieces of at most `PIECE_RADII` R for the BVH,
//! each owning the projections t ∈ [t0, t1), so a photon is scored once.

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;

use crate::geometry::aabox::AaBox;
use crate::spectral::nodes::NODES as BETA_NODES;

/// Marks a query without an observer row (D = (1, 0, 0, 0)).
pub const NO_ROW: u32 = u32::MAX;

/// Longest BVH piece of a ray query, in kernel radii.
const PIECE_RADII: f64 = 4.0;
/// Most pieces one ray query is cut into (a longer stretch gets longer pieces).
const MAX_PIECES: usize = 64;

#[derive(Clone, Debug)]
pub struct RayQuery {
    pub origin: DVec3,
    /// Direction of the backward ray (away from the observer).
    pub dir: DVec3,
    pub len: f64,
    /// The box of medium the stretch crosses (its kernel's support).
    pub bx: AaBox,
    pub cell: u32,
    pub region: u32,
    /// The medium of the stretch.
    pub medium: u32,
    /// Pixel weight at the stretch's start, surface factors at the nodes
    /// (as `QueryPoint::beta`, without a forced-collision density).
    pub beta: [f64; BETA_NODES],
    /// Columns M_k up to the stretch's start (`VisibilityMap::columns`).
    pub col: u32,
    /// Observer row (`VisibilityMap::rows`, NO_ROW: unpolarized).
    pub row: u32,
}

impl RayQuery {
    /// 1/(πR²) if every photon it can count — in the box, within R of the
    /// stretch — has its disc (extent R √(1 − d_a²) along axis a) inside
    /// the box; else 0.
    fn inv_area_if_clear(&self, r: f64) -> f64 {
        let end = self.origin + self.len * self.dir;
        let (lo, hi) = (self.origin.min(end), self.origin.max(end));
        for a in 0..3 {
            let reach = r * (1.0 - self.dir[a] * self.dir[a]).max(0.0).sqrt();
            if reach == 0.0 {
                continue;
            }
            let y_lo = (lo[a] - r).max(self.bx.min[a]);
            let y_hi = (hi[a] + r).min(self.bx.max[a]);
            if y_lo - reach < self.bx.min[a] || y_hi + reach > self.bx.max[a] {
                return 0.0;
            }
        }
        1.0 / (std::f64::consts::PI * r * r)
    }

    /// Direction toward the observer.
    #[inline]
    pub fn wo(&self) -> DVec3 {
        -self.dir
    }
}

/// A piece of a ray query in the BVH: projections [t0, t1) of query `q`.
#[derive(Clone, Copy, Debug)]
struct Piece {
    q: u32,
    t0: f64,
    t1: f64,
}

/// One batch's ray queries of one observer, behind a BVH over their pieces.
#[derive(Default)]
pub struct RayQueries {
    pub queries: Vec<RayQuery>,
    /// Per query, 1/(πR²) where no photon it can count has a disc cut by
    /// its box (0: compute A(y) per photon).
    inv_area_clear: Vec<f64>,
    pieces: Vec<Piece>,
    radius: f64,
    center: DVec3,
    bvh: Bvh2,
}

impl RayQueries {
    pub fn new(queries: Vec<RayQuery>, radius: f64) -> RayQueries {
        let mut pieces = Vec::new();
        for (i, q) in queries.iter().enumerate() {
            let n = ((q.len / (PIECE_RADII * radius)).ceil() as usize).clamp(1, MAX_PIECES);
            for k in 0..n {
                let t0 = q.len * k as f64 / n as f64;
                let t1 = if k + 1 == n {
                    f64::INFINITY
                } else {
                    q.len * (k + 1) as f64 / n as f64
                };
                let t0 = if k == 0 { f64::NEG_INFINITY } else { t0 };
                pieces.push(Piece {
                    q: i as u32,
                    t0,
                    t1,
                });
            }
        }
        let inv_area_clear = queries
            .iter()
            .map(|q| q.inv_area_if_clear(radius))
            .collect();
        if pieces.is_empty() {
            return RayQueries {
                queries,
                radius,
                inv_area_clear,
                ..Default::default()
            };
        }
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for q in &queries {
            lo = lo.min(q.origin).min(q.origin + q.len * q.dir);
            hi = hi.max(q.origin).max(q.origin + q.len * q.dir);
        }
        let center = 0.5 * (lo + hi);
        let pad = radius * (1.0 + 1e-4) + 1e-6 * (hi - lo).max_element().max(radius);
        let aabbs: Vec<Aabb> = pieces
            .iter()
            .map(|p| {
                let q = &queries[p.q as usize];
                let a = q.origin + p.t0.max(0.0) * q.dir - center;
                let b = q.origin + p.t1.min(q.len) * q.dir - center;
                Aabb::new(
                    a.min(b).as_vec3a() - Vec3A::splat(pad as f32),
                    a.max(b).as_vec3a() + Vec3A::splat(pad as f32),
                )
            })
            .collect();
        let bvh = build_bvh2(
            &aabbs,
            BvhBuildParams::fast_build(),
            &mut Duration::default(),
        );
        RayQueries {
            queries,
            inv_area_clear,
            pieces,
            radius,
            center,
            bvh,
        }
    }

    /// Calls `f(query, t, 1/A(y))` for every ray query of `region` passing
    /// within R of y with y's projection t on its stretch.
    #[inline]
    pub fn for_point(&self, y: DVec3, region: u32, mut f: impl FnMut(&RayQuery, f64, f64)) {
        if self.pieces.is_empty() {
            return;
        }
        let r2 = self.radius * self.radius;
        self.bvh
            .point_traverse((y - self.center).as_vec3a(), |bvh, node| {
                let n = &bvh.nodes[node as usize];
                for i in n.first_index..n.first_index + n.prim_count {
                    let p = self.pieces[bvh.primitive_indices[i as usize] as usize];
                    let q = &self.queries[p.q as usize];
                    if q.region != region {
                        continue;
                    }
                    let d = y - q.origin;
                    let t = d.dot(q.dir);
                    if t < p.t0 || t >= p.t1 || t < 0.0 || t > q.len {
                        continue;
                    }
                    if (d - t * q.dir).length_squared() >= r2 {
                        continue;
                    }
                    let clear = self.inv_area_clear[p.q as usize];
                    let inv_a = if clear > 0.0 {
                        clear
                    } else {
                        1.0 / q.bx.disc_area(y, q.dir, self.radius)
                    };
                    f(q, t, inv_a);
                }
                true
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn query(origin: DVec3, dir: DVec3, len: f64) -> RayQuery {
        RayQuery {
            origin,
            dir,
            len,
            bx: AaBox::from_center_size(DVec3::ZERO, DVec3::new(100.0, 60.0, 4.0)),
            cell: 0,
            region: 1,
            medium: 0,
            beta: [1.0; BETA_NODES],
            col: 0,
            row: NO_ROW,
        }
    }

    /// A photon is found once per ray within R holding its projection, with
    /// its depth along the ray; a long stretch cut into pieces counts once.
    #[test]
    fn photons_meet_each_ray_within_r_once() {
        let down = DVec3::NEG_Z;
        let qs = RayQueries::new(
            vec![
                query(DVec3::new(0.0, 0.0, 2.0), down, 4.0),
                query(DVec3::new(3.0, 0.0, 2.0), down, 4.0),
                // A long oblique stretch: many pieces.
                query(
                    DVec3::new(-40.0, 0.0, 2.0),
                    DVec3::new(0.999, 0.0, -0.0447).normalize(),
                    80.0,
                ),
            ],
            1.0,
        );
        let mut got = Vec::new();
        qs.for_point(DVec3::new(0.5, 0.2, 0.5), 1, |q, t, inv_a| {
            got.push((q.origin.x, t, inv_a))
        });
        got.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(got.len(), 2, "{got:?}");
        assert!((got[1].1 - 1.5).abs() < 1e-12);
        assert!((got[1].2 * std::f64::consts::PI - 1.0).abs() < 1e-12);
        // Another region: nothing; beyond R: nothing.
        let mut n = 0;
        qs.for_point(DVec3::new(0.5, 0.2, 0.5), 2, |_, _, _| n += 1);
        qs.for_point(DVec3::new(1.6, 0.0, -1.0), 1, |_, _, _| n += 1);
        assert_eq!(n, 0);
    }

    /// The shortcut 1/(πR²) only where no countable photon's disc is cut.
    #[test]
    fn the_clear_shortcut_holds_only_away_from_the_walls() {
        let down = DVec3::NEG_Z;
        let inner = query(DVec3::new(0.0, 0.0, 2.0), down, 4.0);
        let by_wall = query(DVec3::new(-48.5, 0.0, 2.0), down, 4.0);
        let tilted = query(
            DVec3::new(0.0, 0.0, 2.0),
            DVec3::new(0.3, 0.0, -1.0).normalize(),
            4.0,
        );
        assert!((inner.inv_area_if_clear(1.0) * std::f64::consts::PI - 1.0).abs() < 1e-15);
        assert_eq!(by_wall.inv_area_if_clear(1.0), 0.0);
        // Tilted in a 4 mm slab with R = 1: its discs reach the top and bottom.
        assert_eq!(tilted.inv_area_if_clear(1.0), 0.0);
        // Where it claims clear, the exact area agrees at points it can count.
        let p = DVec3::new(0.7, -0.5, 1.9);
        assert!((inner.bx.disc_area(p, down, 1.0) - std::f64::consts::PI).abs() < 1e-12);
    }
}
