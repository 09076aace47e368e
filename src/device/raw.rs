//! The device file as written: serde structs that reject unknown fields.
//! Nothing here is checked beyond types; `validate` turns these into `Device`.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::Deserialize;

pub type Vec3 = [f64; 3];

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

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawShape {
    Box {
        center: Vec3,
        size: Vec3,
    },
    Mesh {
        file: String,
        #[serde(default)]
        scale: Option<f64>,
        #[serde(default)]
        translate: Option<Vec3>,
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

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawFlux {
    #[serde(default)]
    pub lm: Option<f64>,
    #[serde(default)]
    pub w: Option<f64>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSpectrum {
    WhiteLed {
        // Parsed as text and checked by the validator, so that a wrong value
        // is named by its full JSON path (serde loses the path inside tagged
        // enums); the schema lists the values of the enum.
        #[schemars(with = "RawWhiteLed")]
        variant: String,
    },
    Blackbody {
        temperature_k: f64,
    },
    Gaussian {
        peak_nm: f64,
        fwhm_nm: f64,
    },
    Monochromatic {
        wavelength_nm: f64,
    },
    /// Two columns (wavelength nm, relative value), one header line.
    Csv {
        file: String,
    },
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawPattern {
    Lambertian,
    CosN {
        n: f64,
    },
    /// Two columns (theta deg, relative intensity), one header line.
    Table {
        file: String,
    },
    /// An IES LM-63 file (Type C): I(C, γ) as measured, C-planes resolved
    /// (symmetric C ranges 0, 0–90, 0–180 filled in by their symmetry).
    Ies {
        file: String,
    },
    /// A EULUMDAT (.ldt) file, any symmetry Isym 0–4: I(C, γ) as for `ies`.
    Ldt {
        file: String,
    },
}

#[derive(Debug, Deserialize, JsonSchema, Clone, Copy)]
#[serde(rename_all = "snake_case")]
pub enum RawRayFormat {
    /// IES TM-25-13.
    Tm25,
    /// Zemax OpticStudio binary source file.
    Zemax,
    /// CSV: x_mm, y_mm, z_mm, kx, ky, kz, flux_w or flux_lm, optional wavelength_nm.
    Text,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawArray {
    pub count: u32,
    pub pitch_mm: f64,
    /// Direction of the row (default: the emitter's width axis).
    #[serde(default)]
    pub axis: Option<Vec3>,
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawSource {
    Led {
        name: String,
        position: Vec3,
        direction: Vec3,
        #[serde(default)]
        up: Option<Vec3>,
        size: [f64; 2],
        pattern: RawPattern,
        spectrum: RawSpectrum,
        flux: RawFlux,
        #[serde(default)]
        array: Option<RawArray>,
        #[serde(default)]
        polarization: Option<RawPolarization>,
    },
    /// A measured source: rays read from a TM-25, Zemax binary or text ray
    /// file, drawn with replacement ∝ their flux.
    RayFile {
        name: String,
        /// The ray file (relative to the device file).
        file: String,
        /// Default: from the extension (.tm25ray, .dat/.ray, .csv/.txt).
        #[serde(default)]
        format: Option<RawRayFormat>,
        /// Where the file's origin sits (mm).
        position: Vec3,
        /// Where the file's +z axis points.
        direction: Vec3,
        /// Where the file's +y axis points (default +z, or +y along ±z).
        #[serde(default)]
        up: Option<Vec3>,
        /// Required when the file carries no spectral data; refused when it does.
        #[serde(default)]
        spectrum: Option<RawSpectrum>,
        /// Default: the file's total (its header's, else the rays' sum).
        #[serde(default)]
        flux: Option<RawFlux>,
        #[serde(default)]
        array: Option<RawArray>,
        #[serde(default)]
        polarization: Option<RawPolarization>,
    },
    Beam {
        name: String,
        position: Vec3,
        direction: Vec3,
        #[serde(default)]
        radius: f64,
        /// Reference for the polarization angle (default +z, or +y along ±z).
        #[serde(default)]
        up: Option<Vec3>,
        spectrum: RawSpectrum,
        flux: RawFlux,
        #[serde(default)]
        polarization: Option<RawPolarization>,
    },
}

/// "unpolarized", "right_circular", "left_circular", {"linear_deg": a} (the
/// direction of E, from the width axis toward `up`), or {"stokes": [I, Q, U, V]}
/// referred to the width axis.
#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(
    untagged,
    expecting = "expected \"unpolarized\", \"right_circular\", \"left_circular\", {\"linear_deg\": angle} or {\"stokes\": [I, Q, U, V]}"
)]
pub enum RawPolarization {
    #[schemars(with = "RawNamedPolarization")]
    Named(String),
    Linear(RawLinear),
    Stokes(RawStokes),
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawLinear {
    pub linear_deg: f64,
}

#[derive(Debug, Deserialize, Clone, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawStokes {
    pub stokes: [f64; 4],
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum RawObserver {
    /// A perspective pinhole camera rendering the device (bidirectional estimators).
    Camera {
        name: String,
        position: Vec3,
        look_at: Vec3,
        #[serde(default)]
        up: Option<Vec3>,
        /// Vertical field of view, degrees.
        fov_deg: f64,
        /// Width and height in pixels.
        resolution: [u32; 2],
        #[serde(default)]
        radius_mm: Option<f64>,
        #[serde(default)]
        queries_per_pixel: Option<u32>,
        /// Progressive radius: R^d_{b+1} = R^d_b (b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (default 0.7; 1 = fixed).
        #[serde(default)]
        progressive_alpha: Option<f64>,
        #[serde(default)]
        #[schemars(with = "Option<RawEstimator>")]
        estimator: Option<String>,
        #[serde(default)]
        surface_depth: Option<u32>,
    },
    /// Luminance of a box face seen from a direction, on a grid of cells
    /// (the bidirectional estimators, docs/method.md §3).
    LuminanceMap {
        name: String,
        /// "<body>.<face>" of a box.
        face: String,
        /// Direction toward the observer (default: the face's outward normal).
        #[serde(default)]
        view: Option<Vec3>,
        /// Cells along the face's first and second axis (see devices/README.md).
        cells: [u32; 2],
        /// Query-sphere radius in mm (default: half the smaller cell pitch).
        #[serde(default)]
        radius_mm: Option<f64>,
        /// Backward rays per cell per batch (default 4).
        #[serde(default)]
        queries_per_cell: Option<u32>,
        /// Progressive radius: R^d_{b+1} = R^d_b (b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (default 0.7; 1 = fixed).
        #[serde(default)]
        progressive_alpha: Option<f64>,
        /// "auto", "point", "beam", "both", "forward" or "column".
        #[serde(default)]
        #[schemars(with = "Option<RawEstimator>")]
        estimator: Option<String>,
        /// Half-angle of the forward-only cross-check cone (default 10°; 0: off).
        #[serde(default)]
        forward_cone_deg: Option<f64>,
        /// Backward bounces off diffuse (Lambertian) surfaces before the surface query (default 0).
        #[serde(default)]
        surface_depth: Option<u32>,
    },
    /// Illuminance and irradiance on a rectangle, from the light arriving
    /// at it (forward rays crossing it: kernel-free).
    IlluminanceMap {
        name: String,
        /// "<body>.<face>" of a box: the light arriving at the face from outside.
        #[serde(default)]
        face: Option<String>,
        /// Or a free rectangle anywhere: the light crossing it toward −normal.
        #[serde(default)]
        rectangle: Option<RawRectangle>,
        /// Cells along the rectangle's first (u) and second axis.
        cells: [u32; 2],
    },
    FarField {
        name: String,
        #[serde(default)]
        axis: Option<Vec3>,
        #[serde(default)]
        phi_zero: Option<Vec3>,
        #[serde(default)]
        theta_step_deg: Option<f64>,
        #[serde(default)]
        phi_step_deg: Option<f64>,
        /// Ideal linear analysers: transmission-axis angles (degrees) in the
        /// plane ⊥ axis, from phi_zero toward axis × phi_zero.
        #[serde(default)]
        analysers_deg: Vec<f64>,
        /// Only light leaving through this box face ("body.+z"): its
        /// luminance against viewing angle in the plane of phi_zero
        /// ("horizontal") and the plane ⊥ it ("vertical"). The axis is then
        /// the face's outward normal.
        #[serde(default)]
        face: Option<String>,
        /// With `face`: only light leaving through a disc of the face, centre
        /// at face fractions `uv` (0..1 along its u, v axes), `radius_mm`
        /// (a luminance meter's spot: viewing angle at one point, e.g. a
        /// VESA point).
        #[serde(default)]
        spot: Option<RawSpot>,
        /// With `face`: also the whole conoscope — luminance and colour in
        /// every far-field bin out to θ = 80°, as a CSV and a polar picture.
        #[serde(default)]
        conoscope: bool,
    },
}

#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawSpot {
    pub uv: [f64; 2],
    pub radius_mm: f64,
}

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

/// The closed choices of the device file, as serde enums: the schema lists
/// their values, and a wrong one is refused by the parser naming the field.
///
/// A free rectangle: centre, size along u and v (mm), the normal of its lit
/// side, and its first axis (default: x, or y where the normal is along x,
/// projected into the plane).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RawRectangle {
    pub center: Vec3,
    pub size: [f64; 2],
    pub normal: Vec3,
    #[serde(default)]
    pub u_axis: Option<Vec3>,
}

/// A luminance map's or camera's estimator (`forward`: face maps only).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawEstimator {
    Auto,
    Point,
    Beam,
    Both,
    Forward,
    Column,
    Ray,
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

/// The phosphor-converted white LED spectra.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawWhiteLed {
    Warm,
    Neutral,
    Cool,
}

/// A world axis (a concentration profile's).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawWorldAxis {
    X,
    Y,
    Z,
}

/// One of a box face's two axes (a coverage table along one of them).
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawFaceAxis {
    U,
    V,
}

/// The polarization states a source can name.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawNamedPolarization {
    Unpolarized,
    RightCircular,
    LeftCircular,
}
