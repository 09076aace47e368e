//! Sources, their flux, spectrum, pattern, ray files and polarization as a device file writes them.
//! Nothing here is checked beyond types (device/validate/).

use schemars::JsonSchema;
use serde::Deserialize;

use super::geometry::Vec3;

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

/// The phosphor-converted white LED spectra.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawWhiteLed {
    Warm,
    Neutral,
    Cool,
}

/// The polarization states a source can name.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawNamedPolarization {
    Unpolarized,
    RightCircular,
    LeftCircular,
}
