//! lightguide: a spectral Monte Carlo volume tracer for diffuse light guides,
//! backlights and scattering devices. Data flows one way (docs/architecture.md):
//! device JSON → `device::Device` → `scene::Scene` → `plan::Plan` →
//! `transport` → `tally` → `report`.

pub mod bench;
pub mod checkpoint;
pub mod cli;
pub mod device;
#[cfg(feature = "mpi")]
pub mod distributed;
pub mod error;
pub mod geometry;
pub mod hash;
pub mod media;
pub mod optics;
pub mod optimize;
pub mod photometry;
pub mod plan;
pub mod polarization;
pub mod progress;
pub mod report;
pub mod results;
pub mod run;
pub mod sampling;
pub mod scene;
pub mod sources;
pub mod spectral;
pub mod stats;
pub mod sweep;
pub mod tally;
pub mod transport;
pub mod warnings;

pub use error::Error;
