//! The forward pass: rays from the sources through bodies and media to
//! escape, absorption or truncation, scored into a batch's flat tally.
//!
//! Per ray: one wavelength (stratified over the batch jointly with the source
//! choice), a flux weight in W, a region. Free flight in media (docs/method.md §3),
//! Fresnel reflection/refraction chosen stochastically with probability
//! R = (Rs + Rp)/2, opaque finishes, and a hard bound on events whose flux is
//! tallied as truncated. Survival mode keeps weights constant (the balance
//! closes ray by ray); weight mode uses implicit capture and Russian roulette,
//! whose net gain/loss is its own, zero-mean, balance term.

use glam::DVec3;

use super::polarization::{PolState, Scalar};
use crate::device::AbsorptionMode;
use crate::geometry::frame::{reflect, sample_cosine_hemisphere};
use crate::optics::{Finish, fresnel, refract};
use crate::polarization::Stokes;
use crate::sampling::Rng;
use crate::scene::{AMBIENT, BodyShape, Scene, Skip};
use crate::spectral::{KM_LM_PER_W, photopic_v, xyz_bar};
use crate::tally::map::{EST_BEAM, EST_FORWARD, EST_POINT, MapGeom};
use crate::tally::ray::RayTally as Tally;
use crate::tally::visibility::VisibilityMap;
use crate::tally::{FarFieldBins, Layout, Unit};

/// Roulette starts below this fraction of the start weight (weight mode).
const ROULETTE_FRACTION: f64 = 1.0 / 16.0;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub rays: u64,
    /// Straight ray pieces (each ends in a collision, at a surface or at infinity).
    pub segments: u64,
    /// Rays whose event count reached max_events.
    pub truncated_rays: u64,
    /// Rays that found no exit from a closed body (mesh rounding); tallied as truncated.
    pub leaks: u64,
    /// Thread time spent in the backward pass (query tracing and BVH builds), ns.
    /// A timing, not a tally: it differs between runs.
    pub backward_ns: u64,
}

impl Counters {
    pub fn add(&mut self, o: &Counters) {
        self.rays += o.rays;
        self.segments += o.segments;
        self.truncated_rays += o.truncated_rays;
        self.leaks += o.leaks;
        self.backward_ns += o.backward_ns;
    }
}

pub struct Forward<'a> {
    pub scene: &'a Scene,
    pub layout: &'a Layout,
    pub far_fields: &'a [FarFieldBins],
    pub max_events: u32,
    pub absorption: AbsorptionMode,
    /// Trace Stokes vectors (the plan's decision).
    pub polarized: bool,
    /// Cumulative power fraction of each source (last = 1).
    source_cdf: Vec<f64>,
    /// Luminance maps (bidirectional estimators, docs/method.md §3).
    pub maps: Vec<MapGeom>,
}

impl<'a> Forward<'a> {
    pub fn new(
        scene: &'a Scene,
        layout: &'a Layout,
        far_fields: &'a [FarFieldBins],
        max_events: u32,
        absorption: AbsorptionMode,
        polarized: bool,
    ) -> Self {
        let mut acc = 0.0;
        let mut source_cdf: Vec<f64> = scene
            .sources
            .iter()
            .map(|s| {
                acc += s.source.total_power_w();
                acc
            })
            .collect();
        for c in source_cdf.iter_mut() {
            *c /= acc;
        }
        if let Some(last) = source_cdf.last_mut() {
            *last = 1.0;
        }
        Forward {
            scene,
            layout,
            far_fields,
            max_events,
            absorption,
            polarized,
            source_cdf,
            maps: Vec::new(),
        }
    }

    /// Trace one batch of `n_rays` from its own stream (seed, batch).
    pub fn run_batch(&self, seed: u64, batch: u64, n_rays: u64) -> (Vec<f64>, Counters) {
        if self.polarized {
            self.run_batch_with::<Stokes>(seed, batch, n_rays)
        } else {
            self.run_batch_with::<Scalar>(seed, batch, n_rays)
        }
    }

    fn run_batch_with<P: PolState>(
        &self,
        seed: u64,
        batch: u64,
        n_rays: u64,
    ) -> (Vec<f64>, Counters) {
        let mut v = vec![0.0; self.layout.len()];
        let mut c = Counters::default();
        let t_backward = std::time::Instant::now();
        // Backward pass first: each batch its own query points (stream 1 + map).
        let vis: Vec<VisibilityMap> = self
            .maps
            .iter()
            .enumerate()
            .map(|(m, g)| {
                if !g.point && !g.beam {
                    return VisibilityMap::new(Vec::new(), Vec::new(), g.radius_mm);
                }
                let mut r = Rng::stream(seed, 1 + m as u64, batch);
                let mut gb = g.clone();
                gb.radius_mm = g.radius_at(batch);
                let (volume, surface) = super::backward::trace_queries(self.scene, &gb, &mut r);
                VisibilityMap::new(volume, surface, gb.radius_mm)
            })
            .collect();
        c.backward_ns = t_backward.elapsed().as_nanos() as u64;
        let mut rng = Rng::stream(seed, 0, batch);
        let w0 = self.scene.total_power_w / n_rays as f64;
        for i in 0..n_rays {
            // Stratified over the batch: source, copy and wavelength.
            let u = (i as f64 + rng.uniform()) / n_rays as f64;
            let s = self
                .source_cdf
                .partition_point(|&x| x <= u)
                .min(self.source_cdf.len() - 1);
            let lo = if s == 0 { 0.0 } else { self.source_cdf[s - 1] };
            let u_s = ((u - lo) / (self.source_cdf[s] - lo)).clamp(0.0, 1.0 - f64::EPSILON);
            let src = &self.scene.sources[s];
            let n_copies = src.source.centers.len() as f64;
            let u_lambda = (u_s * n_copies).fract();
            let lambda = src.source.spectrum.sample(u_lambda);
            let e = src.source.sample(u_s, &mut rng);
            let region = src.regions[e.copy];
            let pol = P::new(e.dir, src.source.stokes, src.source.reference_axis());
            self.trace(
                e.origin, e.dir, pol, lambda, w0, region, &mut rng, &mut v, &mut c, &vis,
            );
        }
        c.rays = n_rays;
        (v, c)
    }

    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn trace<P: PolState>(
        &self,
        mut pos: DVec3,
        mut dir: DVec3,
        mut pol: P,
        lambda: f64,
        w0: f64,
        mut region: u32,
        rng: &mut Rng,
        v: &mut [f64],
        c: &mut Counters,
        vis: &[VisibilityMap],
    ) {
        let l = self.layout;
        let scene = self.scene;
        let c3 = xyz_bar(lambda);
        let mut t = Tally {
            v,
            k: [
                1.0,
                KM_LM_PER_W * photopic_v(lambda),
                KM_LM_PER_W * c3[0],
                KM_LM_PER_W * c3[2],
            ],
        };
        let st = l.stride();
        let mut w = w0;
        t.add(l.emitted(Unit::W), st, w);
        let mut here = scene.region_at(region, lambda);
        let mut skip = Skip::NONE;
        let mut last_face: Option<u32> = None;
        let mut events = 0u32;
        let roulette_weight = w0 * ROULETTE_FRACTION;
        loop {
            if events >= self.max_events {
                t.add(l.truncated(Unit::W), st, w);
                c.truncated_rays += 1;
                return;
            }
            let hit = scene.intersect(region, pos, dir, skip);
            c.segments += 1;
            // Free flight in a medium (docs/method.md §3).
            if let Some((mk, m)) = here.medium {
                let profile = scene.media[mk].profile.as_ref();
                let t_free = match profile {
                    None => m.sample_free_path(rng),
                    // A concentration profile: the sampled path is a column
                    // M = ∫ m dt (optical depth σ_t M), inverted to a distance.
                    Some(p) => {
                        let mc = m.sample_free_path(rng);
                        let t_max = hit.map_or(f64::INFINITY, |h| h.t);
                        if mc.is_finite() {
                            p.invert(pos, dir, mc, t_max).unwrap_or(f64::INFINITY)
                        } else {
                            f64::INFINITY
                        }
                    }
                };
                let collides = hit.is_none_or(|h| t_free < h.t);
                // Point–beam deposits along the travelled part of the segment (eq. 4).
                if !self.maps.is_empty() {
                    let len = if collides {
                        t_free
                    } else {
                        hit.map_or(0.0, |h| h.t)
                    };
                    let phase = &scene.media[mk].phase;
                    for (mi, g) in self.maps.iter().enumerate() {
                        if g.beam {
                            let cells = l.map_cells[mi];
                            vis[mi].for_segment(pos, dir, len, region, |q, geo| {
                                let c = q.beta_at(lambda)
                                    * pol.phase_weight(phase, lambda, dir, q.wo)
                                    * w
                                    * geo;
                                t.add(l.map(mi, EST_BEAM, Unit::W, q.cell as usize), cells, c);
                            });
                        }
                    }
                }
                if collides {
                    pos += t_free * dir;
                    events += 1;
                    // Point–point deposits at the collision, before absorb/scatter (eq. 3),
                    // with σ_t where the collision is.
                    let sigma_t_here = m.sigma_t * profile.map_or(1.0, |p| p.mult(pos));
                    if !self.maps.is_empty() {
                        let phase = &scene.media[mk].phase;
                        for (mi, g) in self.maps.iter().enumerate() {
                            if g.point {
                                let cells = l.map_cells[mi];
                                vis[mi].for_point(pos, region, |q, geo| {
                                    let c = q.beta_at(lambda)
                                        * pol.phase_weight(phase, lambda, dir, q.wo)
                                        * w
                                        * geo
                                        / sigma_t_here;
                                    t.add(l.map(mi, EST_POINT, Unit::W, q.cell as usize), cells, c);
                                });
                            }
                        }
                    }
                    let body = (region - 1) as usize;
                    match self.absorption {
                        AbsorptionMode::Survival => {
                            if rng.uniform() >= m.albedo {
                                t.add(l.absorbed_volume(Unit::W, body), st, w);
                                return;
                            }
                        }
                        AbsorptionMode::Weight => {
                            let absorbed = w * (1.0 - m.albedo);
                            t.add(l.absorbed_volume(Unit::W, body), st, absorbed);
                            w -= absorbed;
                            if w < roulette_weight {
                                let after = if rng.uniform() * roulette_weight < w {
                                    roulette_weight
                                } else {
                                    0.0
                                };
                                t.add(l.roulette(Unit::W), st, w - after);
                                w = after;
                                if w == 0.0 {
                                    return;
                                }
                            }
                        }
                    }
                    dir = pol.scatter(&scene.media[mk].phase, lambda, dir, rng);
                    skip = Skip::NONE;
                    continue;
                }
            }
            let Some(h) = hit else {
                if region == AMBIENT {
                    let iw = match last_face {
                        Some(f) => l.escaped(Unit::W, f as usize),
                        None => l.lost(Unit::W),
                    };
                    t.add(iw, st, w);
                    // Forward-only luminance: escapes through a map's face within its cone.
                    for (mi, g) in self.maps.iter().enumerate() {
                        if let (Some((cos_cone, omega)), Some(f), Some(def)) =
                            (g.cone, last_face, g.face_def())
                        {
                            if f == g.face && dir.dot(def.view) >= cos_cone {
                                let rel = pos - def.origin;
                                let a = rel.dot(def.u) / def.u.length_squared();
                                let b = rel.dot(def.v) / def.v.length_squared();
                                let [nu, nv] = g.cells;
                                let (i, j) = ((a * nu as f64).floor(), (b * nv as f64).floor());
                                if i >= 0.0 && j >= 0.0 && (i as usize) < nu && (j as usize) < nv {
                                    let cell = j as usize * nu + i as usize;
                                    // L = dΦ / (dA cosθ dω).
                                    let c = w / (dir.dot(def.normal) * g.cell_area * omega);
                                    t.add(
                                        l.map(mi, EST_FORWARD, Unit::W, cell),
                                        l.map_cells[mi],
                                        c,
                                    );
                                }
                            }
                        }
                    }
                    for (o, ff) in self.far_fields.iter().enumerate() {
                        ff.score(o, l, &mut t, dir, w, pol.stokes());
                    }
                } else {
                    c.leaks += 1;
                    t.add(l.truncated(Unit::W), st, w);
                }
                return;
            };
            // Surface interaction.
            events += 1;
            pos += h.t * dir;
            let body = &scene.bodies[h.body as usize];
            let face = body.face_base + h.local_face;
            last_face = Some(face);
            let cos_d = dir.dot(h.normal);
            let n_facing = if cos_d < 0.0 { h.normal } else { -h.normal };
            let cos_i = cos_d.abs();
            let is_mesh = matches!(body.shape, BodyShape::Mesh(_));
            // After the interaction the ray is inside the body or outside it.
            let mut inside_after = h.exiting;
            let bi = h.body as usize;
            let mut finish = scene.faces[face as usize].finish;
            let mut scored = false;
            if let Finish::Dots {
                reflectance,
                pattern,
            } = finish
            {
                // Printed dots: surface queries exist where backward rays met a
                // dot and estimate its radiance (ρ/π)E, so every arrival scores
                // (eq. 2); then a dot with the local coverage, else the bare face.
                self.surface_deposit(vis, pos, face, dir, lambda, w, &mut t);
                scored = true;
                let c = scene.patterns[pattern as usize].at(pos);
                finish = Finish::dot_or_bare(reflectance, c, rng.uniform());
            }
            match finish {
                Finish::Fresnel => {
                    let other = if h.exiting { body.parent } else { body.region };
                    let there = scene.region_at(other, lambda);
                    let f = fresnel(cos_i, here.n, there.n);
                    let (r, plane) =
                        pol.fresnel_reflectance(dir, n_facing, &f, cos_i, here.n, there.n);
                    let reflected = rng.uniform() < r;
                    let d_new = if reflected {
                        reflect(dir, n_facing)
                    } else {
                        refract(dir, n_facing, here.n / there.n, cos_i, f.cos_t)
                    };
                    pol.fresnel_apply(plane, d_new, reflected, &f, cos_i, here.n, there.n);
                    dir = d_new;
                    if !reflected {
                        region = other;
                        here = there;
                        inside_after = !h.exiting;
                    }
                }
                Finish::Mirror { reflectance } | Finish::Lambertian { reflectance } => {
                    // Surface estimator (eq. 2) at diffuse surfaces, before reflect/absorb.
                    if !scored && matches!(finish, Finish::Lambertian { .. }) {
                        self.surface_deposit(vis, pos, face, dir, lambda, w, &mut t);
                    }
                    if !self.reflect_or_absorb(
                        reflectance,
                        &mut w,
                        rng,
                        &mut t,
                        bi,
                        roulette_weight,
                    ) {
                        return;
                    }
                    if let Finish::Mirror { .. } = finish {
                        let d_new = reflect(dir, n_facing);
                        pol.mirror(dir, n_facing, d_new);
                        dir = d_new;
                    } else {
                        dir = sample_cosine_hemisphere(n_facing, rng.uniform(), rng.uniform());
                        pol.depolarize(dir);
                    }
                }
                Finish::Absorber => {
                    t.add(l.absorbed_surface(Unit::W, bi), st, w);
                    return;
                }
                Finish::Dots { .. } => {
                    unreachable!("dots are resolved to a dot or the bare face above")
                }
            }
            skip = Skip::after(&h, is_mesh, inside_after);
        }
    }

    /// Surface estimator (eq. 2): every surface query of this face within R on
    /// the arrival side takes the ray's flux.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn surface_deposit(
        &self,
        vis: &[VisibilityMap],
        pos: DVec3,
        face: u32,
        dir: DVec3,
        lambda: f64,
        w: f64,
        t: &mut Tally,
    ) {
        let l = self.layout;
        for (mi, g) in self.maps.iter().enumerate() {
            let cells = l.map_cells[mi];
            vis[mi].for_surface(pos, face, dir, |q| {
                let c = q.beta_at(lambda) * w;
                for (on, e) in [(g.point, EST_POINT), (g.beam, EST_BEAM)] {
                    if on {
                        t.add(l.map(mi, e, Unit::W, q.cell as usize), cells, c);
                    }
                }
            });
        }
    }

    /// Opaque reflection with reflectance ρ: analog (survive with ρ) or by
    /// weight (w × ρ, roulette below the threshold). Returns false if the ray ended.
    #[inline]
    fn reflect_or_absorb(
        &self,
        rho: f64,
        w: &mut f64,
        rng: &mut Rng,
        t: &mut Tally,
        body: usize,
        roulette_weight: f64,
    ) -> bool {
        let l = self.layout;
        let st = l.stride();
        match self.absorption {
            AbsorptionMode::Survival => {
                if rng.uniform() >= rho {
                    t.add(l.absorbed_surface(Unit::W, body), st, *w);
                    return false;
                }
                true
            }
            AbsorptionMode::Weight => {
                let absorbed = *w * (1.0 - rho);
                t.add(l.absorbed_surface(Unit::W, body), st, absorbed);
                *w -= absorbed;
                if *w < roulette_weight {
                    let after = if rng.uniform() * roulette_weight < *w {
                        roulette_weight
                    } else {
                        0.0
                    };
                    t.add(l.roulette(Unit::W), st, *w - after);
                    *w = after;
                }
                *w > 0.0
            }
        }
    }
}
