//! Participating media: coefficients σ_s(λ), σ_a(λ), phase functions, and
//! free-flight sampling (docs/method.md §3). Mie from particle descriptions is the
//! next `Phase`/`Coefficient` source (issue 3); its place is `Phase::Tabulated`
//! today and a `Phase::Mie` arm later.

pub mod medium;
pub mod mie;
pub mod particles;
pub mod phase;
pub mod profile;

pub use medium::{Coefficient, Medium};
pub use phase::Phase;
