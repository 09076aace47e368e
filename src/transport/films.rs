//! The forward pass through a film stack over a face (optics/film.rs): the
//! face's Fresnel event and the walk between the films, a layered system at
//! the face's position. Gap g lies above g films; a ray going up in gap g
//! meets film g from below, going down it meets film g − 1 from above. A
//! diffuser is a random walk in depth through its layer (free flights along
//! |d·n|, Fresnel at both surfaces, HG scattering, depolarizing); a
//! polarizing sheet splits the ray's intensity into its transmitted and
//! reflected parts (PolState::sheet_split), picks one with its share of
//! I, and absorbs the rest as the finishes do (survival or weight).
//!
//! Tallied per stack (tally/layout.rs `StackFlow`): every entry from the
//! face, what leaves the top, what is sent back down (and for the first
//! time), what leaves the top after having been sent back (the recycled
//! light), each film's absorption, and the intensity and Stokes vector of
//! the light entering the analysed film (the rear polarizer) from below.

use super::forward::{Forward, Next, Ray, interface};
use super::polarization::PolState;
use super::surface::Site;
use crate::geometry::frame::reflect;
use crate::media::Phase;
use crate::media::medium::MediumAt;
use crate::optics::film::{Film, FilmStack};
use crate::polarization::stokes::perpendicular;
use crate::sampling::Rng;
use crate::scene::Hit;
use crate::tally::ray::RayTally as Tally;
use crate::tally::{StackFlow, Unit};

/// Where a ray leaves a film or the stack.
pub(super) enum Exit {
    /// Above it, going up.
    Up,
    /// Below it, going down.
    Down,
    Absorbed,
    Truncated,
}

/// What leaving a stack means for the surface event: out of the top, the
/// ray goes on outside the body; down, it meets the face (None).
fn after_stack<P: PolState>(e: Exit, ray: &mut Ray<P>, site: &Site) -> Option<Next> {
    match e {
        Exit::Up => {
            ray.skip = site.skip(false);
            Some(Next::Continue)
        }
        Exit::Down => None,
        Exit::Absorbed => Some(Next::End),
        Exit::Truncated => Some(Next::Truncated),
    }
}

impl Forward<'_> {
    /// A surface event on a face under a film stack (`Finish::Filmed`: a
    /// Fresnel face beneath). A ray from the ambient crosses the stack first;
    /// every ray then meets the face, and one that ends up outside crosses
    /// the stack from below, until it leaves the top, goes into the body, or
    /// ends. Takes and returns the ray by value (forward.rs says why).
    #[inline(never)]
    pub(super) fn filmed_surface<P: PolState>(
        &self,
        mut ray: Ray<P>,
        h: Hit,
        stack: usize,
        rng: &mut Rng,
        t: &mut Tally,
        roulette_w: f64,
    ) -> (Next, Ray<P>) {
        let next = self.filmed_event(&mut ray, h, stack, rng, t, roulette_w);
        if next == Next::Truncated {
            // The one place a stack's event bound is tallied.
            t.add(self.layout.truncated(Unit::W), self.layout.stride(), ray.w);
        }
        (next, ray)
    }

    fn filmed_event<P: PolState>(
        &self,
        ray: &mut Ray<P>,
        h: Hit,
        stack: usize,
        rng: &mut Rng,
        t: &mut Tally,
        roulette_w: f64,
    ) -> Next {
        let site = Site::at(self.scene, h, ray.dir);
        ray.last_face = Some(site.face);
        let st = &self.scene.stacks[stack];
        let inner = site.body.region;
        let outer = site.body.parent;
        let mut outside = !site.hit.exiting;
        if outside {
            let e = self.cross_stack(ray, stack, false, rng, t, roulette_w);
            if let Some(next) = after_stack(e, ray, &site) {
                return next;
            }
        }
        for _ in 0..self.max_events {
            let there = if outside { inner } else { outer };
            let n_facing = if outside { st.normal } else { -st.normal };
            let far = self.scene.region_at(there, ray.lambda);
            let reflected = interface(ray, n_facing, ray.here.n, far.n, rng);
            if !reflected {
                ray.region = there;
                ray.here = far;
                outside = !outside;
            }
            if !outside {
                ray.skip = site.skip(true);
                return Next::Continue;
            }
            debug_assert_eq!(ray.region, outer);
            let e = self.cross_stack(ray, stack, true, rng, t, roulette_w);
            if let Some(next) = after_stack(e, ray, &site) {
                return next;
            }
        }
        Next::Truncated
    }

    /// Through stack k from below (a ray that just left its face) or from above.
    fn cross_stack<P: PolState>(
        &self,
        ray: &mut Ray<P>,
        k: usize,
        from_below: bool,
        rng: &mut Rng,
        t: &mut Tally,
        roulette_w: f64,
    ) -> Exit {
        let l = self.layout;
        let st = &self.scene.stacks[k];
        let stride = l.stack_stride(k);
        let n = st.films.len();
        let flow = |f| l.stack_flow(k, Unit::W, f);
        let (mut gap, mut up) = if from_below {
            t.add(flow(StackFlow::Entered), stride, ray.w);
            (0, true)
        } else {
            t.add(flow(StackFlow::FromAbove), stride, ray.w);
            (n, false)
        };
        let n_gap = ray.here.n;
        for _ in 0..self.max_events {
            if up && gap == n {
                t.add(flow(StackFlow::Top), stride, ray.w);
                if ray.returned {
                    t.add(flow(StackFlow::TopRecycled), stride, ray.w);
                }
                return Exit::Up;
            }
            if !up && gap == 0 {
                t.add(flow(StackFlow::Returned), stride, ray.w);
                if !ray.returned {
                    t.add(flow(StackFlow::ReturnedFirst), stride, ray.w);
                    ray.returned = true;
                }
                return Exit::Down;
            }
            let f = if up { gap } else { gap - 1 };
            let analysed = up && st.analysed == Some(f);
            if analysed {
                self.analysed(ray, st, k, f, t);
            }
            match self.film(ray, st, k, f, n_gap, rng, t, roulette_w) {
                Exit::Up => {
                    if analysed {
                        t.add(flow(StackFlow::AnalysedPassed), stride, ray.w);
                    }
                    up = true;
                    gap = f + 1;
                }
                Exit::Down => {
                    up = false;
                    gap = f;
                }
                e => return e,
            }
        }
        Exit::Truncated
    }

    /// The light entering the analysed film from below: its flux, and its
    /// Stokes vector referred to the film's own pass axis projected ⊥ d
    /// (the frame in which the film acts on it, whatever its direction).
    fn analysed<P: PolState>(
        &self,
        ray: &Ray<P>,
        st: &FilmStack,
        k: usize,
        f: usize,
        t: &mut Tally,
    ) {
        let l = self.layout;
        t.add(
            l.stack_flow(k, Unit::W, StackFlow::Analysed),
            l.stack_stride(k),
            ray.w,
        );
        if let Some(s) = ray.pol.stokes() {
            let mut s = *s;
            s.rotate_to(perpendicular(ray.dir, st.axes[f]), ray.dir);
            for c in 0..3 {
                t.v[l.stack_stokes(k, c)] += ray.w * s.s[c + 1];
            }
        }
    }

    /// Film f of stack k met by a ray in the gap next to it (index n_gap).
    #[allow(clippy::too_many_arguments)]
    fn film<P: PolState>(
        &self,
        ray: &mut Ray<P>,
        st: &FilmStack,
        k: usize,
        f: usize,
        n_gap: f64,
        rng: &mut Rng,
        t: &mut Tally,
        roulette_w: f64,
    ) -> Exit {
        let absorbed = self.layout.stack_absorbed(k, Unit::W, f);
        let stride = self.layout.stack_stride(k);
        let up = ray.dir.dot(st.normal) > 0.0;
        match &st.films[f] {
            Film::ReflectivePolarizer(p) | Film::AbsorbingPolarizer(p) => {
                let s = &p.at(ray.lambda);
                let (it, ir) = ray.pol.sheet_split(ray.dir, st.axes[f], s);
                let keep = it + ir;
                if !self.absorb(keep, absorbed, stride, &mut ray.w, rng, t, roulette_w) {
                    return Exit::Absorbed;
                }
                let reflected = rng.uniform() * keep >= it;
                ray.pol.sheet_apply(s, reflected, st.normal);
                if reflected {
                    ray.dir = reflect(ray.dir, st.normal);
                }
                if up != reflected {
                    Exit::Up
                } else {
                    Exit::Down
                }
            }
            Film::Prism(pr) => self.prism_film(ray, pr, st.axes[f], st.normal, n_gap, rng),
            Film::Diffuser {
                thickness_mm,
                sigma_s,
                sigma_a,
                g,
                index,
                ..
            } => {
                let n_f = index.n(ray.lambda);
                let m = MediumAt::new(*sigma_s, *sigma_a);
                // Into the film through the surface facing the ray.
                let facing = if up { -st.normal } else { st.normal };
                if interface(ray, facing, n_gap, n_f, rng) {
                    return if up { Exit::Down } else { Exit::Up };
                }
                let mut z = if up { 0.0 } else { *thickness_mm };
                let phase = Phase::HenyeyGreenstein { g: *g };
                for _ in 0..self.max_events {
                    let dz = ray.dir.dot(st.normal);
                    let to_surface = if dz > 0.0 {
                        (thickness_mm - z) / dz
                    } else if dz < 0.0 {
                        -z / dz
                    } else {
                        f64::INFINITY
                    };
                    let s = m.sample_free_path(rng);
                    if s < to_surface {
                        z = (z + s * dz).clamp(0.0, *thickness_mm);
                        if !self.absorb(m.albedo, absorbed, stride, &mut ray.w, rng, t, roulette_w)
                        {
                            return Exit::Absorbed;
                        }
                        ray.dir = ray.pol.scatter(&phase, ray.lambda, ray.dir, rng);
                        continue;
                    }
                    // At a surface from inside: out into the gap, or back in.
                    let top = dz > 0.0;
                    z = if top { *thickness_mm } else { 0.0 };
                    let facing = if top { -st.normal } else { st.normal };
                    if !interface(ray, facing, n_f, n_gap, rng) {
                        return if top { Exit::Up } else { Exit::Down };
                    }
                }
                Exit::Truncated
            }
        }
    }
}
