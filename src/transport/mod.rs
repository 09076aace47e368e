//! Transport: the forward pass from the sources and the backward pass from
//! the observers (docs/method.md §3). Batches are the unit of parallel work.

pub mod backward;
pub mod forward;
pub mod kernel;
pub mod polarization;

pub use forward::{Counters, Forward};
