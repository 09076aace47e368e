//! Tallies: what a batch accumulates, and batch statistics (mean ± standard
//! error over independent batches, docs/method.md §7). A batch's tally is a flat
//! vector of scores laid out by `Layout`, so merging and statistics are one
//! loop and batches merge in index order (bit-reproducible).

pub mod estimator;
pub mod far_field;
pub mod illuminance;
pub mod layout;
pub mod map;
pub mod ray;
pub mod ray_queries;
pub mod resample;
pub mod sample_points;
pub mod scorers;
pub mod stats;
pub mod visibility;

pub use estimator::{Estimator, EstimatorSet};
pub use far_field::FarFieldBins;
pub use layout::{Layout, StackFlow, Unit};
pub use stats::{BatchStats, Estimate};
