//! Tallies: what a batch accumulates (the statistics over batches, mean ±
//! standard error, are src/stats.rs; docs/method.md §7). A batch's tally is a flat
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
pub mod scorers;
pub mod visibility;

pub use crate::stats::{BatchStats, Estimate};
pub use estimator::{Estimator, EstimatorSet};
pub use far_field::FarFieldBins;
pub use layout::{Layout, StackFlow, Unit};
