//! Surface optics: Fresnel coefficients at smooth dielectric interfaces and
//! the surface finishes (mirror, Lambertian, ABg scatter, absorber, printed
//! dots), and the films stacked over a face.

pub mod abg;
pub mod bsdf_table;
pub mod coverage;
pub mod film;
pub mod finish;
pub mod fresnel;
pub mod index;
pub mod printed_dots;
pub mod scatter;

pub use coverage::{CoveragePattern, Printing};
pub use finish::{Finish, NO_TABLE, Reflectance};
pub use fresnel::{Fresnel, fresnel, refract};
pub use index::IndexModel;
pub use printed_dots::PrintedDots;
