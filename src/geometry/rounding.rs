//! The one rounding rule for robust offsets: an error bound that scales with
//! the magnitude of the coordinates involved, never a global epsilon.

/// Rounding-error bound for a point of magnitude `scale`: a few ulps of the
/// largest coordinate involved. Used instead of a global epsilon, so the same
/// code is robust for 1 µm features and 10 m scenes, near or far from origin.
#[inline]
pub fn rounding_bound(scale: f64) -> f64 {
    64.0 * f64::EPSILON * scale
}
