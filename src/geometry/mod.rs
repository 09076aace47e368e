//! Shapes and ray intersection in f64 (glam DVec3): axis-aligned boxes with
//! addressable faces, triangle meshes behind an obvhs BVH, orthonormal frames.

pub mod aabox;
pub mod disc;
pub mod face_support;
pub mod frame;
pub mod mesh;
pub mod section;

pub use aabox::{AaBox, BoxFace};
pub use frame::Frame;
pub use mesh::Mesh;

/// Rounding-error bound for a point of magnitude `scale`: a few ulps of the
/// largest coordinate involved. Used instead of a global epsilon, so the same
/// code is robust for 1 µm features and 10 m scenes, near or far from origin.
#[inline]
pub fn rounding_bound(scale: f64) -> f64 {
    64.0 * f64::EPSILON * scale
}
