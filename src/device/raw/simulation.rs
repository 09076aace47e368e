//! The simulation block of a device file: rays, seed, batches, absorption, polarization.
//! Nothing here is checked beyond types (device/validate/).

use schemars::JsonSchema;
use serde::Deserialize;

#[derive(Debug, Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSimulation {
    /// An integer; 1e6 style is accepted when it is a whole number.
    #[serde(default, deserialize_with = "whole_number")]
    #[schemars(with = "Option<f64>")]
    pub rays: Option<u64>,
    #[serde(default)]
    pub batches: Option<u32>,
    #[serde(default)]
    pub seed: Option<u64>,
    #[serde(default)]
    pub threads: Option<usize>,
    #[serde(default)]
    pub max_events: Option<u32>,
    /// "survival" (analog) or "weight" (implicit capture + roulette).
    #[serde(default)]
    pub absorption: Option<RawAbsorption>,
    /// "auto" (trace Stokes vectors when the device has a polarizing element
    /// or output), "on", or "off" (scalar: Fresnel averaged).
    #[serde(default)]
    pub polarization: Option<RawPolarizationMode>,
}

/// Accept 1000000 or 1e6 (a whole, non-negative number below 2^53) as u64.
fn whole_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<u64>, D::Error> {
    let v = f64::deserialize(d)?;
    if v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 9.007_199_254_740_992e15 {
        Ok(Some(v as u64))
    } else {
        Err(serde::de::Error::custom(format!(
            "expected a whole number of rays, got {v}"
        )))
    }
}

/// How absorption is traced: survival (Russian roulette on absorption) or weight.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawAbsorption {
    Survival,
    Weight,
}

/// Whether rays carry Stokes vectors: decided by the plan (auto), or forced.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawPolarizationMode {
    Auto,
    On,
    Off,
}
