//! What walks a film stack (transport/films.rs): the walker's interface,
//! implemented by a forward ray (forward_films.rs) and a backward path
//! (backward_films.rs), the index on either side of one of the walk's
//! surfaces, where a walker leaves a film, and what it passes for the tallies.

use glam::DVec3;

use crate::optics::IndexModel;
use crate::optics::film::Polarizer;
use crate::sampling::Rng;
use crate::scene::{Scene, Skip};

/// Where a walker leaves a film or the stack.
pub(super) enum Exit {
    /// Above it, going up.
    Up,
    /// Below it, going down.
    Down,
    Absorbed,
    Truncated,
}

/// The index on one side of a surface of the walk: a region's (the gaps
/// are the ambient's; the body's under the face) or a film's material.
#[derive(Clone, Copy)]
pub(super) enum Ior<'a> {
    Region(u32),
    Film(&'a IndexModel),
}

impl Ior<'_> {
    #[inline]
    pub(super) fn n(self, scene: &Scene, lambda_nm: f64) -> f64 {
        match self {
            Ior::Region(r) => scene.index_at(r, lambda_nm),
            Ior::Film(index) => index.n(lambda_nm),
        }
    }
}

/// What the walk passes through, for the walker's tallies.
#[derive(Clone, Copy)]
pub(super) enum StackEvent {
    /// Into the stack, from the face below or from above.
    Entered { from_below: bool },
    /// Out of the top, going up.
    Top,
    /// Out of the bottom, going down to the face.
    Bottom,
    /// About to meet the analysed film (the rear polarizer) from below.
    Analysing { film: usize },
    /// Through the analysed film, upward.
    AnalysedPassed,
}

/// A walker through a stack: a forward ray or a backward path. Directions
/// are the walker's own (a backward path's is opposite to the light's);
/// normals passed in face the walker (n·d < 0).
pub(super) trait Walker {
    fn dir(&self) -> DVec3;
    /// A smooth surface between index `a` (the walker's side) and `b`:
    /// reflect or refract; true if reflected.
    fn fresnel(&mut self, n_facing: DVec3, a: Ior, b: Ior, rng: &mut Rng) -> bool;
    /// The face under the stack, between regions `from` and `to`: true if
    /// reflected; refracted, the walker is in `to`.
    fn face(&mut self, n_facing: DVec3, from: u32, to: u32, rng: &mut Rng) -> bool;
    /// Polarizing sheet `film` (pass axis `axis` in the plane of normal
    /// `normal`): Some(reflected), or None where the walker ends there.
    fn sheet(
        &mut self,
        p: &Polarizer,
        axis: DVec3,
        normal: DVec3,
        film: usize,
        rng: &mut Rng,
    ) -> Option<bool>;
    /// A diffuser's particle (single-scattering albedo, HG g) in `film`:
    /// false where the walker ends there, else it takes a new direction.
    fn scatter(&mut self, albedo: f64, g: f64, film: usize, rng: &mut Rng) -> bool;
    /// A measured film's event: keep `keep` of the walker and send it along
    /// `d_new`, depolarized; false where the walker ends there.
    fn redirect(&mut self, d_new: DVec3, keep: f64, film: usize, rng: &mut Rng) -> bool;
    /// The walker leaves the stack's face event; `skip` for its next
    /// intersection.
    fn leave(&mut self, skip: Skip);
    /// The walk passed `e` (the forward pass's stack tallies).
    fn record(&mut self, e: StackEvent);
}
