//! Orthonormal frames around a unit vector (Duff et al. 2017, "Building an
//! Orthonormal Basis, Revisited", JCGT 6(1), listing 3: branchless, no
//! singularity) and direction sampling helpers.

use glam::DVec3;

#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub s: DVec3,
    pub t: DVec3,
    pub n: DVec3,
}

impl Frame {
    #[inline]
    pub fn from_normal(n: DVec3) -> Frame {
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = DVec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }

    /// World direction from a local (sinθ cosφ, sinθ sinφ, cosθ).
    #[inline]
    pub fn to_world(&self, x: f64, y: f64, z: f64) -> DVec3 {
        self.s * x + self.t * y + self.n * z
    }

    /// Direction at polar cosine `cos_theta` and azimuth `phi` about `n`.
    #[inline]
    pub fn direction(&self, cos_theta: f64, phi: f64) -> DVec3 {
        let cos_theta = cos_theta.clamp(-1.0, 1.0);
        let sin_theta = (1.0 - cos_theta * cos_theta).max(0.0).sqrt();
        let (sp, cp) = phi.sin_cos();
        self.to_world(sin_theta * cp, sin_theta * sp, cos_theta)
    }
}

/// Cosine-weighted direction on the hemisphere about `n` (pdf cosθ/π).
#[inline]
pub fn sample_cosine_hemisphere(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let frame = Frame::from_normal(n);
    frame.direction((1.0 - u1).sqrt(), 2.0 * std::f64::consts::PI * u2)
}

/// Mirror reflection of `d` about unit normal `n`: d − 2 (d·n) n.
#[inline]
pub fn reflect(d: DVec3, n: DVec3) -> DVec3 {
    d - 2.0 * d.dot(n) * n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_are_orthonormal_everywhere() {
        for n in [
            DVec3::Z,
            -DVec3::Z,
            DVec3::X,
            DVec3::new(0.3, -0.4, -0.8).normalize(),
            DVec3::new(1e-9, 0.0, -1.0).normalize(),
        ] {
            let f = Frame::from_normal(n);
            for (a, b) in [(f.s, f.t), (f.t, f.n), (f.s, f.n)] {
                assert!(a.dot(b).abs() < 1e-12);
            }
            for v in [f.s, f.t, f.n] {
                assert!((v.length() - 1.0).abs() < 1e-12);
            }
            assert!((f.s.cross(f.t) - f.n).length() < 1e-12, "right-handed");
        }
    }

    #[test]
    fn cosine_hemisphere_mean_cosine_is_two_thirds() {
        // E[cosθ] = ∫cos²θ/π dω = 2/3 for the cosine-weighted density.
        let n = DVec3::new(0.2, 0.5, -0.7).normalize();
        let m = 100_000;
        let mut acc = 0.0;
        for i in 0..m {
            let u1 = (i as f64 + 0.5) / m as f64;
            let u2 = ((i as f64) * 0.618_033_988_749_895).fract();
            let d = sample_cosine_hemisphere(n, u1, u2);
            assert!(d.dot(n) >= 0.0);
            acc += d.dot(n);
        }
        assert!((acc / m as f64 - 2.0 / 3.0).abs() < 1e-3);
    }
}
