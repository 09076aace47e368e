//! Participating media: coefficients σ_s(λ), σ_a(λ), phase functions, and
//! free-flight sampling (docs/method.md §3). Particle media (Mie theory over
//! a size distribution) become tabulated coefficients and `Phase::Mie`.

pub mod definition;
pub mod medium;
pub mod mie;
pub mod particles;
pub mod phase;
pub mod profile;

pub use definition::{MediumDef, MediumOptics, ParticleSpec};
pub use medium::{Coefficient, Medium};
pub use phase::Phase;
