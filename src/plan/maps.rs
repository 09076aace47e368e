//! Which estimators each luminance map and camera runs, with its kernel radius and queries (docs/method.md §3).

use crate::device::{Device, EstimatorChoice, LuminanceMapDef};
use crate::scene::Scene;
use crate::spectral::LAMBDA_REF;
use crate::tally::estimator::{ColumnView, Cone, EstimatorSet};
use crate::tally::map::{FaceGrid, MapGeom, Pinhole, View};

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
