//! The wavelength range every spectrum is defined on, and the one reference
//! wavelength for choices made once for all wavelengths.

/// The wavelength range over which spectra are defined and sampled (nm).
/// Matches the tabulated range of the reference photometry (380–780 nm).
pub const LAMBDA_MIN_NM: f64 = 380.0;
pub const LAMBDA_MAX_NM: f64 = 780.0;

/// The reference wavelength (nm) of choices made once for all wavelengths:
/// the peak of V(λ). The backward pass makes its branch choices and
/// forced-collision densities there, and the plan's σ_t·R rule reads σ_t there.
pub const LAMBDA_REF: f64 = 555.0;
