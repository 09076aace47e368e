//! LED angular intensity patterns about the emitter normal: Lambertian
//! (I ∝ cosθ), cosⁿ (I ∝ cosⁿθ), or a table I(θ). For a flat emitter the
//! radiant intensity I(θ) is the density of emitted directions (up to a
//! constant), so sampling draws directions with pdf ∝ I(θ).

use crate::sampling::{AngularTable, Rng};

#[derive(Clone, Debug)]
pub enum Pattern {
    Lambertian,
    CosN(f64),
    Table(AngularTable),
}

impl Pattern {
    /// cosθ with density ∝ cosⁿθ over the hemisphere: cosθ = ξ^{1/(n+1)}.
    #[inline]
    pub fn sample_cos(&self, rng: &mut Rng) -> f64 {
        match self {
            Pattern::Lambertian => rng.uniform_open0().sqrt(),
            Pattern::CosN(n) => rng.uniform_open0().powf(1.0 / (n + 1.0)),
            Pattern::Table(t) => t.sample_cos(rng),
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Pattern::Lambertian => "lambertian".into(),
            Pattern::CosN(n) => format!("cos^{n}"),
            Pattern::Table(_) => "table".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
