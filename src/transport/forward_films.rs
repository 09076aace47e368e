//! The forward pass through a film stack (films.rs walks it): a ray
//! carrying flux. A polarizing sheet splits the ray's intensity into its
//! transmitted and reflected parts (PolState::sheet_split), picks one with
//! its share of I, and absorbs the rest as the finishes do (survival or
//! weight); a diffuser's particle absorbs 1 − albedo the same way.
//!
//! Tallied per stack (tally/layout.rs `StackFlow`): every entry from the
//! face, what leaves the top, what is sent back down (and for the first
//! time), what leaves the top after having been sent back (the recycled
//! light), each film's absorption, and the intensity and Stokes vector of
//! the light entering the analysed film (the rear polarizer) from below.

use glam::DVec3;

use super::films::filmed_face;
use super::forward::{Forward, Next, Ray, interface};
use super::polarization::PolState;
use super::surface::Site;
use super::walker::{Ior, StackEvent, Walker};
use crate::geometry::frame::reflect;
use crate::media::Phase;
use crate::optics::film::Polarizer;
use crate::polarization::stokes::perpendicular;
use crate::sampling::Rng;
use crate::scene::{Hit, Skip};
use crate::tally::ray::RayTally as Tally;
use crate::tally::{StackFlow, Unit};

/// A forward ray in stack `k`, with the tally it scores into.
struct RayWalk<'w, 'f, 't, P> {
    fwd: &'w Forward<'f>,
    ray: &'w mut Ray<P>,
    t: &'w mut Tally<'t>,
    roulette_w: f64,
    k: usize,
}

impl<P: PolState> RayWalk<'_, '_, '_, P> {
    fn flow(&mut self, f: StackFlow) {
        let l = self.fwd.layout;
        self.t.add(
            l.stack_flow(self.k, Unit::W, f),
            l.stack_stride(self.k),
            self.ray.w,
        );
    }

    /// Keep `keep` of the ray in film f (survival or weight).
    fn keep(&mut self, keep: f64, film: usize, rng: &mut Rng) -> bool {
        let l = self.fwd.layout;
        self.fwd.absorb(
            keep,
            l.stack_absorbed(self.k, Unit::W, film),
            l.stack_stride(self.k),
            &mut self.ray.w,
            rng,
            self.t,
            self.roulette_w,
        )
    }

    /// The light entering the analysed film from below: its flux, and its
    /// Stokes vector referred to the film's own pass axis projected ⊥ d
    /// (the frame in which the film acts on it, whatever its direction).
    fn analysed(&mut self, film: usize) {
        let l = self.fwd.layout;
        self.flow(StackFlow::Analysed);
        if let Some(s) = self.ray.pol.stokes() {
            let st = &self.fwd.scene.stacks[self.k];
            let mut s = *s;
            s.rotate_to(perpendicular(self.ray.dir, st.axes[film]), self.ray.dir);
            for c in 0..3 {
                self.t.v[l.stack_stokes(self.k, c)] += self.ray.w * s.s[c + 1];
            }
        }
    }
}

impl<P: PolState> Walker for RayWalk<'_, '_, '_, P> {
    #[inline]
    fn dir(&self) -> DVec3 {
        self.ray.dir
    }

    fn fresnel(&mut self, n_facing: DVec3, a: Ior, b: Ior, rng: &mut Rng) -> bool {
        let (l, scene) = (self.ray.lambda, self.fwd.scene);
        interface(self.ray, n_facing, a.n(scene, l), b.n(scene, l), rng)
    }

    fn face(&mut self, n_facing: DVec3, _from: u32, to: u32, rng: &mut Rng) -> bool {
        let far = self.fwd.scene.region_at(to, self.ray.lambda);
        let reflected = interface(self.ray, n_facing, self.ray.here.n, far.n, rng);
        if !reflected {
            self.ray.region = to;
            self.ray.here = far;
        }
        reflected
    }

    fn sheet(
        &mut self,
        p: &Polarizer,
        axis: DVec3,
        normal: DVec3,
        film: usize,
        rng: &mut Rng,
    ) -> Option<bool> {
        let s = &p.at(self.ray.lambda);
        let (it, ir) = self.ray.pol.sheet_split(self.ray.dir, axis, s);
        let keep = it + ir;
        if !self.keep(keep, film, rng) {
            return None;
        }
        let reflected = rng.uniform() * keep >= it;
        self.ray.pol.sheet_apply(s, reflected, normal);
        if reflected {
            self.ray.dir = reflect(self.ray.dir, normal);
        }
        Some(reflected)
    }

    fn scatter(&mut self, albedo: f64, g: f64, film: usize, rng: &mut Rng) -> bool {
        if !self.keep(albedo, film, rng) {
            return false;
        }
        let phase = Phase::HenyeyGreenstein { g };
        let ray = &mut *self.ray;
        ray.dir = ray.pol.scatter(&phase, ray.lambda, ray.dir, rng);
        true
    }

    fn redirect(&mut self, d_new: DVec3, keep: f64, film: usize, rng: &mut Rng) -> bool {
        if !self.keep(keep, film, rng) {
            return false;
        }
        let ray = &mut *self.ray;
        ray.dir = d_new;
        ray.pol.depolarize(d_new);
        true
    }

    #[inline]
    fn leave(&mut self, skip: Skip) {
        self.ray.skip = skip;
    }

    fn record(&mut self, e: StackEvent) {
        match e {
            StackEvent::Entered { from_below: true } => self.flow(StackFlow::Entered),
            StackEvent::Entered { from_below: false } => self.flow(StackFlow::FromAbove),
            StackEvent::Top => {
                self.flow(StackFlow::Top);
                if self.ray.flags & super::forward::RETURNED != 0 {
                    self.flow(StackFlow::TopRecycled);
                }
            }
            StackEvent::Bottom => {
                self.flow(StackFlow::Returned);
                if self.ray.flags & super::forward::RETURNED == 0 {
                    self.flow(StackFlow::ReturnedFirst);
                    self.ray.flags |= super::forward::RETURNED;
                }
            }
            StackEvent::Analysing { film } => self.analysed(film),
            StackEvent::AnalysedPassed => self.flow(StackFlow::AnalysedPassed),
        }
    }
}

impl Forward<'_> {
    /// A surface event on a face under a film stack (`Finish::Filmed`),
    /// walked by films.rs. Takes and returns the ray by value (forward.rs
    /// says why).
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
        let site = Site::at(self.scene, h, ray.dir);
        ray.last_face = Some(site.face);
        let mut walk = RayWalk {
            fwd: self,
            ray: &mut ray,
            t: &mut *t,
            roulette_w,
            k: stack,
        };
        let next = filmed_face(&mut walk, self.scene, &site, stack, self.max_events, rng);
        if next == Next::Truncated {
            // The one place a stack's event bound is tallied.
            t.add(self.layout.truncated(Unit::W), self.layout.stride(), ray.w);
        }
        (next, ray)
    }
}
