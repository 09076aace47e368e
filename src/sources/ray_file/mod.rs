//! Measured sources as ray files: the rays a near-field goniophotometer (or
//! a vendor's source model) recorded — start point, direction, flux, and
//! optionally a wavelength or a spectrum — read from an IES TM-25-13 file,
//! a Zemax binary source file or a text table. A run emits by drawing one of
//! the file's rays with replacement, with probability ∝ its flux (alias
//! method), so the rays' positions, directions and colours stay correlated
//! as measured; the emitted ray carries the source's flux / rays drawn.
//!
//! Coordinates: the file's own frame, in mm; a device places it with
//! `position` (the file's origin), `direction` (the file's +z) and `up` (the
//! file's +y), so the file's +x is the emitter frame's width axis s.

pub mod text;
pub mod tm25;
pub mod zemax;

use std::path::Path;

use glam::DVec3;

use crate::sampling::{AliasTable, Rng};
use crate::spectral::spectrum::Tabulated;
use crate::spectral::{KM_LM_PER_W, Spectrum, photopic_v};

/// Largest ray file read (≈ 76 million 28-byte rays).
pub const MAX_RAY_FILE_BYTES: u64 = 2 << 30;

/// The layouts read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayFormat {
    /// IES TM-25-13 (.tm25ray), little-endian binary.
    Tm25,
    /// The Zemax OpticStudio binary source file (.dat, .ray): a 208-byte header
    /// of counts and total flux, then 7 or 8 floats per ray.
    Zemax,
    /// Text (.csv): a header line naming the columns, one ray per line.
    Text,
}

impl RayFormat {
    pub fn name(self) -> &'static str {
        match self {
            RayFormat::Tm25 => "TM-25",
            RayFormat::Zemax => "Zemax binary",
            RayFormat::Text => "text",
        }
    }

    /// The format a file's extension implies, if any.
    pub fn from_extension(path: &Path) -> Option<RayFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "tm25ray" | "tm25" => Some(RayFormat::Tm25),
            "dat" | "ray" => Some(RayFormat::Zemax),
            "csv" | "txt" => Some(RayFormat::Text),
            _ => None,
        }
    }
}

/// What the flux column of a file counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FluxUnit {
    W,
    Lm,
}

impl FluxUnit {
    pub fn name(self) -> &'static str {
        match self {
            FluxUnit::W => "W",
            FluxUnit::Lm => "lm",
        }
    }
}

/// One ray as read: start point (mm) and unit direction in the file's frame,
/// its flux, and its wavelength (nm) or spectral table (0-based) where the
/// file gives one per ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FileRay {
    pub pos: [f32; 3],
    pub dir: [f32; 3],
    pub flux: f32,
    pub lambda_nm: Option<f32>,
    pub table: Option<u32>,
}

/// A spectral table of a file: wavelengths (nm, increasing) and weights.
pub type SpectralTable = (Vec<f64>, Vec<f64>);

/// The spectral data of a file.
#[derive(Clone, Debug, PartialEq)]
pub enum FileSpectrum {
    /// None: the device gives the spectrum.
    None,
    /// Every ray at one wavelength (nm).
    Single(f64),
    /// Each ray's own `lambda_nm`.
    PerRay,
    /// One table for every ray.
    Shared(SpectralTable),
    /// Each ray's `table` indexes these.
    Indexed(Vec<SpectralTable>),
}

/// A file as read, before the device places it.
#[derive(Clone, Debug)]
pub struct RayFileData {
    pub format: RayFormat,
    pub rays: Vec<FileRay>,
    pub flux_unit: FluxUnit,
    /// The source's total flux as the header states it, in `flux_unit`
    /// (None: not stated, or marked unknown).
    pub header_flux: Option<f64>,
    pub spectrum: FileSpectrum,
    /// Columns read but not used (per-ray Stokes vectors, tristimulus values),
    /// said in the run plan.
    pub ignored: Vec<String>,
}

impl RayFileData {
    /// Σ of the rays' fluxes, in `flux_unit`.
    pub fn rays_flux(&self) -> f64 {
        self.rays.iter().map(|r| r.flux as f64).sum()
    }
}

/// A file's bytes (read by the device layer, at most MAX_RAY_FILE_BYTES) in
/// `format`. The message says what is wrong and where (byte offset, ray or
/// line), without the file's name, which the caller adds.
pub fn parse(bytes: &[u8], format: RayFormat) -> Result<RayFileData, String> {
    let data = match format {
        RayFormat::Tm25 => tm25::parse(bytes)?,
        RayFormat::Zemax => zemax::parse(bytes)?,
        RayFormat::Text => text::parse(bytes)?,
    };
    if data.rays.is_empty() {
        return Err("the file holds no rays".into());
    }
    if !(data.rays_flux() > 0.0) {
        return Err("every ray's flux is zero".into());
    }
    Ok(data)
}

/// A ray's start point and direction checked (finite, direction non-zero)
/// and the direction normalized; `what` names the ray in the message.
pub(crate) fn checked_ray(
    pos: [f32; 3],
    dir: [f32; 3],
    what: &dyn Fn() -> String,
) -> Result<([f32; 3], [f32; 3]), String> {
    if pos.iter().chain(&dir).any(|v| !v.is_finite()) {
        return Err(format!(
            "{}: position or direction is not a finite number",
            what()
        ));
    }
    let d = DVec3::new(dir[0] as f64, dir[1] as f64, dir[2] as f64);
    let len = d.length();
    if !(len > 1e-6) {
        return Err(format!(
            "{}: direction ({}, {}, {}) has no length",
            what(),
            dir[0],
            dir[1],
            dir[2]
        ));
    }
    let d = d / len;
    Ok((pos, [d.x as f32, d.y as f32, d.z as f32]))
}

/// A ray's flux checked: finite and ≥ 0.
pub(crate) fn checked_flux(flux: f32, what: &dyn Fn() -> String) -> Result<f32, String> {
    if flux.is_finite() && flux >= 0.0 {
        Ok(flux)
    } else {
        Err(format!(
            "{}: flux {flux} must be a finite number ≥ 0",
            what()
        ))
    }
}

/// The rays of a placed ray-file source, ready to sample.
pub struct RaySet {
    /// Start point (mm) and unit direction in the file's frame.
    rays: Vec<[f32; 6]>,
    /// Per-ray wavelength (nm), or empty.
    lambda: Vec<f32>,
    /// Per-ray index into `tables`, or empty.
    table: Vec<u32>,
    tables: Vec<Spectrum>,
    /// None when every ray has the same flux (then the index is uniform).
    alias: Option<AliasTable>,
    /// Start points' bounding box in the file's frame (mm).
    pub bbox: [[f64; 3]; 2],
    pub format: RayFormat,
    pub file: String,
    pub flux_unit: FluxUnit,
    pub rays_flux: f64,
    pub header_flux: Option<f64>,
    pub ignored: Vec<String>,
    /// Exact luminous efficacy (lm/W) of what is sampled when the file gives
    /// wavelengths per ray: K_m Σ φᵢ V(λᵢ) / Σ φᵢ; None otherwise.
    pub efficacy: Option<f64>,
    pub spectral: &'static str,
}

impl std::fmt::Debug for RaySet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "RaySet({} rays from {} file {})",
            self.rays.len(),
            self.format.name(),
            self.file
        )
    }
}

/// A sampled ray in the file's frame.
pub struct FileSample {
    pub pos: DVec3,
    pub dir: DVec3,
    /// The ray's wavelength (nm) when the file fixes it.
    pub lambda: Option<f64>,
}

impl RaySet {
    /// The set for `data`, and the source's spectrum that follows from the
    /// file (None: the file has none, the device must give it).
    pub fn new(data: RayFileData, file: String) -> Result<(RaySet, Option<Spectrum>), String> {
        let weights: Vec<f64> = data.rays.iter().map(|r| r.flux as f64).collect();
        let rays_flux: f64 = weights.iter().sum();
        let alias = if weights.iter().all(|&w| w == weights[0]) {
            None
        } else {
            Some(AliasTable::new(&weights).ok_or("the rays' fluxes are not a distribution")?)
        };
        let mut bbox = [[f64::INFINITY; 3], [f64::NEG_INFINITY; 3]];
        for r in &data.rays {
            for k in 0..3 {
                bbox[0][k] = bbox[0][k].min(r.pos[k] as f64);
                bbox[1][k] = bbox[1][k].max(r.pos[k] as f64);
            }
        }
        let tabulated = |(l, v): &SpectralTable, which: &str| -> Result<Spectrum, String> {
            Tabulated::new(l.clone(), v.clone())
                .map(Spectrum::Tabulated)
                .map_err(|e| format!("{which}: {e}"))
        };
        let (spectrum, tables, lambda, table, efficacy, spectral) = match &data.spectrum {
            FileSpectrum::None => (
                None,
                vec![],
                vec![],
                vec![],
                None,
                "none (the device's spectrum)",
            ),
            FileSpectrum::Single(l) => (
                Some(Spectrum::Monochromatic(*l)),
                vec![],
                vec![],
                vec![],
                None,
                "one wavelength",
            ),
            FileSpectrum::Shared(t) => (
                Some(tabulated(t, "the spectral table")?),
                vec![],
                vec![],
                vec![],
                None,
                "one table for every ray",
            ),
            FileSpectrum::PerRay => {
                let lambda: Vec<f32> = data
                    .rays
                    .iter()
                    .map(|r| r.lambda_nm.unwrap_or(0.0))
                    .collect();
                let k = KM_LM_PER_W
                    * data
                        .rays
                        .iter()
                        .zip(&lambda)
                        .map(|(r, &l)| r.flux as f64 * photopic_v(l as f64))
                        .sum::<f64>()
                    / rays_flux;
                let s = histogram(
                    data.rays
                        .iter()
                        .zip(&lambda)
                        .map(|(r, &l)| (l as f64, r.flux as f64)),
                );
                (
                    Some(s),
                    vec![],
                    lambda,
                    vec![],
                    Some(k),
                    "a wavelength per ray",
                )
            }
            FileSpectrum::Indexed(ts) => {
                let tables = ts
                    .iter()
                    .enumerate()
                    .map(|(k, t)| tabulated(t, &format!("spectral table {}", k + 1)))
                    .collect::<Result<Vec<_>, _>>()?;
                let table: Vec<u32> = data.rays.iter().map(|r| r.table.unwrap_or(0)).collect();
                // The source's spectrum: the flux-weighted mix of the tables.
                let mut share = vec![0.0; tables.len()];
                for (r, &t) in data.rays.iter().zip(&table) {
                    share[t as usize] += r.flux as f64 / rays_flux;
                }
                let k = tables
                    .iter()
                    .zip(&share)
                    .map(|(t, w)| w * t.luminous_efficacy())
                    .sum::<f64>();
                let mix = mixture(&tables, &share);
                (
                    Some(mix),
                    tables,
                    vec![],
                    table,
                    Some(k),
                    "a spectral table per ray",
                )
            }
        };
        let set = RaySet {
            rays: data
                .rays
                .iter()
                .map(|r| [r.pos[0], r.pos[1], r.pos[2], r.dir[0], r.dir[1], r.dir[2]])
                .collect(),
            lambda,
            table,
            tables,
            alias,
            bbox,
            format: data.format,
            file,
            flux_unit: data.flux_unit,
            rays_flux,
            header_flux: data.header_flux,
            ignored: data.ignored,
            efficacy,
            spectral,
        };
        Ok((set, spectrum))
    }

    pub fn len(&self) -> usize {
        self.rays.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rays.is_empty()
    }

    /// Draw a ray with probability ∝ its flux.
    #[inline]
    pub fn sample(&self, rng: &mut Rng) -> FileSample {
        let i = match &self.alias {
            Some(a) => a.sample(rng),
            None => ((rng.uniform() * self.rays.len() as f64) as usize).min(self.rays.len() - 1),
        };
        let r = &self.rays[i];
        let lambda = if !self.lambda.is_empty() {
            Some(self.lambda[i] as f64)
        } else if !self.table.is_empty() {
            Some(self.tables[self.table[i] as usize].sample(rng.uniform()))
        } else {
            None
        };
        FileSample {
            pos: DVec3::new(r[0] as f64, r[1] as f64, r[2] as f64),
            // Renormalized in f64: the stored f32 unit vector is 1 ± 1e-7.
            dir: DVec3::new(r[3] as f64, r[4] as f64, r[5] as f64).normalize(),
            lambda,
        }
    }
}

/// The spectrum of per-ray wavelengths: their flux-weighted histogram in
/// 1 nm bins (for the wavelength range, the spectral nodes and the reports;
/// the tracer uses each ray's own wavelength).
fn histogram(rays: impl Iterator<Item = (f64, f64)>) -> Spectrum {
    let pairs: Vec<(f64, f64)> = rays.collect();
    let lo = pairs.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = pairs.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    if hi - lo < 1e-9 {
        return Spectrum::Monochromatic(lo);
    }
    let (a, b) = (lo.floor(), hi.floor() + 1.0);
    let n = (b - a) as usize;
    let mut v = vec![0.0; n];
    for (l, w) in pairs {
        v[((l - a) as usize).min(n - 1)] += w;
    }
    let centres: Vec<f64> = (0..n).map(|k| a + k as f64 + 0.5).collect();
    match Tabulated::new(centres, v) {
        Ok(t) if n >= 2 => Spectrum::Tabulated(t),
        _ => Spectrum::Monochromatic(0.5 * (lo + hi)),
    }
}

/// Σ wₖ Sₖ/∫Sₖ on a 1 nm grid over the tables' span.
fn mixture(tables: &[Spectrum], share: &[f64]) -> Spectrum {
    let lo = tables
        .iter()
        .map(|t| t.range().0)
        .fold(f64::INFINITY, f64::min);
    let hi = tables
        .iter()
        .map(|t| t.range().1)
        .fold(f64::NEG_INFINITY, f64::max);
    let n = ((hi - lo).ceil() as usize).max(1) + 1;
    let grid: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let v: Vec<f64> = grid
        .iter()
        .map(|&l| {
            tables
                .iter()
                .zip(share)
                .map(|(t, w)| match t {
                    Spectrum::Tabulated(t) => w * t.eval(l) / t.integral(),
                    Spectrum::Monochromatic(_) => 0.0,
                })
                .sum()
        })
        .collect();
    match Tabulated::new(grid, v) {
        Ok(t) => Spectrum::Tabulated(t),
        Err(_) => tables[0].clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(flux: f32, lambda: Option<f32>) -> FileRay {
        FileRay {
            pos: [0.0, 0.0, 0.0],
            dir: [0.0, 0.0, 1.0],
            flux,
            lambda_nm: lambda,
            table: None,
        }
    }

    #[test]
    fn per_ray_wavelengths_give_the_exact_efficacy() {
        let data = RayFileData {
            format: RayFormat::Text,
            rays: vec![
                ray(1.0, Some(450.0)),
                ray(3.0, Some(555.0)),
                ray(0.0, Some(700.0)),
            ],
            flux_unit: FluxUnit::W,
            header_flux: None,
            spectrum: FileSpectrum::PerRay,
            ignored: vec![],
        };
        let (set, spectrum) = RaySet::new(data, "t.csv".into()).unwrap();
        let want = KM_LM_PER_W * (photopic_v(450.0) + 3.0 * photopic_v(555.0)) / 4.0;
        assert!((set.efficacy.unwrap() - want).abs() < 1e-9 * want);
        let (lo, hi) = spectrum.unwrap().range();
        assert!(lo <= 450.0 && hi >= 700.0);
        // The zero-flux ray is never drawn; the others 1 : 3.
        let mut rng = Rng::stream(1, 2, 3);
        let mut n = [0u32; 3];
        for _ in 0..40_000 {
            let s = set.sample(&mut rng);
            let l = s.lambda.unwrap();
            n[if l < 500.0 {
                0
            } else if l < 600.0 {
                1
            } else {
                2
            }] += 1;
        }
        assert_eq!(n[2], 0);
        let f = n[1] as f64 / 40_000.0;
        assert!(
            (f - 0.75).abs() < 4.0 * (0.75f64 * 0.25 / 40_000.0).sqrt(),
            "{f}"
        );
    }

    #[test]
    fn extensions_name_formats() {
        assert_eq!(
            RayFormat::from_extension(Path::new("a/LED.TM25RAY")),
            Some(RayFormat::Tm25)
        );
        assert_eq!(
            RayFormat::from_extension(Path::new("rays.dat")),
            Some(RayFormat::Zemax)
        );
        assert_eq!(
            RayFormat::from_extension(Path::new("rays.csv")),
            Some(RayFormat::Text)
        );
        assert_eq!(RayFormat::from_extension(Path::new("rays.bin")), None);
    }
}
