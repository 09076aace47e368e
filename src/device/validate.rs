//! Raw → Device: every check names the JSON path of the culprit. Files the
//! device references (OBJ meshes, CSV spectra and patterns) are read here.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec3;

use crate::device::{CameraDef, EstimatorChoice, LuminanceMapDef, PolarizationMode};

use super::raw::*;
use super::{
    AbsorptionMode, BodyDef, Device, DeviceError, FaceRef, FarFieldDef, Shape, Simulation,
    materials,
};
use crate::geometry::{AaBox, BoxFace, Frame, Mesh};
use crate::media::medium::ParticleMedium;
use crate::media::particles::{ParticleIndex, Particles, SizeDistribution};
use crate::media::{Coefficient, Medium, Phase};
use crate::optics::{Finish, IndexModel};
use crate::sampling::AngularTable;
use crate::sources::{Emitter, Pattern, Source};
use crate::spectral::spectrum::Tabulated;
use crate::spectral::{Spectrum, WhiteLed};
use num_complex::Complex64 as C;

/// Most triangles a mesh may have (a guard against files that declare billions).
const MAX_TRIANGLES: usize = 20_000_000;
/// Most rows a CSV table may have.
const MAX_CSV_ROWS: usize = 1_000_000;
/// Largest radiant flux of one source, W (a gigawatt: far beyond any
/// luminaire, small enough that squared tallies stay finite).
const MAX_SOURCE_W: f64 = 1e9;
/// Largest scattering or absorption coefficient, 1/mm (a 1 nm mean free path).
const MAX_COEFFICIENT: f64 = 1e6;
/// Largest query radius, mm (10 km).
const MAX_RADIUS_MM: f64 = 1e7;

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

    fn reflectance(&self, path: &str, r: f64) -> R<f64> {
        if r.is_finite() && (0.0..=1.0).contains(&r) {
            Ok(r)
        } else {
            self.err(path, format!("reflectance must be in [0, 1], got {r}"))
        }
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
    fn csv2(&self, path: &str, file: &str) -> R<Vec<(f64, f64)>> {
        let full = self.resolve_file(file);
        let shown = full.display().to_string();
        let bytes = super::files::read_capped(&full, super::files::MAX_TABLE_BYTES)
            .or_else(|e| self.err(path, format!("{shown}: {e}")))?;
        let mut rd = csv::ReaderBuilder::new()
            .has_headers(true)
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(bytes.as_slice());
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
        // Materials.
        let mut user_materials = BTreeMap::new();
        for (name, m) in &raw.materials {
            let path = format!("materials.{name}");
            if materials::builtin(name).is_some() {
                return self.err(
                    path,
                    format!("shadows the built-in material {name:?}; choose another name"),
                );
            }
            user_materials.insert(name.clone(), self.material(&path, m)?);
        }
        let material = |path: &str, name: &str| -> R<IndexModel> {
            if let Some(m) = user_materials.get(name) {
                return Ok(m.clone());
            }
            match materials::builtin(name) {
                Some(m) => Ok(m),
                None => self.err(
                    path,
                    format!(
                        "no material named {name:?}; known: {}",
                        names(
                            materials::BUILTIN_NAMES
                                .iter()
                                .map(|s| s.to_string())
                                .chain(user_materials.keys().cloned())
                        )
                    ),
                ),
            }
        };
        let ambient_name = raw.ambient.clone().unwrap_or_else(|| "air".into());
        let ambient = material("ambient", &ambient_name)?;

        // Media are resolved after the sources (Mie tables need their wavelengths).
        let medium_names: Vec<String> = raw.media.keys().cloned().collect();

        // Bodies.
        if raw.bodies.is_empty() {
            return self.err("bodies", "a device needs at least one body");
        }
        let mut seen = HashSet::new();
        let mut bodies = Vec::new();
        let mut patterns: Vec<crate::optics::CoveragePattern> = Vec::new();
        for (i, b) in raw.bodies.iter().enumerate() {
            let path = format!("bodies[{i}]");
            if b.name.is_empty() || b.name.contains('.') {
                return self.err(
                    format!("{path}.name"),
                    "must be non-empty and contain no '.'",
                );
            }
            if !seen.insert(b.name.clone()) {
                return self.err(
                    format!("{path}.name"),
                    format!("duplicate body name {:?}", b.name),
                );
            }
            let shape = self.shape(&format!("{path}.shape"), &b.shape)?;
            let n_faces = match shape {
                Shape::Box(_) => 6,
                Shape::Mesh { .. } => 1,
            };
            let base = match &b.finish {
                Some(RawFinish::Dots { .. }) => {
                    return self.err(
                        format!("{path}.finish"),
                        "printed dots go on one box face: put them in `faces`, e.g. faces.-z",
                    );
                }
                Some(f) => self.finish(&format!("{path}.finish"), f)?,
                None => Finish::Fresnel,
            };
            let mut finishes = vec![base; n_faces];
            if !b.faces.is_empty() && n_faces == 1 {
                return self.err(
                    format!("{path}.faces"),
                    "per-face finishes apply to boxes only; use `finish` for a mesh",
                );
            }
            for (key, f) in &b.faces {
                let fpath = format!("{path}.faces.{key}");
                let Some(face) = BoxFace::from_name(key) else {
                    return self.err(
                        fpath,
                        format!("unknown face {key:?}; valid: {}", names(BoxFace::NAMES)),
                    );
                };
                finishes[face as usize] = match (f, &shape) {
                    (
                        RawFinish::Dots {
                            reflectance,
                            coverage,
                        },
                        Shape::Box(bx),
                    ) => {
                        let (origin, u, v) = bx.face_frame(face as usize);
                        let (cells, values) =
                            self.coverage(&format!("{fpath}.coverage"), coverage)?;
                        patterns.push(crate::optics::CoveragePattern {
                            origin,
                            u,
                            v,
                            cells,
                            values,
                        });
                        Finish::Dots {
                            reflectance: self
                                .reflectance(&format!("{fpath}.reflectance"), *reflectance)?,
                            pattern: (patterns.len() - 1) as u32,
                        }
                    }
                    _ => self.finish(&fpath, f)?,
                };
            }
            let transmissive = finishes.iter().any(|f| !f.is_opaque());
            let index = match (&b.material, transmissive) {
                (Some(m), _) => Some(material(&format!("{path}.material"), m)?),
                (None, false) => None,
                (None, true) => {
                    return self.err(
                        format!("{path}.material"),
                        "required: the body has a fresnel (transmissive) face",
                    );
                }
            };
            let medium = match &b.medium {
                None => None,
                Some(m) => {
                    let Some(k) = medium_names.iter().position(|x| x == m) else {
                        return self.err(
                            format!("{path}.medium"),
                            format!("no medium named {m:?}; known: {}", names(&medium_names)),
                        );
                    };
                    if !transmissive && b.material.is_none() {
                        return self.err(
                            format!("{path}.medium"),
                            "an opaque body (no fresnel face) holds a medium only as an enclosure (a room): give it a material for its interior, and put the sources or cameras inside",
                        );
                    }
                    Some(k)
                }
            };
            bodies.push(BodyDef {
                name: b.name.clone(),
                shape,
                index,
                material: b.material.clone(),
                medium,
                finishes,
            });
        }

        // Emitting face.
        let emitting_face = match &raw.emitting_face {
            None => None,
            Some(s) => Some(self.face_ref("emitting_face", s, &bodies)?),
        };

        // Sources.
        if raw.sources.is_empty() {
            return self.err("sources", "a device needs at least one source");
        }
        let mut seen = HashSet::new();
        let mut sources = Vec::new();
        for (i, s) in raw.sources.iter().enumerate() {
            let src = self.source(&format!("sources[{i}]"), s)?;
            if !seen.insert(src.name.clone()) {
                return self.err(
                    format!("sources[{i}].name"),
                    format!("duplicate source name {:?}", src.name),
                );
            }
            sources.push(src);
        }

        // Observers.
        let default_axis = emitting_face
            .and_then(|f| match bodies[f.body].shape {
                Shape::Box(_) => Some(BoxFace::ALL[f.local].normal()),
                Shape::Mesh { .. } => None,
            })
            .unwrap_or(DVec3::Z);
        let mut seen = HashSet::new();
        let mut far_fields = Vec::new();
        let mut luminance_maps = Vec::new();
        let mut cameras = Vec::new();
        for (i, o) in raw.observers.iter().enumerate() {
            let path = format!("observers[{i}]");
            match o {
                RawObserver::Camera {
                    name,
                    position,
                    look_at,
                    up,
                    fov_deg,
                    resolution,
                    radius_mm,
                    queries_per_pixel,
                    estimator,
                    surface_depth,
                    progressive_alpha,
                } => {
                    let progressive_alpha =
                        self.alpha(&format!("{path}.progressive_alpha"), *progressive_alpha)?;
                    self.unique_observer(&mut seen, &path, name)?;
                    let position = self.vec3(&format!("{path}.position"), *position)?;
                    let target = self.vec3(&format!("{path}.look_at"), *look_at)?;
                    let dist = (target - position).length();
                    if !(dist > 0.0) {
                        return self.err(format!("{path}.look_at"), "must differ from position");
                    }
                    let forward = (target - position) / dist;
                    let up = match up {
                        Some(u) => self.unit(&format!("{path}.up"), *u)?,
                        None => {
                            if forward.z.abs() < 0.9 {
                                DVec3::Z
                            } else {
                                DVec3::Y
                            }
                        }
                    };
                    let right = forward.cross(up);
                    if right.length() < 1e-6 {
                        return self.err(
                            format!("{path}.up"),
                            "must not be parallel to the viewing direction",
                        );
                    }
                    let right = right.normalize();
                    let up = right.cross(forward);
                    if !(fov_deg.is_finite() && *fov_deg > 0.1 && *fov_deg < 170.0) {
                        return self
                            .err(format!("{path}.fov_deg"), "must lie in (0.1, 170) degrees");
                    }
                    let res = [resolution[0] as usize, resolution[1] as usize];
                    if res[0] == 0 || res[1] == 0 || res[0] * res[1] > 4_000_000 {
                        return self.err(format!("{path}.resolution"), "need 1..4e6 pixels in all");
                    }
                    let tan_half_fov = (0.5 * fov_deg.to_radians()).tan();
                    // Default radius: two pixel footprints at the look-at distance.
                    let radius_mm = match radius_mm {
                        Some(r) => self.radius(&format!("{path}.radius_mm"), *r)?,
                        None => 2.0 * 2.0 * dist * tan_half_fov / res[1] as f64,
                    };
                    let queries_per_pixel =
                        self.queries(&format!("{path}.queries_per_pixel"), *queries_per_pixel, 1)?;
                    let estimator = self.estimator_choice(
                        &format!("{path}.estimator"),
                        estimator.as_deref(),
                        false,
                    )?;
                    let surface_depth =
                        self.surface_depth(&format!("{path}.surface_depth"), *surface_depth)?;
                    cameras.push(CameraDef {
                        name: name.clone(),
                        position,
                        forward,
                        right,
                        up,
                        tan_half_fov,
                        resolution: res,
                        radius_mm,
                        queries_per_pixel,
                        estimator,
                        surface_depth,
                        progressive_alpha,
                    });
                }
                RawObserver::LuminanceMap {
                    name,
                    face,
                    view,
                    cells,
                    radius_mm,
                    queries_per_cell,
                    estimator,
                    forward_cone_deg,
                    surface_depth,
                    progressive_alpha,
                } => {
                    let progressive_alpha =
                        self.alpha(&format!("{path}.progressive_alpha"), *progressive_alpha)?;
                    self.unique_observer(&mut seen, &path, name)?;
                    let f = self.face_ref(&format!("{path}.face"), face, &bodies)?;
                    let Shape::Box(bx) = &bodies[f.body].shape else {
                        return self.err(format!("{path}.face"), "luminance maps are of box faces");
                    };
                    let normal = BoxFace::ALL[f.local].normal();
                    let (origin, u, v) = bx.face_frame(f.local);
                    let view = match view {
                        Some(w) => self.unit(&format!("{path}.view"), *w)?,
                        None => normal,
                    };
                    if view.dot(normal) < 0.05 {
                        return self.err(
                            format!("{path}.view"),
                            "must look at the face from outside, less than ~87° from its normal",
                        );
                    }
                    let cells_u = [cells[0] as usize, cells[1] as usize];
                    if cells_u[0] == 0 || cells_u[1] == 0 || cells_u[0] * cells_u[1] > 4_000_000 {
                        return self.err(format!("{path}.cells"), "need 1..4e6 cells in all");
                    }
                    let pitch =
                        (u.length() / cells_u[0] as f64).min(v.length() / cells_u[1] as f64);
                    let radius_mm = match radius_mm {
                        Some(r) => self.radius(&format!("{path}.radius_mm"), *r)?,
                        None => 0.5 * pitch,
                    };
                    let queries_per_cell =
                        self.queries(&format!("{path}.queries_per_cell"), *queries_per_cell, 4)?;
                    let estimator = self.estimator_choice(
                        &format!("{path}.estimator"),
                        estimator.as_deref(),
                        true,
                    )?;
                    let forward_cone_deg = forward_cone_deg.unwrap_or(10.0);
                    if !(forward_cone_deg.is_finite() && (0.0..=60.0).contains(&forward_cone_deg)) {
                        return self.err(
                            format!("{path}.forward_cone_deg"),
                            "must lie in 0..60 degrees",
                        );
                    }
                    if estimator == EstimatorChoice::Forward && forward_cone_deg == 0.0 {
                        return self.err(
                            format!("{path}.forward_cone_deg"),
                            "must be > 0 with estimator \"forward\" (the cone is the estimate)",
                        );
                    }
                    let surface_depth =
                        self.surface_depth(&format!("{path}.surface_depth"), *surface_depth)?;
                    luminance_maps.push(LuminanceMapDef {
                        name: name.clone(),
                        face: f,
                        origin,
                        u,
                        v,
                        normal,
                        view,
                        cells: cells_u,
                        radius_mm,
                        queries_per_cell,
                        estimator,
                        forward_cone_deg,
                        surface_depth,
                        progressive_alpha,
                    });
                }
                RawObserver::FarField {
                    name,
                    axis,
                    phi_zero,
                    theta_step_deg,
                    phi_step_deg,
                    analysers_deg,
                } => {
                    self.unique_observer(&mut seen, &path, name)?;
                    let axis = match axis {
                        Some(a) => self.unit(&format!("{path}.axis"), *a)?,
                        None => default_axis,
                    };
                    let phi_zero = match phi_zero {
                        Some(p) => {
                            let p = self.unit(&format!("{path}.phi_zero"), *p)?;
                            let q = p - p.dot(axis) * axis;
                            if q.length() < 1e-6 {
                                return self.err(
                                    format!("{path}.phi_zero"),
                                    "must not be parallel to the axis",
                                );
                            }
                            q.normalize()
                        }
                        None => {
                            let r = if axis.x.abs() < 0.9 {
                                DVec3::X
                            } else {
                                DVec3::Y
                            };
                            (r - r.dot(axis) * axis).normalize()
                        }
                    };
                    let step = |p: &str, v: Option<f64>, default: f64, span: f64| -> R<f64> {
                        let v = v.unwrap_or(default);
                        let k = span / v;
                        if !(v.is_finite() && (0.5..=90.0).contains(&v))
                            || (k - k.round()).abs() > 1e-9
                        {
                            return self.err(
                                p,
                                format!("must be within 0.5..90 and divide {span} evenly, got {v}"),
                            );
                        }
                        Ok(v)
                    };
                    let theta_step_deg = step(
                        &format!("{path}.theta_step_deg"),
                        *theta_step_deg,
                        5.0,
                        180.0,
                    )?;
                    let phi_step_deg =
                        step(&format!("{path}.phi_step_deg"), *phi_step_deg, 15.0, 360.0)?;
                    let mut analysers = Vec::new();
                    for (k, &a) in analysers_deg.iter().enumerate() {
                        let a = self.finite(&format!("{path}.analysers_deg[{k}]"), a)?;
                        let r = a.to_radians();
                        analysers.push((a, r.cos() * phi_zero + r.sin() * axis.cross(phi_zero)));
                    }
                    if analysers.len() > 16 {
                        return self.err(format!("{path}.analysers_deg"), "at most 16 analysers");
                    }
                    far_fields.push(FarFieldDef {
                        name: name.clone(),
                        axis,
                        phi_zero,
                        theta_step_deg,
                        phi_step_deg,
                        analysers,
                    });
                }
            }
        }

        // Media, on the wavelength range the sources emit.
        let (mut l_min, mut l_max) = (f64::INFINITY, f64::NEG_INFINITY);
        for src in &sources {
            let (a, b) = src.spectrum.range();
            l_min = l_min.min(a);
            l_max = l_max.max(b);
        }
        let mut media = Vec::new();
        for (k, (name, m)) in raw.media.iter().enumerate() {
            let path = format!("media.{name}");
            let mut medium = self.medium(&path, name, m, (l_min, l_max), &material)?;
            if let Some(p) = &m.profile {
                medium.profile = Some(self.profile(&format!("{path}.profile"), p)?);
            }
            // A particle medium is defined in its host: bodies must agree.
            if let Some(pm) = &medium.particles {
                for (i, b) in raw.bodies.iter().enumerate() {
                    if b.medium.as_deref() == Some(name.as_str())
                        && b.material.as_deref() != Some(pm.host_name.as_str())
                    {
                        return self.err(
                            format!("bodies[{i}].material"),
                            format!(
                                "medium {name:?} is made of particles in {:?}, but this body's material is {:?}",
                                pm.host_name,
                                b.material.as_deref().unwrap_or("(none)")
                            ),
                        );
                    }
                }
            }
            debug_assert_eq!(medium_names[k], *name);
            media.push(medium);
        }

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
            emitting_face,
            simulation,
            patterns,
        })
    }

    /// Observer names are unique and non-empty (they name output files).
    fn unique_observer(&self, seen: &mut HashSet<String>, path: &str, name: &str) -> R<()> {
        if name.is_empty() || !seen.insert(name.to_string()) {
            return self.err(
                format!("{path}.name"),
                format!("observer names must be unique and non-empty: {name:?}"),
            );
        }
        Ok(())
    }

    fn alpha(&self, path: &str, a: Option<f64>) -> R<f64> {
        let a = a.unwrap_or(0.7);
        if !(a.is_finite() && a > 0.0 && a <= 1.0) {
            return self.err(
                path,
                format!("must lie in (0, 1] (1: fixed radius), got {a}"),
            );
        }
        Ok(a)
    }

    /// Backward rays per cell or pixel per batch: 1..10000 (default `default`).
    fn queries(&self, path: &str, q: Option<u32>, default: u32) -> R<u32> {
        let q = q.unwrap_or(default);
        if !(1..=10_000).contains(&q) {
            return self.err(path, "must lie in 1..10000");
        }
        Ok(q)
    }

    /// Diffuse bounces a backward ray follows before its surface query: ≤ 16.
    fn surface_depth(&self, path: &str, d: Option<u32>) -> R<u32> {
        let d = d.unwrap_or(0);
        if d > 16 {
            return self.err(path, "must be ≤ 16");
        }
        Ok(d)
    }

    /// `forward` (the forward-only cone estimate alone) exists for face maps only.
    fn estimator_choice(
        &self,
        path: &str,
        e: Option<&str>,
        allow_forward: bool,
    ) -> R<EstimatorChoice> {
        let valid = if allow_forward {
            "auto, point, beam, both, forward"
        } else {
            "auto, point, beam, both"
        };
        Ok(match e {
            None | Some("auto") => EstimatorChoice::Auto,
            Some("point") => EstimatorChoice::Point,
            Some("beam") => EstimatorChoice::Beam,
            Some("both") => EstimatorChoice::Both,
            Some("forward") if allow_forward => EstimatorChoice::Forward,
            Some(o) => {
                return self.err(path, format!("unknown estimator {o:?}; valid: {valid}"));
            }
        })
    }

    fn face_ref(&self, path: &str, s: &str, bodies: &[BodyDef]) -> R<FaceRef> {
        let (body, face) = match s.split_once('.') {
            Some((b, f)) => (b, Some(f)),
            None => (s, None),
        };
        let Some(bi) = bodies.iter().position(|b| b.name == body) else {
            return self.err(
                path,
                format!(
                    "no body named {body:?}; known: {}",
                    names(bodies.iter().map(|b| b.name.as_str()))
                ),
            );
        };
        match (&bodies[bi].shape, face) {
            (Shape::Box(_), Some(f)) => match BoxFace::from_name(f) {
                Some(face) => Ok(FaceRef {
                    body: bi,
                    local: face as usize,
                }),
                None => self.err(
                    path,
                    format!("unknown face {f:?}; valid: {}", names(BoxFace::NAMES)),
                ),
            },
            (Shape::Box(_), None) => self.err(
                path,
                format!("name a face of box {body:?}, e.g. \"{body}.+z\""),
            ),
            (Shape::Mesh { .. }, None) => Ok(FaceRef { body: bi, local: 0 }),
            (Shape::Mesh { .. }, Some(_)) => {
                self.err(path, format!("{body:?} is a mesh: name it without a face"))
            }
        }
    }

    fn material(&self, path: &str, m: &RawMaterial) -> R<IndexModel> {
        let model = match m {
            RawMaterial::Constant { n } => {
                IndexModel::Constant(self.finite(&format!("{path}.n"), *n)?)
            }
            RawMaterial::Cauchy { a, b_um2, c_um4 } => IndexModel::Cauchy {
                a: self.finite(&format!("{path}.a"), *a)?,
                b: self.finite(&format!("{path}.b_um2"), *b_um2)?,
                c: self.finite(&format!("{path}.c_um4"), *c_um4)?,
            },
            RawMaterial::Sellmeier { b, c_um2 } => {
                if b.is_empty() || b.len() != c_um2.len() {
                    return self.err(path, "b and c_um2 need the same, non-zero number of terms");
                }
                for (i, v) in b.iter().enumerate() {
                    self.finite(&format!("{path}.b[{i}]"), *v)?;
                }
                for (i, v) in c_um2.iter().enumerate() {
                    self.finite(&format!("{path}.c_um2[{i}]"), *v)?;
                }
                IndexModel::Sellmeier {
                    b: b.clone(),
                    c: c_um2.clone(),
                }
            }
        };
        // The index must be physical over the whole visible range.
        for k in 0..=40 {
            let l = 380.0 + 10.0 * k as f64;
            let n = model.n(l);
            if !(n.is_finite() && (1.0..=10.0).contains(&n)) {
                return self.err(
                    path,
                    format!(
                        "refractive index must lie in [1, 10] over 380–780 nm; n({l} nm) = {n}"
                    ),
                );
            }
        }
        Ok(model)
    }

    fn coefficient_value(&self, path: &str, v: f64) -> R<f64> {
        let v = self.non_negative(path, v)?;
        if v > MAX_COEFFICIENT {
            return self.err(
                path,
                format!("must be ≤ {MAX_COEFFICIENT:e} /mm, got {v:e}"),
            );
        }
        Ok(v)
    }

    fn coefficient(&self, path: &str, c: &RawCoefficient) -> R<Coefficient> {
        match c {
            RawCoefficient::Constant(v) => {
                Ok(Coefficient::Constant(self.coefficient_value(path, *v)?))
            }
            RawCoefficient::Table(t) => {
                if t.lambda_nm.len() < 2 || t.lambda_nm.len() != t.per_mm.len() {
                    return self.err(
                        path,
                        "lambda_nm and per_mm need the same length, at least 2",
                    );
                }
                let mut rows = Vec::new();
                for (i, (&l, &v)) in t.lambda_nm.iter().zip(&t.per_mm).enumerate() {
                    self.positive(&format!("{path}.lambda_nm[{i}]"), l)?;
                    if !(200.0..=3000.0).contains(&l) {
                        return self.err(
                            format!("{path}.lambda_nm[{i}]"),
                            format!(
                                "{l} nm lies outside 200..3000 nm, where the materials are defined"
                            ),
                        );
                    }
                    self.coefficient_value(&format!("{path}.per_mm[{i}]"), v)?;
                    if i > 0 && l <= t.lambda_nm[i - 1] {
                        return self.err(
                            format!("{path}.lambda_nm[{i}]"),
                            "wavelengths must be strictly increasing",
                        );
                    }
                    rows.push((l, v));
                }
                Ok(Coefficient::Tabulated(rows))
            }
        }
    }

    fn medium(
        &self,
        path: &str,
        name: &str,
        m: &RawMedium,
        lambda_range: (f64, f64),
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Medium> {
        let sigma_a = match &m.sigma_a {
            Some(c) => self.coefficient(&format!("{path}.sigma_a"), c)?,
            None => Coefficient::Constant(0.0),
        };
        if let Some(p) = &m.particles {
            for (field, present) in [
                ("sigma_s", m.sigma_s.is_some()),
                ("phase", m.phase.is_some()),
            ] {
                if present {
                    return self.err(
                        format!("{path}.{field}"),
                        "not allowed with `particles`: scattering and the phase matrix come from Mie theory (sigma_a, if given, is the host's absorption)",
                    );
                }
            }
            return self.particle_medium(
                &format!("{path}.particles"),
                name,
                p,
                sigma_a,
                lambda_range,
                material,
            );
        }
        let (Some(raw_s), Some(raw_phase)) = (&m.sigma_s, &m.phase) else {
            return self.err(path, "give sigma_s and phase, or particles");
        };
        let sigma_s = self.coefficient(&format!("{path}.sigma_s"), raw_s)?;
        let ppath = format!("{path}.phase");
        let phase = match raw_phase {
            RawPhase::Isotropic => Phase::Isotropic,
            RawPhase::Rayleigh => Phase::Rayleigh,
            RawPhase::HenyeyGreenstein { g } => {
                if !(g.is_finite() && *g > -1.0 && *g < 1.0) {
                    return self.err(
                        format!("{ppath}.g"),
                        format!("must lie in (−1, 1), got {g}"),
                    );
                }
                Phase::HenyeyGreenstein { g: *g }
            }
            RawPhase::Tabulated { theta_deg, p } => {
                Phase::Tabulated(self.angular_table(&ppath, theta_deg, p)?)
            }
        };
        Ok(Medium {
            profile: None,
            name: name.to_string(),
            sigma_s,
            sigma_a,
            phase,
            particles: None,
        })
    }

    fn particle_medium(
        &self,
        path: &str,
        name: &str,
        p: &RawParticles,
        host_sigma_a: Coefficient,
        (l_min, l_max): (f64, f64),
        material: &dyn Fn(&str, &str) -> R<IndexModel>,
    ) -> R<Medium> {
        let ipath = format!("{path}.index");
        let index = match &p.index {
            RawParticleIndex::Real(n) => {
                ParticleIndex::Constant(C::new(self.positive(&ipath, *n)?, 0.0))
            }
            RawParticleIndex::Name(s) => ParticleIndex::Material {
                model: material(&ipath, s)?,
                k: 0.0,
            },
            RawParticleIndex::Complex(c) => {
                let n = self.positive(&format!("{ipath}.n"), c.n)?;
                let k = self.non_negative(&format!("{ipath}.k"), c.k)?;
                ParticleIndex::Constant(C::new(n, k))
            }
            RawParticleIndex::Material(mi) => {
                let model = material(&format!("{ipath}.material"), &mi.material)?;
                ParticleIndex::Material {
                    model,
                    k: self.non_negative(&format!("{ipath}.k"), mi.k)?,
                }
            }
        };
        let size = match (p.radius_um, &p.lognormal) {
            (Some(r), None) => {
                let r = self.positive(&format!("{path}.radius_um"), r)?;
                if r > 10_000.0 {
                    return self.err(format!("{path}.radius_um"), "must be ≤ 10000 µm");
                }
                SizeDistribution::Single { radius_um: r }
            }
            (None, Some(ln)) => {
                let median_um =
                    self.positive(&format!("{path}.lognormal.median_um"), ln.median_um)?;
                let sigma = self.positive(&format!("{path}.lognormal.sigma"), ln.sigma)?;
                if sigma > 1.5 || median_um * (4.0 * sigma).exp() > 10_000.0 {
                    return self.err(
                        format!("{path}.lognormal"),
                        "sigma must be ≤ 1.5 and the largest radius (median·e^{4σ}) ≤ 10000 µm",
                    );
                }
                SizeDistribution::LogNormal { median_um, sigma }
            }
            _ => return self.err(path, "give exactly one of radius_um or lognormal"),
        };
        let fv = p.volume_fraction;
        if !(fv.is_finite() && fv > 0.0 && fv < 0.74) {
            return self.err(
                format!("{path}.volume_fraction"),
                format!("must lie in (0, 0.74) (0.74: closest packing of spheres), got {fv}"),
            );
        }
        let host = material(&format!("{path}.host"), &p.host)?;
        let step = match p.lambda_step_nm {
            Some(s) => {
                let s = self.positive(&format!("{path}.lambda_step_nm"), s)?;
                if !(0.1..=100.0).contains(&s) {
                    return self.err(format!("{path}.lambda_step_nm"), "must lie in 0.1..100 nm");
                }
                s
            }
            None => 10.0,
        };
        let lambdas: Vec<f64> = if l_min == l_max {
            vec![l_min]
        } else {
            let a = (l_min / step).floor() * step;
            let n = ((l_max - a) / step).ceil() as usize;
            (0..=n).map(|i| a + step * i as f64).collect()
        };
        // Everything Mie gives is proportional to the number density, so the
        // tables are computed once per process at unit volume fraction and
        // scaled (sweeps over the concentration reuse them), cached or not.
        let unit = Particles {
            index,
            size,
            volume_fraction: 1.0,
            host,
        };
        let key = format!(
            "{:?}|{:?}|{:?}|{lambdas:?}",
            unit.index, unit.size, unit.host
        );
        let cached = mie_cache().lock().ok().and_then(|c| c.get(&key).cloned());
        let (unit_nodes, table) = match cached {
            Some(t) => t,
            None => {
                // Midpoint checks refine the nodes where σ or g is not linear enough.
                let lambdas = if lambdas.len() > 1 {
                    unit.refine_nodes(&lambdas, 2e-4)
                } else {
                    lambdas
                };
                let Some(t) = unit.tabulate(&lambdas) else {
                    return self.err(path, "these particles do not scatter (zero Mie scattering)");
                };
                if let Ok(mut c) = mie_cache().lock() {
                    c.insert(key, t.clone());
                }
                t
            }
        };
        let nodes: Vec<_> = unit_nodes
            .into_iter()
            .map(|mut o| {
                o.sigma_s *= fv;
                o.sigma_a *= fv;
                o.number_density *= fv;
                o
            })
            .collect();
        let particles = Particles {
            volume_fraction: fv,
            ..unit
        };
        let sigma_s =
            Coefficient::Tabulated(nodes.iter().map(|o| (o.lambda_nm, o.sigma_s)).collect());
        let sigma_a = Coefficient::Tabulated(
            nodes
                .iter()
                .map(|o| (o.lambda_nm, o.sigma_a + host_sigma_a.at(o.lambda_nm)))
                .collect(),
        );
        Ok(Medium {
            profile: None,
            name: name.to_string(),
            sigma_s,
            sigma_a,
            phase: Phase::Mie(table),
            particles: Some(ParticleMedium {
                particles,
                host_name: p.host.clone(),
                host_sigma_a,
                nodes,
            }),
        })
    }

    /// A measured C-γ table as an LED pattern: a table I(γ) when every
    /// C-plane is the same (rotational symmetry), else I(C, γ) resolved.
    fn c_gamma_pattern(&self, path: &str, phot: &crate::sources::cgamma::Photometry) -> R<Pattern> {
        let rows = &phot.cd;
        if rows.iter().all(|r| r == &rows[0]) {
            return Ok(Pattern::Table(self.angular_table(
                path,
                &phot.gamma_deg,
                &phot.mean_over_c(),
            )?));
        }
        // Every value finite and ≥ 0; the γ grid checked as a table's (with the
        // C-summed values, so that a dark C-plane is allowed); C increasing.
        for (k, row) in rows.iter().enumerate() {
            if let Some(v) = row.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return self.err(
                    path,
                    format!("C = {}°: intensity {v} must be ≥ 0", phot.c_deg[k]),
                );
            }
        }
        let summed: Vec<f64> = (0..phot.gamma_deg.len())
            .map(|j| rows.iter().map(|r| r.get(j).copied().unwrap_or(0.0)).sum())
            .collect();
        self.angular_table(path, &phot.gamma_deg, &summed)?;
        if rows.iter().any(|r| r.len() != phot.gamma_deg.len()) {
            return self.err(path, "every C-plane needs one value per γ angle");
        }
        if phot.c_deg.windows(2).any(|w| w[1] <= w[0]) {
            return self.err(path, "C angles must be strictly increasing");
        }
        match crate::sources::pattern::CGammaPattern::new(
            &phot.gamma_deg,
            &phot.c_deg,
            rows.clone(),
        ) {
            Some(p) => Ok(Pattern::CGamma(Box::new(p))),
            None => self.err(path, "the table has no positive values"),
        }
    }

    fn angular_table(&self, path: &str, theta_deg: &[f64], value: &[f64]) -> R<AngularTable> {
        if theta_deg.len() < 2 || theta_deg.len() != value.len() {
            return self.err(path, "angles and values need the same length, at least 2");
        }
        for (i, (&t, &v)) in theta_deg.iter().zip(value).enumerate() {
            if !(t.is_finite() && (0.0..=180.0).contains(&t)) {
                return self.err(
                    path,
                    format!("angle {} must lie in [0, 180] degrees, got {t}", i + 1),
                );
            }
            if i > 0 && t <= theta_deg[i - 1] {
                return self.err(
                    path,
                    format!("angles must be strictly increasing (entry {})", i + 1),
                );
            }
            if !(v.is_finite() && v >= 0.0) {
                return self.err(path, format!("value {} must be ≥ 0, got {v}", i + 1));
            }
        }
        let th = theta_deg.iter().map(|t| t.to_radians()).collect();
        match AngularTable::new(th, value.to_vec()) {
            Some(t) => Ok(t),
            None => self.err(path, "the table has no positive values"),
        }
    }

    fn shape(&self, path: &str, s: &RawShape) -> R<Shape> {
        match s {
            RawShape::Box { center, size } => {
                let c = self.vec3(&format!("{path}.center"), *center)?;
                for (i, v) in size.iter().enumerate() {
                    self.positive(&format!("{path}.size[{i}]"), *v)?;
                }
                Ok(Shape::Box(AaBox::from_center_size(
                    c,
                    DVec3::from_array(*size),
                )))
            }
            RawShape::Mesh {
                file,
                scale,
                translate,
            } => {
                let scale = match scale {
                    Some(s) => self.positive(&format!("{path}.scale"), *s)?,
                    None => 1.0,
                };
                let translate = match translate {
                    Some(t) => self.vec3(&format!("{path}.translate"), *t)?,
                    None => DVec3::ZERO,
                };
                let full = self.resolve_file(file);
                let shown = full.display().to_string();
                let fpath = format!("{path}.file");
                // The same file (path and bytes) placed the same way was read
                // and its BVH built before in this process (sweep points,
                // optimizer iterations): reuse it. The bytes are read once
                // (capped), hashed, and parsed from memory on a miss.
                let bytes = super::files::read_capped(&full, super::files::MAX_MESH_BYTES)
                    .or_else(|e| self.err(&fpath, format!("{shown}: {e}")))?;
                let key = format!(
                    "{}|{}|{:016x}|{scale:e}|{:e},{:e},{:e}",
                    full.display(),
                    bytes.len(),
                    crate::hash::fnv1a(&bytes, crate::hash::FNV_OFFSET),
                    translate.x,
                    translate.y,
                    translate.z
                );
                if let Some(mesh) = mesh_cache().lock().ok().and_then(|c| c.get(&key).cloned()) {
                    return Ok(Shape::Mesh {
                        mesh,
                        file: file.clone(),
                    });
                }
                let opts = tobj::LoadOptions {
                    triangulate: true,
                    single_index: false,
                    ..Default::default()
                };
                // Materials are not used: the loader refuses any mtllib.
                let (models, _) = tobj::load_obj_buf(&mut bytes.as_slice(), &opts, |_| {
                    Err(tobj::LoadError::OpenFileFailed)
                })
                .or_else(|e| self.err(&fpath, format!("{shown}: not a readable OBJ file: {e}")))?;
                let mut tris = Vec::new();
                for m in &models {
                    let p = &m.mesh.positions;
                    let idx = &m.mesh.indices;
                    if idx.len() / 3 + tris.len() > MAX_TRIANGLES {
                        return self.err(
                            &fpath,
                            format!("{shown}: more than {MAX_TRIANGLES} triangles"),
                        );
                    }
                    let vert = |k: u32| -> R<DVec3> {
                        let k = k as usize * 3;
                        if k + 2 >= p.len() {
                            return self
                                .err(&fpath, format!("{shown}: face references a missing vertex"));
                        }
                        let v = DVec3::new(p[k] as f64, p[k + 1] as f64, p[k + 2] as f64);
                        if !v.is_finite() {
                            return self.err(&fpath, format!("{shown}: vertex is not finite"));
                        }
                        Ok(v * scale + translate)
                    };
                    for f in idx.chunks_exact(3) {
                        tris.push([vert(f[0])?, vert(f[1])?, vert(f[2])?]);
                    }
                }
                if tris.is_empty() {
                    return self.err(fpath, format!("{shown}: contains no faces"));
                }
                match Mesh::new(tris) {
                    Some(mesh) => {
                        // A body is a closed solid: an open or non-manifold
                        // surface has no inside, and rays leak through it.
                        let edges = mesh.edge_check();
                        if edges.open + edges.non_manifold > 0 {
                            let at = edges.example.unwrap_or_default();
                            return self.err(
                                fpath,
                                format!(
                                    "{shown}: not a closed surface: {} edges belong to one triangle only and {} to more than two (first near ({:.4}, {:.4}, {:.4}) mm); every edge must be shared by exactly two triangles",
                                    edges.open, edges.non_manifold, at.x, at.y, at.z
                                ),
                            );
                        }
                        let mesh = Arc::new(mesh);
                        if let Ok(mut c) = mesh_cache().lock() {
                            if c.len() >= MESH_CACHE_ENTRIES {
                                c.clear();
                            }
                            c.insert(key, mesh.clone());
                        }
                        Ok(Shape::Mesh {
                            mesh,
                            file: file.clone(),
                        })
                    }
                    None => self.err(fpath, format!("{shown}: every triangle has zero area")),
                }
            }
        }
    }

    fn finish(&self, path: &str, f: &RawFinish) -> R<Finish> {
        Ok(match f {
            RawFinish::Fresnel => Finish::Fresnel,
            RawFinish::Mirror { reflectance } => Finish::Mirror {
                reflectance: self.reflectance(&format!("{path}.reflectance"), *reflectance)?,
            },
            RawFinish::Lambertian { reflectance } => Finish::Lambertian {
                reflectance: self.reflectance(&format!("{path}.reflectance"), *reflectance)?,
            },
            RawFinish::Absorber => Finish::Absorber,
            RawFinish::Dots { .. } => {
                return self.err(path, "printed dots go on box faces (`faces`)");
            }
        })
    }

    /// A concentration profile: {"axis": "x", "from_mm": a, "to_mm": b,
    /// "values": [...]}, multipliers ≥ 0 of σ_s and σ_a over equal cells.
    fn profile(&self, path: &str, p: &RawProfile) -> R<crate::media::profile::Profile> {
        let axis = match p.axis.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            o => {
                return self.err(
                    format!("{path}.axis"),
                    format!("{o:?}: use \"x\", \"y\" or \"z\""),
                );
            }
        };
        if !(p.from_mm.is_finite() && p.to_mm.is_finite() && p.to_mm > p.from_mm) {
            return self.err(format!("{path}.to_mm"), "need finite from_mm < to_mm");
        }
        if p.values.is_empty() || p.values.len() > 100_000 {
            return self.err(format!("{path}.values"), "need 1..100000 values");
        }
        if let Some(k) = p
            .values
            .iter()
            .position(|x| !(x.is_finite() && *x >= 0.0 && *x <= 1e6))
        {
            return self.err(
                format!("{path}.values[{k}]"),
                format!("a multiplier must lie in 0..1e6, got {}", p.values[k]),
            );
        }
        Ok(crate::media::profile::Profile {
            axis,
            lo: p.from_mm,
            hi: p.to_mm,
            values: p.values.clone(),
        })
    }

    /// Dot coverage: a number (uniform), {"axis": "u"|"v", "values": [...]}
    /// (cells along one face axis), or {"cells": [nu, nv], "values": [...]}
    /// (first index fastest); each value in [0, 1].
    fn coverage(&self, path: &str, c: &RawCoverage) -> R<([usize; 2], Vec<f64>)> {
        let (cells, values) = match c {
            RawCoverage::Uniform(x) => ([1, 1], vec![*x]),
            RawCoverage::Axis(RawCoverageAxis { axis, values }) => match axis.as_str() {
                "u" => ([values.len(), 1], values.clone()),
                "v" => ([1, values.len()], values.clone()),
                o => return self.err(format!("{path}.axis"), format!("{o:?}: use \"u\" or \"v\"")),
            },
            RawCoverage::Grid(RawCoverageGrid { cells, values }) => {
                ([cells[0] as usize, cells[1] as usize], values.clone())
            }
        };
        if cells[0] == 0 || cells[1] == 0 || cells[0] * cells[1] > 1_000_000 {
            return self.err(format!("{path}.cells"), "need 1..1e6 cells");
        }
        if values.len() != cells[0] * cells[1] {
            return self.err(
                format!("{path}.values"),
                format!(
                    "{} values for {}×{} cells",
                    values.len(),
                    cells[0],
                    cells[1]
                ),
            );
        }
        if let Some(k) = values
            .iter()
            .position(|x| !(x.is_finite() && (0.0..=1.0).contains(x)))
        {
            return self.err(
                format!("{path}.values[{k}]"),
                format!("coverage must lie in 0..1, got {}", values[k]),
            );
        }
        Ok((cells, values))
    }

    fn spectrum(&self, path: &str, s: &RawSpectrum) -> R<Spectrum> {
        let tab = |r: Result<Spectrum, crate::spectral::spectrum::SpectrumError>| -> R<Spectrum> {
            r.or_else(|e| self.err(path, e.to_string()))
        };
        match s {
            RawSpectrum::WhiteLed { variant } => {
                let v = match variant.as_str() {
                    "warm" => WhiteLed::Warm,
                    "neutral" => WhiteLed::Neutral,
                    "cool" => WhiteLed::Cool,
                    other => {
                        return self.err(
                            format!("{path}.variant"),
                            format!("unknown white LED {other:?}; valid: warm, neutral, cool"),
                        );
                    }
                };
                Ok(Spectrum::white_led(v))
            }
            RawSpectrum::Blackbody { temperature_k } => {
                let t = self.positive(&format!("{path}.temperature_k"), *temperature_k)?;
                if !(500.0..=100_000.0).contains(&t) {
                    return self.err(
                        format!("{path}.temperature_k"),
                        format!("must lie in 500..100000 K, got {t}"),
                    );
                }
                tab(Spectrum::blackbody(t))
            }
            RawSpectrum::Gaussian { peak_nm, fwhm_nm } => {
                let p = self.positive(&format!("{path}.peak_nm"), *peak_nm)?;
                let w = self.positive(&format!("{path}.fwhm_nm"), *fwhm_nm)?;
                if w < 2.0 {
                    return self.err(format!("{path}.fwhm_nm"), "narrower than the 1 nm tabulation can represent; use a monochromatic spectrum");
                }
                tab(Spectrum::gaussian(p, w))
            }
            RawSpectrum::Monochromatic { wavelength_nm } => {
                let l = self.positive(&format!("{path}.wavelength_nm"), *wavelength_nm)?;
                if !(200.0..=3000.0).contains(&l) {
                    return self.err(
                        format!("{path}.wavelength_nm"),
                        format!("must lie in 200..3000 nm, got {l}"),
                    );
                }
                Ok(Spectrum::Monochromatic(l))
            }
            RawSpectrum::Csv { file } => {
                let rows = self.csv2(&format!("{path}.file"), file)?;
                // The materials' dispersion formulas and the CIE tables hold
                // within this range; outside it (a Sellmeier pole below
                // ~150 nm, negative or nonsense wavelengths) nothing is defined.
                if let Some(i) = rows
                    .iter()
                    .position(|&(l, _)| !(200.0..=3000.0).contains(&l))
                {
                    return self.err(
                        format!("{path}.file"),
                        format!(
                            "{file} line {}: wavelength {} nm outside 200..3000 nm, where the materials are defined",
                            i + 2,
                            rows[i].0
                        ),
                    );
                }
                let (l, v): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
                Tabulated::new(l, v)
                    .map(Spectrum::Tabulated)
                    .or_else(|e| self.err(format!("{path}.file"), format!("{file}: {e}")))
            }
        }
    }

    /// Convert a flux spec to watts with the spectrum's luminous efficacy.
    fn flux(&self, path: &str, f: &RawFlux, spectrum: &Spectrum) -> R<f64> {
        match (f.lm, f.w) {
            (Some(lm), None) => {
                let lm = self.positive(&format!("{path}.lm"), lm)?;
                let k = spectrum.luminous_efficacy();
                if !(k > 0.0) {
                    return self.err(
                        format!("{path}.lm"),
                        "the spectrum has no visible light (efficacy 0 lm/W): give the flux in w",
                    );
                }
                Ok(lm / k)
            }
            (None, Some(w)) => self.positive(&format!("{path}.w"), w),
            _ => return self.err(path, "give exactly one of lm or w"),
        }
        .and_then(|w| {
            // Tallies square the weights for their errors: bounded, they stay finite.
            if w > MAX_SOURCE_W {
                let key = if f.lm.is_some() { "lm" } else { "w" };
                self.err(
                    format!("{path}.{key}"),
                    format!(
                        "{w:e} W is beyond the largest source this tool traces ({MAX_SOURCE_W:e} W)"
                    ),
                )
            } else {
                Ok(w)
            }
        })
    }

    fn source(&self, path: &str, s: &RawSource) -> R<Source> {
        match s {
            RawSource::Led {
                name,
                position,
                direction,
                up,
                size,
                pattern,
                spectrum,
                flux,
                array,
                polarization,
            } => {
                let pos = self.vec3(&format!("{path}.position"), *position)?;
                let frame = self.emitter_frame(path, *direction, *up)?;
                for (i, v) in size.iter().enumerate() {
                    self.non_negative(&format!("{path}.size[{i}]"), *v)?;
                }
                let pattern = match pattern {
                    RawPattern::Lambertian => Pattern::Lambertian,
                    RawPattern::CosN { n } => {
                        let n = self.non_negative(&format!("{path}.pattern.n"), *n)?;
                        if n > 10_000.0 {
                            return self.err(format!("{path}.pattern.n"), "must be ≤ 10000");
                        }
                        Pattern::CosN(n)
                    }
                    RawPattern::Ies { file } | RawPattern::Ldt { file } => {
                        let p = format!("{path}.pattern.file");
                        let full = self.resolve_file(file);
                        let text =
                            super::files::read_text_capped(&full, super::files::MAX_TABLE_BYTES)
                                .or_else(|e| self.err(&p, format!("{}: {e}", full.display())))?;
                        let parsed = match pattern {
                            RawPattern::Ldt { .. } => crate::sources::cgamma::parse_ldt(&text),
                            _ => crate::sources::cgamma::parse_ies(&text),
                        };
                        let phot = parsed
                            .and_then(|t| t.full_circle())
                            .or_else(|e| self.err(&p, format!("{}: {e}", full.display())))?;
                        self.c_gamma_pattern(&p, &phot)?
                    }
                    RawPattern::Table { file } => {
                        let p = format!("{path}.pattern.file");
                        let rows = self.csv2(&p, file)?;
                        let (th, v): (Vec<f64>, Vec<f64>) = rows.into_iter().unzip();
                        Pattern::Table(self.angular_table(&p, &th, &v)?)
                    }
                };
                let spectrum = self.spectrum(&format!("{path}.spectrum"), spectrum)?;
                let power_w = self.flux(&format!("{path}.flux"), flux, &spectrum)?;
                let centers = match array {
                    None => vec![pos],
                    Some(a) => {
                        let ap = format!("{path}.array");
                        if a.count == 0 || a.count > 100_000 {
                            return self.err(format!("{ap}.count"), "must lie in 1..100000");
                        }
                        let pitch = self.positive(&format!("{ap}.pitch_mm"), a.pitch_mm)?;
                        let axis = match a.axis {
                            Some(x) => self.unit(&format!("{ap}.axis"), x)?,
                            None => frame.s,
                        };
                        let mid = 0.5 * (a.count as f64 - 1.0);
                        (0..a.count)
                            .map(|k| pos + axis * (pitch * (k as f64 - mid)))
                            .collect()
                    }
                };
                Ok(Source {
                    name: name.clone(),
                    emitter: Emitter::Led {
                        frame,
                        size: *size,
                        pattern,
                    },
                    spectrum,
                    power_w,
                    centers,
                    stokes: self
                        .polarization(&format!("{path}.polarization"), polarization.as_ref())?,
                })
            }
            RawSource::Beam {
                name,
                position,
                direction,
                radius,
                up,
                spectrum,
                flux,
                polarization,
            } => {
                let pos = self.vec3(&format!("{path}.position"), *position)?;
                let frame = self.emitter_frame(path, *direction, *up)?;
                let radius = self.non_negative(&format!("{path}.radius"), *radius)?;
                let spectrum = self.spectrum(&format!("{path}.spectrum"), spectrum)?;
                let power_w = self.flux(&format!("{path}.flux"), flux, &spectrum)?;
                Ok(Source {
                    name: name.clone(),
                    emitter: Emitter::Beam { frame, radius },
                    spectrum,
                    power_w,
                    centers: vec![pos],
                    stokes: self
                        .polarization(&format!("{path}.polarization"), polarization.as_ref())?,
                })
            }
        }
    }

    /// An emitter's frame: n = direction, t = `up` made orthogonal to it
    /// (default +z, or +y for an emitter facing ±z), s = t × n (the width axis).
    fn emitter_frame(&self, path: &str, direction: Vec3, up: Option<Vec3>) -> R<Frame> {
        let n = self.unit(&format!("{path}.direction"), direction)?;
        let up = match up {
            Some(u) => self.unit(&format!("{path}.up"), u)?,
            None if n.z.abs() < 0.9 => DVec3::Z,
            None => DVec3::Y,
        };
        let t = up - up.dot(n) * n;
        if t.length() < 1e-6 {
            return self.err(format!("{path}.up"), "must not be parallel to direction");
        }
        let t = t.normalize();
        Ok(Frame {
            s: t.cross(n),
            t,
            n,
        })
    }

    /// Source polarization as a normalized Stokes vector referred to the
    /// width axis s, with e⊥ = s × n = −up (polarization/mod.rs): a linear
    /// polarization at angle α from s toward up has Q = cos 2α, U = −sin 2α.
    fn polarization(&self, path: &str, p: Option<&RawPolarization>) -> R<[f64; 4]> {
        Ok(match p {
            None => [1.0, 0.0, 0.0, 0.0],
            Some(RawPolarization::Named(n)) => match n.as_str() {
                "unpolarized" => [1.0, 0.0, 0.0, 0.0],
                "right_circular" => [1.0, 0.0, 0.0, 1.0],
                "left_circular" => [1.0, 0.0, 0.0, -1.0],
                o => return self.err(path, format!("unknown polarization {o:?}; valid: unpolarized, right_circular, left_circular, {{\"linear_deg\": a}}, {{\"stokes\": [I, Q, U, V]}}")),
            },
            Some(RawPolarization::Linear(l)) => {
                let a = self.finite(&format!("{path}.linear_deg"), l.linear_deg)?.to_radians();
                [1.0, (2.0 * a).cos(), -(2.0 * a).sin(), 0.0]
            }
            Some(RawPolarization::Stokes(st)) => {
                let v = st.stokes;
                for (i, c) in v.iter().enumerate() {
                    self.finite(&format!("{path}.stokes[{i}]"), *c)?;
                }
                let p = (v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt();
                if !(v[0] > 0.0) || p > v[0] * (1.0 + 1e-9) {
                    return self.err(format!("{path}.stokes"), "needs I > 0 and I ≥ √(Q² + U² + V²)");
                }
                [1.0, v[1] / v[0], v[2] / v[0], v[3] / v[0]]
            }
        })
    }

    fn simulation(&self, s: &RawSimulation) -> R<Simulation> {
        let rays = s.rays.unwrap_or(1_000_000);
        let batches = s.batches.unwrap_or(20);
        if !(2..=100_000).contains(&batches) {
            return self.err(
                "simulation.batches",
                format!("must lie in 2..100000 (standard errors need at least 2), got {batches}"),
            );
        }
        if rays < batches as u64 || rays > 1_000_000_000_000 {
            return self.err(
                "simulation.rays",
                format!("must lie in batches..1e12, got {rays}"),
            );
        }
        let max_events = s.max_events.unwrap_or(100_000);
        if max_events == 0 {
            return self.err("simulation.max_events", "must be ≥ 1");
        }
        let threads = s.threads.unwrap_or(0);
        if threads > 1024 {
            return self.err("simulation.threads", "must be ≤ 1024 (0: all cores)");
        }
        let absorption = match s.absorption.as_deref() {
            None | Some("survival") => AbsorptionMode::Survival,
            Some("weight") => AbsorptionMode::Weight,
            Some(o) => {
                return self.err(
                    "simulation.absorption",
                    format!("unknown mode {o:?}; valid: survival, weight"),
                );
            }
        };
        let polarization = match s.polarization.as_deref() {
            None | Some("auto") => PolarizationMode::Auto,
            Some("on") => PolarizationMode::On,
            Some("off") => PolarizationMode::Off,
            Some(o) => {
                return self.err(
                    "simulation.polarization",
                    format!("unknown mode {o:?}; valid: auto, on, off"),
                );
            }
        };
        Ok(Simulation {
            rays,
            batches,
            seed: s.seed.unwrap_or(1),
            threads,
            max_events,
            absorption,
            polarization,
        })
    }
}

type MieTables = (
    Vec<crate::media::particles::ParticleOptics>,
    std::sync::Arc<crate::media::phase::mie_table::MieTable>,
);

/// Meshes kept by `mesh_cache` (it is emptied when full).
const MESH_CACHE_ENTRIES: usize = 32;

/// Meshes with their BVHs, per (file path, size and FNV-1a hash of its
/// bytes, scale, translation), for this process.
fn mesh_cache() -> &'static std::sync::Mutex<std::collections::HashMap<String, Arc<Mesh>>> {
    static CACHE: std::sync::OnceLock<
        std::sync::Mutex<std::collections::HashMap<String, Arc<Mesh>>>,
    > = std::sync::OnceLock::new();
    CACHE.get_or_init(Default::default)
}

/// Mie tables at unit volume fraction, per particle kind, for this process.
fn mie_cache() -> &'static std::sync::Mutex<std::collections::HashMap<String, MieTables>> {
    static CACHE: std::sync::OnceLock<
        std::sync::Mutex<std::collections::HashMap<String, MieTables>>,
    > = std::sync::OnceLock::new();
    CACHE.get_or_init(Default::default)
}
