//! Materials, media, particles and phase functions as a device file writes them.
//! Nothing here is checked beyond types (device/validate/).

use schemars::JsonSchema;
use serde::Deserialize;

use super::geometry::RawWorldAxis;

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawMaterial {
    Constant {
        n: f64,
    },
    Cauchy {
        a: f64,
        b_um2: f64,
        #[serde(default)]
        c_um4: f64,
    },
    Sellmeier {
        b: Vec<f64>,
        c_um2: Vec<f64>,
    },
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(
    untagged,
    expecting = "expected a number (1/mm) or a table {\"lambda_nm\": [...], \"per_mm\": [...]}"
)]
pub enum RawCoefficient {
    Constant(f64),
    Table(RawCoefficientTable),
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCoefficientTable {
    pub lambda_nm: Vec<f64>,
    pub per_mm: Vec<f64>,
}

/// Either coefficients and a phase function, or `particles` (then the
/// scattering and the phase matrix come from Mie theory and `sigma_a` is the
/// host's own absorption, added).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMedium {
    #[serde(default)]
    pub sigma_s: Option<RawCoefficient>,
    #[serde(default)]
    pub sigma_a: Option<RawCoefficient>,
    #[serde(default)]
    pub phase: Option<RawPhase>,
    #[serde(default)]
    pub particles: Option<RawParticles>,
    /// Concentration along an axis: σ_s and σ_a times `values` over equal
    /// cells from `from_mm` to `to_mm` (held at the end values outside).
    #[serde(default)]
    pub profile: Option<RawProfile>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawProfile {
    pub axis: RawWorldAxis,
    pub from_mm: f64,
    pub to_mm: f64,
    pub values: Vec<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawParticles {
    /// Particle refractive index: a number, a material name, {"n", "k"}, or {"material", "k"}.
    pub index: RawParticleIndex,
    #[serde(default)]
    pub radius_um: Option<f64>,
    #[serde(default)]
    pub lognormal: Option<RawLogNormal>,
    pub volume_fraction: f64,
    /// Host material name (must be the material of the bodies using the medium).
    pub host: String,
    /// Wavelength node spacing of the Mie tables (default 10 nm).
    #[serde(default)]
    pub lambda_step_nm: Option<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawLogNormal {
    pub median_um: f64,
    /// Standard deviation of ln r.
    pub sigma: f64,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(
    untagged,
    expecting = "expected a particle index: a number, a material name, {\"n\": 1.59, \"k\": 0}, or {\"material\": \"polystyrene\", \"k\": 0}"
)]
pub enum RawParticleIndex {
    Real(f64),
    Name(String),
    Complex(RawComplexIndex),
    Material(RawMaterialIndex),
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawComplexIndex {
    pub n: f64,
    #[serde(default)]
    pub k: f64,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawMaterialIndex {
    pub material: String,
    #[serde(default)]
    pub k: f64,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawPhase {
    Isotropic,
    #[serde(rename = "hg")]
    HenyeyGreenstein {
        g: f64,
    },
    /// p(θ) at the given angles (degrees, 0..180), any normalization.
    Tabulated {
        theta_deg: Vec<f64>,
        p: Vec<f64>,
    },
    /// 3/(16π)(1 + cos²θ), with the Rayleigh phase matrix.
    Rayleigh,
}
