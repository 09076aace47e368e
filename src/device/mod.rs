//! The device: read JSON (`raw`), validate every field with its JSON path
//! (`validate`), and hand out typed, unit-resolved domain objects.

pub mod error;
pub mod estimator_choice;
pub mod files;
pub mod materials;
pub mod raw;
mod validate;

use std::path::{Path, PathBuf};

use glam::DVec3;

pub use error::DeviceError;
pub use estimator_choice::EstimatorChoice;

use crate::geometry::{AaBox, BoxFace};
use crate::media::MediumDef;
use crate::optics::{Finish, IndexModel};
use crate::sources::Source;

#[derive(Debug)]
pub enum Shape {
    Box(AaBox),
    /// An OBJ file, read and checked closed when the scene is built.
    Mesh(MeshSpec),
}

/// Where an OBJ mesh is and how it is placed: vertex · scale + translate (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSpec {
    /// As the device file gives it.
    pub file: String,
    /// Resolved against the device file's folder.
    pub path: PathBuf,
    pub scale: f64,
    pub translate: DVec3,
}

#[derive(Debug)]
pub struct BodyDef {
    pub name: String,
    pub shape: Shape,
    /// Interior index (None: opaque body, every face has an opaque finish).
    pub index: Option<IndexModel>,
    pub material: Option<String>,
    pub medium: Option<usize>,
    /// One finish per face: 6 for a box (BoxFace order), 1 for a mesh.
    pub finishes: Vec<Finish>,
    /// Film stacks over faces of a box, in face order.
    pub films: Vec<FaceFilms>,
}

/// The films over one box face (BoxFace index), from the face outward.
#[derive(Clone, Debug)]
pub struct FaceFilms {
    pub face: usize,
    pub films: Vec<crate::optics::film::Film>,
}

impl BodyDef {
    pub fn face_count(&self) -> usize {
        self.finishes.len()
    }

    /// "<body>.<face>" for a box face, "<body>" for a mesh.
    pub fn face_name(&self, local: usize) -> String {
        match self.shape {
            Shape::Box(_) => format!("{}.{}", self.name, BoxFace::ALL[local].name()),
            Shape::Mesh { .. } => self.name.clone(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AbsorptionMode {
    /// Analog: a collision absorbs with probability 1 − albedo; weights never
    /// change, so flux balance closes exactly ray by ray.
    Survival,
    /// Implicit capture: weight × albedo at each collision, Russian roulette
    /// below 1/16 of the start weight (survivors carry 1/q, unbiased).
    Weight,
}

#[derive(Clone, Debug)]
pub struct Simulation {
    pub rays: u64,
    pub batches: u32,
    pub seed: u64,
    /// 0: all cores.
    pub threads: usize,
    pub max_events: u32,
    pub absorption: AbsorptionMode,
    pub polarization: PolarizationMode,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PolarizationMode {
    Auto,
    On,
    Off,
}

#[derive(Clone, Debug)]
pub struct FarFieldDef {
    pub name: String,
    pub axis: DVec3,
    pub phi_zero: DVec3,
    pub theta_step_deg: f64,
    pub phi_step_deg: f64,
    /// Transmission axes of ideal linear analysers (unit vectors ⊥ axis).
    pub analysers: Vec<(f64, DVec3)>,
    /// Only light leaving through this box face (axis: its outward normal),
    /// and the face's area (mm²): its luminance against viewing angle.
    pub face: Option<(FaceRef, f64)>,
    /// Within the face, only light leaving through this disc (centre,
    /// radius mm); the face's area above is then the disc's.
    pub spot: Option<(DVec3, f64)>,
    /// With `face`: the whole conoscope (every bin to 80°) besides the planes.
    pub conoscope: bool,
}

/// A luminance map of a box face: cells on the face rectangle spanned by
/// `u` (cells[0]) and `v` (cells[1]) from `origin`.
#[derive(Clone, Debug)]
pub struct LuminanceMapDef {
    /// Its JSON path (`observers[i]`), for messages about it.
    pub path: String,
    pub name: String,
    pub face: FaceRef,
    pub origin: DVec3,
    /// Face axes scaled to the full face extent (mm).
    pub u: DVec3,
    pub v: DVec3,
    pub normal: DVec3,
    pub view: DVec3,
    pub cells: [usize; 2],
    pub radius_mm: f64,
    pub queries_per_cell: u32,
    /// Whether the file gave `queries_per_cell` (else a target run's pilot
    /// may choose it, run/pilot.rs).
    pub queries_given: bool,
    pub estimator: EstimatorChoice,
    pub forward_cone_deg: f64,
    pub surface_depth: u32,
    pub progressive_alpha: f64,
}

/// An illuminance map (docs/method.md §3, "Illuminance"): the flux of the
/// forward rays arriving at a rectangle, per cell and area — the light
/// arriving at a box face from outside it, or crossing a free rectangle
/// toward −normal. Cell (i, j) covers origin + [i, i+1]/cells[0]·u +
/// [j, j+1]/cells[1]·v.
#[derive(Clone, Debug)]
pub struct IlluminanceMapDef {
    /// Its JSON path (`observers[i]`), for messages about it.
    pub path: String,
    pub name: String,
    /// The box face it lies on (None: a free rectangle).
    pub face: Option<FaceRef>,
    pub origin: DVec3,
    /// The rectangle's axes scaled to its extent (mm).
    pub u: DVec3,
    pub v: DVec3,
    /// Unit normal of the side light arrives at (a face's outward normal).
    pub normal: DVec3,
    pub cells: [usize; 2],
}

/// A perspective pinhole camera: pixel (i, j) (j = 0 at the top) looks along
/// forward + (2(i+½)/w − 1)·tan(fov/2)·aspect·right + (1 − 2(j+½)/h)·tan(fov/2)·up.
#[derive(Clone, Debug)]
pub struct CameraDef {
    /// Its JSON path (`observers[i]`), for messages about it.
    pub path: String,
    pub name: String,
    pub position: DVec3,
    pub forward: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub tan_half_fov: f64,
    pub resolution: [usize; 2],
    pub radius_mm: f64,
    pub queries_per_pixel: u32,
    /// Whether the file gave `queries_per_pixel` (else a target run's pilot
    /// may choose it, run/pilot.rs).
    pub queries_given: bool,
    pub estimator: EstimatorChoice,
    pub surface_depth: u32,
    pub progressive_alpha: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceRef {
    pub body: usize,
    pub local: usize,
}

#[derive(Debug)]
pub struct Device {
    pub name: String,
    pub description: Option<String>,
    pub ambient_name: String,
    pub ambient: IndexModel,
    /// As given; the scene computes particle media (scene/media.rs).
    pub media: Vec<MediumDef>,
    pub bodies: Vec<BodyDef>,
    pub sources: Vec<Source>,
    pub far_fields: Vec<FarFieldDef>,
    pub luminance_maps: Vec<LuminanceMapDef>,
    pub cameras: Vec<CameraDef>,
    pub illuminance_maps: Vec<IlluminanceMapDef>,
    pub emitting_face: Option<FaceRef>,
    pub simulation: Simulation,
    /// Printed-dot coverage of the faces whose finish is `Dots`.
    pub patterns: Vec<crate::optics::Printing>,
    /// The finishes' spectral reflectance tables (λ nm, ρ), indexed by
    /// `Reflectance::table`.
    pub reflectances: Vec<Vec<(f64, f64)>>,
    /// The finishes' scatter models, indexed by `Finish::Scatter::model`.
    pub scatter: Vec<crate::optics::scatter::Scatter>,
}

impl Device {
    /// Read and validate a device file. Relative paths inside it (OBJ, CSV)
    /// resolve against the file's folder.
    pub fn load(path: &Path) -> Result<Device, DeviceError> {
        let file = path.display().to_string();
        let text = Device::read_text(path)?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Device::from_json(&text, &file, &dir)
    }

    /// The device file's text, size-capped, without a UTF-8 byte-order mark
    /// (sweep and optimize edit it as JSON before validating).
    pub fn read_text(path: &Path) -> Result<String, DeviceError> {
        let text = files::read_text_capped(path, files::MAX_DEVICE_BYTES).map_err(|message| {
            DeviceError {
                file: path.display().to_string(),
                location: "file".into(),
                message,
            }
        })?;
        Ok(match text.strip_prefix('\u{feff}') {
            Some(rest) => rest.to_string(),
            None => text,
        })
    }

    /// Parse and validate device JSON held in memory (`file` names it in errors).
    pub fn from_json(text: &str, file: &str, dir: &Path) -> Result<Device, DeviceError> {
        let raw = validate::parse(text, file)?;
        validate::Ctx {
            file: file.to_string(),
            dir: dir.to_path_buf(),
        }
        .device(raw)
    }
}

/// The JSON Schema (draft 2020-12) of the device file, from the `Raw*` serde
/// types: what `lightguide schema` prints and schema/device.schema.json holds.
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(raw::RawDevice);
    serde_json::to_string_pretty(&schema).unwrap_or_default()
}
