//! A homogeneous medium: scattering and absorption coefficients (1/mm,
//! constant or piecewise linear over wavelength) and a phase function.

use super::Phase;
use super::particles::{ParticleOptics, Particles};
use crate::sampling::Rng;

#[derive(Clone, Debug)]
pub enum Coefficient {
    Constant(f64),
    /// (λ nm, value 1/mm), λ strictly increasing; clamped outside the range.
    Tabulated(Vec<(f64, f64)>),
}

impl Coefficient {
    pub fn at(&self, lambda_nm: f64) -> f64 {
        match self {
            Coefficient::Constant(v) => *v,
            Coefficient::Tabulated(t) => crate::spectral::table::interpolate(t, lambda_nm),
        }
    }

    pub fn is_zero(&self) -> bool {
        match self {
            Coefficient::Constant(v) => *v == 0.0,
            Coefficient::Tabulated(t) => t.iter().all(|&(_, v)| v == 0.0),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Medium {
    pub name: String,
    pub sigma_s: Coefficient,
    pub sigma_a: Coefficient,
    pub phase: Phase,
    /// Set when the medium was computed from a particle description.
    pub particles: Option<ParticleMedium>,
    /// Concentration varying along an axis (multiplies σ_s and σ_a).
    pub profile: Option<super::profile::Profile>,
}

/// The description and what it gave at each wavelength node.
#[derive(Clone, Debug)]
pub struct ParticleMedium {
    pub particles: Particles,
    pub host_name: String,
    pub host_sigma_a: Coefficient,
    pub nodes: Vec<ParticleOptics>,
}

/// The medium's optical properties at one wavelength, cached per ray.
#[derive(Clone, Copy, Debug)]
pub struct MediumAt {
    pub sigma_t: f64,
    pub albedo: f64,
}

impl Coefficient {
    /// Whether it is > 0 at some wavelength (piecewise linear: at a node).
    pub fn positive_anywhere(&self) -> bool {
        match self {
            Coefficient::Constant(v) => *v > 0.0,
            Coefficient::Tabulated(t) => t.iter().any(|&(_, v)| v > 0.0),
        }
    }
}

impl Medium {
    /// Whether it scatters at some wavelength.
    pub fn scatters_anywhere(&self) -> bool {
        self.sigma_s.positive_anywhere()
    }

    pub fn at(&self, lambda_nm: f64) -> MediumAt {
        MediumAt::new(self.sigma_s.at(lambda_nm), self.sigma_a.at(lambda_nm))
    }
}

impl MediumAt {
    /// From σ_s and σ_a (1/mm): σ_t and the albedo σ_s/σ_t (0 where σ_t = 0).
    #[inline]
    pub fn new(sigma_s: f64, sigma_a: f64) -> MediumAt {
        let t = sigma_s + sigma_a;
        MediumAt {
            sigma_t: t,
            albedo: if t > 0.0 { sigma_s / t } else { 0.0 },
        }
    }

    /// Free path with density σ_t exp(−σ_t t) (docs/method.md §3): t = −ln ξ / σ_t.
    #[inline]
    pub fn sample_free_path(&self, rng: &mut Rng) -> f64 {
        if self.sigma_t > 0.0 {
            -rng.uniform_open0().ln() / self.sigma_t
        } else {
            f64::INFINITY
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn free_paths_have_mean_one_over_sigma_t() {
        let m = MediumAt {
            sigma_t: 2.5,
            albedo: 0.9,
        };
        let mut rng = Rng::stream(11, 0, 0);
        let n = 200_000;
        let mean = (0..n).map(|_| m.sample_free_path(&mut rng)).sum::<f64>() / n as f64;
        // sd of an exponential equals its mean.
        assert!((mean - 0.4).abs() < 4.0 * 0.4 / (n as f64).sqrt());
    }

    #[test]
    fn tabulated_coefficient_interpolates_and_clamps() {
        let c = Coefficient::Tabulated(vec![(400.0, 1.0), (500.0, 3.0)]);
        assert_eq!(c.at(450.0), 2.0);
        assert_eq!(c.at(300.0), 1.0);
        assert_eq!(c.at(900.0), 3.0);
    }
}
