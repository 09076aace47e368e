//! Spectra, wavelength sampling and the CIE tables (docs/method.md §4): every ray
//! carries one continuous wavelength; photometric quantities use V(λ).

pub mod cie;
pub mod colour;
pub mod nodes;
pub mod range;
pub mod spectrum;
pub mod table;

pub use cie::{KM_LM_PER_W, photopic_v, xyz_bar};
pub use range::{LAMBDA_MAX_NM, LAMBDA_MIN_NM, LAMBDA_REF};
pub use spectrum::{Spectrum, WhiteLed};
