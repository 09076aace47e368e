//! LED angular intensity patterns about the emitter normal: Lambertian
//! (I ∝ cosθ), cosⁿ (I ∝ cosⁿθ), a table I(θ), or a measured C-γ table
//! I(C, γ) (IES, EULUMDAT). The radiant intensity is the density of emitted
//! directions (up to a constant), so sampling draws directions with pdf ∝ I.

use crate::sampling::{AngularTable, Rng};

#[derive(Clone, Debug)]
pub enum Pattern {
    Lambertian,
    CosN(f64),
    Table(AngularTable),
    /// I(C, γ) that varies with C: bilinear between the table's nodes.
    CGamma(Box<CGammaPattern>),
}

impl Pattern {
    /// cosθ with density ∝ cosⁿθ over the hemisphere: cosθ = ξ^{1/(n+1)}.
    #[inline]
    pub fn sample_cos(&self, rng: &mut Rng) -> f64 {
        match self {
            Pattern::Lambertian => rng.uniform_open0().sqrt(),
            Pattern::CosN(n) => rng.uniform_open0().powf(1.0 / (n + 1.0)),
            Pattern::Table(t) => t.sample_cos(rng),
            Pattern::CGamma(p) => p.marginal.sample_cos(rng),
        }
    }

    /// (cosθ, φ) of an emitted direction, φ from the emitter's width axis
    /// toward its up axis. Rotationally symmetric patterns draw φ uniformly
    /// after cosθ; a C-γ table draws φ from I(C, γ) at the drawn γ.
    #[inline]
    pub fn sample(&self, rng: &mut Rng) -> (f64, f64) {
        let cos_t = self.sample_cos(rng);
        let phi = match self {
            Pattern::CGamma(p) => p.sample_phi(cos_t, rng),
            _ => 2.0 * std::f64::consts::PI * rng.uniform(),
        };
        (cos_t, phi)
    }

    pub fn describe(&self) -> String {
        match self {
            Pattern::Lambertian => "lambertian".into(),
            Pattern::CosN(n) => format!("cos^{n}"),
            Pattern::Table(_) => "table".into(),
            Pattern::CGamma(p) => format!("C-γ table ({} C-planes)", p.c.len() - 1),
        }
    }
}

/// A measured intensity table I(C, γ), bilinear in (C, γ) between nodes.
/// Sampling is exact for that interpolant: γ from its marginal ∫ I dC (which
/// is linear in γ between nodes, so an `AngularTable` of the per-γ trapezoid
/// sums samples it exactly), then C from the piecewise-linear I(·, γ).
/// C is read as lightguide's IES/LDT writer defines it: φ = 360° − C, φ from
/// the width axis toward up, so a far field written with its axis along the
/// LED and `phi_zero` along its width axis is reproduced.
#[derive(Clone, Debug)]
pub struct CGammaPattern {
    marginal: AngularTable,
    /// γ nodes, radians, increasing from 0.
    gamma: Vec<f64>,
    /// C nodes, radians, 0 … 2π (the last repeats the first).
    c: Vec<f64>,
    /// Intensity [c][γ] (any scale).
    cd: Vec<Vec<f64>>,
}

impl CGammaPattern {
    /// From a full-circle table (C 0…360 with 360 repeating 0); None when it
    /// has no positive intensity.
    pub fn new(gamma_deg: &[f64], c_deg: &[f64], cd: Vec<Vec<f64>>) -> Option<CGammaPattern> {
        let gamma: Vec<f64> = gamma_deg.iter().map(|g| g.to_radians()).collect();
        let c: Vec<f64> = c_deg.iter().map(|c| c.to_radians()).collect();
        // ∫ I(C, γ_j) dC by the trapezoid rule: exact for the linear-in-C interpolant.
        let sums: Vec<f64> = (0..gamma.len())
            .map(|j| {
                (1..c.len())
                    .map(|k| 0.5 * (cd[k - 1][j] + cd[k][j]) * (c[k] - c[k - 1]))
                    .sum()
            })
            .collect();
        let marginal = AngularTable::new(gamma.clone(), sums)?;
        Some(CGammaPattern {
            marginal,
            gamma,
            c,
            cd,
        })
    }

    /// φ at the drawn cosγ: C from the piecewise-linear density I(C, γ),
    /// then φ = 2π − C.
    fn sample_phi(&self, cos_g: f64, rng: &mut Rng) -> f64 {
        let g = cos_g.clamp(-1.0, 1.0).acos();
        let n = self.gamma.len();
        let j = self.gamma.partition_point(|&x| x <= g).clamp(1, n - 1);
        let f = ((g - self.gamma[j - 1]) / (self.gamma[j] - self.gamma[j - 1])).clamp(0.0, 1.0);
        let at = |k: usize| self.cd[k][j - 1] + (self.cd[k][j] - self.cd[k][j - 1]) * f;
        let masses: Vec<f64> = (1..self.c.len())
            .map(|k| 0.5 * (at(k - 1) + at(k)) * (self.c[k] - self.c[k - 1]))
            .collect();
        let total: f64 = masses.iter().sum();
        let u = rng.uniform();
        if !(total > 0.0) {
            return 2.0 * std::f64::consts::PI * u;
        }
        let mut target = u * total;
        let mut k = 0;
        while k + 1 < masses.len() && target >= masses[k] {
            target -= masses[k];
            k += 1;
        }
        // Within [c_k, c_k+1] the density is a + b x (x from c_k): invert
        // a x + b x²/2 = target.
        let h = self.c[k + 1] - self.c[k];
        let (a, b) = (at(k), (at(k + 1) - at(k)) / h);
        let x = if b.abs() < 1e-12 * a.abs().max(1e-300) {
            target / a.max(1e-300)
        } else {
            let disc = (a * a + 2.0 * b * target).max(0.0);
            // The root in [0, h], written to avoid cancellation.
            2.0 * target / (a + disc.sqrt())
        };
        let c = self.c[k] + x.clamp(0.0, h);
        (2.0 * std::f64::consts::PI - c).rem_euclid(2.0 * std::f64::consts::PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c_gamma_samples_follow_the_table() {
        // I(C, γ) = cos γ (1 + 0.8 cos C) over the hemisphere, tabulated every
        // 5° in γ and 10° in C: the sampled ⟨cos C⟩ at any γ is
        // ∫ cos C (1 + 0.8 cos C) dC / ∫ (1 + 0.8 cos C) dC = 0.4 (up to the
        // interpolant's trapezoid error), and ⟨cos γ⟩ = 2/3.
        let g: Vec<f64> = (0..=36).map(|j| 5.0 * j as f64).collect();
        let c: Vec<f64> = (0..=36).map(|k| 10.0 * k as f64).collect();
        let cd: Vec<Vec<f64>> = c
            .iter()
            .map(|cc| {
                g.iter()
                    .map(|gg| gg.to_radians().cos().max(0.0) * (1.0 + 0.8 * cc.to_radians().cos()))
                    .collect()
            })
            .collect();
        // The interpolant's own ⟨cos C⟩ (piecewise-linear I in C), numerically.
        let p = CGammaPattern::new(&g, &c, cd).unwrap();
        let lin = |x: f64| {
            let k = ((x / 10.0).floor() as usize).min(35);
            let f = (x - 10.0 * k as f64) / 10.0;
            let v = |kk: usize| 1.0 + 0.8 * (10.0 * kk as f64).to_radians().cos();
            v(k) + (v(k + 1) - v(k)) * f
        };
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..360_000 {
            let x = (i as f64 + 0.5) / 1000.0;
            num += lin(x) * x.to_radians().cos();
            den += lin(x);
        }
        let want_cos_c = num / den;
        let pattern = Pattern::CGamma(Box::new(p));
        let mut rng = Rng::stream(5, 0, 0);
        let n = 400_000;
        let (mut sc, mut sg, mut sc2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let (cos_g, phi) = pattern.sample(&mut rng);
            let cos_c = (2.0 * std::f64::consts::PI - phi).cos();
            sc += cos_c;
            sc2 += cos_c * cos_c;
            sg += cos_g;
        }
        let (mc, mg) = (sc / n as f64, sg / n as f64);
        let se = ((sc2 / n as f64 - mc * mc) / n as f64).sqrt();
        assert!(
            (mc - want_cos_c).abs() < 4.0 * se,
            "⟨cos C⟩ {mc} vs {want_cos_c} ± {se}"
        );
        assert!((mg - 2.0 / 3.0).abs() < 3e-3, "⟨cos γ⟩ {mg}");
    }

    #[test]
    fn cos_n_mean_cosine() {
        // E[cosθ] for pdf ∝ cosⁿθ sinθ on [0, π/2] is (n+1)/(n+2).
        for (p, n) in [(Pattern::Lambertian, 1.0), (Pattern::CosN(4.0), 4.0)] {
            let mut rng = Rng::stream(2, 0, 0);
            let m = 100_000;
            let mean = (0..m).map(|_| p.sample_cos(&mut rng)).sum::<f64>() / m as f64;
            assert!((mean - (n + 1.0) / (n + 2.0)).abs() < 3e-3, "{mean}");
        }
    }
}
