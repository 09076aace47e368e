//! Shapes and ray intersection in f64 (glam DVec3): axis-aligned boxes with
//! addressable faces, triangle meshes behind an obvhs BVH, orthonormal frames.

pub mod aabox;
pub mod disc;
pub mod face_support;
pub mod frame;
pub mod mesh;
pub mod mesh_topology;
pub mod rounding;
pub mod section;

pub use aabox::{AaBox, BoxFace};
pub use frame::Frame;
pub use mesh::Mesh;
pub use rounding::rounding_bound;
