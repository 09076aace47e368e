//! The backward pass: rays from a luminance map's cells into the device
//! (docs/method.md §3), leaving query points.
//!
//! A backward ray starts on the face, travelling along −view. Its pixel
//! weight β splits in two: the surface factors, carried at the wavelength
//! nodes of tally/visibility.rs (constant in λ unless an index disperses),
//! and the columns M_k of each medium travelled, so that the media's
//! transmittance and σ_s are evaluated at each photon's own λ, exactly:
//! - crossing from region a (observer side) into b: L_a = T (n_a/n_b)² L_b,
//!   so β ×= T (n_a/n_b)²; reflection β ×= R; the branch is chosen with the
//!   reference wavelength's probability (mixed with the nodes' where the
//!   index disperses: `branch_probability`) and the weights divided by it;
//! - in a medium segment of length s, a query is forced inside it (the
//!   "forced collision" of transport codes): t from σ0 e^(−σ0 t)/(1 − e^(−σ0 s))
//!   at the reference wavelength, query weight β σ_s(λ) e^(−σ_t(λ) t)/q(t),
//!   because L = ∫_0^s e^(−σ_t t) σ_s ∫p L dω dt + e^(−σ_t s) L_beyond;
//!   the ray then continues with the segment's column added (β e^(−σ_t(λ) s)
//!   at the photon's λ; diffuse depth 0: every medium segment yields one
//!   query, none scatters); for the ray estimator the segment itself is the
//!   query (tally/ray_queries.rs: its start's weight and columns, no forced
//!   point), the photons read the transmittance to their own depth on it;
//! - a face under a film stack: the path walks the stack as the forward
//!   rays do, each event taken in reverse (backward_films.rs), and goes on
//!   into the body or out above the stack;
//! - mirrors reflect (β ×= ρ); a Lambertian surface continues the ray into
//!   its cosine lobe (β ×= ρ) `surface_depth` times (default 0), then leaves
//!   a surface query (eq. 2, β ρ/(π · πR²)) and ends the ray; absorbers end it.
//!
//! Each query also carries 1/(queries per cell), so a cell's deposits average
//! its queries.
//!
//! Under the polarized plan the path also carries the observer's row D of
//! the Mueller chain (polarization/row.rs, docs/method.md §5), from D = (1, 0,
//! 0, 0) at the unpolarized observer: each Fresnel event applies its Mueller
//! matrix normalized by M11 (β holds M11, the unpolarized factor, at the
//! nodes; the ratios are those of the reference wavelength), a mirror its
//! diag(1, 1, −1, −1), a Lambertian bounce depolarizes (D → (D_I, 0, 0, 0)).
//! A volume query keeps D for the deposit's D·P·S; a surface query, where
//! the forward light is depolarized, folds D_I into β.

use glam::DVec3;

use crate::geometry::face_support::FaceSupport;
use crate::geometry::frame::sample_cosine_hemisphere;
use crate::optics::Finish;
use crate::sampling::Rng;
use crate::scene::{AMBIENT, BodyShape, Hit, Scene};
use crate::tally::map::{FaceGrid, MapGeom, Pinhole, Radii, View};
use crate::tally::ray_queries::RayQuery;
use crate::tally::visibility::{
    BETA_NODES, NO_ROW, QueryPoint, QueryRecords, SurfaceQuery, VisibilityMap,
};
use crate::transport::backward_films::PathWalk;
use crate::transport::films::filmed_face;
use crate::transport::flight;
use crate::transport::forward::Next;
use crate::transport::kernel::{SurfaceKernel, query_volumes, surface_kernel};
use crate::transport::path::{Path, interface};
use crate::transport::surface::Site;
use crate::transport::walker::Ior;

const MAX_EVENTS: u32 = 256;

/// This batch's query points of every map and camera, each from its own
/// stream (seed, 1 + map, batch) with the batch's kernel radius; an observer
/// without a bidirectional estimator gets an empty map. `polarized`: carry
/// the observer's Mueller row (the plan's Stokes state).
pub fn visibility_maps(
    scene: &Scene,
    maps: &[MapGeom],
    seed: u64,
    batch: u64,
    polarized: bool,
) -> Vec<VisibilityMap> {
    maps.iter()
        .enumerate()
        .map(|(m, g)| {
            let n_media = scene.channels();
            let mut radii = g.radii_at(batch);
            if !g.estimators.point {
                // No volume kernel runs: the spheres' BVH need not reach further.
                radii.volume = radii.area;
            }
            if !g.estimators.needs_queries() {
                return VisibilityMap::new(QueryRecords::default(), n_media, radii);
            }
            let mut r = Rng::stream(seed, 1 + m as u64, batch);
            let out = trace_queries(scene, g, radii, polarized, &mut r);
            VisibilityMap::new(out.rec, n_media, radii)
        })
        .collect()
}

/// Query points of one luminance map or camera for one batch, with that
/// batch's kernel radii.
pub fn trace_queries(
    scene: &Scene,
    g: &MapGeom,
    radii: Radii,
    polarized: bool,
    rng: &mut Rng,
) -> Queries {
    let mut out = Queries {
        radii,
        polarized,
        rec: QueryRecords::default(),
        sigma_ref: scene.channel_depths(scene.lambda_ref),
        basis_ref: scene.nodes.basis(scene.lambda_ref),
    };
    match &g.view {
        View::Face(def) => trace_face(scene, g, def, rng, &mut out),
        View::Camera(cam) => trace_camera(scene, g, cam, rng, &mut out),
    }
    out
}

/// What the backward rays of one map leave: volume and surface queries and
/// their medium columns (scene.media.len() per query, in push order).
pub struct Queries {
    /// The batch's kernel radii the queries' volumes and areas are for.
    pub radii: Radii,
    /// Whether paths carry the observer's Mueller row.
    pub polarized: bool,
    pub rec: QueryRecords,
    /// σ_t of each medium at the reference wavelength (the roulette's measure).
    sigma_ref: Vec<f64>,
    /// The nodes' interpolation basis there.
    basis_ref: [f64; BETA_NODES],
}

impl Queries {
    /// Store the path's observer row (NO_ROW: unpolarized).
    fn push_row(&mut self, path: &Path) -> u32 {
        match path.row {
            Some(r) => {
                self.rec.rows.push(r);
                (self.rec.rows.len() - 1) as u32
            }
            None => NO_ROW,
        }
    }

    /// Store the path's columns (plus `extra` in medium k) as a new record.
    fn push_columns(&mut self, path: &Path, extra: Option<(usize, f64)>) -> u32 {
        let cols = &mut self.rec.columns;
        let n = path.columns.len();
        let id = if n == 0 { 0 } else { cols.len() / n };
        cols.extend_from_slice(&path.columns);
        if let Some((k, m)) = extra {
            let at = cols.len() - n + k;
            cols[at] += m;
        }
        id as u32
    }
}

/// Pinhole rays through each pixel (jittered); a query's weight is radiance
/// along the pixel ray, so the image is in the same units as a face map.
fn trace_camera(scene: &Scene, g: &MapGeom, cam: &Pinhole, rng: &mut Rng, out: &mut Queries) {
    let [w, h] = cam.resolution;
    let aspect = w as f64 / h as f64;
    let w_q = 1.0 / g.queries as f64;
    let mut path = Path::with_media(scene.channels(), out.polarized);
    for j in 0..h {
        for i in 0..w {
            let cell = (j * w + i) as u32;
            for _ in 0..g.queries {
                let sx =
                    (2.0 * (i as f64 + rng.uniform()) / w as f64 - 1.0) * cam.tan_half_fov * aspect;
                let sy = (1.0 - 2.0 * (j as f64 + rng.uniform()) / h as f64) * cam.tan_half_fov;
                let d = (cam.forward + sx * cam.right + sy * cam.up).normalize();
                let path = path.start(cam.position, d, g.start_region, w_q);
                follow(Walk { scene, g, cell }, path, rng, out, None);
            }
        }
    }
}

fn trace_face(scene: &Scene, g: &MapGeom, def: &FaceGrid, rng: &mut Rng, out: &mut Queries) {
    let body_index = def.body as u32;
    let body = &scene.bodies[def.body];
    let w_q = 1.0 / g.queries as f64;
    let mut path = Path::with_media(scene.channels(), out.polarized);
    let [nu, nv] = g.cells;
    for j in 0..nv {
        for i in 0..nu {
            let cell = (j * nu + i) as u32;
            for _ in 0..g.queries {
                let x0 = def.origin
                    + def.u * ((i as f64 + rng.uniform()) / nu as f64)
                    + def.v * ((j as f64 + rng.uniform()) / nv as f64);
                let path = path.start(x0, -def.view, body.parent, w_q);
                // The face itself is the first surface event (Fresnel, mirror,
                // diffuse or absorbing), met from its outside region.
                let first = Hit {
                    t: 0.0,
                    body: body_index,
                    local_face: def.local as u32,
                    prim: u32::MAX,
                    normal: def.normal,
                    exiting: false,
                };
                follow(Walk { scene, g, cell }, path, rng, out, Some(first));
            }
        }
    }
}

/// What every event of one backward path reads: the scene, the observer and
/// the cell the path started in.
#[derive(Clone, Copy)]
struct Walk<'a> {
    scene: &'a Scene,
    g: &'a MapGeom,
    cell: u32,
}

fn follow(w: Walk, path: &mut Path, rng: &mut Rng, out: &mut Queries, mut first: Option<Hit>) {
    let Walk { scene, g, .. } = w;
    let mut surface_bounces = 0;
    for _ in 0..MAX_EVENTS {
        if !survives_roulette(path, out, g.queries, rng) {
            return;
        }
        let hit = match first.take() {
            Some(h) => Some(h),
            None => scene.intersect(path.region, path.pos, path.d, path.skip),
        };
        if let (Some(k), Some(h)) = (scene.regions[path.region as usize].medium, hit) {
            medium_segment(w, path, rng, out, k, h.t);
        }
        let Some(h) = hit else { return };
        if !surface_event(w, path, rng, out, h, &mut surface_bounces) {
            return;
        }
        if path.region == AMBIENT && scene.regions[0].children.is_empty() {
            return;
        }
    }
}

/// Russian roulette on a faint path (unbiased), judged at λ_ref: false where
/// the path ends.
fn survives_roulette(path: &mut Path, out: &Queries, queries: u32, rng: &mut Rng) -> bool {
    let depth: f64 = path
        .columns
        .iter()
        .zip(&out.sigma_ref)
        .map(|(m, s)| m * s)
        .sum();
    let b_ref = crate::spectral::nodes::interpolate(&out.basis_ref, &path.beta) * (-depth).exp();
    if b_ref < 1e-3 / queries as f64 {
        if rng.uniform() < 0.5 {
            return false;
        }
        for b in path.beta.iter_mut() {
            *b *= 2.0;
        }
    }
    true
}

/// The path's segment of length s through medium k: its ray query, its
/// forced point query, and the segment's column added to the path's.
fn medium_segment(w: Walk, path: &mut Path, rng: &mut Rng, out: &mut Queries, k: usize, s: f64) {
    let Walk { scene, g, cell } = w;
    let m = &scene.media[k];
    let profile = m.profile.as_ref();
    let column = flight::column(profile, path.pos, path.d, s);
    if g.estimators.ray {
        ray_query(scene, out, path, cell, k, s);
    }
    let s0 = flight::forced_density(
        m.at(scene.lambda_ref).sigma_t,
        column,
        m.scatters_anywhere(),
    );
    let point_queries = g.estimators.point || g.estimators.beam;
    let forced = if point_queries {
        flight::forced_collision(s0, profile, path.pos, path.d, s, column, rng)
    } else {
        None
    };
    if let Some(f) = forced {
        let pos = path.pos + f.t * path.d;
        // Weight β σ_s(λ) e^(−σ_t(λ) M)/q(M), σ_s and the transmittance
        // evaluated per photon (VisibilityMap::weight); the profile's
        // m(x) cancels between σ_s m(x) and the density q(M) m(x) of t.
        let mut beta = path.beta;
        for b in beta.iter_mut() {
            *b /= f.pdf;
        }
        let [v_point, v_beam] = query_volumes(scene, path.region, pos, out.radii);
        let col = out.push_columns(path, Some((k, f.column)));
        let row = out.push_row(path);
        out.rec.volume.push(QueryPoint {
            pos,
            wo: -path.d,
            cell,
            region: path.region,
            v_point,
            v_beam,
            beta,
            col,
            medium: k as u32,
            row,
        });
    }
    // Transmittance through the whole segment: exp(−σ_t M(s)) at any λ.
    path.columns[k] += column;
}

/// The surface the path meets at `h`: a query where a diffuse surface ends
/// it, else the path reflected, refracted or walked through a film stack;
/// false where the path ends there.
fn surface_event(
    w: Walk,
    path: &mut Path,
    rng: &mut Rng,
    out: &mut Queries,
    h: Hit,
    surface_bounces: &mut u32,
) -> bool {
    let Walk { scene, g, cell } = w;
    path.pos += h.t * path.d;
    let site = Site::at(scene, h, path.d);
    let (body, face, n_facing) = (site.body, site.face, site.n_facing);
    let mut inside_after = site.inside_if_reflected();
    // A surface query's kernel here (eq. 2): its area and where it stops.
    let r_area = out.radii.area;
    // A box face's query divides each arrival by its own disc's part of
    // the support; a mesh's by its own kernel area.
    let kernel_here = |pos| match surface_kernel(
        scene,
        h.body as usize,
        h.local_face,
        pos,
        r_area,
        n_facing,
        h.exiting,
    ) {
        SurfaceKernel::Face(support) => (1.0, Some(support)),
        SurfaceKernel::Mesh { area } => (area, None),
    };
    // Printed dots: a dot with the local coverage (then a diffuse surface;
    // the forward pass scores every arrival there), else the bare face.
    let mut finish = site.finish;
    if let Some(dots) = site.dots(scene, path.pos) {
        let (c, reflectance) = (dots.coverage, dots.reflectance);
        if *surface_bounces >= g.surface_depth {
            // Split rather than choose: a surface query for the dots with
            // weight c, and the path on through the bare face with 1 − c
            // (the same expectation, far less noise at low coverage).
            if c > 0.0 {
                let (area, support) = kernel_here(path.pos);
                let (rho, channel) = scene.reflectance_split(reflectance);
                let k = c * rho / std::f64::consts::PI / area;
                let q = surface_query(out, path, cell, face, n_facing, support, k, channel);
                out.rec.surface.push(q);
            }
            for b in path.beta.iter_mut() {
                *b *= 1.0 - c;
            }
            finish = Finish::Fresnel;
        } else {
            finish = Finish::dot_or_bare(reflectance, c, rng.uniform());
        }
    }
    match finish {
        Finish::Fresnel => {
            let other = site.other;
            let (d, refracted) = interface(
                path,
                scene,
                Ior::Region(path.region),
                Ior::Region(other),
                n_facing,
                rng,
            );
            path.d = d;
            if refracted {
                path.region = other;
                inside_after = !h.exiting;
            }
        }
        Finish::Mirror { reflectance } => {
            path.mirror(n_facing);
            path.reflect_off(scene, reflectance);
        }
        Finish::Lambertian { reflectance } => {
            if *surface_bounces >= g.surface_depth {
                // Surface query (eq. 2): L = (ρ/π) Σ Φ_j / A, A the part of
                // the disc πR² the arrivals are counted on (`surface_kernel`).
                let (area, support) = kernel_here(path.pos);
                let (rho, channel) = scene.reflectance_split(reflectance);
                let k = rho / std::f64::consts::PI / area;
                let q = surface_query(out, path, cell, face, n_facing, support, k, channel);
                out.rec.surface.push(q);
                return false;
            }
            *surface_bounces += 1;
            path.d = sample_cosine_hemisphere(n_facing, rng.uniform(), rng.uniform());
            if let Some(row) = path.row.as_mut() {
                row.depolarize(-path.d);
            }
            path.reflect_off(scene, reflectance);
        }
        Finish::Absorber => return false,
        Finish::Scatter { model } => {
            // The model is reciprocal: the path scatters as light would
            // (β ×= TIS + specular at its incidence), and goes on.
            let m = &scene.scatter[model as usize];
            let keep = m.kept(path.d, n_facing);
            if !(keep > 0.0) {
                return false;
            }
            for b in path.beta.iter_mut() {
                *b *= keep;
            }
            if rng.uniform() * keep < m.specular() {
                path.mirror(n_facing);
            } else {
                let Some(d_new) = m.scatter(path.d, n_facing, rng) else {
                    return false;
                };
                path.d = d_new;
                if let Some(row) = path.row.as_mut() {
                    row.depolarize(-path.d);
                }
            }
        }
        Finish::Dots { .. } => {
            unreachable!("dots are resolved to a dot or the bare face above")
        }
        Finish::Filmed { stack } => {
            let mut walk = PathWalk {
                path: &mut *path,
                scene,
            };
            let next = filmed_face(&mut walk, scene, &site, stack as usize, MAX_EVENTS, rng);
            if next != Next::Continue {
                return false;
            }
            // The walk set the skip; the region tells the side.
            inside_after = path.region == body.region;
        }
    }
    path.skip = site.skip(inside_after);
    true
}

/// A ray query along the path's stretch of length s through medium k
/// (tally/ray_queries.rs): its weight and columns at the stretch's start.
fn ray_query(scene: &Scene, out: &mut Queries, path: &Path, cell: u32, k: usize, s: f64) {
    let region = &scene.regions[path.region as usize];
    let Some(BodyShape::Box(bx)) = region.body.map(|b| &scene.bodies[b as usize].shape) else {
        return; // Scene::ray_unfit keeps the ray estimator to boxes
    };
    if !(s > 0.0 && s.is_finite()) {
        return;
    }
    let col = out.push_columns(path, None);
    let row = out.push_row(path);
    out.rec.rays.push(RayQuery {
        origin: path.pos,
        dir: path.d,
        len: s,
        bx: *bx,
        cell,
        region: path.region,
        medium: k as u32,
        beta: path.beta,
        col,
        row,
    });
}

/// A surface query at the path's position with its weight times k (and one
/// more bounce counted in `channel`, a spectral reflectance's).
fn surface_query(
    out: &mut Queries,
    path: &Path,
    cell: u32,
    face: u32,
    normal: DVec3,
    support: Option<FaceSupport>,
    k: f64,
    channel: Option<usize>,
) -> SurfaceQuery {
    // The forward light is depolarized here: D·S = D_I S_I.
    let k = k * path.row_intensity();
    let mut beta = path.beta;
    for b in beta.iter_mut() {
        *b *= k;
    }
    SurfaceQuery {
        pos: path.pos,
        cell,
        face,
        normal,
        support,
        region: path.region,
        beta,
        col: out.push_columns(path, channel.map(|c| (c, 1.0))),
    }
}
