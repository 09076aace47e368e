//! The device file's top level: everything it holds, by name.
//! Nothing here is checked beyond types (device/validate/).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

use super::bodies::RawBody;
use super::media::{RawMaterial, RawMedium};
use super::observers::RawObserver;
use super::simulation::RawSimulation;
use super::sources::RawSource;

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "lightguide device file")]
pub struct RawDevice {
    /// The JSON Schema this file follows (editors use it; ignored by lightguide).
    #[serde(default, rename = "$schema")]
    pub schema: Option<String>,
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    /// Material name of the surroundings (default "air").
    #[serde(default)]
    pub ambient: Option<String>,
    #[serde(default)]
    pub materials: BTreeMap<String, RawMaterial>,
    #[serde(default)]
    pub media: BTreeMap<String, RawMedium>,
    pub bodies: Vec<RawBody>,
    pub sources: Vec<RawSource>,
    #[serde(default)]
    pub observers: Vec<RawObserver>,
    /// "<body>.<face>" (or "<body>" for a mesh): the face whose out-coupled
    /// flux defines the efficiency and the default far-field axis.
    #[serde(default)]
    pub emitting_face: Option<String>,
    #[serde(default)]
    pub simulation: RawSimulation,
}
