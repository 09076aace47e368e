//! The run plan (docs/method.md §6): the one record of what a run does,
//! decided once at load (record.rs), printed (display.rs) and stored in
//! summary.json.

mod display;
mod lines;
mod maps;
mod modes;
mod options;
mod pilot;
mod record;
pub mod schedule;

pub use lines::map_lines;
pub use maps::{column_view, map_geometry};
pub use modes::{Polarization, Spectral};
pub use options::{MapError, RunOptions, Target, TargetOutput};
pub use pilot::{Pilot, PilotTrial};
pub use record::{Plan, RunDecisions};
