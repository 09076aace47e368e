//! The backward pass through a film stack (films.rs walks it): a path from
//! an observer, carrying β at the wavelength nodes and the observer's
//! Mueller row D (backward.rs). The walk's events are reciprocal, so the
//! path takes the light's events in reverse:
//! - a smooth surface (a film's or the face's) is the backward Fresnel
//!   event of backward.rs (`interface`: β ×= T (n_a/n_b)² or R, the branch
//!   chosen at λ_ref, D ← D·M/M11);
//! - a diffuser's particle: β ×= albedo, the new direction drawn from HG
//!   (symmetric in its two directions, so the light's density is the
//!   path's), D → (D_I, 0, 0, 0) (the particle depolarizes);
//! - a polarizing sheet: the light met M_t (transmitted, the path goes on)
//!   or M_r (reflected, the path is mirrored), in the frames the forward
//!   pass uses (transport/polarization.rs `sheet_apply`: e∥ the pass axis
//!   projected ⊥ the light's direction, its mirror image after a
//!   reflection). The branch is drawn with probability ∝ (D·M)_I, what
//!   each branch passes of the observer's row, mixed with 1/10 of the
//!   unpolarized shares so that no branch with weight is ever left out;
//!   β ×= M11/p, D ← D·M/M11. Over an ideal rear polarizer the path then
//!   follows the pass light, where a choice by unpolarized shares would
//!   spend half its paths on a branch that carries almost nothing.
//!
//! The sheet's coefficients are read at λ_ref: the scene refuses backward
//! observers through a polarizer with tabulated coefficients (the row's
//! ratios could not follow them across the nodes).

use glam::DVec3;

use super::path::{Path, interface};
use super::polarization::sheet_mueller;
use super::walker::{Ior, StackEvent, Walker};
use crate::geometry::frame::reflect;
use crate::media::Phase;
use crate::optics::film::{Polarizer, Sheet};
use crate::polarization::ObserverRow;
use crate::polarization::stokes::perpendicular;
use crate::sampling::Rng;
use crate::scene::{Scene, Skip};

/// The share of a sheet's branch choice made by the unpolarized fractions.
const DEFENSIVE: f64 = 0.1;

pub(super) struct PathWalk<'w> {
    pub(super) path: &'w mut Path,
    pub(super) scene: &'w Scene,
}

impl Walker for PathWalk<'_> {
    #[inline]
    fn dir(&self) -> DVec3 {
        self.path.d
    }

    fn fresnel(&mut self, n_facing: DVec3, a: Ior, b: Ior, rng: &mut Rng) -> bool {
        let (d, refracted) = interface(self.path, self.scene, a, b, n_facing, rng);
        self.path.d = d;
        !refracted
    }

    fn face(&mut self, n_facing: DVec3, from: u32, to: u32, rng: &mut Rng) -> bool {
        let (a, b) = (Ior::Region(from), Ior::Region(to));
        let (d, refracted) = interface(self.path, self.scene, a, b, n_facing, rng);
        self.path.d = d;
        if refracted {
            self.path.region = to;
        }
        !refracted
    }

    fn sheet(
        &mut self,
        p: &Polarizer,
        axis: DVec3,
        normal: DVec3,
        _film: usize,
        rng: &mut Rng,
    ) -> Option<bool> {
        let path = &mut *self.path;
        let [through, mirrored] =
            sheet_branches(&p.at(self.scene.lambda_ref), path.row, path.d, axis, normal)?;
        let reflected = rng.uniform() < mirrored.p;
        let b = if reflected { mirrored } else { through };
        for x in path.beta.iter_mut() {
            *x *= b.m11 / b.p;
        }
        path.row = b.row;
        path.d = b.d;
        Some(reflected)
    }

    fn scatter(&mut self, albedo: f64, g: f64, _film: usize, rng: &mut Rng) -> bool {
        if albedo <= 0.0 {
            return false;
        }
        let path = &mut *self.path;
        for b in path.beta.iter_mut() {
            *b *= albedo;
        }
        let phase = Phase::HenyeyGreenstein { g };
        path.d = phase.sample(path.d, self.scene.lambda_ref, rng);
        if let Some(row) = path.row.as_mut() {
            row.depolarize(-path.d);
        }
        true
    }

    fn redirect(&mut self, d_new: DVec3, keep: f64, _film: usize, _rng: &mut Rng) -> bool {
        if !(keep > 0.0) {
            return false;
        }
        let path = &mut *self.path;
        for b in path.beta.iter_mut() {
            *b *= keep;
        }
        path.d = d_new;
        if let Some(row) = path.row.as_mut() {
            row.depolarize(-path.d);
        }
        true
    }

    #[inline]
    fn leave(&mut self, skip: Skip) {
        self.path.skip = skip;
    }

    #[inline]
    fn record(&mut self, _: StackEvent) {}
}

/// One branch of a backward path at a polarizing sheet: the light's
/// interaction M there (its M11 and the row D·M/M11 it leaves), the path's
/// new direction, and the probability of taking it.
#[derive(Clone, Copy, Debug)]
struct Branch {
    p: f64,
    m11: f64,
    row: Option<ObserverRow>,
    d: DVec3,
}

/// The transmitted and reflected branches of a path along `d` (row `row`)
/// at a sheet with coefficients `s`, pass axis `axis`, normal `normal`;
/// None where the sheet neither transmits nor reflects.
fn sheet_branches(
    s: &Sheet,
    row: Option<ObserverRow>,
    d: DVec3,
    axis: DVec3,
    normal: DVec3,
) -> Option<[Branch; 2]> {
    let (t, r) = s.unpolarized();
    if t + r <= 0.0 {
        return None;
    }
    let d_out = -d;
    let d_reflected = reflect(d, normal);
    // D·M for each branch (not yet normalized), in the forward pass's
    // frames: e_pass of the light's direction, mirrored on reflection.
    let (m_t, m_r) = sheet_mueller(s);
    let rows = row.map(|row| {
        let e_t = perpendicular(d_out, axis);
        let mut through = row;
        through.back_between(&m_t, e_t, d_out, e_t);
        let e_in = perpendicular(-d_reflected, axis);
        let e_image = e_in - 2.0 * e_in.dot(normal) * normal;
        let mut mirrored = row;
        mirrored.back_between(&m_r, e_image, d_out, e_in);
        (through, mirrored)
    });
    let (a_t, a_r) = match &rows {
        Some((through, mirrored)) => (through.d[0].max(0.0), mirrored.d[0].max(0.0)),
        None => (t, r),
    };
    let unpolarized_r = r / (t + r);
    let p_r = if a_t + a_r > 0.0 {
        (1.0 - DEFENSIVE) * a_r / (a_t + a_r) + DEFENSIVE * unpolarized_r
    } else {
        unpolarized_r
    };
    let normalized = |mut row: ObserverRow, m11: f64| {
        if m11 > 0.0 {
            row.d.iter_mut().for_each(|c| *c /= m11);
        }
        row
    };
    Some([
        Branch {
            p: 1.0 - p_r,
            m11: t,
            row: rows.map(|(through, _)| normalized(through, t)),
            d,
        },
        Branch {
            p: p_r,
            m11: r,
            row: rows.map(|(_, mirrored)| normalized(mirrored, r)),
            d: d_reflected,
        },
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::frame::sample_cosine_hemisphere;
    use crate::polarization::Stokes;
    use crate::transport::polarization::PolState;

    /// Each branch's expected share, p × (M11/p) × D'·S, equals what the
    /// forward pass's sheet gives the same light: its part's intensity
    /// times D·S_out, S_out carried by PolState::sheet_split/apply; for
    /// random directions, axes, states and analysers, both branches.
    #[test]
    fn a_sheet_read_backward_measures_what_the_forward_sheet_passes() {
        let mut rng = Rng::stream(11, 0, 0);
        let n = DVec3::Z;
        let s = Sheet {
            t_pass: 0.85,
            r_pass: 0.1,
            t_block: 0.04,
            r_block: 0.9,
        };
        for _ in 0..300 {
            let l_in = -sample_cosine_hemisphere(n, rng.uniform(), rng.uniform());
            let phi = 6.3 * rng.uniform();
            let axis = DVec3::new(phi.cos(), phi.sin(), 0.0);
            let s_in = {
                let (q, u) = (rng.uniform() - 0.5, rng.uniform() - 0.5);
                let v = (1.0 - 2.0 * (q * q + u * u)).max(0.0).sqrt() * (rng.uniform() - 0.5);
                Stokes {
                    s: [1.0, q, u, v],
                    par: perpendicular(l_in, DVec3::new(0.3, -0.8, 0.1)),
                }
            };
            for reflected in [false, true] {
                // Forward.
                let mut st = s_in;
                let (it, ir) = st.sheet_split(l_in, axis, &s);
                st.sheet_apply(&s, reflected, n);
                let l_out = if reflected { reflect(l_in, n) } else { l_in };
                let analyser = ObserverRow {
                    d: [1.0, 0.6 * rng.uniform(), -0.3, 0.2],
                    par: perpendicular(l_out, DVec3::new(1.0, 2.0, 0.5)),
                };
                let mut out = st;
                out.rotate_to(analyser.par, l_out);
                let forward = if reflected { ir } else { it } * analyser.measure(out.s);
                // Backward, from the analyser along −l_out.
                let b = sheet_branches(&s, Some(analyser), -l_out, axis, n).unwrap()
                    [reflected as usize];
                assert!(
                    (b.d + l_in).length() < 1e-12,
                    "the path goes back along the light"
                );
                let row = b.row.unwrap();
                let mut at = s_in;
                at.rotate_to(row.par, l_in);
                let backward = b.m11 * row.measure(at.s);
                assert!(
                    (forward - backward).abs() < 1e-12,
                    "reflected {reflected}: {forward} vs {backward}"
                );
                let both = sheet_branches(&s, Some(analyser), -l_out, axis, n).unwrap();
                assert!(both[0].p > 0.0 && both[1].p > 0.0);
                assert!((both[0].p + both[1].p - 1.0).abs() < 1e-12);
            }
        }
    }

    /// Behind an ideal analyser aligned with the sheet's pass axis, the path
    /// follows the pass light: the reflected branch (which returns only the
    /// little r_pass) is drawn about as rarely as it carries.
    #[test]
    fn behind_an_aligned_analyser_the_path_mostly_passes() {
        let s = Sheet {
            t_pass: 0.92,
            r_pass: 0.04,
            t_block: 0.04,
            r_block: 0.96,
        };
        let d = -DVec3::Z;
        let analyser = ObserverRow {
            d: [0.5, 0.5, 0.0, 0.0],
            par: DVec3::X,
        };
        let [t, r] = sheet_branches(&s, Some(analyser), d, DVec3::X, DVec3::Z).unwrap();
        assert!(r.p < 0.15 && t.p > 0.85, "{t:?} {r:?}");
        // Unpolarized (scalar plan): the shares of unpolarized light.
        let [t, r] = sheet_branches(&s, None, d, DVec3::X, DVec3::Z).unwrap();
        assert!((t.p - 0.48 / 0.98).abs() < 1e-12 && (r.p - 0.5 / 0.98).abs() < 1e-12);
    }
}
