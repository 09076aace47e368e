//! The walk through a film stack over a face (optics/film.rs), one for both
//! passes: the forward pass walks it with a ray carrying flux
//! (forward_films.rs), the backward pass with a path carrying the
//! observer's weight and Mueller row (backward_films.rs). Every event of the
//! walk (a Fresnel surface, a polarizing sheet, a diffuser's scattering) is
//! reciprocal, so the same random walk read backward estimates radiance:
//! only what an event does to the walker differs, and that is the
//! [`Walker`]'s.
//!
//! The stack is a layered system at the face's position: gap g lies above g
//! films; a walker going up in gap g meets film g from below, going down it
//! meets film g − 1 from above. A diffuser is a random walk in depth through
//! its layer (free flights along |d·n|, Fresnel at both surfaces, HG
//! scattering, depolarizing); a prism film is exact geometry in one period
//! (prism.rs); a polarizing sheet transmits or reflects (the walker's
//! choice, with its weights).

use super::forward::Next;
use super::surface::Site;
use super::walker::{Exit, Ior, StackEvent, Walker};
use crate::media::medium::MediumAt;
use crate::optics::film::Film;
use crate::sampling::Rng;
use crate::scene::Scene;

/// What leaving a stack means for the face event: out of the top, the
/// walker goes on outside the body; down, it meets the face (None).
fn after_stack(e: Exit, w: &mut impl Walker, site: &Site) -> Option<Next> {
    match e {
        Exit::Up => {
            w.leave(site.skip(false));
            Some(Next::Continue)
        }
        Exit::Down => None,
        Exit::Absorbed => Some(Next::End),
        Exit::Truncated => Some(Next::Truncated),
    }
}

/// A surface event at a face under film stack `stack` (`Finish::Filmed`: a
/// Fresnel face beneath). A walker from the ambient crosses the stack first;
/// every walker then meets the face, and one that ends up outside crosses
/// the stack from below, until it leaves the top, goes into the body, or
/// ends.
pub(super) fn filmed_face<W: Walker>(
    w: &mut W,
    scene: &Scene,
    site: &Site,
    stack: usize,
    max_events: u32,
    rng: &mut Rng,
) -> Next {
    let st = &scene.stacks[stack];
    let inner = site.body.region;
    let outer = site.body.parent;
    let walk = StackWalk {
        scene,
        stack,
        gap: outer,
        max_events,
    };
    let mut outside = !site.hit.exiting;
    if outside {
        let e = walk.cross(w, false, rng);
        if let Some(next) = after_stack(e, w, site) {
            return next;
        }
    }
    for _ in 0..max_events {
        let (here, there) = if outside {
            (outer, inner)
        } else {
            (inner, outer)
        };
        let n_facing = if outside { st.normal } else { -st.normal };
        if !w.face(n_facing, here, there, rng) {
            outside = !outside;
        }
        if !outside {
            w.leave(site.skip(true));
            return Next::Continue;
        }
        let e = walk.cross(w, true, rng);
        if let Some(next) = after_stack(e, w, site) {
            return next;
        }
    }
    Next::Truncated
}

/// One stack's walk: its films, the region of its gaps, the event bound.
struct StackWalk<'a> {
    scene: &'a Scene,
    stack: usize,
    gap: u32,
    max_events: u32,
}

impl StackWalk<'_> {
    /// Through the stack from below (a walker that just left its face) or
    /// from above.
    fn cross<W: Walker>(&self, w: &mut W, from_below: bool, rng: &mut Rng) -> Exit {
        let st = &self.scene.stacks[self.stack];
        let n = st.films.len();
        w.record(StackEvent::Entered { from_below });
        let (mut gap, mut up) = if from_below { (0, true) } else { (n, false) };
        for _ in 0..self.max_events {
            if up && gap == n {
                w.record(StackEvent::Top);
                return Exit::Up;
            }
            if !up && gap == 0 {
                w.record(StackEvent::Bottom);
                return Exit::Down;
            }
            let f = if up { gap } else { gap - 1 };
            let analysed = up && st.analysed == Some(f);
            if analysed {
                w.record(StackEvent::Analysing { film: f });
            }
            match self.film(w, f, rng) {
                Exit::Up => {
                    if analysed {
                        w.record(StackEvent::AnalysedPassed);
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

    /// Film f met by a walker in the gap next to it.
    fn film<W: Walker>(&self, w: &mut W, f: usize, rng: &mut Rng) -> Exit {
        let st = &self.scene.stacks[self.stack];
        let gap = Ior::Region(self.gap);
        let up = w.dir().dot(st.normal) > 0.0;
        match &st.films[f] {
            Film::ReflectivePolarizer(p) | Film::AbsorbingPolarizer(p) => {
                match w.sheet(p, st.axes[f], st.normal, f, rng) {
                    None => Exit::Absorbed,
                    Some(reflected) if up != reflected => Exit::Up,
                    Some(_) => Exit::Down,
                }
            }
            Film::Prism(pr) => {
                super::prism::prism_film(w, pr, st.axes[f], st.normal, gap, self.max_events, rng)
            }
            Film::Measured { brdf, btdf } => {
                // Reflected into the BRDF's lobe or transmitted into the
                // BTDF's (sampled as a reflection, then through the plane);
                // both reciprocal between the equal gaps on either side.
                let facing = if up { -st.normal } else { st.normal };
                let d = w.dir();
                let r = brdf.as_ref().map_or(0.0, |t| t.tis_along(d, facing));
                let t = btdf.tis_along(d, facing);
                let keep = r + t;
                if !(keep > 0.0) {
                    return Exit::Absorbed;
                }
                let reflected = rng.uniform() * keep < r;
                let lobe = match (reflected, brdf) {
                    (true, Some(b)) => b.scatter(d, facing, rng),
                    _ => btdf
                        .scatter(d, facing, rng)
                        .map(|o| o - 2.0 * o.dot(facing) * facing),
                };
                let Some(d_new) = lobe else {
                    return Exit::Absorbed;
                };
                if !w.redirect(d_new, keep, f, rng) {
                    return Exit::Absorbed;
                }
                if d_new.dot(st.normal) > 0.0 {
                    Exit::Up
                } else {
                    Exit::Down
                }
            }
            Film::Diffuser {
                thickness_mm,
                sigma_s,
                sigma_a,
                g,
                index,
                ..
            } => {
                let film = Ior::Film(index);
                let m = MediumAt::new(*sigma_s, *sigma_a);
                // Into the film through the surface facing the walker.
                let facing = if up { -st.normal } else { st.normal };
                if w.fresnel(facing, gap, film, rng) {
                    return if up { Exit::Down } else { Exit::Up };
                }
                let mut z = if up { 0.0 } else { *thickness_mm };
                for _ in 0..self.max_events {
                    let dz = w.dir().dot(st.normal);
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
                        if !w.scatter(m.albedo, *g, f, rng) {
                            return Exit::Absorbed;
                        }
                        continue;
                    }
                    // At a surface from inside: out into the gap, or back in.
                    let top = dz > 0.0;
                    z = if top { *thickness_mm } else { 0.0 };
                    let facing = if top { -st.normal } else { st.normal };
                    if !w.fresnel(facing, film, gap, rng) {
                        return if top { Exit::Up } else { Exit::Down };
                    }
                }
                Exit::Truncated
            }
        }
    }
}
