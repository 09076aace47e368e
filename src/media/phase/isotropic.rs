//! Isotropic scattering: p = 1/(4π).

#[inline]
pub fn eval() -> f64 {
    1.0 / (4.0 * std::f64::consts::PI)
}

/// cosθ uniform on [−1, 1].
#[inline]
pub fn sample_cos(u: f64) -> f64 {
    1.0 - 2.0 * u
}
