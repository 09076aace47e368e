//! The observer's side of the Mueller chain (docs/method.md §5): a row
//! vector D with a reference frame, such that light with Stokes vector S here
//! (in the same frame) reaches the observer with intensity D·S. D is the
//! first row of the chain M_n ⋯ M_1 that the light meets from here to the
//! observer; an unpolarized detector (a luminance map, a camera) starts as
//! D = (1, 0, 0, 0).
//!
//! Walking a backward path away from the observer, each interaction M the
//! light meets on its way out turns D into D·M, i.e. Mᵀ applied to D. A frame
//! rotation R(φ) acts on D as on S (R is orthogonal on (Q, U): D_old·S_old =
//! D_new·S_new with D_new = R D_old), so D is rotated with the Stokes rule
//! (BH eq. 2.87, polarization/mod.rs).

use glam::DVec3;

use super::{PlaneMueller, Stokes};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverRow {
    /// (D_I, D_Q, D_U, D_V), referred to `par` like a Stokes vector.
    pub d: [f64; 4],
    /// e∥ of the frame, ⊥ to the light's direction at this point.
    pub par: DVec3,
}

impl ObserverRow {
    /// An unpolarized detector for light travelling along `dir`.
    pub fn unpolarized(dir: DVec3) -> ObserverRow {
        let s = Stokes::unpolarized(dir);
        ObserverRow { d: s.s, par: s.par }
    }

    /// e⊥ = e∥ × dir (dir: the light's direction).
    #[inline]
    pub fn perp(&self, dir: DVec3) -> DVec3 {
        self.par.cross(dir)
    }

    /// Refer to a new e∥ (⊥ dir), the Stokes rule.
    #[inline]
    pub fn rotate_to(&mut self, new_par: DVec3, dir: DVec3) {
        let mut s = Stokes {
            s: self.d,
            par: self.par,
        };
        s.rotate_to(new_par, dir);
        self.d = s.s;
        self.par = new_par;
    }

    /// D ← D·M for a plane interaction with e⊥ = `perp` (unit, normal to the
    /// plane) that turns light arriving along `d_in` into light leaving
    /// along `d_out`: D is first referred to the leaving light's plane frame
    /// (e∥ = d_out × e⊥), then becomes the row for the arriving light in its
    /// plane frame (e∥ = d_in × e⊥). D·M = (Mᵀ Dᵀ)ᵀ; the plane block's
    /// transpose flips M34.
    #[inline]
    pub fn back_through(&mut self, m: &PlaneMueller, perp: DVec3, d_out: DVec3, d_in: DVec3) {
        self.rotate_to(d_out.cross(perp), d_out);
        self.d = m.transposed().apply(self.d);
        self.par = d_in.cross(perp);
    }

    /// D ← D·M for an interaction M between explicit frames: light leaving
    /// along `d_out` referred to e∥ = `par_out`, arriving referred to e∥ =
    /// `par_in` (a polarizing sheet's pass-axis frames, polarization/row.rs
    /// `back_through` for a plane interaction's).
    #[inline]
    pub fn back_between(&mut self, m: &PlaneMueller, par_out: DVec3, d_out: DVec3, par_in: DVec3) {
        self.rotate_to(par_out, d_out);
        self.d = m.transposed().apply(self.d);
        self.par = par_in;
    }

    /// D·diag(1, 0, 0, 0): the light was made unpolarized on its way (a
    /// Lambertian surface), so only its intensity reaches the observer.
    #[inline]
    pub fn depolarize(&mut self, dir: DVec3) {
        *self = ObserverRow {
            d: [self.d[0], 0.0, 0.0, 0.0],
            par: Stokes::unpolarized(dir).par,
        };
    }

    /// D·S for S referred to the same frame.
    #[inline]
    pub fn measure(&self, s: [f64; 4]) -> f64 {
        self.d[0] * s[0] + self.d[1] * s[1] + self.d[2] * s[2] + self.d[3] * s[3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Carried backward through a chain of interactions, the row gives the
    /// same measurement as the Stokes vector carried forward through it,
    /// with frames that turn between the interactions.
    #[test]
    fn the_row_carried_backward_measures_what_the_stokes_vector_carried_forward_gives() {
        let mut rng = crate::sampling::Rng::stream(5, 0, 0);
        for _ in 0..200 {
            // A random path of three plane interactions: directions d0 → d1 → d2 → d3.
            let dirs: Vec<DVec3> = (0..4)
                .map(|_| {
                    crate::geometry::frame::sample_cosine_hemisphere(
                        DVec3::Z,
                        rng.uniform(),
                        rng.uniform(),
                    )
                })
                .collect();
            let ms: Vec<PlaneMueller> = (0..3)
                .map(|_| {
                    use num_complex::Complex64 as C;
                    PlaneMueller::from_amplitudes(
                        C::from_polar(rng.uniform(), 6.0 * rng.uniform()),
                        C::from_polar(rng.uniform(), 6.0 * rng.uniform()),
                    )
                })
                .collect();
            let perps: Vec<DVec3> = (0..3)
                .map(|k| dirs[k].cross(dirs[k + 1]).normalize())
                .collect();
            // Forward: a polarized source state along d0.
            let mut s = Stokes {
                s: [1.0, 0.3, -0.5, 0.6],
                par: crate::polarization::stokes::perpendicular(dirs[0], DVec3::X),
            };
            let mut flux = 1.0;
            for k in 0..3 {
                s.rotate_to(dirs[k].cross(perps[k]), dirs[k]);
                flux *= s.apply(&ms[k], dirs[k + 1].cross(perps[k]));
            }
            // The observer: a linear analyser along some axis ⊥ d3, (1, 1, 0, 0)/2 in its frame.
            let axis = crate::polarization::stokes::perpendicular(dirs[3], DVec3::Y);
            let forward = flux * s.analyser_pass(axis, dirs[3]);
            let mut row = ObserverRow {
                d: [0.5, 0.5, 0.0, 0.0],
                par: axis,
            };
            for k in (0..3).rev() {
                row.back_through(&ms[k], perps[k], dirs[k + 1], dirs[k]);
            }
            let s0 = Stokes {
                s: [1.0, 0.3, -0.5, 0.6],
                par: crate::polarization::stokes::perpendicular(dirs[0], DVec3::X),
            };
            let mut at = s0;
            at.rotate_to(row.par, dirs[0]);
            let backward = row.measure(at.s);
            assert!(
                (forward - backward).abs() < 1e-12,
                "{forward} vs {backward}"
            );
        }
    }
}
