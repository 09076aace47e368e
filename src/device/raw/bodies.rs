//! Bodies, their face finishes, printed coverage and film stacks as a device file writes them.
//! Nothing here is checked beyond types (device/validate/).

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

use super::geometry::{RawFaceAxis, RawShape};

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub name: String,
    pub shape: RawShape,
    /// Material name (built-in or from `materials`); required unless every
    /// face is opaque.
    #[serde(default)]
    pub material: Option<String>,
    #[serde(default)]
    pub medium: Option<String>,
    /// Finish of every face (default: fresnel).
    #[serde(default)]
    pub finish: Option<RawFinish>,
    /// Per-face finishes of a box: keys "+x", "-x", "+y", "-y", "+z", "-z".
    #[serde(default)]
    pub faces: BTreeMap<String, RawFinish>,
    /// Film stacks over box faces (same keys), each listed from the face
    /// outward; the face keeps its own finish (fresnel) underneath.
    #[serde(default)]
    pub films: BTreeMap<String, Vec<RawFilm>>,
}

/// A fraction: a number, or {"lambda_nm": [...], "values": [...]} (linear
/// between the wavelengths, held outside them).
#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(
    untagged,
    expecting = "expected a fraction: a number, or {\"lambda_nm\": [...], \"values\": [...]}"
)]
pub enum RawFraction {
    Constant(f64),
    Table(RawFractionTable),
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFractionTable {
    pub lambda_nm: Vec<f64>,
    pub values: Vec<f64>,
}

impl RawFilm {
    /// Whether the film is in the stack (`enabled`, default true).
    pub fn enabled(&self) -> bool {
        let e = match self {
            RawFilm::Diffuser { enabled, .. }
            | RawFilm::Measured { enabled, .. }
            | RawFilm::Prism { enabled, .. }
            | RawFilm::ReflectivePolarizer { enabled, .. }
            | RawFilm::AbsorbingPolarizer { enabled, .. } => enabled,
        };
        e.unwrap_or(true)
    }
}

/// One film of a stack. Films are separated by thin gaps of the ambient.
#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawFilm {
    /// A film measured on a scatterometer: its BTDF and (optionally) BRDF as
    /// tables (the `bsdf` finish's CSV layout, θ_out from the normal on the
    /// side the light leaves, Δφ 0 straight through / on the specular side).
    Measured {
        btdf: String,
        #[serde(default)]
        brdf: Option<String>,
        #[serde(default)]
        enabled: Option<bool>,
    },
    /// A diffuser sheet: Henyey–Greenstein scatterers in a layer of its own
    /// index (a material name, default "pc").
    Diffuser {
        thickness_mm: f64,
        sigma_s: f64,
        #[serde(default)]
        sigma_a: Option<f64>,
        g: f64,
        #[serde(default)]
        material: Option<String>,
        /// false: the film is left out (a sweep switches films off and on).
        #[serde(default)]
        enabled: Option<bool>,
    },
    /// A prism film (BEF): straight prisms of apex `apex_deg` at pitch
    /// `pitch_um`, pointing away from the face, grooves along `groove_deg`
    /// (from the face's u axis toward v), on a flat substrate (default
    /// 0.125 mm) of the same material (default "pc"); `apex_radius_um`
    /// rounds each apex into a circular arc tangent to both faces (default
    /// 0: sharp).
    Prism {
        apex_deg: f64,
        pitch_um: f64,
        groove_deg: f64,
        #[serde(default)]
        substrate_mm: Option<f64>,
        #[serde(default)]
        apex_radius_um: Option<f64>,
        #[serde(default)]
        material: Option<String>,
        /// false: the film is left out (a sweep switches films off and on).
        #[serde(default)]
        enabled: Option<bool>,
    },
    /// Transmits the field along `axis_deg` (from the face's u axis toward
    /// v), reflects the one across it (a DBEF). Defaults: r_pass = 1 −
    /// t_pass, t_block = 1 − r_block.
    ReflectivePolarizer {
        axis_deg: f64,
        t_pass: RawFraction,
        r_block: RawFraction,
        #[serde(default)]
        r_pass: Option<RawFraction>,
        #[serde(default)]
        t_block: Option<RawFraction>,
        /// false: the film is left out (a sweep switches films off and on).
        #[serde(default)]
        enabled: Option<bool>,
    },
    /// Transmits the field along `axis_deg`, absorbs the one across it (the
    /// LCD's rear polarizer). Defaults: t_pass 1, t_block 0.
    AbsorbingPolarizer {
        axis_deg: f64,
        #[serde(default)]
        t_pass: Option<RawFraction>,
        #[serde(default)]
        t_block: Option<RawFraction>,
        /// false: the film is left out (a sweep switches films off and on).
        #[serde(default)]
        enabled: Option<bool>,
    },
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawFinish {
    Fresnel,
    /// `reflectance`: a number, or {"lambda_nm": [...], "values": [...]}.
    Mirror {
        reflectance: RawFraction,
    },
    Lambertian {
        reflectance: RawFraction,
    },
    Absorber,
    /// ABg scatter (LightTools/TracePro/Zemax): BSDF = a / (b + |β − β₀|^g)
    /// 1/sr, β the direction projected on the face, β₀ the specular one's;
    /// `specular` more reflected as a mirror (default 0), the rest absorbed.
    Abg {
        a: f64,
        b: f64,
        g: f64,
        #[serde(default)]
        specular: Option<f64>,
    },
    /// A measured isotropic BRDF: a CSV with columns theta_in_deg,
    /// theta_out_deg, dphi_deg (0: the specular side … 180), brdf_per_sr on a
    /// full grid (θ_in from 0, θ_out 0…90, Δφ 0…180).
    Bsdf {
        file: String,
    },
    /// White printed dots on a smooth (fresnel) box face: coverage is the
    /// fraction of the face they cover, a number or a table over the face.
    Dots {
        reflectance: RawFraction,
        coverage: RawCoverage,
    },
}

/// A number (uniform), {"axis": "u" | "v", "values": [...]} (cells along one
/// face axis), or {"cells": [nu, nv], "values": [...]} (first index fastest).
#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(
    untagged,
    expecting = "expected a coverage: a number, {\"axis\": \"u\", \"values\": [...]}, {\"cells\": [nu, nv], \"values\": [...]} or {\"file\": \"dots.csv\"}"
)]
pub enum RawCoverage {
    Uniform(f64),
    Axis(RawCoverageAxis),
    Grid(RawCoverageGrid),
    /// Dots given one by one: a CSV with columns u_mm, v_mm (the centre
    /// from the face's origin along its u, v axes) and diameter_mm (more
    /// columns are ignored: `lightguide dots` writes such a file).
    File(RawCoverageFile),
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCoverageFile {
    pub file: String,
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCoverageAxis {
    /// Checked by the validator (inside a tagged finish serde would lose the path).
    #[schemars(with = "RawFaceAxis")]
    pub axis: String,
    pub values: Vec<f64>,
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawCoverageGrid {
    pub cells: [u32; 2],
    pub values: Vec<f64>,
}
