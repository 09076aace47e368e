//! Phase functions p(cosθ), ∫ p dω = 1, θ the angle between the incident
//! propagation direction and the scattered one (θ = 0 is forward). One file
//! per function; this enum is the single dispatch point.

mod hg;
mod isotropic;
pub mod mie_table;
pub mod rayleigh;

use std::sync::Arc;

use glam::DVec3;

use crate::geometry::Frame;
use crate::sampling::{AngularTable, Rng};
pub use mie_table::{MieNode, MieTable};

#[derive(Clone, Debug)]
pub enum Phase {
    Isotropic,
    HenyeyGreenstein {
        g: f64,
    },
    Tabulated(AngularTable),
    Rayleigh,
    /// Computed from a particle description (media/particles.rs).
    Mie(Arc<MieTable>),
}

impl Phase {
    /// p(cosθ) in 1/sr at wavelength λ (nm; only Mie depends on it).
    pub fn eval(&self, lambda_nm: f64, cos_theta: f64) -> f64 {
        match self {
            Phase::Isotropic => isotropic::eval(),
            Phase::HenyeyGreenstein { g } => hg::eval(*g, cos_theta),
            Phase::Tabulated(t) => t.eval(cos_theta),
            Phase::Rayleigh => rayleigh::eval(cos_theta),
            Phase::Mie(t) => t.eval(lambda_nm, cos_theta),
        }
    }

    /// ⟨cosθ⟩ at λ.
    pub fn mean_cosine(&self, lambda_nm: f64) -> f64 {
        match self {
            Phase::Isotropic | Phase::Rayleigh => 0.0,
            Phase::HenyeyGreenstein { g } => *g,
            Phase::Tabulated(t) => t.mean_cosine(),
            Phase::Mie(t) => t.g(lambda_nm),
        }
    }

    #[inline]
    pub fn sample_cos(&self, lambda_nm: f64, rng: &mut Rng) -> f64 {
        match self {
            Phase::Isotropic => isotropic::sample_cos(rng.uniform()),
            Phase::HenyeyGreenstein { g } => hg::sample_cos(*g, rng.uniform()),
            Phase::Tabulated(t) => t.sample_cos(rng),
            Phase::Rayleigh => rayleigh::sample_cos(rng.uniform()),
            Phase::Mie(t) => t.sample_cos(lambda_nm, rng),
        }
    }

    /// cosθ and the normalized Mueller elements (S12/S11, S33/S11, S34/S11)
    /// at it, for phase functions that carry polarization (Rayleigh, Mie);
    /// None for the scalar ones.
    #[inline]
    pub fn sample_polarized(&self, lambda_nm: f64, rng: &mut Rng) -> Option<(f64, [f64; 3])> {
        match self {
            Phase::Rayleigh => {
                let c = rayleigh::sample_cos(rng.uniform());
                Some((c, rayleigh::ratios(c)))
            }
            Phase::Mie(t) => Some(t.sample_polarized(lambda_nm, rng)),
            _ => None,
        }
    }

    /// (S12/S11, S33/S11, S34/S11) at cosθ for the polarizing phase functions.
    pub fn ratios(&self, lambda_nm: f64, cos_theta: f64) -> Option<[f64; 3]> {
        match self {
            Phase::Rayleigh => Some(rayleigh::ratios(cos_theta)),
            Phase::Mie(t) => Some(t.ratios(lambda_nm, cos_theta)),
            _ => None,
        }
    }

    pub fn is_polarizing(&self) -> bool {
        matches!(self, Phase::Rayleigh | Phase::Mie(_))
    }

    pub fn describe(&self) -> &'static str {
        match self {
            Phase::Isotropic => "isotropic",
            Phase::HenyeyGreenstein { .. } => "Henyey-Greenstein",
            Phase::Tabulated(_) => "tabulated",
            Phase::Rayleigh => "Rayleigh",
            Phase::Mie(_) => "Mie",
        }
    }

    /// New direction for a ray travelling along `wi` (unit).
    #[inline]
    pub fn sample(&self, wi: DVec3, lambda_nm: f64, rng: &mut Rng) -> DVec3 {
        let c = self.sample_cos(lambda_nm, rng);
        let phi = 2.0 * std::f64::consts::PI * rng.uniform();
        Frame::from_normal(wi).direction(c, phi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integral_and_mean(p: &Phase) -> (f64, f64) {
        let n = 200_000;
        let (mut i0, mut i1) = (0.0, 0.0);
        for k in 0..n {
            let c = -1.0 + 2.0 * (k as f64 + 0.5) / n as f64;
            let v = p.eval(550.0, c) * 2.0 * std::f64::consts::PI * 2.0 / n as f64;
            i0 += v;
            i1 += v * c;
        }
        (i0, i1)
    }

    #[test]
    fn phase_functions_integrate_to_one_with_mean_cosine_g() {
        for p in [
            Phase::Isotropic,
            Phase::HenyeyGreenstein { g: 0.7 },
            Phase::HenyeyGreenstein { g: -0.3 },
            Phase::HenyeyGreenstein { g: 0.0 },
            Phase::Rayleigh,
        ] {
            let (i0, i1) = integral_and_mean(&p);
            assert!((i0 - 1.0).abs() < 1e-6, "{p:?}: ∫p = {i0}");
            assert!(
                (i1 - p.mean_cosine(550.0)).abs() < 1e-6,
                "{p:?}: <cos> = {i1}"
            );
        }
    }

    #[test]
    fn sampled_mean_cosine_matches_g_even_near_the_limits() {
        for g in [0.0, 0.7, -0.5, 0.999, -0.999] {
            let p = Phase::HenyeyGreenstein { g };
            let mut rng = Rng::stream(5, 0, 0);
            let n = 200_000;
            let cs: Vec<f64> = (0..n).map(|_| p.sample_cos(550.0, &mut rng)).collect();
            assert!(cs.iter().all(|c| c.abs() <= 1.0 && c.is_finite()));
            let mean = cs.iter().sum::<f64>() / n as f64;
            let var = cs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            assert!(
                (mean - g).abs() <= 4.0 * (var / n as f64).sqrt() + 1e-9,
                "g={g}: {mean}"
            );
        }
    }

    /// χ² of 1e5 samples of cosθ in 20 equal bins against an exact CDF;
    /// 19 degrees of freedom: P(χ² > 43.8) ≈ 1e-3.
    fn chi_square_cos(p: &Phase, cdf: impl Fn(f64) -> f64, seed: u64) -> f64 {
        let mut rng = Rng::stream(seed, 0, 0);
        let (n, bins) = (100_000, 20);
        let mut h = vec![0f64; bins];
        for _ in 0..n {
            let c = p.sample_cos(550.0, &mut rng);
            h[(((c + 1.0) / 2.0 * bins as f64) as usize).min(bins - 1)] += 1.0;
        }
        (0..bins)
            .map(|b| {
                let lo = -1.0 + 2.0 * b as f64 / bins as f64;
                let hi = -1.0 + 2.0 * (b + 1) as f64 / bins as f64;
                let e = (cdf(hi) - cdf(lo)) * n as f64;
                (h[b] - e).powi(2) / e
            })
            .sum()
    }

    #[test]
    fn hg_sampler_passes_chi_square() {
        let g = 0.6;
        let cdf = |c: f64| {
            (1.0 - g * g) / (2.0 * g) * (1.0 / (1.0 + g * g - 2.0 * g * c).sqrt() - 1.0 / (1.0 + g))
        };
        let chi2 = chi_square_cos(&Phase::HenyeyGreenstein { g }, cdf, 9);
        assert!(chi2 < 43.8, "χ² = {chi2}");
    }

    #[test]
    fn rayleigh_sampler_passes_chi_square() {
        let chi2 = chi_square_cos(
            &Phase::Rayleigh,
            |c: f64| (c * c * c + 3.0 * c + 4.0) / 8.0,
            13,
        );
        assert!(chi2 < 43.8, "χ² = {chi2}");
    }
}
