//! Raw → Device: every check names the JSON path of the culprit. Files the
//! device references (OBJ meshes, CSV spectra and patterns) are read here.
//! One file per section of the device file; this one parses, holds the
//! shared checks and assembles the sections.

mod bodies;
mod films;
mod media;
mod observers;
mod simulation;
mod sources;

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use glam::DVec3;

use crate::device::{
    CameraDef, EstimatorChoice, IlluminanceMapDef, LuminanceMapDef, PolarizationMode,
};

use super::raw::*;
use super::{
    AbsorptionMode, BodyDef, Device, DeviceError, FaceRef, FarFieldDef, Shape, Simulation,
    materials,
};
use crate::geometry::{AaBox, BoxFace, Frame};
use crate::media::particles::{ParticleIndex, Particles, SizeDistribution};
use crate::media::{Coefficient, MediumDef, MediumOptics, ParticleSpec, Phase};
use crate::optics::film::Fraction;
use crate::optics::{Finish, IndexModel, Reflectance};
use crate::sampling::AngularTable;
use crate::sources::{Emitter, Pattern, Source};
use crate::spectral::spectrum::Tabulated;
use crate::spectral::{Spectrum, WhiteLed};
use num_complex::Complex64 as C;

/// Most triangles a mesh may have (a guard against files that declare billions).
/// Most rows a CSV table may have.
const MAX_CSV_ROWS: usize = 1_000_000;
/// What a device's finishes index: spectral reflectance tables and ABg models.
#[derive(Default)]
struct Tables {
    reflectances: Vec<Vec<(f64, f64)>>,
    scatter: Vec<crate::optics::scatter::Scatter>,
}

/// The CSV dialect of every referenced table: a header row, fields trimmed,
/// '#' lines skipped.
fn csv_reader(bytes: &[u8]) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes)
}
/// Largest radiant flux of one source, W (a gigawatt: far beyond any
/// luminaire, small enough that squared tallies stay finite).
const MAX_SOURCE_W: f64 = 1e9;
/// Largest scattering or absorption coefficient, 1/mm (a 1 nm mean free path).
const MAX_COEFFICIENT: f64 = 1e6;
/// Largest query radius, mm (10 km).
const MAX_RADIUS_MM: f64 = 1e7;
/// Vacuum wavelengths (nm) a spectrum or a tabulated coefficient may use:
/// where the materials' dispersion formulas and the CIE tables are defined.
const WAVELENGTH_NM: std::ops::RangeInclusive<f64> = 200.0..=3000.0;

/// Parse JSON into the raw structs; errors carry the JSON path and position.
/// A UTF-8 byte-order mark is accepted (editors on Windows write one); a
/// document that is not one JSON object, or anything after it, is refused.
pub fn parse(text: &str, file: &str) -> Result<RawDevice, DeviceError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let at = |offset: usize| {
        let before = &text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before
            .rfind('\n')
            .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
            + 1;
        format!("line {line} column {column}")
    };
    let first = text.len() - text.trim_start().len();
    match text[first..].chars().next() {
        Some('{') => {}
        found => {
            return Err(DeviceError {
                file: file.to_string(),
                location: at(first),
                message: match found {
                    None => "the file is empty; a device is one JSON object { … }".into(),
                    Some(c) => format!(
                        "a device is one JSON object {{ … }}; the document starts with {c:?}"
                    ),
                },
            });
        }
    }
    let de = &mut serde_json::Deserializer::from_str(text);
    let raw: RawDevice = serde_path_to_error::deserialize(&mut *de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let msg = inner.to_string();
        // serde_json appends " at line L column C"; show the position first.
        let msg = match msg.rfind(" at line ") {
            Some(i) => msg[..i].to_string(),
            None => msg,
        };
        let location = if path.is_empty() || path == "." {
            format!("line {} column {}", inner.line(), inner.column())
        } else {
            format!("{path} (line {} column {})", inner.line(), inner.column())
        };
        DeviceError {
            file: file.to_string(),
            location,
            message: msg,
        }
    })?;
    // serde stops at the object's closing brace: whatever follows is a mistake
    // (a stray `}` from an edit, two documents pasted together).
    if let Err(e) = de.end() {
        return Err(DeviceError {
            file: file.to_string(),
            location: format!("line {} column {}", e.line(), e.column()),
            message: "characters after the end of the device's JSON object".into(),
        });
    }
    Ok(raw)
}

pub struct Ctx {
    pub file: String,
    pub dir: PathBuf,
}

type R<T> = Result<T, DeviceError>;

fn names(keys: impl IntoIterator<Item = impl AsRef<str>>) -> String {
    let v: Vec<String> = keys.into_iter().map(|k| k.as_ref().to_string()).collect();
    if v.is_empty() {
        "(none)".into()
    } else {
        v.join(", ")
    }
}

impl Ctx {
    fn err<T>(&self, path: impl Into<String>, message: impl Into<String>) -> R<T> {
        Err(DeviceError {
            file: self.file.clone(),
            location: path.into(),
            message: message.into(),
        })
    }

    fn finite(&self, path: &str, v: f64) -> R<f64> {
        if v.is_finite() {
            Ok(v)
        } else {
            self.err(path, "must be a finite number")
        }
    }

    fn positive(&self, path: &str, v: f64) -> R<f64> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            self.err(path, format!("must be positive, got {v}"))
        }
    }

    fn radius(&self, path: &str, v: f64) -> R<f64> {
        let v = self.positive(path, v)?;
        if v > MAX_RADIUS_MM {
            return self.err(path, format!("must be ≤ {MAX_RADIUS_MM:e} mm, got {v:e}"));
        }
        Ok(v)
    }

    fn non_negative(&self, path: &str, v: f64) -> R<f64> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            self.err(path, format!("must be ≥ 0, got {v}"))
        }
    }

    fn vec3(&self, path: &str, v: Vec3) -> R<DVec3> {
        for (i, c) in v.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *c)?;
        }
        Ok(DVec3::from_array(v))
    }

    fn unit(&self, path: &str, v: Vec3) -> R<DVec3> {
        let d = self.vec3(path, v)?;
        let l = d.length();
        if !(l > 0.0) || !l.is_finite() {
            return self.err(path, "must be a non-zero direction");
        }
        Ok(d / l)
    }

    /// A finish's reflectance: a number in [0, 1], or a table of them over
    /// increasing wavelengths, kept in `tables` (the scene's spectral
    /// reflectances, indexed by `Reflectance::table`).
    fn reflectance(&self, path: &str, r: &RawFraction, tables: &mut Tables) -> R<Reflectance> {
        match self.fraction(path, r)? {
            Fraction::Constant(v) => Ok(Reflectance::constant(v)),
            Fraction::Tabulated(t) => {
                if tables.reflectances.len() >= crate::optics::NO_TABLE as usize {
                    return self.err(path, "too many tabulated reflectances in one device");
                }
                let value = crate::spectral::table::interpolate(&t, crate::spectral::LAMBDA_REF);
                tables.reflectances.push(t);
                Ok(Reflectance {
                    value,
                    table: (tables.reflectances.len() - 1) as u16,
                })
            }
        }
    }

    /// A closed choice written as text, read into its serde enum (the
    /// parser's own message, "unknown variant …, expected one of …", at `path`).
    fn choice<T: serde::de::DeserializeOwned>(&self, path: &str, value: &str) -> R<T> {
        T::deserialize(serde_json::Value::String(value.to_string()))
            .or_else(|e| self.err(path, e.to_string()))
    }

    fn resolve_file(&self, file: &str) -> PathBuf {
        let p = Path::new(file);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.dir.join(p)
        }
    }

    /// A two-column numeric CSV with one header line; errors name file and line.
    /// A referenced CSV file's name as shown in messages and its bytes
    /// (size-capped), or the error naming `path` and the file.
    fn csv_bytes(&self, path: &str, file: &str) -> R<(String, Vec<u8>)> {
        let full = self.resolve_file(file);
        let shown = full.display().to_string();
        let bytes = super::files::read_capped(&full, super::files::MAX_TABLE_BYTES)
            .or_else(|e| self.err(path, format!("{shown}: {e}")))?;
        Ok((shown, bytes))
    }

    /// Where each of `names` is in a CSV's header line, or the error naming
    /// the one missing and what the file has.
    fn columns(
        &self,
        path: &str,
        shown: &str,
        head: &csv::StringRecord,
        names: &[&str],
    ) -> R<Vec<usize>> {
        names
            .iter()
            .map(|name| match head.iter().position(|h| h == *name) {
                Some(k) => Ok(k),
                None => self.err(
                    path,
                    format!(
                        "{shown}: no column {name:?} (needs {}; found {})",
                        names.join(", "),
                        head.iter().collect::<Vec<_>>().join(", ")
                    ),
                ),
            })
            .collect()
    }

    /// A CSV whose header names its columns: for each data line, its line
    /// number and the values of `names` in that order, each a finite
    /// number; errors name the file, the line and the column.
    fn named_csv(
        &self,
        path: &str,
        file: &str,
        names: &[&str],
    ) -> R<(String, Vec<(u64, Vec<f64>)>)> {
        let (shown, bytes) = self.csv_bytes(path, file)?;
        let mut rd = csv_reader(&bytes);
        let head = rd
            .headers()
            .or_else(|e| self.err(path, format!("{shown}: {e}")))?
            .clone();
        let cols = self.columns(path, &shown, &head, names)?;
        let mut rows = Vec::new();
        for rec in rd.records() {
            let rec = rec.or_else(|e| self.err(path, format!("{shown}: {e}")))?;
            let line = rec.position().map_or(0, |p| p.line());
            let mut row = Vec::with_capacity(names.len());
            for (k, &c) in cols.iter().enumerate() {
                match rec.get(c).map(str::parse::<f64>) {
                    Some(Ok(x)) if x.is_finite() => row.push(x),
                    _ => {
                        return self.err(
                            path,
                            format!(
                                "{shown} line {line}: {} is not a finite number: {:?}",
                                names[k],
                                rec.get(c).unwrap_or("")
                            ),
                        );
                    }
                }
            }
            rows.push((line, row));
            if rows.len() > MAX_CSV_ROWS {
                return self.err(path, format!("{shown}: more than {MAX_CSV_ROWS} rows"));
            }
        }
        Ok((shown, rows))
    }

    fn csv2(&self, path: &str, file: &str) -> R<Vec<(f64, f64)>> {
        let (shown, bytes) = self.csv_bytes(path, file)?;
        let mut rd = csv_reader(&bytes);
        let mut rows = Vec::new();
        for (i, rec) in rd.records().enumerate() {
            let line = i + 2;
            let rec = rec.or_else(|e| self.err(path, format!("{shown} line {line}: {e}")))?;
            if rec.len() < 2 {
                return self.err(
                    path,
                    format!(
                        "{shown} line {line}: expected two columns, found {}",
                        rec.len()
                    ),
                );
            }
            let num = |k: usize| -> R<f64> {
                match rec[k].parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => self.err(
                        path,
                        format!(
                            "{shown} line {line}: column {} is not a finite number: {:?}",
                            k + 1,
                            &rec[k]
                        ),
                    ),
                }
            };
            rows.push((num(0)?, num(1)?));
            if rows.len() > MAX_CSV_ROWS {
                return self.err(path, format!("{shown}: more than {MAX_CSV_ROWS} rows"));
            }
        }
        if rows.len() < 2 {
            return self.err(
                path,
                format!("{shown}: needs at least 2 data rows, found {}", rows.len()),
            );
        }
        Ok(rows)
    }

    pub fn device(&self, raw: RawDevice) -> R<Device> {
        if raw.name.trim().is_empty() || raw.name.contains(['/', '\\']) || raw.name.starts_with('.')
        {
            return self.err("name", "must be a non-empty name without '/' or '\\' and not starting with '.' (it names the report folder)");
        }
        let user_materials = self.user_materials(&raw.materials)?;
        let material = |path: &str, name: &str| self.material_named(&user_materials, path, name);
        let ambient_name = raw.ambient.clone().unwrap_or_else(|| "air".into());
        let ambient = material("ambient", &ambient_name)?;

        // Media are resolved after the sources (Mie tables need their wavelengths).
        let medium_names: Vec<String> = raw.media.keys().cloned().collect();

        let (bodies, patterns, tables) = self.bodies(&raw.bodies, &material, &medium_names)?;

        // Emitting face.
        let emitting_face = match &raw.emitting_face {
            None => None,
            Some(s) => Some(self.face_ref("emitting_face", s, &bodies)?),
        };

        let sources = self.sources(&raw.sources)?;

        let observers::Observers {
            far_fields,
            luminance_maps,
            cameras,
            illuminance_maps,
        } = self.observers(&raw.observers, &bodies, emitting_face)?;

        let media = self.media(&raw, &sources, &material, &medium_names)?;

        let simulation = self.simulation(&raw.simulation)?;
        Ok(Device {
            name: raw.name,
            description: raw.description,
            ambient_name,
            ambient,
            media,
            bodies,
            sources,
            far_fields,
            luminance_maps,
            cameras,
            illuminance_maps,
            emitting_face,
            simulation,
            patterns,
            reflectances: tables.reflectances,
            scatter: tables.scatter,
        })
    }
}
