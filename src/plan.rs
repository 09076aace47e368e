//! The run plan: what this run needs, decided once at load from the scene
//! and the requested outputs (docs/method.md §6), printed at start-up and stored
//! in summary.json.

use serde::Serialize;

use crate::device::{AbsorptionMode, Device, EstimatorChoice, LuminanceMapDef, PolarizationMode};
use crate::optics::{Finish, Printing};
use crate::scene::Scene;
use crate::spectral::LAMBDA_REF;
use crate::tally::estimator::{ColumnView, Cone, EstimatorSet};
use crate::tally::map::{FaceGrid, MapGeom, Pinhole, View};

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
}

/// What the pilot of a `--target-error` run on a map chose (run/pilot.rs):
/// the queries per cell per batch that minimize the modelled time to the
/// target, from a few batches at two query counts.
#[derive(Clone, Debug, Serialize)]
pub struct Pilot {
    /// The map or camera the target is on.
    pub map: String,
    /// The target's error rule: "map", "cells" or "9-point".
    pub rule: &'static str,
    /// Batches per trial (each of the device's batch size; not in the result).
    pub batches_per_trial: u32,
    /// The trials' first batch index (their kernel radius is that batch's).
    pub first_batch: u64,
    pub trials: Vec<PilotTrial>,
    /// The per-batch relative variance of the target's figure, modelled as
    /// query_variance / Q + photon_variance.
    pub query_variance: f64,
    pub photon_variance: f64,
    /// The modelled thread seconds per batch, fixed_s + per_query_s · Q.
    pub fixed_s: f64,
    pub per_query_s: f64,
    pub default_queries: u32,
    pub queries: u32,
    /// Modelled efficiency (1/(variance·time)) at `queries` over that at the default.
    pub predicted_gain: f64,
    /// Wall time the pilot took, s.
    pub wall_s: f64,
    pub why: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct PilotTrial {
    pub queries: u32,
    /// The target figure's relative variance per batch.
    pub variance: f64,
    /// Modelled thread seconds per batch.
    pub work_s: f64,
}

/// The ray state the forward pass runs with: a zero-sized scalar state or a
/// Stokes vector (transport/polarization.rs), with the reason it was chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum Polarization {
    Stokes { why: String },
    Scalar { why: String },
}

impl Polarization {
    pub fn is_stokes(&self) -> bool {
        matches!(self, Polarization::Stokes { .. })
    }
}

impl std::fmt::Display for Polarization {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Polarization::Stokes { why } => write!(f, "Stokes vectors ({why})"),
            Polarization::Scalar { why } => write!(f, "scalar ({why})"),
        }
    }
}

/// summary.json keeps its documented keys: `polarized` (bool) and
/// `polarization` (the sentence the plan prints).
impl Serialize for Polarization {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(2))?;
        m.serialize_entry("polarized", &self.is_stokes())?;
        m.serialize_entry("polarization", &self.to_string())?;
        m.end()
    }
}

/// Wavelength sampling: none when every source is one and the same line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Spectral {
    Monochromatic { nm: f64 },
    Sampled,
}

impl std::fmt::Display for Spectral {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Spectral::Monochromatic { nm } => {
                write!(f, "monochromatic {nm} nm (no spectral sampling)")
            }
            Spectral::Sampled => write!(
                f,
                "sampled: one continuous wavelength per ray; face maps also give colour (x, y, u′v′ per cell)"
            ),
        }
    }
}

/// Stored as the sentence the plan prints (summary.json `plan.spectral`).
impl Serialize for Spectral {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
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

    pub fn new(device: &Device, scene: &Scene) -> Plan {
        let volume_transport = scene
            .bodies
            .iter()
            .zip(&scene.regions[1..])
            .filter(|(_, r)| r.medium.is_some())
            .map(|(b, r)| {
                let m = &scene.media[r.medium.unwrap_or(0)];
                match &m.profile {
                    Some(p) => format!(
                        "{} ({}, concentration graded along {} in {} cells)",
                        b.name,
                        m.name,
                        ["x", "y", "z"][p.axis],
                        p.values.len()
                    ),
                    None => format!("{} ({})", b.name, m.name),
                }
            })
            .collect();
        let lambdas: Vec<(f64, f64)> = device.sources.iter().map(|s| s.spectrum.range()).collect();
        let mono = lambdas.iter().all(|&(a, b)| a == b && a == lambdas[0].0);
        let spectral = if mono {
            Spectral::Monochromatic { nm: lambdas[0].0 }
        } else {
            Spectral::Sampled
        };
        let dispersion = device.ambient.is_dispersive()
            || device
                .bodies
                .iter()
                .any(|b| b.index.as_ref().is_some_and(|m| m.is_dispersive()));
        let mesh_bvh = scene
            .bodies
            .iter()
            .filter_map(|b| match &b.shape {
                crate::scene::BodyShape::Mesh(mesh) => {
                    Some(format!("{} ({} triangles)", b.name, mesh.triangle_count()))
                }
                _ => None,
            })
            .collect();
        let box_interiors = scene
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
            .collect();
        let mut notes = Vec::new();
        // Polarization (docs/method.md §5–6): what in the device needs it.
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
        let polarization = match device.simulation.polarization {
            PolarizationMode::On => Polarization::Stokes {
                why: "simulation.polarization = on".into(),
            },
            PolarizationMode::Off => {
                if !needs.is_empty() {
                    notes.push(format!("polarization is off although the device has {}: results approximate them", needs.join(", ")));
                }
                Polarization::Scalar {
                    why: "off: Fresnel reflectance (Rs+Rp)/2, scattering from p(θ) alone".into(),
                }
            }
            PolarizationMode::Auto if needs.is_empty() => Polarization::Scalar {
                why: "auto: nothing polarizing; Fresnel reflectance (Rs+Rp)/2, an approximation below 1e-3 for depolarizing scatterers".into(),
            },
            PolarizationMode::Auto => Polarization::Stokes {
                why: format!("auto: {}", needs.join(", ")),
            },
        };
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
        let ray_files = ray_file_lines(device, &mut notes);
        if device.emitting_face.is_none() {
            notes.push("no emitting_face given: efficiency is not computed".into());
        }
        let luminance_maps = map_lines(scene, &map_geometry(device, scene));
        if !luminance_maps.is_empty() {
            notes.push("luminance maps and cameras: progressive radius R^d(b+1) = R^d(b)(b + α)/(b + 1) over batches, d = 3 point–point, 2 ray, point–beam and surface (α = 1: fixed); R above is the first batch's".into());
        }
        Plan {
            forward_pass: true,
            backward_pass: !luminance_maps.is_empty(),
            luminance_maps,
            volume_transport,
            polarization,
            spectral,
            dispersion,
            mesh_bvh,
            box_interiors,
            absorption: device.simulation.absorption,
            max_events: device.simulation.max_events,
            far_fields: device.far_fields.iter().map(|f| f.name.clone()).collect(),
            film_stacks: scene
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
                .collect(),
            printed: scene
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
                .collect(),
            ray_files,
            scatter: scene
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
                .collect(),
            pilot: None,
            weight_window: None,
            notes,
        }
    }
}

/// The plan's line for each ray-file source; a note where the file's header
/// and its rays disagree on the total flux.
fn ray_file_lines(device: &Device, notes: &mut Vec<String>) -> Vec<String> {
    let mut out = Vec::new();
    for s in &device.sources {
        let crate::sources::Emitter::RayFile { rays, .. } = &s.emitter else {
            continue;
        };
        let unit = rays.flux_unit.name();
        let stated = match rays.header_flux {
            Some(h) => format!("header {h:.6} {unit}, rays {:.6} {unit}", rays.rays_flux),
            None => format!("rays {:.6} {unit}, header states none", rays.rays_flux),
        };
        let mut line = format!(
            "{}: {} ({} file, {} rays; {stated}; emits {:.6} W, {:.4} lm per copy), drawn with replacement ∝ flux; spectrum: {}",
            s.name,
            rays.file,
            rays.format.name(),
            rays.len(),
            s.power_w,
            s.power_w * s.luminous_efficacy(),
            rays.spectral
        );
        if !rays.ignored.is_empty() {
            line.push_str(&format!("; not used: {}", rays.ignored.join(", ")));
        }
        out.push(line);
        if let Some(h) = rays.header_flux
            && (h - rays.rays_flux).abs() > 0.01 * h
        {
            notes.push(format!(
                "source {:?}: the ray file's header states {h} {unit} but its rays sum to {} {unit}; the header's total is emitted unless flux is given",
                s.name, rays.rays_flux
            ));
        }
    }
    out
}

/// The run plan's line for each luminance map and camera: cells, queries,
/// radius, σ_t·R and the estimators it runs.
pub fn map_lines(scene: &Scene, maps: &[MapGeom]) -> Vec<String> {
    let ray_unfit = scene.ray_unfit();
    maps.iter()
        .map(|g| {
            let sigma = match g.face_grid() {
                Some(f) => scene.regions[scene.bodies[f.body].region as usize]
                    .medium
                    .map(|k| scene.media[k].at(LAMBDA_REF).sigma_t),
                None => scene
                    .media
                    .iter()
                    .map(|m| m.at(LAMBDA_REF).sigma_t)
                    .reduce(f64::max),
            };
            let e = &g.estimators;
            let mut names: Vec<&str> = Vec::new();
            for (on, name) in [
                (e.column.is_some(), "column (kernel-free, no backward pass)"),
                (e.ray, "ray"),
                (e.point, "point–point"),
                (e.beam, "point–beam"),
            ] {
                if on {
                    names.push(name);
                }
            }
            let mut est = if names.is_empty() {
                "forward-only (no backward pass)".to_string()
            } else {
                names.join(" and ")
            };
            if (e.point || e.beam) && sigma.is_some() {
                if let Some(why) = &ray_unfit {
                    est.push_str(&format!(" (not ray: it {why})"));
                }
            }
            format!(
                "{} {} ({}×{} {}, {} queries each per batch, R = {:.4} mm, σ_t·R = {}): {est}{}",
                if g.face_grid().is_some() {
                    "map"
                } else {
                    "camera"
                },
                g.name,
                g.cells[0],
                g.cells[1],
                if g.face_grid().is_some() {
                    "cells"
                } else {
                    "pixels"
                },
                g.queries,
                g.radius_mm,
                sigma.map_or("-".to_string(), |s| format!("{:.3}", s * g.radius_mm)),
                match (g.estimators.forward, g.face_grid()) {
                    (Some(c), Some(_)) => format!(", forward-only within {}°", c.half_angle_deg),
                    _ => String::new(),
                }
            )
        })
        .collect()
}

impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let list = |v: &[String]| {
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        writeln!(f, "run plan:")?;
        writeln!(f, "  forward pass      on")?;
        if self.backward_pass {
            writeln!(f, "  backward pass     on:")?;
            for m in &self.luminance_maps {
                writeln!(f, "                      {m}")?;
            }
        } else {
            writeln!(
                f,
                "  backward pass     skipped (no observer needs query points)"
            )?;
        }
        if self.volume_transport.is_empty() {
            writeln!(f, "  volume transport  skipped (no media)")?;
        } else {
            writeln!(f, "  volume transport  {}", list(&self.volume_transport))?;
        }
        writeln!(f, "  polarization      {}", self.polarization)?;
        writeln!(
            f,
            "  spectral          {}{}",
            self.spectral,
            if self.dispersion {
                ", dispersive indices"
            } else {
                ""
            }
        )?;
        for p in &self.printed {
            writeln!(f, "  printed dots      {p}")?;
        }
        for r in &self.ray_files {
            writeln!(f, "  ray file          {r}")?;
        }
        for r in &self.scatter {
            writeln!(f, "  scatter           {r}")?;
        }
        for st in &self.film_stacks {
            writeln!(f, "  film stack        {st}")?;
        }
        if self.mesh_bvh.is_empty() {
            writeln!(f, "  mesh BVH          skipped (boxes only)")?;
        } else {
            writeln!(f, "  mesh BVH          {}", list(&self.mesh_bvh))?;
        }
        if !self.box_interiors.is_empty() {
            writeln!(
                f,
                "  box interiors     {} (exit found directly, smooth faces taken inline)",
                list(&self.box_interiors)
            )?;
        }
        writeln!(
            f,
            "  absorption        {:?}, max {} events per ray",
            self.absorption, self.max_events
        )?;
        writeln!(f, "  far field         {}", list(&self.far_fields))?;
        if let Some(p) = &self.pilot {
            writeln!(f, "  pilot             {}", p.why)?;
        }
        if let Some(w) = &self.weight_window {
            writeln!(f, "  weight window     {w}")?;
        }
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}

/// σ_t·R below which `auto` picks point–beam (docs/method.md §3: the
/// track-length estimator wins when the query spheres are optically thin).
/// Measured by `lightguide bench` (reports/bench/, 2 cores) on the 100×60×4 mm
/// edge-lit slab, 20×12 cells, R = 2.5 mm, 8 queries per cell: per forward
/// ray point–beam has 25× (σ_t·R 0.003) to 1.05× (2.5) lower variance, but
/// each ray deposits into every sphere its segments cross: a run of the same
/// rays takes 14–17× point–point's time at σ_t·R ≤ 0.01 (few collisions for
/// point–point to score) and 1.8–6× above. In time point–beam wins at
/// σ_t·R = 0.0032 (1.75× and 1.89× more efficient in two full runs), ties at
/// 0.005 (0.94×, 1.23×) and loses from 0.01 up (0.56–0.89×). The threshold
/// sits between 0.0032 and 0.005.
pub const AUTO_BEAM_BELOW_SIGMA_T_R: f64 = 0.004;

/// Which of point–point, point–beam and ray a map or camera runs.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Kernels {
    point: bool,
    beam: bool,
    ray: bool,
}

fn estimators(
    choice: crate::device::EstimatorChoice,
    has_medium: bool,
    sigma_t_r: f64,
    ray_fit: bool,
) -> Kernels {
    use crate::device::EstimatorChoice;
    let k = |point, beam, ray| Kernels { point, beam, ray };
    match (has_medium, choice) {
        (_, EstimatorChoice::Forward | EstimatorChoice::Column) => k(false, false, false),
        // No medium: only diffuse surfaces are seen, scored in the point block.
        (false, _) => k(true, false, false),
        (_, EstimatorChoice::Point) => k(true, false, false),
        (_, EstimatorChoice::Beam) => k(false, true, false),
        (_, EstimatorChoice::Both) => k(true, true, false),
        // Scene::check_ray_observers refused an unfit scene at load.
        (_, EstimatorChoice::Ray) => k(false, false, true),
        // The ray estimator wherever its kernel holds: no smoothing along
        // the view, so none of the sphere's bias where σ_t R is not small
        // (docs/method.md §3); else point–beam or point–point by σ_t R.
        (_, EstimatorChoice::Auto) if ray_fit => k(false, false, true),
        (_, EstimatorChoice::Auto) => {
            let beam = sigma_t_r < AUTO_BEAM_BELOW_SIGMA_T_R;
            k(!beam, beam, false)
        }
    }
}

/// The column estimator's view of a face map's box (tally/scorers/column.rs),
/// where it can see the map (Scene::column_unfit); None otherwise.
pub fn column_view(scene: &Scene, def: &LuminanceMapDef) -> Option<ColumnView> {
    if scene
        .column_unfit(def.face.body, def.view, def.normal)
        .is_some()
    {
        return None;
    }
    let body = &scene.bodies[def.face.body];
    let crate::scene::BodyShape::Box(bx) = &body.shape else {
        return None;
    };
    let medium = scene.regions[body.region as usize].medium?;
    Some(ColumnView {
        bx: *bx,
        face: crate::geometry::aabox::BoxFace::ALL[def.face.local],
        face_base: body.face_base,
        region: body.region,
        outside: body.parent,
        medium,
    })
}

/// What the forward pass needs of each luminance map and camera, estimators resolved.
pub fn map_geometry(device: &Device, scene: &Scene) -> Vec<MapGeom> {
    let ray_fit = scene.ray_unfit().is_none();
    let mut out: Vec<MapGeom> = device
        .luminance_maps
        .iter()
        .map(|def| {
            let body = &scene.bodies[def.face.body];
            let medium = scene.regions[body.region as usize].medium;
            let sigma_t_r = medium.map_or(0.0, |k| {
                scene.media[k].at(LAMBDA_REF).sigma_t * def.radius_mm
            });
            // `auto` takes the column estimator wherever it can see the map
            // (kernel-free; 1.3–6.3× the efficiency of the fastest of point,
            // beam and ray on the benchmark slab, reports/bench).
            let column = match def.estimator {
                EstimatorChoice::Column | EstimatorChoice::Auto => column_view(scene, def),
                _ => None,
            };
            let kernels = if column.is_some() {
                Kernels {
                    point: false,
                    beam: false,
                    ray: false,
                }
            } else {
                estimators(def.estimator, medium.is_some(), sigma_t_r, ray_fit)
            };
            let forward = (def.forward_cone_deg > 0.0)
                .then(|| Cone::from_half_angle_deg(def.forward_cone_deg));
            let cell_area = def.u.length() * def.v.length() / (def.cells[0] * def.cells[1]) as f64;
            MapGeom {
                view: View::Face(FaceGrid {
                    body: def.face.body,
                    local: def.face.local,
                    origin: def.origin,
                    u: def.u,
                    v: def.v,
                    normal: def.normal,
                    view: def.view,
                }),
                name: def.name.clone(),
                cells: def.cells,
                radius_mm: def.radius_mm,
                progressive_alpha: def.progressive_alpha,
                queries: def.queries_per_cell,
                queries_given: def.queries_given,
                surface_depth: def.surface_depth,
                start_region: body.parent,
                face: scene.face_id(def.face),
                estimators: EstimatorSet {
                    point: kernels.point,
                    beam: kernels.beam,
                    ray: kernels.ray,
                    forward,
                    column,
                },
                cell_area,
            }
        })
        .collect();
    for cam in &device.cameras {
        // A camera sees every medium; σ_t·R of the densest decides `auto`.
        let sigma = scene
            .media
            .iter()
            .map(|m| m.at(LAMBDA_REF).sigma_t)
            .fold(0.0, f64::max);
        let kernels = estimators(
            cam.estimator,
            scene.has_media(),
            sigma * cam.radius_mm,
            ray_fit,
        );
        out.push(MapGeom {
            view: View::Camera(Pinhole {
                position: cam.position,
                forward: cam.forward,
                right: cam.right,
                up: cam.up,
                tan_half_fov: cam.tan_half_fov,
                resolution: cam.resolution,
            }),
            name: cam.name.clone(),
            cells: cam.resolution,
            radius_mm: cam.radius_mm,
            progressive_alpha: cam.progressive_alpha,
            queries: cam.queries_per_pixel,
            queries_given: cam.queries_given,
            surface_depth: cam.surface_depth,
            start_region: scene.region_of_point(cam.position),
            face: u32::MAX,
            estimators: EstimatorSet {
                point: kernels.point,
                beam: kernels.beam,
                ray: kernels.ray,
                forward: None,
                column: None,
            },
            cell_area: 0.0,
        });
    }
    out
}
