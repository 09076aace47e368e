//! optimize.json as a type: what `lightguide optimize` designed and how the
//! uniformity of the device as given, the start and the result compare;
//! written by the optimizer, read back by its design report.

use serde::{Deserialize, Serialize};

use super::uniformity::Uniformity;
use crate::tally::Estimate;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimizeSummary {
    pub device: String,
    pub design: DesignRecord,
    /// The `--set` changes made before optimizing, PATH=VALUE.
    pub set: Vec<String>,
    pub design_cells: [usize; 2],
    pub iterations: usize,
    pub best_iteration: usize,
    pub selection: String,
    pub gain: f64,
    pub queries_per_cell: u32,
    pub rays_per_iteration: u64,
    pub final_rays: u64,
    pub threads: usize,
    pub wall_s: f64,
    pub before: Uniformity,
    pub start: Option<Uniformity>,
    pub after: Uniformity,
    pub efficiency_before: Estimate,
    pub efficiency_start: Option<Estimate>,
    pub efficiency_after: Estimate,
    pub raised_9_point_over_given: bool,
    pub raised_9_point_over_start: Option<bool>,
}

/// What was designed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DesignRecord {
    Dots {
        face: String,
        reflectance: f64,
        start_coverage: f64,
    },
    ConcentrationProfile {
        medium: String,
        /// "x", "y" or "z".
        axis: String,
    },
}

impl OptimizeSummary {
    /// optimize.json's text (sorted keys, as serde_json's maps write them).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(&serde_json::to_value(self)?)
    }
}
