//! Rayleigh scattering (small-particle limit of Mie): p = 3/(16π)(1 + cos²θ);
//! Mueller matrix ∝ [[1+μ², μ²−1, 0, 0], [μ²−1, 1+μ², 0, 0], [0, 0, 2μ, 0],
//! [0, 0, 0, 2μ]]/2 (BH §5.1, same sign convention as mie.rs).

#[inline]
pub fn eval(cos_theta: f64) -> f64 {
    3.0 / (16.0 * std::f64::consts::PI) * (1.0 + cos_theta * cos_theta)
}

/// Exact inversion of the CDF F(μ) = (μ³ + 3μ + 4)/8: μ³ + 3μ = q with
/// q = 8u − 4 has the single real root μ = A − 1/A, A = ∛(q/2 + √(q²/4 + 1)).
#[inline]
pub fn sample_cos(u: f64) -> f64 {
    let q = 8.0 * u - 4.0;
    let a = (0.5 * q + (0.25 * q * q + 1.0).sqrt()).cbrt();
    (a - 1.0 / a).clamp(-1.0, 1.0)
}

/// Normalized Mueller elements (S12/S11, S33/S11, S34/S11).
pub fn ratios(cos_theta: f64) -> [f64; 3] {
    let m2 = cos_theta * cos_theta;
    [(m2 - 1.0) / (1.0 + m2), 2.0 * cos_theta / (1.0 + m2), 0.0]
}
