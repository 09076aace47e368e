//! Wavelength nodes for quantities smooth in λ that a backward path carries
//! (its Fresnel factors through dispersive indices): Chebyshev points of the
//! first kind over the sources' spectral range, and barycentric interpolation
//! between them, exact to ~1e-8 for the analytic n(λ) of Sellmeier and
//! Cauchy models (convergence ∝ ρ^−N, ρ set by the nearest pole in λ).

/// Nodes per quantity.
pub const NODES: usize = 12;

/// The nodes of one scene's spectral range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WavelengthNodes {
    lambda: [f64; NODES],
    /// Barycentric weights (−1)^k sin θ_k.
    weight: [f64; NODES],
    /// False where nothing the nodes carry depends on λ (no index
    /// disperses): every node holds the same value, and node 0 is read.
    varies: bool,
}

impl WavelengthNodes {
    /// Over [lo, hi] nm; a range narrower than 1 nm (a monochromatic
    /// source) is widened to 1 nm around its middle.
    pub fn new(lo: f64, hi: f64, varies: bool) -> Self {
        let (mid, half) = (0.5 * (lo + hi), (0.5 * (hi - lo)).max(0.5));
        // θ_k = (2k+1)π/(2N); node k = mid − half·cos θ_k, increasing in λ.
        let theta = |k: usize| std::f64::consts::PI * (2 * k + 1) as f64 / (2 * NODES) as f64;
        WavelengthNodes {
            lambda: std::array::from_fn(|k| mid - half * theta(k).cos()),
            weight: std::array::from_fn(|k| {
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                sign * theta(k).sin()
            }),
            varies,
        }
    }

    /// Whether node values may differ (some index disperses).
    pub fn varies(&self) -> bool {
        self.varies
    }

    /// Node k, increasing in λ.
    pub fn lambda(&self, k: usize) -> f64 {
        self.lambda[k]
    }

    /// The Lagrange basis at λ: f(λ) ≈ Σ_k basis_k f(λ_k). The barycentric
    /// formula for Chebyshev points of the first kind, weights
    /// (−1)^k sin θ_k (Berrut & Trefethen 2004, SIAM Review 46, eq. 5.3).
    pub fn basis(&self, lambda_nm: f64) -> [f64; NODES] {
        let unit = |k: usize| std::array::from_fn(|j| if j == k { 1.0 } else { 0.0 });
        if !self.varies {
            return unit(0);
        }
        let mut b = [0.0; NODES];
        let mut sum = 0.0;
        for (k, bk) in b.iter_mut().enumerate() {
            let dx = lambda_nm - self.lambda[k];
            if dx == 0.0 {
                return unit(k);
            }
            *bk = self.weight[k] / dx;
            sum += *bk;
        }
        for bk in b.iter_mut() {
            *bk /= sum;
        }
        b
    }
}

/// Σ_k basis_k values_k.
#[inline]
pub fn interpolate(basis: &[f64; NODES], values: &[f64; NODES]) -> f64 {
    basis.iter().zip(values).map(|(b, v)| b * v).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dispersive Fresnel chain as a backward path carries it: into
    /// polycarbonate (one-term Sellmeier, pole at 146 nm) 60° off the
    /// normal, T (n²) and one internal reflection R at the refracted angle;
    /// interpolated from the nodes it matches the direct evaluation within
    /// 1e-6 at every wavelength (measured 3.4e-8; the linear interpolation
    /// on nine nodes 50 nm apart it replaces was off by up to 2.6e-3).
    #[test]
    fn dispersive_fresnel_chains_are_exact_between_the_nodes() {
        // n² = 1 + B λ²/(λ² − C), λ in µm (the material library's `pc`).
        let pc = |l: f64| {
            let l2 = (l * 1e-3).powi(2);
            (1.0 + 1.4182 * l2 / (l2 - 0.021304)).sqrt()
        };
        let chain = |l: f64| {
            let n = pc(l);
            let (cos_o, sin_o) = (60f64.to_radians().cos(), 60f64.to_radians().sin());
            let cos_i = (1.0 - (sin_o / n).powi(2)).sqrt();
            // Unpolarized Fresnel reflectance (Hecht, Optics, eq. 4.43–4.44).
            let r = |c1: f64, c2: f64, n1: f64, n2: f64| {
                let rs = (n1 * c1 - n2 * c2) / (n1 * c1 + n2 * c2);
                let rp = (n2 * c1 - n1 * c2) / (n2 * c1 + n1 * c2);
                0.5 * (rs * rs + rp * rp)
            };
            let t = 1.0 - r(cos_o, cos_i, 1.0, n);
            t * n * n * r(cos_i, cos_o, n, 1.0)
        };
        let nodes = WavelengthNodes::new(380.0, 780.0, true);
        let values: [f64; NODES] = std::array::from_fn(|k| chain(nodes.lambda(k)));
        let mut worst: f64 = 0.0;
        for i in 0..=800 {
            let l = 380.0 + 0.5 * i as f64;
            let got = interpolate(&nodes.basis(l), &values);
            worst = worst.max(((got - chain(l)) / chain(l)).abs());
        }
        assert!(worst < 1e-6, "worst relative error {worst:e}");
        // The nodes lie inside the range, increasing; the basis sums to one.
        assert!(nodes.lambda(0) > 380.0 && nodes.lambda(NODES - 1) < 780.0);
        assert!((0..NODES - 1).all(|k| nodes.lambda(k) < nodes.lambda(k + 1)));
        assert!((nodes.basis(431.7).iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert_eq!(
            interpolate(&nodes.basis(nodes.lambda(3)), &values),
            values[3]
        );
    }
}
