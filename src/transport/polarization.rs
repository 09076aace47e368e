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
use crate::optics::fresnel::reflection_amplitudes;
use crate::polarization::stokes::perpendicular;
use crate::polarization::{PlaneMueller, Stokes};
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
    fn scatter(&mut self, phase: &Phase, lambda: f64, d: DVec3, rng: &mut Rng) -> DVec3;
    fn stokes(&self) -> Option<&Stokes>;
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
    fn scatter(&mut self, phase: &Phase, lambda: f64, d: DVec3, rng: &mut Rng) -> DVec3 {
        phase.sample(d, lambda, rng)
    }
    #[inline]
    fn stokes(&self) -> Option<&Stokes> {
        None
    }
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
        let m = PlaneMueller {
            m11: 1.0,
            m12: 0.0,
            m33: -1.0,
            m34: 0.0,
        };
        self.apply(&m, d_new.cross(perp));
    }
    #[inline]
    fn depolarize(&mut self, d_new: DVec3) {
        *self = Stokes::unpolarized(d_new);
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
}
