//! Surface optics: Fresnel coefficients at smooth dielectric interfaces and
//! the surface finishes (mirror, Lambertian, absorber).

pub mod finish;
pub mod fresnel;
pub mod index;

pub use finish::Finish;
pub use fresnel::{Fresnel, fresnel, refract};
pub use index::IndexModel;
