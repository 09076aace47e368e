//! The forward pass: rays from the sources through bodies and media to
//! escape, absorption or truncation. The balance terms are tallied here; the
//! observers' deposits are the scorers' (tally/scorers), called with path events.
//!
//! Per ray: one wavelength (stratified over the batch jointly with the source
//! choice), a flux weight in W, a region. Free flight in media (docs/method.md §3),
//! Fresnel reflection/refraction chosen stochastically with probability
//! R = (Rs + Rp)/2, opaque finishes, and a hard bound on events whose flux is
//! tallied as truncated. Survival mode keeps weights constant (the balance
//! closes ray by ray); weight mode uses implicit capture and Russian roulette,
//! whose net gain/loss is its own, zero-mean, balance term.

use glam::DVec3;

use super::counters::Counters;
use super::flight::free_path;
use super::polarization::{PolState, Scalar};
use super::surface::Site;
use super::window::{WeightWindow, WindowAction};
use crate::device::AbsorptionMode;
use crate::geometry::frame::{reflect, sample_cosine_hemisphere};
use crate::optics::{Finish, fresnel, refract};
use crate::polarization::{ObserverRow, Stokes};
use crate::sampling::Rng;
use crate::scene::{AMBIENT, Hit, PlainBox, RegionAt, Scene, Skip};
use crate::spectral::{KM_LM_PER_W, photopic_v, xyz_bar};
use crate::tally::illuminance::IlluminanceTarget;
use crate::tally::map::MapGeom;
use crate::tally::ray::RayTally as Tally;
use crate::tally::scorers::{Arrival, Collision, Escape, Scorers, Segment};
use crate::tally::visibility::{AtLambda, VisibilityMap};
use crate::tally::{FarFieldBins, Layout, Unit};

/// Roulette starts below this fraction of the start weight (weight mode).
const ROULETTE_FRACTION: f64 = 1.0 / 16.0;

pub struct Forward<'a> {
    pub scene: &'a Scene,
    pub layout: &'a Layout,
    pub far_fields: &'a [FarFieldBins],
    /// Luminance maps and cameras (bidirectional estimators, docs/method.md §3).
    pub maps: &'a [MapGeom],
    /// Illuminance maps (kernel-free arrival tallies, tally/illuminance.rs).
    pub illuminance: &'a [IlluminanceTarget],
    pub max_events: u32,
    pub absorption: AbsorptionMode,
    /// Trace Stokes vectors (the plan's decision).
    pub polarized: bool,
    /// Cumulative power fraction of each source (last = 1).
    source_cdf: Vec<f64>,
    /// Splitting and roulette toward a map's dim cells (transport/window.rs).
    pub window: Option<WeightWindow>,
    /// Per region: a box with no body inside (scene/plain_box.rs), whose
    /// exit and smooth faces the walk takes without the general search.
    plain: Vec<Option<PlainBox>>,
}

/// A ray waiting to be walked: a split copy (transport/window.rs) takes its
/// own scattering direction first.
#[derive(Clone, Copy)]
pub(super) struct Banked<P> {
    pub(super) ray: Ray<P>,
    pub(super) events: u32,
    pub(super) scatter_first: bool,
}

/// A forward ray's state between events.
#[derive(Clone, Copy)]
pub(super) struct Ray<P> {
    pub(super) pos: DVec3,
    pub(super) dir: DVec3,
    pub(super) pol: P,
    pub(super) lambda: f64,
    /// Flux carried, W.
    pub(super) w: f64,
    pub(super) region: u32,
    pub(super) here: RegionAt,
    pub(super) skip: Skip,
    /// The face of the last surface event (an escape's face).
    pub(super) last_face: Option<u32>,
    /// RETURNED: sent back by a film stack at least once (transport/films.rs);
    /// SEEN: collided in a medium or bounced off a diffuse surface since the
    /// source, light a backward path can meet (tally: `escaped_direct`).
    /// Bits of one byte: a second bool grew the ray, +2 % instructions.
    pub(super) flags: u8,
}

pub(super) const RETURNED: u8 = 1;
pub(super) const SEEN: u8 = 2;

impl<P: PolState> Ray<P> {
    /// A mirror reflection off the face of normal `n_facing`, the Stokes
    /// vector with it.
    #[inline(always)]
    fn mirror(&mut self, n_facing: DVec3) {
        let d_new = reflect(self.dir, n_facing);
        self.pol.mirror(self.dir, n_facing, d_new);
        self.dir = d_new;
    }
}

/// A smooth dielectric interface with facing normal `n_facing` (on the
/// arrival side), n1 here and n2 across: reflect or refract with the ray's
/// own Fresnel probability (R = (Rs + Rp)/2, or its polarized reflectance);
/// true if reflected. The faces' Fresnel event and every surface inside a
/// film stack (transport/films.rs, prism.rs).
#[inline(always)]
pub(super) fn interface<P: PolState>(
    ray: &mut Ray<P>,
    n_facing: DVec3,
    n1: f64,
    n2: f64,
    rng: &mut Rng,
) -> bool {
    let d = ray.dir;
    let cos_i = d.dot(n_facing).abs();
    let f = fresnel(cos_i, n1, n2);
    let (r, plane) = ray.pol.fresnel_reflectance(d, n_facing, &f, cos_i, n1, n2);
    let reflected = rng.uniform() < r;
    let d_new = if reflected {
        reflect(d, n_facing)
    } else {
        refract(d, n_facing, n1 / n2, cos_i, f.cos_t)
    };
    ray.pol
        .fresnel_apply(plane, d_new, reflected, &f, cos_i, n1, n2);
    ray.dir = d_new;
    reflected
}

/// What reaches an observer of `ray` scattered by `phase` toward wo (the
/// scorers' `Phase`), made only where a scorer asks: built once for both
/// kinds of deposit, it cost every segment of a run that has neither.
#[inline(always)]
fn toward<'r, P: PolState>(
    ray: &'r Ray<P>,
    phase: &'r crate::media::Phase,
) -> impl Fn(DVec3, Option<&ObserverRow>) -> f64 + 'r {
    move |wo, row| ray.pol.phase_weight(phase, ray.lambda, ray.dir, wo, row)
}

/// Whether a ray goes on after an event.
#[derive(PartialEq)]
pub(super) enum Next {
    Continue,
    End,
    /// Ended by the event bound inside a film stack (tallied as truncated).
    Truncated,
}

impl<'a> Forward<'a> {
    pub fn new(
        scene: &'a Scene,
        layout: &'a Layout,
        far_fields: &'a [FarFieldBins],
        maps: &'a [MapGeom],
        illuminance: &'a [IlluminanceTarget],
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
            maps,
            illuminance,
            max_events,
            absorption,
            polarized,
            source_cdf,
            window: None,
            plain: scene.plain_boxes(),
        }
    }

    /// Trace one batch of `n_rays` from its own stream (seed, 0, batch),
    /// scoring the maps' deposits against this batch's query points `vis`.
    pub fn run_batch(
        &self,
        seed: u64,
        batch: u64,
        n_rays: u64,
        vis: &[VisibilityMap],
    ) -> (Vec<f64>, Counters) {
        if self.polarized {
            self.run_batch_with::<Stokes>(seed, batch, n_rays, vis)
        } else {
            self.run_batch_with::<Scalar>(seed, batch, n_rays, vis)
        }
    }

    fn run_batch_with<P: PolState>(
        &self,
        seed: u64,
        batch: u64,
        n_rays: u64,
        vis: &[VisibilityMap],
    ) -> (Vec<f64>, Counters) {
        let mut v = vec![0.0; self.layout.len()];
        let mut c = Counters::default();
        let scorers = Scorers::new(
            self.layout,
            self.maps,
            vis,
            self.far_fields,
            self.illuminance,
            self.scene,
            P::POLARIZED,
        );
        // The media (and spectral reflectances) at each ray's wavelength, for
        // the queries' weights.
        let n_media = self.scene.media.len();
        let mut at = AtLambda {
            lambda: 0.0,
            sigma_t: vec![0.0; self.scene.channels()],
            sigma_s: vec![0.0; n_media],
            basis: [0.0; crate::tally::visibility::BETA_NODES],
        };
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
            let e = src.source.sample(u_s, &mut rng);
            // A ray file's ray may carry its own wavelength.
            let lambda = e
                .lambda
                .unwrap_or_else(|| src.source.spectrum.sample(u_lambda));
            let region = src.regions[e.copy];
            if scorers.has_maps() {
                at.lambda = lambda;
                at.basis = self.scene.nodes.basis(lambda);
                for (k, m) in self.scene.media.iter().enumerate() {
                    let c = m.at(lambda);
                    at.sigma_t[k] = c.sigma_t;
                    at.sigma_s[k] = c.sigma_t * c.albedo;
                }
                for (j, t) in self.scene.reflectances.iter().enumerate() {
                    at.sigma_t[n_media + j] = crate::scene::reflectance_depth(t, lambda);
                }
            }
            let ray = Ray {
                pos: e.origin,
                dir: e.dir,
                pol: P::new(e.dir, src.source.stokes, src.source.reference_axis()),
                lambda,
                w: w0,
                region,
                here: self.scene.region_at(region, lambda),
                skip: Skip::NONE,
                last_face: None,
                flags: 0,
            };
            self.trace(ray, &mut rng, &mut v, &mut c, &scorers, &at);
        }
        c.rays = n_rays;
        (v, c)
    }

    #[inline]
    fn trace<P: PolState>(
        &self,
        ray: Ray<P>,
        rng: &mut Rng,
        v: &mut [f64],
        c: &mut Counters,
        sc: &Scorers,
        at: &AtLambda,
    ) {
        let c3 = xyz_bar(ray.lambda);
        let mut t = Tally {
            v,
            k: [
                1.0,
                KM_LM_PER_W * photopic_v(ray.lambda),
                KM_LM_PER_W * c3[0],
                KM_LM_PER_W * c3[2],
            ],
            deposits: 0,
        };
        t.add(self.layout.emitted(Unit::W), self.layout.stride(), ray.w);
        // The ray, then the copies a weight window split off it, each walked
        // to its end in turn (the bank stays empty without a window).
        let w0 = ray.w;
        let mut bank: Vec<Banked<P>> = Vec::new();
        let first = Banked {
            ray,
            events: 0,
            scatter_first: false,
        };
        let mut next = Some(first);
        while let Some(b) = next {
            self.walk(b, w0, rng, &mut t, c, sc, at, &mut bank);
            next = bank.pop();
        }
        c.deposits += t.deposits;
    }

    /// One ray's events, from emission to its end.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn walk<P: PolState>(
        &self,
        from: Banked<P>,
        w0: f64,
        rng: &mut Rng,
        t: &mut Tally,
        c: &mut Counters,
        sc: &Scorers,
        at: &AtLambda,
        bank: &mut Vec<Banked<P>>,
    ) {
        let l = self.layout;
        let scene = self.scene;
        let st = l.stride();
        let roulette_weight = w0 * ROULETTE_FRACTION;
        let Banked {
            mut ray,
            mut events,
            scatter_first,
        } = from;
        if scatter_first {
            // A split copy: its own direction from the collision it was made at.
            if let Some((mk, _)) = ray.here.medium {
                ray.dir = ray
                    .pol
                    .scatter(&scene.media[mk].phase, ray.lambda, ray.dir, rng);
                ray.skip = Skip::NONE;
            }
        }
        loop {
            if events >= self.max_events {
                t.add(l.truncated(Unit::W), st, ray.w);
                c.truncated_rays += 1;
                return;
            }
            let inside = self.plain[ray.region as usize].as_ref();
            let hit = match inside {
                Some(b) => Some(b.exit(ray.pos, ray.dir)),
                None => scene.intersect(ray.region, ray.pos, ray.dir, ray.skip),
            };
            c.segments += 1;
            // No surface ahead inside a body is a leak (a gap in a mesh, or
            // rounding): no free flight then, so it is counted as leaked by
            // `escape` below at once, not scattered on in the body's medium
            // outside the body.
            let leak = hit.is_none() && ray.region != AMBIENT;
            // Free flight in a medium (docs/method.md §3).
            if let (false, Some((mk, m))) = (leak, ray.here.medium) {
                let medium = &scene.media[mk];
                let t_hit = hit.map_or(f64::INFINITY, |h| h.t);
                let (t_free, mult) =
                    free_path(&m, medium.profile.as_ref(), ray.pos, ray.dir, t_hit, rng);
                let collides = t_free < t_hit;
                if sc.scores_segments() {
                    let len = if collides {
                        t_free
                    } else {
                        hit.map_or(0.0, |h| h.t)
                    };
                    let seg = Segment {
                        pos: ray.pos,
                        dir: ray.dir,
                        len,
                        region: ray.region,
                        at,
                        w: ray.w,
                    };
                    sc.segment(t, &seg, toward(&ray, &medium.phase));
                }
                if collides {
                    if sc.has_free_rectangles() {
                        sc.crossings(t, ray.pos, ray.dir, t_free, ray.w);
                    }
                    ray.pos += t_free * ray.dir;
                    events += 1;
                    ray.flags |= SEEN;
                    if sc.scores_collisions() {
                        // Deposits before absorb/scatter, σ_t where the collision is.
                        let col = Collision {
                            pos: ray.pos,
                            dir: ray.dir,
                            region: ray.region,
                            at,
                            w: ray.w,
                            // σ_t of the cell the column ran out in (m > 0).
                            sigma_t: m.sigma_t * mult,
                        };
                        sc.collision(t, &col, toward(&ray, &medium.phase));
                    }
                    let absorbed = l.absorbed_volume(Unit::W, (ray.region - 1) as usize);
                    if !self.absorb(m.albedo, absorbed, st, &mut ray.w, rng, t, roulette_weight) {
                        return;
                    }
                    if let Some(win) = self.window.as_ref().filter(|w| w.region == ray.region) {
                        match win.check(ray.pos, ray.w, w0, rng.uniform()) {
                            WindowAction::Keep => {}
                            WindowAction::Split { n, w } => {
                                ray.w = w;
                                for _ in 1..n {
                                    bank.push(Banked {
                                        ray,
                                        events,
                                        scatter_first: true,
                                    });
                                }
                            }
                            WindowAction::Survive { w } => {
                                t.add(l.roulette(Unit::W), st, ray.w - w);
                                ray.w = w;
                            }
                            WindowAction::Kill => {
                                t.add(l.roulette(Unit::W), st, ray.w);
                                return;
                            }
                        }
                    }
                    ray.dir = ray.pol.scatter(&medium.phase, ray.lambda, ray.dir, rng);
                    ray.skip = Skip::NONE;
                    continue;
                }
            }
            if sc.has_free_rectangles() {
                let len = hit.map_or(f64::INFINITY, |h| h.t);
                sc.crossings(t, ray.pos, ray.dir, len, ray.w);
            }
            let Some(h) = hit else {
                self.escape(&ray, t, c, sc);
                return;
            };
            events += 1;
            ray.pos += h.t * ray.dir;
            if let Some(b) = inside.filter(|b| b.smooth(h.local_face)) {
                self.smooth_exit(&mut ray, b, h, rng);
                continue;
            }
            match self.surface(&mut ray, h, rng, t, sc, at, roulette_weight) {
                Next::Continue => {}
                Next::End => return,
                Next::Truncated => {
                    c.truncated_rays += 1;
                    return;
                }
            }
        }
    }

    /// No surface ahead: out of the device into the ambient (scored by the
    /// face it left through), or a leak from a closed body.
    #[inline(always)]
    fn escape<P: PolState>(&self, ray: &Ray<P>, t: &mut Tally, c: &mut Counters, sc: &Scorers) {
        let l = self.layout;
        let st = l.stride();
        if ray.region != AMBIENT {
            c.leaks += 1;
            t.add(l.truncated(Unit::W), st, ray.w);
            return;
        }
        let iw = match ray.last_face {
            Some(f) => l.escaped(Unit::W, f as usize),
            None => l.lost(Unit::W),
        };
        t.add(iw, st, ray.w);
        if let (Some(f), 0) = (ray.last_face, ray.flags & SEEN) {
            // W only: what the warning reads.
            t.v[l.escaped_direct(Unit::W, f as usize)] += ray.w;
        }
        let e = Escape {
            pos: ray.pos,
            dir: ray.dir,
            face: ray.last_face,
            w: ray.w,
            stokes: ray.pol.stokes(),
        };
        sc.escape(t, &e);
    }

    /// A plain box's smooth face met from inside (scene/plain_box.rs): the
    /// Fresnel event of `surface`, without its lookups — the ray leaves
    /// through the face or is reflected back in.
    #[inline(always)]
    fn smooth_exit<P: PolState>(&self, ray: &mut Ray<P>, b: &PlainBox, h: Hit, rng: &mut Rng) {
        ray.last_face = Some(b.face_base + h.local_face);
        let n_out = b.outside_index(self.scene, ray.lambda);
        // Leaving: the normal on the arrival side is the inward one.
        if interface(ray, -h.normal, ray.here.n, n_out, rng) {
            ray.skip = Skip::NONE;
        } else {
            ray.region = b.outside;
            ray.here = self.scene.region_at(b.outside, ray.lambda);
            ray.skip = Skip {
                body: b.body,
                prim: u32::MAX,
            };
        }
    }

    /// A surface event at `ray.pos`: Fresnel, opaque finishes, printed dots.
    #[inline(always)]
    fn surface<P: PolState>(
        &self,
        ray: &mut Ray<P>,
        h: Hit,
        rng: &mut Rng,
        t: &mut Tally,
        sc: &Scorers,
        at: &AtLambda,
        roulette_weight: f64,
    ) -> Next {
        let l = self.layout;
        let site = Site::at(self.scene, h, ray.dir);
        ray.last_face = Some(site.face);
        let n_facing = site.n_facing;
        let mut inside_after = site.inside_if_reflected();
        let bi = h.body as usize;
        let arrival = |ray: &Ray<P>| Arrival {
            pos: ray.pos,
            face: site.face,
            normal: n_facing,
            region: ray.region,
            at,
            w: ray.w,
        };
        if !h.exiting {
            sc.face_arrival(t, site.face, ray.pos, ray.w);
        }
        let mut finish = site.finish;
        let mut scored = false;
        if let Some(d) = site.dots(self.scene, ray.pos) {
            // Printed dots: surface queries exist where backward rays met a
            // dot and estimate its radiance (ρ/π)E, so every arrival scores
            // (eq. 2); then a dot with the local coverage, else the bare face.
            sc.arrival(t, &arrival(ray));
            scored = true;
            finish = Finish::dot_or_bare(d.reflectance, d.coverage, rng.uniform());
        }
        match finish {
            Finish::Fresnel => {
                let there = self.scene.region_at(site.other, ray.lambda);
                if !interface(ray, n_facing, ray.here.n, there.n, rng) {
                    ray.region = site.other;
                    ray.here = there;
                    inside_after = !h.exiting;
                }
            }
            Finish::Mirror { reflectance } | Finish::Lambertian { reflectance } => {
                let lambertian = matches!(finish, Finish::Lambertian { .. });
                // Surface estimator (eq. 2) at diffuse surfaces, before reflect/absorb.
                if !scored && lambertian {
                    sc.arrival(t, &arrival(ray));
                }
                let absorbed = l.absorbed_surface(Unit::W, bi);
                if !self.absorb(
                    reflectance.at(&self.scene.reflectances, ray.lambda),
                    absorbed,
                    l.stride(),
                    &mut ray.w,
                    rng,
                    t,
                    roulette_weight,
                ) {
                    return Next::End;
                }
                if lambertian {
                    ray.flags |= SEEN;
                    ray.dir = sample_cosine_hemisphere(n_facing, rng.uniform(), rng.uniform());
                    ray.pol.depolarize(ray.dir);
                } else {
                    ray.mirror(n_facing);
                }
            }
            Finish::Absorber => {
                t.add(l.absorbed_surface(Unit::W, bi), l.stride(), ray.w);
                return Next::End;
            }
            Finish::Scatter { model } => {
                // Kept: the TIS at this incidence plus the specular part.
                let m = &self.scene.scatter[model as usize];
                let keep = m.kept(ray.dir, n_facing);
                let absorbed = l.absorbed_surface(Unit::W, bi);
                if !self.absorb(
                    keep,
                    absorbed,
                    l.stride(),
                    &mut ray.w,
                    rng,
                    t,
                    roulette_weight,
                ) {
                    return Next::End;
                }
                if rng.uniform() * keep < m.specular() {
                    ray.mirror(n_facing);
                } else if let Some(d_new) = m.scatter(ray.dir, n_facing, rng) {
                    ray.dir = d_new;
                    ray.pol.depolarize(d_new);
                } else {
                    t.add(absorbed, l.stride(), ray.w);
                    return Next::End;
                }
            }
            Finish::Dots { .. } => {
                unreachable!("dots are resolved to a dot or the bare face above")
            }
            Finish::Filmed { stack } => {
                // By value, and the site rebuilt there: a reference passed
                // into the (not inlined) call would keep the ray and the
                // site in memory on every path of the tracer's loop.
                let (next, out) =
                    self.filmed_surface(*ray, h, stack as usize, rng, t, roulette_weight);
                *ray = out;
                return next;
            }
        }
        ray.skip = site.skip(inside_after);
        Next::Continue
    }

    /// Keep a fraction `keep` (albedo or reflectance) of the ray, the rest
    /// tallied at `absorbed`: analog (survive with probability `keep`) or by
    /// weight (w × keep, then Russian roulette below the threshold, its net
    /// gain or loss tallied). Returns false if the ray ended.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn absorb(
        &self,
        keep: f64,
        absorbed: usize,
        absorbed_stride: usize,
        w: &mut f64,
        rng: &mut Rng,
        t: &mut Tally,
        roulette_weight: f64,
    ) -> bool {
        let l = self.layout;
        let st = l.stride();
        match self.absorption {
            AbsorptionMode::Survival => {
                if rng.uniform() >= keep {
                    t.add(absorbed, absorbed_stride, *w);
                    return false;
                }
                true
            }
            AbsorptionMode::Weight => {
                let lost = *w * (1.0 - keep);
                t.add(absorbed, absorbed_stride, lost);
                *w -= lost;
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
