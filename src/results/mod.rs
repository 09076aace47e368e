//! A run's results as types: the summary (summary.json), the uniformity
//! figures, map and camera entries, camera images. Computed here from the
//! tallies; the report writes them, the HTML report and the optimizer read them.

pub mod collect;
pub mod colour;
pub mod design;
pub mod films;
pub mod illuminance;
pub mod image;
pub mod maps;
pub mod summary;
pub mod uniformity;
pub mod viewing;

pub use collect::{far_field_flux, far_field_stem, summary};
pub use summary::Summary;
pub use uniformity::{Uniformity, axis_profile, sample_points, uniformity};
