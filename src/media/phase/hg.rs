//! Henyey–Greenstein (1941): p(cosθ) = (1 − g²) / (4π (1 + g² − 2g cosθ)^{3/2}).
//! Carries no polarization: the polarized tracer applies it as a depolarizing
//! scatterer, the intensity row only (docs/method.md §5).

#[inline]
pub fn eval(g: f64, cos_theta: f64) -> f64 {
    let d = 1.0 + g * g - 2.0 * g * cos_theta;
    (1.0 - g * g) / (4.0 * std::f64::consts::PI * d * d.sqrt())
}

/// Inverse CDF (e.g. Wang, Jacques & Zheng 1995, MCML eq. 3.28):
/// cosθ = (1 + g² − ((1 − g²)/(1 − g + 2gξ))²) / (2g); isotropic as g → 0.
#[inline]
pub fn sample_cos(g: f64, u: f64) -> f64 {
    if g.abs() < 1e-6 {
        return 1.0 - 2.0 * u;
    }
    let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
}
