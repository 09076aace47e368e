//! A run's results as types: the summary (summary.json), the uniformity
//! figures, map and camera entries, camera images. Computed here from the
//! tallies; the report writes them, the HTML report and the optimizer read them.

pub mod all;
pub mod collect;
pub mod colour;
pub mod design;
pub mod dot_layout;
pub mod far_field;
pub mod files;
pub mod films;
pub mod illuminance;
pub mod image;
pub mod luminance;
pub mod maps;
pub mod media;
pub mod summary;
pub mod uniformity;
pub mod viewing;

pub use all::{MapFigures, Results};
pub use collect::{efficiency_w, far_field_flux};
pub use files::{Output, file_name};
pub use summary::Summary;
pub use uniformity::{Uniformity, axis_profile, sample_points, uniformity};
