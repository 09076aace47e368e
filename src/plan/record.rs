//! The run plan: what this run needs, decided once at load from the scene
//! and the requested outputs (docs/method.md §6), printed at start-up and stored
//! in summary.json.

use super::lines::{map_lines, ray_file_lines};
use super::maps::map_geometry;
use super::modes::{Polarization, Spectral};
use super::options::RunOptions;
use super::pilot::Pilot;
use super::schedule::Schedule;
use crate::device::{AbsorptionMode, Device, PolarizationMode};
use crate::optics::{Finish, Printing};
use crate::scene::Scene;
use crate::tally::illuminance::IlluminanceTarget;
use crate::tally::map::MapGeom;
use crate::tally::{FarFieldBins, Layout};
use crate::transport::window::WeightWindow;
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub forward_pass: bool,
    /// Whether any observer (a luminance map or camera) needs query points.
    pub backward_pass: bool,
    /// Bodies whose interior is a scattering/absorbing medium (free-flight code runs only there).
    pub volume_transport: Vec<String>,
    /// Whether forward rays carry Stokes vectors, and why (summary.json:
    /// `polarized` and `polarization`).
    #[serde(flatten)]
    pub polarization: Polarization,
    /// One continuous wavelength per ray, or one wavelength for all.
    pub spectral: Spectral,
    pub dispersion: bool,
    pub mesh_bvh: Vec<String>,
    /// Box bodies with no body inside: the forward walk finds their exit
    /// directly and takes their smooth faces inline (scene/plain_box.rs).
    pub box_interiors: Vec<String>,
    pub absorption: AbsorptionMode,
    pub max_events: u32,
    pub far_fields: Vec<String>,
    /// Luminance maps: estimators, radius, σ_t·R.
    pub luminance_maps: Vec<String>,
    /// Film stacks: the face and its films (absent in summary.json where none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub film_stacks: Vec<String>,
    /// Each face with printed dots: a coverage table or dots one by one.
    pub printed: Vec<String>,
    /// Each ray-file source: its file, rays, flux and what of it is used.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ray_files: Vec<String>,
    /// Each face with an ABg scatter finish: its model and TIS.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scatter: Vec<String>,
    /// What a target run's pilot chose (run/pilot.rs); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pilot: Option<Pilot>,
    /// A per-cell target's weight window (transport/window.rs); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_window: Option<String>,
    pub notes: Vec<String>,
    /// The run's decisions, read by every later stage (summary.json states
    /// rays, seed and batches at its top level; these are not in its plan).
    #[serde(skip)]
    pub run: RunDecisions,
}

/// What a run fixes before its first batch, from the device and the
/// command-line options: rays, seed, threads, which batches and their size,
/// the observers resolved into their tally shapes, the tally layout, and
/// (after the pilot) the weight window.
#[derive(Clone, Debug)]
pub struct RunDecisions {
    pub rays: u64,
    pub seed: u64,
    pub threads: usize,
    pub schedule: Schedule,
    pub far_fields: Vec<FarFieldBins>,
    pub maps: Vec<MapGeom>,
    pub illuminance: Vec<IlluminanceTarget>,
    pub layout: Layout,
    pub emitting_face: Option<usize>,
    /// A per-cell target's weight window (the pilot's, run/pilot.rs).
    pub window: Option<WeightWindow>,
}

impl Plan {
    /// Whether forward rays carry Stokes vectors.
    pub fn polarized(&self) -> bool {
        self.polarization.is_stokes()
    }

    /// Whether maps give colour (x, y, u′v′ per cell: results/colour.rs):
    /// where wavelengths are sampled.
    pub fn gives_colour(&self) -> bool {
        matches!(self.spectral, Spectral::Sampled)
    }

    /// Every decision of a run on `device` with the command line's `opts`,
    /// made once: what runs and why (printed, stored) and the run's shape.
    pub fn new(device: &Device, scene: &Scene, opts: &RunOptions) -> Result<Plan, crate::Error> {
        let run = RunDecisions::new(device, scene, opts)?;
        let (polarization, polarization_note) = polarization(device, scene);
        let ray_files = ray_file_lines(device);
        let luminance_maps = map_lines(scene, &run.maps);
        let mut notes: Vec<String> = polarization_note.into_iter().collect();
        notes.extend(degenerate_mesh_notes(device, scene));
        notes.extend(ray_files.iter().filter_map(|(_, note)| note.clone()));
        if device.emitting_face.is_none() {
            notes.push("no emitting_face given: efficiency is not computed".into());
        }
        if !luminance_maps.is_empty() {
            notes.push("luminance maps and cameras: progressive radius R^d(b+1) = R^d(b)(b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (α = 1: fixed); R above is the first batch's".into());
        }
        Ok(Plan {
            forward_pass: true,
            backward_pass: !luminance_maps.is_empty(),
            luminance_maps,
            volume_transport: volume_lines(scene),
            polarization,
            spectral: spectral(device),
            dispersion: device.ambient.is_dispersive()
                || device
                    .bodies
                    .iter()
                    .any(|b| b.index.as_ref().is_some_and(|m| m.is_dispersive())),
            mesh_bvh: mesh_lines(scene),
            box_interiors: box_lines(scene),
            absorption: device.simulation.absorption,
            max_events: device.simulation.max_events,
            far_fields: device.far_fields.iter().map(|f| f.name.clone()).collect(),
            film_stacks: film_lines(scene),
            printed: printed_lines(scene),
            ray_files: ray_files.into_iter().map(|(line, _)| line).collect(),
            scatter: scatter_lines(scene),
            pilot: None,
            weight_window: None,
            notes,
            run,
        })
    }
}

impl RunDecisions {
    fn new(
        device: &Device,
        scene: &Scene,
        opts: &RunOptions,
    ) -> Result<RunDecisions, crate::Error> {
        let sim = &device.simulation;
        let rays = super::schedule::run_rays(sim, opts.rays);
        let threads = match opts.threads.unwrap_or(sim.threads) {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        };
        let far_fields: Vec<FarFieldBins> = device
            .far_fields
            .iter()
            .map(|def| FarFieldBins::new(def, def.face.map(|(f, _)| scene.face_id(f))))
            .collect();
        let maps = map_geometry(device, scene);
        let illuminance: Vec<IlluminanceTarget> = device
            .illuminance_maps
            .iter()
            .map(|def| {
                let face = def.face.map(|f| scene.face_id(f));
                let surface =
                    face.map_or("rectangle".into(), |f| scene.faces[f as usize].name.clone());
                IlluminanceTarget::new(def, face, surface)
            })
            .collect();
        let layout = Layout::with_maps(
            scene.faces.len(),
            scene.bodies.len(),
            far_fields
                .iter()
                .map(|f| (f.len(), f.n_theta, f.analysers.len()))
                .collect(),
            maps.iter().map(|g| g.cells[0] * g.cells[1]).collect(),
            illuminance.iter().map(|t| t.n_cells()).collect(),
        )
        .with_stacks(scene.stacks.iter().map(|s| s.films.len()).collect());
        Ok(RunDecisions {
            rays,
            seed: super::schedule::run_seed(sim, opts.seed),
            threads,
            schedule: Schedule::new(sim, rays, opts)?,
            far_fields,
            maps,
            illuminance,
            layout,
            emitting_face: device.emitting_face.map(|f| scene.face_id(f) as usize),
            window: None,
        })
    }
}

/// Each body holding a medium (free-flight code runs only there).
fn volume_lines(scene: &Scene) -> Vec<String> {
    scene
        .bodies
        .iter()
        .zip(&scene.regions[1..])
        .filter_map(|(b, r)| Some((b, &scene.media[r.medium?])))
        .map(|(b, m)| match &m.profile {
            Some(p) => format!(
                "{} ({}, concentration graded along {} in {} cells)",
                b.name,
                m.name,
                ["x", "y", "z"][p.axis],
                p.values.len()
            ),
            None => format!("{} ({})", b.name, m.name),
        })
        .collect()
}

/// One wavelength for all where every source is one and the same line.
fn spectral(device: &Device) -> Spectral {
    let lambdas: Vec<(f64, f64)> = device.sources.iter().map(|s| s.spectrum.range()).collect();
    if lambdas.iter().all(|&(a, b)| a == b && a == lambdas[0].0) {
        Spectral::Monochromatic { nm: lambdas[0].0 }
    } else {
        Spectral::Sampled
    }
}

fn mesh_lines(scene: &Scene) -> Vec<String> {
    scene
        .bodies
        .iter()
        .filter_map(|b| match &b.shape {
            crate::scene::BodyShape::Mesh(mesh) => {
                Some(format!("{} ({} triangles)", b.name, mesh.triangle_count()))
            }
            _ => None,
        })
        .collect()
}

/// Box bodies with no body inside, and which of their faces are smooth.
fn box_lines(scene: &Scene) -> Vec<String> {
    scene
        .plain_boxes()
        .iter()
        .flatten()
        .map(|b| {
            let smooth: Vec<&str> = crate::geometry::aabox::BoxFace::ALL
                .iter()
                .filter(|f| b.smooth(**f as u32))
                .map(|f| f.name())
                .collect();
            format!(
                "{} ({} smooth faces{})",
                scene.bodies[b.body as usize].name,
                smooth.len(),
                if smooth.len() < 6 && !smooth.is_empty() {
                    format!(": {}", smooth.join(" "))
                } else {
                    String::new()
                }
            )
        })
        .collect()
}

/// The ray state (docs/method.md §5–6): what in the device needs Stokes
/// vectors, against what the device asks; with a note where it is turned
/// off although something polarizes.
fn polarization(device: &Device, scene: &Scene) -> (Polarization, Option<String>) {
    let mut needs = Vec::new();
    for m in &scene.media {
        if m.phase.is_polarizing() {
            needs.push(format!(
                "{} phase matrix in medium {:?}",
                m.phase.describe(),
                m.name
            ));
        }
    }
    for s in &device.sources {
        if s.is_polarized() {
            needs.push(format!("polarized source {:?}", s.name));
        }
    }
    for st in &scene.stacks {
        if st.polarizes() {
            needs.push(format!("polarizing films over {}", st.face_name));
        }
    }
    for f in &device.far_fields {
        if !f.analysers.is_empty() {
            needs.push(format!("analysers on far field {:?}", f.name));
        }
    }
    match device.simulation.polarization {
        PolarizationMode::On => (
            Polarization::Stokes {
                why: "simulation.polarization = on".into(),
            },
            None,
        ),
        PolarizationMode::Off => (
            Polarization::Scalar {
                why: "off: Fresnel reflectance (Rs+Rp)/2, scattering from p(θ) alone".into(),
            },
            (!needs.is_empty()).then(|| format!("polarization is off although the device has {}: results approximate them", needs.join(", "))),
        ),
        PolarizationMode::Auto if needs.is_empty() => (
            Polarization::Scalar {
                why: "auto: nothing polarizing; Fresnel reflectance (Rs+Rp)/2, an approximation below 1e-3 for depolarizing scatterers".into(),
            },
            None,
        ),
        PolarizationMode::Auto => (
            Polarization::Stokes {
                why: format!("auto: {}", needs.join(", ")),
            },
            None,
        ),
    }
}

/// A note for each mesh that lost zero-area triangles at load.
fn degenerate_mesh_notes(device: &Device, scene: &Scene) -> Vec<String> {
    let mut notes = Vec::new();
    for (d, b) in device.bodies.iter().zip(&scene.bodies) {
        if let (crate::device::Shape::Mesh(spec), crate::scene::BodyShape::Mesh(mesh)) =
            (&d.shape, &b.shape)
        {
            if mesh.degenerate > 0 {
                notes.push(format!(
                    "{}: {} zero-area triangles in {} ignored",
                    b.name, mesh.degenerate, spec.file
                ));
            }
        }
    }
    notes
}

fn film_lines(scene: &Scene) -> Vec<String> {
    scene
        .stacks
        .iter()
        .map(|st| {
            let films: Vec<String> = st.films.iter().map(|f| f.describe()).collect();
            format!(
                "over {}: {} (layers at the face, walked by both passes)",
                st.face_name,
                films.join(" | ")
            )
        })
        .collect()
}

/// Each face with printed dots: a coverage table or dots one by one.
fn printed_lines(scene: &Scene) -> Vec<String> {
    scene
        .faces
        .iter()
        .filter_map(|f| match f.finish {
            Finish::Dots { pattern, .. } => Some((f, &scene.patterns[pattern as usize])),
            _ => None,
        })
        .map(|(f, p)| match p {
            Printing::Coverage(c) => format!(
                "{}: coverage table {}×{}, mean {:.4} (a ray meets a dot with the local coverage)",
                f.name,
                c.cells[0],
                c.cells[1],
                c.mean()
            ),
            Printing::Dots(d) => format!(
                "{}: {} dots from {}, {:.4} of the face, traced as geometry",
                f.name,
                d.dots.len(),
                d.file,
                d.area_fraction()
            ),
        })
        .collect()
}

/// Each face with an ABg scatter finish: its model and TIS.
fn scatter_lines(scene: &Scene) -> Vec<String> {
    scene
        .faces
        .iter()
        .filter_map(|f| match f.finish {
            Finish::Scatter { model } => Some(format!(
                "{}: {}",
                f.name,
                scene.scatter[model as usize].describe()
            )),
            _ => None,
        })
        .collect()
}
