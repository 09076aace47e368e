//! The tracer's polarization state, a type parameter: `Scalar` (zero-sized,
//! Fresnel averaged, scattering from p alone) or `Stokes` (full Mueller
//! calculus, polarization/mod.rs). Monomorphization makes "off" cost nothing.
//!
//! Scalar phase functions (isotropic, Henyey–Greenstein, tabulated p(θ)) carry
//! no polarization information: the polarized tracer treats them as fully
//! depolarizing (the scattered light is unpolarized), the same model as the
//! reference slab Monte Carlo (s/p re-drawn after every scattering).

use glam::DVec3;

use crate::media::Phase;
use crate::optics::Fresnel;
use crate::optics::film::Sheet;
use crate::optics::fresnel::reflection_amplitudes;
use crate::polarization::stokes::perpendicular;
use crate::polarization::{ObserverRow, PlaneMueller, Stokes};
use crate::sampling::Rng;

pub trait PolState: Copy {
    type Plane: Copy;
    const POLARIZED: bool;
    fn new(d: DVec3, stokes: [f64; 4], par_hint: DVec3) -> Self;
    /// Probability of reflection at a dielectric interface, and the plane data.
    fn fresnel_reflectance(
        &mut self,
        d: DVec3,
        n_facing: DVec3,
        f: &Fresnel,
        cos_i: f64,
        n1: f64,
        n2: f64,
    ) -> (f64, Self::Plane);
    fn fresnel_apply(
        &mut self,
        plane: Self::Plane,
        d_new: DVec3,
        reflected: bool,
        f: &Fresnel,
        cos_i: f64,
        n1: f64,
        n2: f64,
    );
    /// Ideal mirror (r_p = 1, r_s = −1: M = diag(1, 1, −1, −1) in the incidence plane).
    fn mirror(&mut self, d: DVec3, n_facing: DVec3, d_new: DVec3);
    fn depolarize(&mut self, d_new: DVec3);
    /// A polarizing sheet (optics/film.rs) with pass axis `axis` in its
    /// plane: the intensities (per unit I) of this ray's transmitted and
    /// reflected parts; refers the state to e_pass, the axis projected ⊥ d.
    fn sheet_split(&mut self, d: DVec3, axis: DVec3, s: &Sheet) -> (f64, f64);
    /// Take the transmitted part (direction unchanged) or the reflected one
    /// (the mirror image about the sheet's normal n); after `sheet_split`.
    fn sheet_apply(&mut self, s: &Sheet, reflected: bool, n: DVec3);
    fn scatter(&mut self, phase: &Phase, lambda: f64, d: DVec3, rng: &mut Rng) -> DVec3;
    fn stokes(&self) -> Option<&Stokes>;
    /// What reaches the observer, per unit flux, of this ray scattered
    /// toward `wo`: D·P(d → wo)·S (docs/method.md §5), D the observer's row
    /// of the Mueller chain beyond the scattering (None: an unpolarized
    /// detector, D = (1, 0, 0, 0), which gives p (1 + (S12/S11) Q')). A
    /// scalar phase function's matrix is p·diag(1, 0, 0, 0) (depolarizing).
    fn phase_weight(
        &self,
        phase: &Phase,
        lambda: f64,
        d: DVec3,
        wo: DVec3,
        row: Option<&ObserverRow>,
    ) -> f64;
}

#[derive(Clone, Copy, Debug, Default)]
pub struct Scalar;

impl PolState for Scalar {
    type Plane = ();
    const POLARIZED: bool = false;
    #[inline]
    fn new(_: DVec3, _: [f64; 4], _: DVec3) -> Self {
        Scalar
    }
    #[inline]
    fn fresnel_reflectance(
        &mut self,
        _: DVec3,
        _: DVec3,
        f: &Fresnel,
        _: f64,
        _: f64,
        _: f64,
    ) -> (f64, ()) {
        (f.r_unpolarized(), ())
    }
    #[inline]
    fn fresnel_apply(&mut self, _: (), _: DVec3, _: bool, _: &Fresnel, _: f64, _: f64, _: f64) {}
    #[inline]
    fn mirror(&mut self, _: DVec3, _: DVec3, _: DVec3) {}
    #[inline]
    fn depolarize(&mut self, _: DVec3) {}
    #[inline]
    fn sheet_split(&mut self, _: DVec3, _: DVec3, s: &Sheet) -> (f64, f64) {
        s.unpolarized()
    }
    #[inline]
    fn sheet_apply(&mut self, _: &Sheet, _: bool, _: DVec3) {}
    #[inline]
    fn scatter(&mut self, phase: &Phase, lambda: f64, d: DVec3, rng: &mut Rng) -> DVec3 {
        phase.sample(d, lambda, rng)
    }
    #[inline]
    fn stokes(&self) -> Option<&Stokes> {
        None
    }
    #[inline]
    fn phase_weight(
        &self,
        phase: &Phase,
        lambda: f64,
        d: DVec3,
        wo: DVec3,
        _: Option<&ObserverRow>,
    ) -> f64 {
        phase.eval(lambda, d.dot(wo))
    }
}

/// A sheet's transmission and reflection matrices in the frame e∥ = e_pass.
#[inline]
pub(super) fn sheet_mueller(s: &Sheet) -> (PlaneMueller, PlaneMueller) {
    let amp = |x: f64| num_complex::Complex64::new(x.sqrt(), 0.0);
    (
        PlaneMueller::from_amplitudes(amp(s.t_pass), amp(s.t_block)),
        PlaneMueller::from_amplitudes(amp(s.r_pass), -amp(s.r_block)),
    )
}

/// e⊥ of the plane containing d and n; at normal incidence any e⊥ ⊥ d will do.
#[inline]
fn plane_perp(st: &Stokes, d: DVec3, n: DVec3) -> DVec3 {
    let p = d.cross(n);
    if p.length_squared() > 1e-20 {
        p.normalize()
    } else {
        st.perp(d)
    }
}

impl PolState for Stokes {
    type Plane = (DVec3, PlaneMueller);
    const POLARIZED: bool = true;
    fn new(d: DVec3, stokes: [f64; 4], par_hint: DVec3) -> Self {
        Stokes {
            s: stokes,
            par: perpendicular(d, par_hint),
        }
    }
    #[inline]
    fn fresnel_reflectance(
        &mut self,
        d: DVec3,
        n_facing: DVec3,
        f: &Fresnel,
        cos_i: f64,
        n1: f64,
        n2: f64,
    ) -> (f64, Self::Plane) {
        let perp = plane_perp(self, d, n_facing);
        self.rotate_to(d.cross(perp), d);
        let (rp, rs) = reflection_amplitudes(cos_i, n1, n2, f);
        let m = PlaneMueller::from_amplitudes(rp, rs);
        (m.intensity(self.s).clamp(0.0, 1.0), (perp, m))
    }
    #[inline]
    fn fresnel_apply(
        &mut self,
        (perp, m_r): Self::Plane,
        d_new: DVec3,
        reflected: bool,
        f: &Fresnel,
        cos_i: f64,
        n1: f64,
        n2: f64,
    ) {
        let m = if reflected {
            m_r
        } else {
            // Transmission: T = (n2 cosθt)/(n1 cosθi) |t|² per component.
            let eta = n2 * f.cos_t / (n1 * cos_i);
            PlaneMueller::from_amplitudes(f.tp.into(), f.ts.into()).scaled(eta)
        };
        self.apply(&m, d_new.cross(perp));
    }
    #[inline]
    fn mirror(&mut self, d: DVec3, n_facing: DVec3, d_new: DVec3) {
        let perp = plane_perp(self, d, n_facing);
        self.rotate_to(d.cross(perp), d);
        self.apply(&PlaneMueller::MIRROR, d_new.cross(perp));
    }
    #[inline]
    fn depolarize(&mut self, d_new: DVec3) {
        *self = Stokes::unpolarized(d_new);
    }
    #[inline]
    fn sheet_split(&mut self, d: DVec3, axis: DVec3, s: &Sheet) -> (f64, f64) {
        self.rotate_to(perpendicular(d, axis), d);
        let (t, r) = sheet_mueller(s);
        (t.intensity(self.s), r.intensity(self.s))
    }
    /// In the frame e∥ = e_pass: a diattenuator with amplitudes (√T_pass,
    /// √T_block) in transmission; in reflection (√R_pass, −√R_block) from
    /// e_pass to its mirror image R e_pass, the sign because the image of
    /// e⊥ = e∥ × d is −(R e∥ × R d) (a mirror reverses handedness; the ideal
    /// mirror's r_p = 1, r_s = −1 is the case R = 1).
    #[inline]
    fn sheet_apply(&mut self, s: &Sheet, reflected: bool, n: DVec3) {
        let (t, r) = sheet_mueller(s);
        if reflected {
            let par = self.par - 2.0 * self.par.dot(n) * n;
            self.apply(&r, par);
        } else {
            self.apply(&t, self.par);
        }
    }
    /// θ from S11 (the unpolarized phase function, exactly), then the
    /// azimuth of the scattering plane from its conditional density
    /// ∝ 1 + (S12/S11)(Q cos 2ψ + U sin 2ψ) by rejection: the pair is drawn
    /// from the full polarized density, so the weight is unchanged.
    fn scatter(&mut self, phase: &Phase, lambda: f64, d: DVec3, rng: &mut Rng) -> DVec3 {
        let (cos_t, ratios) = match phase.sample_polarized(lambda, rng) {
            Some(x) => x,
            None => {
                let d_new = phase.sample(d, lambda, rng);
                self.depolarize(d_new);
                return d_new;
            }
        };
        let r12 = ratios[0];
        let (q, u) = (self.s[1], self.s[2]);
        let bound = 1.0 + r12.abs() * (q * q + u * u).sqrt();
        let perp0 = self.perp(d);
        let (c2, s2, psi_c, psi_s) = loop {
            let psi = 2.0 * std::f64::consts::PI * rng.uniform();
            let (sp, cp) = psi.sin_cos();
            let (c2, s2) = (cp * cp - sp * sp, 2.0 * sp * cp);
            if rng.uniform() * bound <= 1.0 + r12 * (c2 * q + s2 * u) {
                break (c2, s2, cp, sp);
            }
        };
        // Refer to the scattering plane (rotate by ψ), then scatter in it.
        let par_in = psi_c * self.par + psi_s * perp0;
        self.s[1] = c2 * q + s2 * u;
        self.s[2] = -s2 * q + c2 * u;
        self.par = par_in;
        let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
        let d_new = (cos_t * d + sin_t * par_in).normalize();
        let par_out = (cos_t * par_in - sin_t * d).normalize();
        self.apply(&PlaneMueller::from_ratios(ratios), par_out);
        d_new
    }
    #[inline]
    fn stokes(&self) -> Option<&Stokes> {
        Some(self)
    }
    fn phase_weight(
        &self,
        phase: &Phase,
        lambda: f64,
        d: DVec3,
        wo: DVec3,
        row: Option<&ObserverRow>,
    ) -> f64 {
        let c = d.dot(wo);
        let p = phase.eval(lambda, c);
        let Some(ratios) = phase.ratios(lambda, c) else {
            // Depolarizing: D·p diag(1, 0, 0, 0)·S = p D_I.
            return row.map_or(p, |r| p * r.d[0]);
        };
        if row.is_none() && self.dolp() == 0.0 {
            return p;
        }
        // The scattering plane's e⊥ (any ⊥ d when wo = ±d), e∥ = d × e⊥
        // before and wo × e⊥ after (as in `scatter`).
        let cross = d.cross(wo);
        let perp = if cross.length_squared() > 1e-20 {
            cross.normalize()
        } else {
            self.perp(d)
        };
        let mut st = *self;
        st.rotate_to(d.cross(perp), d);
        let out = PlaneMueller::from_ratios(ratios).apply(st.s);
        match row {
            None => p * out[0],
            Some(r) => {
                let mut r = *r;
                r.rotate_to(wo.cross(perp), wo);
                p * r.measure(out)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::fresnel;

    fn unpolarized(d: DVec3) -> Stokes {
        Stokes::unpolarized(d)
    }

    #[test]
    fn brewster_reflection_is_purely_s_polarized() {
        let (n1, n2) = (1.0f64, 1.5f64);
        let th = (n2 / n1).atan();
        let d = DVec3::new(th.sin(), 0.0, -th.cos());
        let n = DVec3::Z;
        let f = fresnel(th.cos(), n1, n2);
        let mut st = unpolarized(d);
        let (r, plane) = st.fresnel_reflectance(d, n, &f, th.cos(), n1, n2);
        assert!((r - 0.5 * f.r_s()).abs() < 1e-15, "only s is reflected");
        let d_new = crate::geometry::frame::reflect(d, n);
        st.fresnel_apply(plane, d_new, true, &f, th.cos(), n1, n2);
        assert!((st.dolp() - 1.0).abs() < 1e-12);
        // E along s = y (perpendicular to the plane of incidence x–z): an analyser along y passes all.
        assert!((st.analyser_pass(DVec3::Y, d_new) - 1.0).abs() < 1e-12);
        assert!(st.analyser_pass(DVec3::X, d_new) < 1e-12);
    }

    #[test]
    fn tir_turns_45_degree_linear_into_elliptical_with_the_retardance() {
        let (n1, n2) = (1.5f64, 1.0f64);
        let th = 60f64.to_radians();
        let d = DVec3::new(th.sin(), 0.0, th.cos());
        let n_facing = -DVec3::Z; // inside the dense medium, hitting the top face
        let f = fresnel(th.cos(), n1, n2);
        assert!(f.tir);
        // Linear at 45° between p and s: U = 1 in the incidence-plane frame.
        let perp = d.cross(n_facing).normalize();
        let mut st = Stokes {
            s: [1.0, 0.0, 1.0, 0.0],
            par: d.cross(perp),
        };
        let (r, plane) = st.fresnel_reflectance(d, n_facing, &f, th.cos(), n1, n2);
        assert!((r - 1.0).abs() < 1e-15);
        let d_new = crate::geometry::frame::reflect(d, n_facing);
        st.fresnel_apply(plane, d_new, true, &f, th.cos(), n1, n2);
        let nn = n2 / n1;
        let delta =
            2.0 * (th.cos() * (th.sin().powi(2) - nn * nn).sqrt() / th.sin().powi(2)).atan();
        assert!(
            (st.s[2] - delta.cos()).abs() < 1e-12,
            "U = cos δ: {:?}",
            st.s
        );
        assert!(
            (st.s[3].abs() - delta.sin()).abs() < 1e-12,
            "|V| = sin δ: {:?}",
            st.s
        );
        assert!(
            (st.dop() - 1.0).abs() < 1e-12,
            "TIR keeps the light fully polarized"
        );
    }

    fn ideal_dbef() -> Sheet {
        Sheet {
            t_pass: 1.0,
            r_pass: 0.0,
            t_block: 0.0,
            r_block: 1.0,
        }
    }

    #[test]
    fn an_ideal_reflective_polarizer_splits_unpolarized_light_in_half_by_axis() {
        let d = DVec3::new(0.3, -0.4, 0.8).normalize();
        let s = ideal_dbef();
        let mut st = unpolarized(d);
        let (t, r) = st.sheet_split(d, DVec3::X, &s);
        assert!((t - 0.5).abs() < 1e-15 && (r - 0.5).abs() < 1e-15);
        let mut tr = st;
        tr.sheet_apply(&s, false, DVec3::Z);
        assert!((tr.dolp() - 1.0).abs() < 1e-12);
        let pass = perpendicular(d, DVec3::X);
        assert!(
            (tr.analyser_pass(pass, d) - 1.0).abs() < 1e-12,
            "along the projected axis"
        );
        // The reflected half is polarized across the axis: a second ideal
        // sheet passes none of it, seen along the reflected direction.
        let d_r = crate::geometry::frame::reflect(d, DVec3::Z);
        st.sheet_apply(&s, true, DVec3::Z);
        assert!((st.dolp() - 1.0).abs() < 1e-12);
        let (t2, r2) = st.sheet_split(d_r, DVec3::X, &s);
        assert!(t2.abs() < 1e-12 && (r2 - 1.0).abs() < 1e-12, "{t2} {r2}");
    }

    #[test]
    fn a_polarization_preserving_mirror_returns_the_blocked_light_blocked() {
        // Reflected by the sheet (normal z), then by a mirror parallel to it,
        // at oblique incidence: the projected-axis model keeps it blocked, so
        // such a recycler gives no gain.
        let s = ideal_dbef();
        for (k, d) in [
            DVec3::new(0.3, -0.4, 0.8),
            DVec3::new(0.7, 0.5, 0.2),
            DVec3::new(-0.1, 0.9, 0.3),
        ]
        .into_iter()
        .enumerate()
        {
            let d = d.normalize();
            let mut st = unpolarized(d);
            st.sheet_split(d, DVec3::new(1.0, 1.0, 0.0).normalize(), &s);
            st.sheet_apply(&s, true, DVec3::Z);
            let down = crate::geometry::frame::reflect(d, DVec3::Z);
            let up = crate::geometry::frame::reflect(down, DVec3::Z);
            st.mirror(down, DVec3::Z, up);
            let (t, r) = st.sheet_split(up, DVec3::new(1.0, 1.0, 0.0).normalize(), &s);
            assert!(
                t.abs() < 1e-12 && (r - 1.0).abs() < 1e-12,
                "case {k}: {t} {r}"
            );
        }
    }

    #[test]
    fn an_absorbing_polarizer_follows_malus() {
        let d = DVec3::Z;
        let s = Sheet {
            t_pass: 0.9,
            r_pass: 0.0,
            t_block: 0.01,
            r_block: 0.0,
        };
        for deg in [0.0f64, 20.0, 45.0, 70.0, 90.0] {
            let a = deg.to_radians();
            let mut st = Stokes {
                s: [1.0, 1.0, 0.0, 0.0],
                par: DVec3::new(a.cos(), a.sin(), 0.0),
            };
            let (t, r) = st.sheet_split(d, DVec3::X, &s);
            let want = 0.9 * a.cos().powi(2) + 0.01 * a.sin().powi(2);
            assert!(
                (t - want).abs() < 1e-14 && r == 0.0,
                "{deg}°: {t} vs {want}"
            );
        }
    }

    #[test]
    fn single_rayleigh_scattering_at_90_degrees_is_fully_polarized() {
        let [r12, r33, r34] = crate::media::phase::rayleigh::ratios(0.0);
        let mut st = unpolarized(DVec3::Z);
        let out = st.apply(&PlaneMueller::from_ratios([r12, r33, r34]), DVec3::X);
        assert!((out - 1.0).abs() < 1e-15);
        assert!((st.dolp() - 1.0).abs() < 1e-15);
        assert_eq!(
            st.s[1], -1.0,
            "polarized perpendicular to the scattering plane"
        );
    }

    #[test]
    fn stokes_vectors_stay_physical_through_many_random_interactions() {
        use crate::media::Phase;
        let mut rng = Rng::stream(77, 0, 0);
        let phases = [Phase::Rayleigh, Phase::HenyeyGreenstein { g: 0.5 }];
        let mut st = Stokes {
            s: [1.0, 0.6, 0.0, 0.8],
            par: DVec3::X,
        };
        let mut d = DVec3::Z;
        let mut worst: f64 = 0.0;
        for k in 0..20_000 {
            match k % 4 {
                0 | 1 => {
                    // A random dielectric interface, reflect or refract.
                    let n = crate::geometry::frame::sample_cosine_hemisphere(
                        -d,
                        rng.uniform(),
                        rng.uniform(),
                    );
                    let cos_i = -d.dot(n);
                    let (n1, n2) = if rng.uniform() < 0.5 {
                        (1.0, 1.0 + 2.0 * rng.uniform())
                    } else {
                        (1.0 + 2.0 * rng.uniform(), 1.0)
                    };
                    let f = fresnel(cos_i, n1, n2);
                    let (r, plane) = st.fresnel_reflectance(d, n, &f, cos_i, n1, n2);
                    let refl = rng.uniform() < r;
                    let d_new = if refl {
                        crate::geometry::frame::reflect(d, n)
                    } else {
                        crate::optics::refract(d, n, n1 / n2, cos_i, f.cos_t)
                    };
                    st.fresnel_apply(plane, d_new, refl, &f, cos_i, n1, n2);
                    d = d_new;
                }
                2 => {
                    let n = crate::geometry::frame::sample_cosine_hemisphere(
                        -d,
                        rng.uniform(),
                        rng.uniform(),
                    );
                    let d_new = crate::geometry::frame::reflect(d, n);
                    st.mirror(d, n, d_new);
                    d = d_new;
                }
                _ => d = st.scatter(&phases[(k / 4) % 2], 550.0, d, &mut rng),
            }
            assert!(
                st.par.dot(d).abs() < 1e-9 && (st.par.length() - 1.0).abs() < 1e-9,
                "frame stays ⊥ d"
            );
            assert!(st.s.iter().all(|c| c.is_finite()));
            worst = worst.max(st.dop());
        }
        assert!(worst <= 1.0 + 1e-12, "degree of polarization {worst}");
    }
}
