//! Refractive index models n(λ), λ the vacuum wavelength. Dispersion
//! formulas take λ in µm, as published.

#[derive(Clone, Debug, PartialEq)]
pub enum IndexModel {
    Constant(f64),
    /// Cauchy: n = A + B/λ² + C/λ⁴ (λ µm; B in µm², C in µm⁴).
    Cauchy {
        a: f64,
        b: f64,
        c: f64,
    },
    /// Sellmeier: n² = 1 + Σ Bᵢ λ²/(λ² − Cᵢ) (λ µm; Cᵢ in µm²).
    Sellmeier {
        b: Vec<f64>,
        c: Vec<f64>,
    },
    /// Standard air, Ciddor (1996) two-term form:
    /// n − 1 = 0.05792105/(238.0185 − λ⁻²) + 0.00167917/(57.362 − λ⁻²).
    Air,
}

impl IndexModel {
    pub fn n(&self, lambda_nm: f64) -> f64 {
        let l = lambda_nm * 1e-3;
        let l2 = l * l;
        match self {
            IndexModel::Constant(n) => *n,
            IndexModel::Cauchy { a, b, c } => a + b / l2 + c / (l2 * l2),
            IndexModel::Sellmeier { b, c } => {
                let s: f64 = b.iter().zip(c).map(|(bi, ci)| bi * l2 / (l2 - ci)).sum();
                (1.0 + s).max(0.0).sqrt()
            }
            IndexModel::Air => {
                let s = 1.0 / l2;
                1.0 + 0.05792105 / (238.0185 - s) + 0.00167917 / (57.362 - s)
            }
        }
    }

    pub fn is_dispersive(&self) -> bool {
        !matches!(self, IndexModel::Constant(_))
    }
}
