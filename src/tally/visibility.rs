//! The visibility map: query points left by backward rays (docs/method.md §3),
//! with a BVH (obvhs) over their spheres, and the two volume estimators'
//! geometric kernels:
//!
//!   point–point (collision, eq. 3):  ∫p L dω ≈ Σ_coll p Φ / (σ_t V)
//!   point–beam (track length, eq. 4): ∫p L dω ≈ Σ_seg  p Φ ℓ / V
//!
//! V is the part of the sphere inside the query's region, exactly the set
//! whose photons the query counts (transport/kernel.rs), so spheres touching
//! the emitting face or a child body are not biased. A query's pixel weight is evaluated at each
//! photon's own wavelength (`QueryWeight`): the media along its backward path
//! enter as columns, exactly; the Fresnel factors of dispersive interfaces
//! at Chebyshev wavelength nodes, interpolated to ~1e-8 (spectral/nodes.rs).

/// Marks a query with no scattering medium of its own (a surface query).
pub const NO_MEDIUM: u32 = u32::MAX;

use std::time::Duration;

use glam::{DVec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::ray::Ray;

use crate::geometry::face_support::FaceSupport;
use crate::polarization::ObserverRow;
use crate::tally::map::Radii;
pub use crate::tally::ray_queries::NO_ROW;
use crate::tally::ray_queries::{RayQueries, RayQuery};

/// Wavelength nodes of the backward throughput (the scene's
/// `WavelengthNodes`: Chebyshev points over the sources' range).
pub const BETA_NODES: usize = crate::spectral::nodes::NODES;

#[derive(Clone, Debug)]
pub struct QueryPoint {
    pub pos: DVec3,
    /// Direction toward the observer (the reverse of the backward ray).
    pub wo: DVec3,
    pub cell: u32,
    pub region: u32,
    /// The part inside the query's region (mm³) of its sphere at the volume
    /// kernel's radius (point–point) and at the area kernel's (point–beam).
    pub v_point: f64,
    pub v_beam: f64,
    /// Pixel weight per unit ∫p L dω (W/(mm² sr) per W/mm²) before the
    /// media: its λ-independent factors times the Fresnel factors (exact at
    /// the nodes, interpolated between them: constant without dispersion).
    pub beta: [f64; BETA_NODES],
    /// This query's medium columns M_k (mm) in `VisibilityMap::columns`.
    pub col: u32,
    /// The medium whose σ_s(λ) scatters toward the observer here.
    pub medium: u32,
    /// Its observer row in `VisibilityMap::rows` (NO_ROW: an unpolarized
    /// detector, the scalar plan).
    pub row: u32,
}

/// What one observer's backward rays of one batch leave.
#[derive(Default)]
pub struct QueryRecords {
    pub volume: Vec<QueryPoint>,
    pub surface: Vec<SurfaceQuery>,
    /// Per record, `n_media` columns M_k (mm).
    pub columns: Vec<f64>,
    /// The first row of the Mueller chain from each polarized volume query
    /// to the observer (referred to a frame ⊥ its `wo`).
    pub rows: Vec<ObserverRow>,
    /// Ray queries (the observer's rays as queries, tally/ray_queries.rs).
    pub rays: Vec<RayQuery>,
}

/// The media's coefficients at one forward ray's wavelength (per medium k:
/// σ_t, σ_s in 1/mm) and the nodes' interpolation basis there, all a
/// query's weight needs besides its own record.
#[derive(Clone, Debug)]
pub struct AtLambda {
    pub lambda: f64,
    /// Per channel (Scene::channels): σ_t of each medium, then −ln ρ(λ) of
    /// each spectral reflectance table.
    pub sigma_t: Vec<f64>,
    pub sigma_s: Vec<f64>,
    pub basis: [f64; BETA_NODES],
}

/// Volume of a sphere of radius r inside a box. Away from the box's edges
/// (at most one face plane per axis closer than r) it is the sphere less the
/// caps cut by those planes, exactly; near an edge or corner, where caps
/// overlap, it is integrated numerically (48 × 48 midpoint cells of the
/// slices z, x with the exact clipped chord in y: error ~1e-4).
pub fn sphere_volume_in_box(c: DVec3, r: f64, min: DVec3, max: DVec3) -> f64 {
    let pi = std::f64::consts::PI;
    let mut v = 4.0 / 3.0 * pi * r * r * r;
    let mut axes_cut = 0;
    for a in 0..3 {
        let mut cut = false;
        for d in [c[a] - min[a], max[a] - c[a]] {
            let h = r - d.max(0.0);
            if h > 0.0 {
                v -= pi * h * h * (3.0 * r - h) / 3.0; // cap volume
                cut = true;
            }
        }
        axes_cut += usize::from(cut);
    }
    if axes_cut <= 1 {
        return v.max(0.0);
    }
    let n = 48;
    let (z0, z1) = ((c.z - r).max(min.z), (c.z + r).min(max.z));
    let mut vol = 0.0;
    for iz in 0..n {
        let z = z0 + (z1 - z0) * (iz as f64 + 0.5) / n as f64;
        let rho2 = r * r - (z - c.z).powi(2);
        if rho2 <= 0.0 {
            continue;
        }
        let rho = rho2.sqrt();
        let (x0, x1) = ((c.x - rho).max(min.x), (c.x + rho).min(max.x));
        let mut area = 0.0;
        for ix in 0..n {
            let x = x0 + (x1 - x0) * (ix as f64 + 0.5) / n as f64;
            let h = (rho2 - (x - c.x).powi(2)).max(0.0).sqrt();
            area += ((c.y + h).min(max.y) - (c.y - h).max(min.y)).max(0.0);
        }
        vol += area * (x1 - x0).max(0.0) / n as f64;
    }
    vol * (z1 - z0).max(0.0) / n as f64
}

/// A query on a diffuse (Lambertian) surface, docs/method.md eq. 2: the radiance
/// leaving it toward the observer is Σ_j (ρ/π) Φ_j / A over the forward rays
/// arriving on the same face and side within R of it, A the kernel's area —
/// each arrival's own on a box face (`support`), the query's on a mesh.
#[derive(Clone, Debug)]
pub struct SurfaceQuery {
    pub pos: DVec3,
    pub cell: u32,
    /// Global face id.
    pub face: u32,
    /// The surface's unit normal on the observer's side: an arrival counts
    /// only where the surface it meets faces the same way (not the far side
    /// of a plate thinner than R, nor a wall at a right angle), as the
    /// kernel's area counts only that surface (transport/kernel.rs
    /// `surface_kernel`).
    pub normal: DVec3,
    /// On a box face, where the kernel counts (geometry/face_support.rs):
    /// an arrival counts there only, and divides by its own disc's part of
    /// it (`beta` then holds β ρ/π); None on a mesh (`beta` holds
    /// β ρ/(π A), A the query's own kernel area).
    pub support: Option<FaceSupport>,
    /// The region on the observer's side of the surface: forward rays
    /// arriving from it are counted (on a curved or creased mesh the side
    /// of whichever facet they meet, as the kernel's area counts them).
    pub region: u32,
    pub beta: [f64; BETA_NODES],
    /// Its medium columns in `VisibilityMap::columns`.
    pub col: u32,
}

pub struct VisibilityMap {
    pub queries: Vec<QueryPoint>,
    pub surface: Vec<SurfaceQuery>,
    /// Per query record, `n_media` columns: the column M_k = ∫ m dt of each
    /// medium k along the backward path up to the query.
    pub columns: Vec<f64>,
    /// Observer rows of polarized volume queries (`QueryPoint::row`,
    /// `RayQuery::row`).
    pub rows: Vec<ObserverRow>,
    /// Ray queries, at the area kernel's radius.
    pub rays: RayQueries,
    pub n_media: usize,
    /// This batch's kernel radii: the volume kernel's (point–point) and the
    /// area kernels' (point–beam, surface queries).
    pub radii: Radii,
    center: DVec3,
    bvh: Bvh2,
    surface_bvh: Bvh2,
}

fn sphere_bvh(points: impl Iterator<Item = DVec3>, center: DVec3, pad: f64) -> Bvh2 {
    let aabbs: Vec<Aabb> = points
        .map(|p| {
            let c = (p - center).as_vec3a();
            Aabb::new(c - Vec3A::splat(pad as f32), c + Vec3A::splat(pad as f32))
        })
        .collect();
    if aabbs.is_empty() {
        Bvh2::default()
    } else {
        build_bvh2(
            &aabbs,
            BvhBuildParams::fast_build(),
            &mut Duration::default(),
        )
    }
}

impl VisibilityMap {
    pub fn new(records: QueryRecords, n_media: usize, radii: Radii) -> VisibilityMap {
        let QueryRecords {
            volume: queries,
            surface,
            columns,
            rows,
            rays,
        } = records;
        let radius = radii.max();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        for p in queries
            .iter()
            .map(|q| q.pos)
            .chain(surface.iter().map(|q| q.pos))
        {
            lo = lo.min(p);
            hi = hi.max(p);
        }
        let center = if lo.x.is_finite() {
            0.5 * (lo + hi)
        } else {
            DVec3::ZERO
        };
        let extent = if lo.x.is_finite() {
            (hi - lo).max_element()
        } else {
            0.0
        };
        let pad = radius * (1.0 + 1e-4) + 1e-6 * extent.max(radius);
        let bvh = sphere_bvh(queries.iter().map(|q| q.pos), center, pad);
        let surface_bvh = sphere_bvh(surface.iter().map(|q| q.pos), center, pad);
        VisibilityMap {
            queries,
            surface,
            columns,
            rows,
            rays: RayQueries::new(rays, radii.area),
            n_media,
            radii,
            center,
            bvh,
            surface_bvh,
        }
    }

    /// Calls `f(query)` for every surface query of `face` within R of x whose
    /// side (region) the forward ray arrives from, on surface facing the
    /// query's way (`normal`: the arrival's surface normal on its side).
    #[inline]
    pub fn for_surface(
        &self,
        x: DVec3,
        face: u32,
        region: u32,
        normal: DVec3,
        mut f: impl FnMut(&SurfaceQuery),
    ) {
        let r2 = self.radii.area * self.radii.area;
        self.candidates(&self.surface_bvh, &self.surface, x, |q| {
            if q.face == face
                && q.region == region
                && q.normal.dot(normal) > 0.0
                && (q.pos - x).length_squared() < r2
                && q.support.is_none_or(|s| s.counts(x))
            {
                f(q);
            }
        });
    }

    /// A query's weight at the photon's wavelength: β(λ) e^(−Σ_k σ_t,k(λ) M_k),
    /// times σ_s(λ) of its own medium for a volume query (docs/method.md §3).
    #[inline]
    pub fn weight(&self, beta: &[f64; BETA_NODES], col: u32, medium: u32, at: &AtLambda) -> f64 {
        let mut w = crate::spectral::nodes::interpolate(&at.basis, beta);
        let n = self.n_media;
        if n > 0 {
            let c = &self.columns[col as usize * n..(col as usize + 1) * n];
            let mut depth = 0.0;
            for (k, m) in c.iter().enumerate() {
                depth += at.sigma_t[k] * m;
            }
            if depth != 0.0 {
                w *= (-depth).exp();
            }
        }
        if medium != NO_MEDIUM {
            w *= at.sigma_s[medium as usize];
        }
        w
    }

    /// A volume query's observer row (None: an unpolarized detector).
    #[inline]
    pub fn row(&self, row: u32) -> Option<&ObserverRow> {
        self.rows.get(row as usize)
    }

    /// Bytes of state per volume query point (the memory bound: O(queries)).
    /// Each also holds `n_media` columns (8 bytes each).
    pub const BYTES_PER_QUERY: usize = std::mem::size_of::<QueryPoint>();

    /// Calls `f(query, 1/V)` for every query of `region` whose sphere holds x.
    #[inline]
    pub fn for_point(&self, x: DVec3, region: u32, mut f: impl FnMut(&QueryPoint, f64)) {
        let r2 = self.radii.volume * self.radii.volume;
        self.candidates(&self.bvh, &self.queries, x, |q| {
            if q.region == region && (q.pos - x).length_squared() < r2 {
                f(q, 1.0 / q.v_point);
            }
        });
    }

    /// Every item whose padded sphere box holds x (callers test the sphere).
    #[inline]
    fn candidates<T>(&self, bvh: &Bvh2, items: &[T], x: DVec3, mut f: impl FnMut(&T)) {
        if items.is_empty() {
            return;
        }
        bvh.point_traverse((x - self.center).as_vec3a(), |bvh, node| {
            let n = &bvh.nodes[node as usize];
            for i in n.first_index..n.first_index + n.prim_count {
                f(&items[bvh.primitive_indices[i as usize] as usize]);
            }
            true
        });
    }

    /// Calls `f(query, ℓ/V)` for every query of `region` whose sphere the
    /// segment o + t d, t ∈ [0, len], crosses, ℓ the chord inside the sphere.
    #[inline]
    pub fn for_segment(
        &self,
        o: DVec3,
        d: DVec3,
        len: f64,
        region: u32,
        mut f: impl FnMut(&QueryPoint, f64),
    ) {
        if self.queries.is_empty() || !(len > 0.0) {
            return;
        }
        let r2 = self.radii.area * self.radii.area;
        let lo = (o - self.center).as_vec3a();
        let t_max = if len.is_finite() {
            (len * (1.0 + 1e-6) + 1e-6) as f32
        } else {
            f32::INFINITY
        };
        let ray = Ray::new(lo, d.as_vec3a(), 0.0, t_max);
        self.bvh.ray_traverse_anyhit(ray, |_ray, id| {
            let q = &self.queries[self.bvh.primitive_indices[id] as usize];
            if q.region != region {
                return;
            }
            // |o + t d − c|² = R²: t = −b ± √(b² − c).
            let oc = o - q.pos;
            let b = d.dot(oc);
            let c = oc.length_squared() - r2;
            let disc = b * b - c;
            if disc <= 0.0 {
                return;
            }
            let s = disc.sqrt();
            let chord = (-b + s).min(len) - (-b - s).max(0.0);
            if chord > 0.0 {
                f(q, chord / q.v_beam);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_radii() -> Radii {
        Radii {
            volume: 1.0,
            area: 1.0,
        }
    }

    fn q(pos: DVec3) -> QueryPoint {
        QueryPoint {
            pos,
            wo: DVec3::Z,
            cell: 0,
            region: 1,
            v_point: 1.0,
            v_beam: 1.0,
            beta: [1.0; BETA_NODES],
            col: 0,
            medium: NO_MEDIUM,
            row: NO_ROW,
        }
    }

    fn records(volume: Vec<QueryPoint>, columns: Vec<f64>) -> QueryRecords {
        QueryRecords {
            volume,
            columns,
            ..Default::default()
        }
    }

    /// The weight at λ is β e^(−σ_t M) σ_s with the coefficients at that λ
    /// exactly, however sharply they vary between the nodes.
    #[test]
    fn weights_are_exact_at_the_photons_wavelength() {
        let mut p = q(DVec3::ZERO);
        p.medium = 1;
        let m = VisibilityMap::new(records(vec![p.clone()], vec![2.0, 0.5]), 2, unit_radii());
        let at = AtLambda {
            lambda: 567.0,
            sigma_t: vec![0.4, 3.0],
            sigma_s: vec![0.0, 0.25],
            basis: crate::spectral::nodes::WavelengthNodes::new(380.0, 780.0, false).basis(567.0),
        };
        let want = (-(0.4 * 2.0 + 3.0 * 0.5f64)).exp() * 0.25;
        let got = m.weight(&p.beta, p.col, p.medium, &at);
        assert!(((got - want) / want).abs() < 1e-15, "{got} {want}");
    }

    #[test]
    fn chords_and_points_are_exact() {
        let m = VisibilityMap::new(
            records(vec![q(DVec3::ZERO), q(DVec3::new(10.0, 0.0, 0.0))], vec![]),
            0,
            unit_radii(),
        );
        let mut got = Vec::new();
        m.for_segment(DVec3::new(-5.0, 0.5, 0.0), DVec3::X, 20.0, 1, |q, l| {
            got.push((q.pos.x, l))
        });
        got.sort_by(|a, b| a.0.total_cmp(&b.0));
        let chord = 2.0 * (1.0f64 - 0.25).sqrt();
        assert_eq!(got.len(), 2);
        assert!((got[0].1 - chord).abs() < 1e-12 && (got[1].1 - chord).abs() < 1e-12);
        // A segment ending inside the first sphere counts only the travelled part.
        let mut got = Vec::new();
        m.for_segment(DVec3::new(-5.0, 0.0, 0.0), DVec3::X, 5.0, 1, |_, l| {
            got.push(l)
        });
        assert_eq!(got.len(), 1);
        assert!((got[0] - 1.0).abs() < 1e-12);
        // Other regions are ignored.
        let mut n = 0;
        m.for_segment(DVec3::new(-5.0, 0.0, 0.0), DVec3::X, 20.0, 2, |_, _| n += 1);
        assert_eq!(n, 0);
        let mut n = 0;
        m.for_point(DVec3::new(0.3, 0.3, 0.3), 1, |_, w| {
            n += 1;
            assert_eq!(w, 1.0)
        });
        assert_eq!(n, 1);
    }

    #[test]
    fn sphere_volume_inside_a_slab() {
        let v = 4.0 / 3.0 * std::f64::consts::PI;
        let (min, max) = (DVec3::new(-10.0, -10.0, -2.0), DVec3::new(10.0, 10.0, 2.0));
        assert!((sphere_volume_in_box(DVec3::ZERO, 1.0, min, max) - v).abs() < 1e-12);
        // Centre on the face: half the sphere.
        assert!(
            (sphere_volume_in_box(DVec3::new(0.0, 0.0, 2.0), 1.0, min, max) - v / 2.0).abs()
                < 1e-12
        );
        // On an edge: a quarter; in a corner: an eighth (numerical branch).
        assert!(
            (sphere_volume_in_box(DVec3::new(10.0, 0.0, 2.0), 1.0, min, max) / (v / 4.0) - 1.0)
                .abs()
                < 2e-3
        );
        assert!(
            (sphere_volume_in_box(DVec3::new(10.0, 10.0, 2.0), 1.0, min, max) / (v / 8.0) - 1.0)
                .abs()
                < 2e-3
        );
        // Near, not on, an edge: the numerical branch agrees with a fine Monte Carlo count.
        let c = DVec3::new(9.6, 0.0, 1.5);
        let mut inside = 0usize;
        let m = 400_000;
        let mut rng = crate::sampling::Rng::stream(1, 0, 0);
        for _ in 0..m {
            let p = c + DVec3::new(
                2.0 * rng.uniform() - 1.0,
                2.0 * rng.uniform() - 1.0,
                2.0 * rng.uniform() - 1.0,
            );
            if (p - c).length_squared() < 1.0 && p.cmple(max).all() && p.cmpge(min).all() {
                inside += 1;
            }
        }
        let mc = 8.0 * inside as f64 / m as f64;
        assert!(
            (sphere_volume_in_box(c, 1.0, min, max) - mc).abs() < 0.01,
            "{} vs {mc}",
            sphere_volume_in_box(c, 1.0, min, max)
        );
    }
}
