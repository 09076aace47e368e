//! Transport: the forward pass from the sources (this issue), the backward
//! pass from observers (issue 4). Batches are the unit of parallel work.

pub mod backward;
pub mod forward;
pub mod kernel;
pub mod polarization;

pub use forward::{Counters, Forward};
