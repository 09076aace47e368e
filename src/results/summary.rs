//! summary.json as types: the stable, documented layout scripts read
//! (README.md, "summary.json"), written by the run and read back by the HTML
//! report and the optimizer. Every tallied quantity is an `Estimate`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::illuminance::IlluminanceSummary;
use super::maps::{CameraSummary, MapSummary};
use crate::stats::nan_if_null;
use crate::tally::Estimate;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub device: String,
    pub description: Option<String>,
    pub lightguide_version: String,
    pub rays: u64,
    pub batches: u32,
    pub seed: u64,
    pub threads: usize,
    pub wall_s: f64,
    /// "rays", "time" or "target error …".
    pub stop_reason: String,
    pub warnings: Vec<String>,
    /// Rates over what this process traced (0 for a merge, the missing
    /// batches for a resumed run).
    pub rays_traced: u64,
    pub rays_per_s: f64,
    pub segments_per_s: f64,
    pub backward_pass_thread_s: f64,
    /// The run plan, key by key as it was printed (plan::Plan).
    pub plan: Value,
    pub sources: Vec<SourceSummary>,
    pub flux: Flux,
    pub emitting_face: Option<String>,
    pub efficiency: Option<Estimate>,
    pub efficiency_lm: Option<Estimate>,
    pub counters: CounterSummary,
    pub far_field: Vec<FarFieldSummary>,
    pub geometry: Geometry,
    pub luminance_maps: Vec<MapSummary>,
    pub cameras: Vec<CameraSummary>,
    /// Illuminance maps (absent where a device has none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub illuminance_maps: Vec<IlluminanceSummary>,
    /// Film stacks (absent where a device has none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub film_stacks: Vec<super::films::StackSummary>,
    pub colour: ColourSummary,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourceSummary {
    pub name: String,
    pub copies: usize,
    pub flux_w: f64,
    pub flux_lm: f64,
    pub luminous_efficacy_lm_per_w: f64,
    /// A measured source's ray file: its path, format and ray count.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ray_file: Option<String>,
}

/// Per face (and "lost": no face), per body.
pub type ByName = BTreeMap<String, Estimate>;

/// Where the flux went, in W and in lm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flux {
    pub emitted_w: Estimate,
    pub escaped_w: ByName,
    pub absorbed_w: ByName,
    pub absorbed_volume_w: ByName,
    pub absorbed_surface_w: ByName,
    pub truncated_w: Estimate,
    pub roulette_w: Estimate,
    pub balance_relative_residual_w: f64,
    pub emitted_lm: Estimate,
    pub escaped_lm: ByName,
    pub absorbed_lm: ByName,
    pub absorbed_volume_lm: ByName,
    pub absorbed_surface_lm: ByName,
    pub truncated_lm: Estimate,
    pub roulette_lm: Estimate,
    pub balance_relative_residual_lm: f64,
}

/// The flux terms of one unit.
pub struct FluxTerms {
    pub emitted: Estimate,
    pub escaped: ByName,
    pub absorbed: ByName,
    pub absorbed_volume: ByName,
    pub absorbed_surface: ByName,
    pub truncated: Estimate,
    pub roulette: Estimate,
    pub balance_relative_residual: f64,
}

impl Flux {
    pub fn new(w: FluxTerms, lm: FluxTerms) -> Flux {
        Flux {
            emitted_w: w.emitted,
            escaped_w: w.escaped,
            absorbed_w: w.absorbed,
            absorbed_volume_w: w.absorbed_volume,
            absorbed_surface_w: w.absorbed_surface,
            truncated_w: w.truncated,
            roulette_w: w.roulette,
            balance_relative_residual_w: w.balance_relative_residual,
            emitted_lm: lm.emitted,
            escaped_lm: lm.escaped,
            absorbed_lm: lm.absorbed,
            absorbed_volume_lm: lm.absorbed_volume,
            absorbed_surface_lm: lm.absorbed_surface,
            truncated_lm: lm.truncated,
            roulette_lm: lm.roulette,
            balance_relative_residual_lm: lm.balance_relative_residual,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CounterSummary {
    pub segments: u64,
    pub truncated_rays: u64,
    pub leaked_rays: u64,
    /// Query deposits of the forward rays and backward paths started: with
    /// the segments, the run's work as the pilot's cost model counts it
    /// (run/pilot.rs).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub deposits: u64,
    #[serde(default, skip_serializing_if = "is_zero")]
    pub backward_paths: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FarFieldSummary {
    pub name: String,
    /// Its goniometric CSV (IES, LDT and PNG share the stem) and colour CSV.
    pub file: String,
    pub colour_file: String,
    pub axis: [f64; 3],
    pub phi_zero: [f64; 3],
    pub theta_step_deg: f64,
    pub phi_step_deg: f64,
    pub flux_w: f64,
    pub flux_lm: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub flux_w_std_err: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub flux_lm_std_err: f64,
    pub analysers: Vec<AnalyserSummary>,
    /// A far field of one face: its luminance against viewing angle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viewing_angle: Option<super::viewing::ViewingAngle>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AnalyserSummary {
    pub transmission_axis_deg: f64,
    pub transmission_axis: [f64; 3],
    pub passed_fraction: Estimate,
    pub passed_w: f64,
}

/// Bodies' bounding boxes and the emitters (mm): enough for the report's sketch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    pub bodies: Vec<BodyBox>,
    pub sources: Vec<SourcePlacement>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyBox {
    pub name: String,
    /// "box" or "mesh".
    pub shape: String,
    pub min_mm: [f64; 3],
    pub max_mm: [f64; 3],
    pub material: Option<String>,
    pub medium: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SourcePlacement {
    pub name: String,
    pub centers_mm: Vec<[f64; 3]>,
    pub direction: [f64; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColourSummary {
    pub emitted: Colour,
    pub emitting_face: Option<Colour>,
}

/// Chromaticity (batch mean ± SE) and CCT/Duv of the mean XYZ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Colour {
    pub x: Estimate,
    pub y: Estimate,
    pub cct_k: Option<f64>,
    pub duv: Option<f64>,
}

impl Summary {
    /// summary.json's text: keys in sorted order (as serde_json's maps
    /// write them), two-space indents, a final newline.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        let v = serde_json::to_value(self)?;
        Ok(serde_json::to_string_pretty(&v)? + "\n")
    }

    /// Read a summary.json, with the reason if it is not one of ours.
    pub fn from_json(bytes: &[u8]) -> Result<Summary, serde_json::Error> {
        serde_json::from_slice(bytes)
    }
}

/// Serde: counters a run did not use are left out of summary.json.
fn is_zero(x: &u64) -> bool {
    *x == 0
}
