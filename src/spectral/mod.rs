//! Spectra, wavelength sampling and the CIE tables (docs/method.md §4): every ray
//! carries one continuous wavelength; photometric quantities use V(λ).

pub mod cie;
pub mod colour;
pub mod spectrum;

pub use cie::{KM_LM_PER_W, photopic_v, xyz_bar};
pub use spectrum::{Spectrum, WhiteLed};

/// The wavelength range over which spectra are defined and sampled (nm).
/// Matches the tabulated range of the reference photometry (380–780 nm).
pub const LAMBDA_MIN_NM: f64 = 380.0;
pub const LAMBDA_MAX_NM: f64 = 780.0;
