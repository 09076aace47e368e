//! The device file as written: serde structs that reject unknown fields.
//! Nothing here is checked beyond types; `validate` turns these into `Device`.
//! One file per part of the device, as validate/ has.

mod bodies;
mod device;
mod geometry;
mod media;
mod observers;
mod simulation;
mod sources;

pub use bodies::{
    RawBody, RawCoverage, RawCoverageAxis, RawCoverageFile, RawCoverageGrid, RawFilm, RawFinish,
    RawFraction, RawFractionTable,
};
pub use device::RawDevice;
pub use geometry::{RawFaceAxis, RawRectangle, RawShape, RawWorldAxis, Vec3};
pub use media::{
    RawCoefficient, RawCoefficientTable, RawComplexIndex, RawLogNormal, RawMaterial,
    RawMaterialIndex, RawMedium, RawParticleIndex, RawParticles, RawPhase, RawProfile,
};
pub use observers::{RawObserver, RawSpot};
pub use simulation::{RawAbsorption, RawPolarizationMode, RawSimulation};
pub use sources::{
    RawArray, RawFlux, RawLinear, RawNamedPolarization, RawPattern, RawPolarization, RawRayFormat,
    RawSource, RawSpectrum, RawStokes, RawWhiteLed,
};
