//! Fresnel coefficients at a smooth dielectric interface (Hecht, Optics, 5th
//! ed., §4.6.2, eqs. 4.42–4.45). s and p amplitudes are computed separately so
//! the polarized tracer can build its Mueller matrices from them; the scalar
//! tracer uses their average R = (Rs + Rp)/2.
//!
//! Conventions: cos_i > 0 is the cosine of the incidence angle, n1 the index
//! on the incident side, n2 the other side. rp follows Hecht's sign
//! (rp = (n2 cosθi − n1 cosθt)/(n2 cosθi + n1 cosθt)), so at normal incidence
//! rs = −rp when n2 > n1.

use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fresnel {
    /// Amplitude reflection coefficients (real; TIR sets `tir` and |r| = 1).
    pub rs: f64,
    pub rp: f64,
    /// Amplitude transmission coefficients (0 under TIR).
    pub ts: f64,
    pub tp: f64,
    /// Cosine of the refraction angle (0 under TIR).
    pub cos_t: f64,
    pub tir: bool,
}

impl Fresnel {
    /// Power reflectances.
    #[inline]
    pub fn r_s(&self) -> f64 {
        self.rs * self.rs
    }
    #[inline]
    pub fn r_p(&self) -> f64 {
        self.rp * self.rp
    }
    /// Reflectance for unpolarized light, (Rs + Rp)/2.
    #[inline]
    pub fn r_unpolarized(&self) -> f64 {
        0.5 * (self.r_s() + self.r_p())
    }
}

/// Fresnel amplitudes for incidence cosine `cos_i` ∈ (0, 1] from n1 into n2.
#[inline]
pub fn fresnel(cos_i: f64, n1: f64, n2: f64) -> Fresnel {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        // Total internal reflection (Hecht §4.7): |rs| = |rp| = 1; the phase
        // retardance is for the polarized tracer.
        return Fresnel {
            rs: 1.0,
            rp: 1.0,
            ts: 0.0,
            tp: 0.0,
            cos_t: 0.0,
            tir: true,
        };
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let (a, b) = (n1 * cos_i, n2 * cos_t); // s: n1 cosθi, n2 cosθt
    let (c, d) = (n2 * cos_i, n1 * cos_t); // p: n2 cosθi, n1 cosθt
    let rs = (a - b) / (a + b); // eq. 4.42
    let rp = (c - d) / (c + d); // eq. 4.43
    let ts = 2.0 * a / (a + b); // eq. 4.44
    let tp = 2.0 * n1 * cos_i / (c + d); // eq. 4.45
    Fresnel {
        rs,
        rp,
        ts,
        tp,
        cos_t,
        tir: false,
    }
}

/// Refracted direction by Snell's law: t = η d + (η cosθi − cosθt) n, with n
/// the unit normal facing the incident side (d·n < 0) and η = n1/n2.
#[inline]
pub fn refract(d: DVec3, n_facing: DVec3, eta: f64, cos_i: f64, cos_t: f64) -> DVec3 {
    (eta * d + (eta * cos_i - cos_t) * n_facing).normalize()
}

/// The direction u inside a face (outward normal `normal`, index n_in
/// inside, n_out outside) that refracts into `view` outside (Snell: the
/// tangential part scales by n_out/n_in); None where no inner direction does
/// (view behind the face, or beyond the critical angle seen from a denser
/// outside).
pub fn inner_view(view: DVec3, normal: DVec3, n_in: f64, n_out: f64) -> Option<DVec3> {
    let cos_v = view.dot(normal);
    let ut = (n_out / n_in) * (view - cos_v * normal);
    let s2 = ut.length_squared();
    (cos_v > 0.0 && s2 < 1.0).then(|| ut + (1.0 - s2).sqrt() * normal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence_reflectance() {
        for (n1, n2) in [(1.0, 1.49), (1.49, 1.0), (1.0, 4.0), (1.0, 1.0001)] {
            let f = fresnel(1.0, n1, n2);
            let r0 = ((n1 - n2) / (n1 + n2)).powi(2);
            assert!((f.r_s() - r0).abs() < 1e-15 && (f.r_p() - r0).abs() < 1e-15);
            // Energy: R + T = 1 with T = (n2 cosθt)/(n1 cosθi)·t².
            let t_s = n2 * f.cos_t / n1 * f.ts * f.ts;
            assert!((f.r_s() + t_s - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn brewster_angle_has_no_p_reflection() {
        let (n1, n2) = (1.0f64, 1.5);
        let theta_b = (n2 / n1).atan();
        let f = fresnel(theta_b.cos(), n1, n2);
        assert!(f.r_p() < 1e-28, "Rp = {}", f.r_p());
        assert!(f.r_s() > 0.1);
        // Energy for p at an oblique angle.
        let f = fresnel(0.6, n1, n2);
        let t_p = n2 * f.cos_t / (n1 * 0.6) * f.tp * f.tp;
        assert!((f.r_p() + t_p - 1.0).abs() < 1e-14);
    }

    #[test]
    fn critical_angle_and_total_internal_reflection() {
        let (n1, n2) = (1.49f64, 1.0);
        let theta_c = (n2 / n1).asin();
        let just_below = fresnel((theta_c - 1e-6).cos(), n1, n2);
        assert!(!just_below.tir && just_below.r_unpolarized() < 1.0);
        let beyond = fresnel((theta_c + 1e-6).cos(), n1, n2);
        assert!(beyond.tir && beyond.r_unpolarized() == 1.0);
        // Reflectance rises to 1 continuously at the critical angle.
        let at = fresnel((theta_c - 1e-12).cos(), n1, n2);
        assert!(at.r_unpolarized() > 0.99);
        // Grazing incidence from the dense side: TIR, from air: R → 1.
        assert!(fresnel(1e-7, n1, n2).tir);
        assert!(fresnel(1e-7, 1.0, 1.49).r_unpolarized() > 0.999);
    }

    #[test]
    fn refraction_obeys_snell() {
        let d = DVec3::new(0.6, 0.0, -0.8);
        let n = DVec3::Z;
        let f = fresnel(0.8, 1.0, 1.5);
        let t = refract(d, n, 1.0 / 1.5, 0.8, f.cos_t);
        assert!((t.x - 0.6 / 1.5).abs() < 1e-14, "sinθt = sinθi/n");
        assert!((t.length() - 1.0).abs() < 1e-14);
    }
}

/// Complex amplitudes (r_p, r_s) for the polarized tracer. Under total
/// internal reflection cosθt = +i√(η² sin²θi − 1) (the evanescent wave decays
/// for e^{−iωt}), so |r| = 1 and r_p, r_s carry the TIR phase shifts whose
/// difference is the retardance (Born & Wolf §1.5.4, eq. 60).
pub fn reflection_amplitudes(
    cos_i: f64,
    n1: f64,
    n2: f64,
    f: &Fresnel,
) -> (num_complex::Complex64, num_complex::Complex64) {
    use num_complex::Complex64 as C;
    if !f.tir {
        return (C::new(f.rp, 0.0), C::new(f.rs, 0.0));
    }
    let eta = n1 / n2;
    let sin2 = 1.0 - cos_i * cos_i;
    let ct = C::new(0.0, (eta * eta * sin2 - 1.0).max(0.0).sqrt());
    let rs = (n1 * cos_i - n2 * ct) / (n1 * cos_i + n2 * ct);
    let rp = (n2 * cos_i - n1 * ct) / (n2 * cos_i + n1 * ct);
    (rp, rs)
}

#[cfg(test)]
mod tir_tests {
    use super::*;

    #[test]
    fn tir_retardance_matches_the_textbook() {
        // Born & Wolf eq. 60: tan(δ/2) = cosθ √(sin²θ − n²) / sin²θ, n = n2/n1.
        let (n1, n2) = (1.5f64, 1.0f64);
        let n = n2 / n1;
        for deg in [42.0f64, 45.0, 50.0, 60.0, 75.0, 89.0] {
            let th = deg.to_radians();
            if th.sin() <= n {
                continue;
            }
            let f = fresnel(th.cos(), n1, n2);
            assert!(f.tir);
            let (rp, rs) = reflection_amplitudes(th.cos(), n1, n2, &f);
            assert!((rp.norm() - 1.0).abs() < 1e-14 && (rs.norm() - 1.0).abs() < 1e-14);
            let delta = (rp * rs.conj()).arg().abs();
            let expect =
                2.0 * (th.cos() * (th.sin().powi(2) - n * n).sqrt() / th.sin().powi(2)).atan();
            assert!(
                (delta - expect).abs() < 1e-12,
                "{deg}°: δ {delta} vs {expect}"
            );
        }
    }
}
