//! A run's `Summary` from its tallies, the device and the scene.

use super::files::{Output, file_name};
use super::image::Image;
use super::maps::{camera_summaries, map_summaries};
use super::summary::*;
use super::viewing::viewing_angle;
use crate::device::Device;
use crate::run::RunResult;
use crate::scene::{BodyShape, Scene};
use crate::tally::Unit;

/// Flux reaching far field k (sum of its bins' means; W or lm).
pub fn far_field_flux(r: &RunResult, k: usize, u: Unit) -> f64 {
    let m = r.stats.means();
    (0..r.far_fields[k].len())
        .map(|b| m[r.layout.far_field(k, u, b)])
        .sum()
}

/// The run's efficiency in W: flux out of the emitting face over flux emitted.
pub fn efficiency_w(r: &RunResult) -> crate::stats::Estimate {
    r.stats.get(r.layout.efficiency(Unit::W))
}

/// Colour of a global score: x, y (batch mean ± SE) and CCT/Duv of the mean XYZ.
fn colour(r: &RunResult, w_index: usize, xy_index: usize) -> Colour {
    let xyz = r.layout.xyz(r.stats.means(), w_index);
    let cct = crate::spectral::colour::cct(xyz);
    Colour {
        x: r.stats.get(xy_index),
        y: r.stats.get(xy_index + 1),
        cct_k: cct.map(|c| c.cct_k),
        duv: cct.map(|c| c.duv),
    }
}

fn flux_terms(scene: &Scene, r: &RunResult, u: Unit) -> FluxTerms {
    let (l, s) = (&r.layout, &r.stats);
    let mut escaped: ByName = scene
        .faces
        .iter()
        .enumerate()
        .map(|(f, face)| (face.name.clone(), s.get(l.escaped(u, f))))
        .collect();
    escaped.insert("lost".into(), s.get(l.lost(u)));
    let per_body = |idx: &dyn Fn(usize) -> usize| -> ByName {
        scene
            .bodies
            .iter()
            .enumerate()
            .map(|(b, body)| (body.name.clone(), s.get(idx(b))))
            .collect()
    };
    let emitted = s.get(l.emitted(u));
    let residual = l.balance_residual(s.means(), u);
    FluxTerms {
        emitted,
        escaped,
        absorbed: per_body(&|b| l.absorbed_total(u, b)),
        absorbed_volume: per_body(&|b| l.absorbed_volume(u, b)),
        absorbed_surface: per_body(&|b| l.absorbed_surface(u, b)),
        truncated: s.get(l.truncated(u)),
        roulette: s.get(l.roulette(u)),
        balance_relative_residual: if emitted.mean > 0.0 {
            residual / emitted.mean
        } else {
            0.0
        },
    }
}

fn far_fields(device: &Device, r: &RunResult) -> Vec<FarFieldSummary> {
    let (l, s) = (&r.layout, &r.stats);
    device
        .far_fields
        .iter()
        .enumerate()
        .map(|(k, ff)| {
            let bins = &r.far_fields[k];
            FarFieldSummary {
                name: ff.name.clone(),
                file: file_name(Output::Goniometric, &ff.name, "csv"),
                colour_file: file_name(Output::ColourOverAngle, &ff.name, "csv"),
                axis: ff.axis.to_array(),
                phi_zero: ff.phi_zero.to_array(),
                theta_step_deg: ff.theta_step_deg,
                phi_step_deg: ff.phi_step_deg,
                flux_w: far_field_flux(r, k, Unit::W),
                flux_lm: far_field_flux(r, k, Unit::Lm),
                flux_w_std_err: s.get(l.far_field_total(k, Unit::W)).std_err,
                flux_lm_std_err: s.get(l.far_field_total(k, Unit::Lm)).std_err,
                analysers: ff
                    .analysers
                    .iter()
                    .enumerate()
                    .map(|(a, (deg, axis))| AnalyserSummary {
                        transmission_axis_deg: *deg,
                        transmission_axis: axis.to_array(),
                        passed_fraction: s.get(l.analyser_fraction(k, a)),
                        passed_w: (0..bins.len())
                            .map(|b| s.get(l.far_field_analyser(k, a, b)).mean)
                            .sum::<f64>(),
                    })
                    .collect(),
                viewing_angle: viewing_angle(device, r, k),
            }
        })
        .collect()
}

fn geometry(device: &Device, scene: &Scene) -> Geometry {
    let bodies = scene
        .bodies
        .iter()
        .zip(&device.bodies)
        .map(|(b, def)| {
            let (kind, min, max) = match &b.shape {
                BodyShape::Box(x) => ("box", x.min, x.max),
                BodyShape::Mesh(m) => ("mesh", m.min, m.max),
            };
            BodyBox {
                name: b.name.clone(),
                shape: kind.into(),
                min_mm: min.to_array(),
                max_mm: max.to_array(),
                material: def.material.clone(),
                medium: def.medium.map(|k| scene.media[k].name.clone()),
            }
        })
        .collect();
    let sources = scene
        .sources
        .iter()
        .map(|s| {
            let n = s.source.frame().n;
            SourcePlacement {
                name: s.source.name.clone(),
                centers_mm: s.source.centers.iter().map(|c| c.to_array()).collect(),
                direction: n.to_array(),
            }
        })
        .collect();
    Geometry { bodies, sources }
}

/// Everything summary.json holds of a run.
pub fn summary(
    device: &Device,
    scene: &Scene,
    r: &RunResult,
    warnings: &[String],
    images: &[Option<&Image>],
) -> Summary {
    let (l, s) = (&r.layout, &r.stats);
    Summary {
        device: device.name.clone(),
        description: device.description.clone(),
        lightguide_version: env!("CARGO_PKG_VERSION").into(),
        rays: r.rays,
        batches: r.batches,
        seed: r.seed,
        threads: r.threads,
        wall_s: r.wall_s,
        stop_reason: r.stop_reason.clone(),
        warnings: warnings.to_vec(),
        rays_traced: r.traced.rays,
        rays_per_s: r.traced.rays as f64 / r.wall_s.max(1e-12),
        segments_per_s: r.traced.segments as f64 / r.wall_s.max(1e-12),
        backward_pass_thread_s: r.counters.backward_ns as f64 * 1e-9,
        plan: serde_json::to_value(&r.plan).unwrap_or(serde_json::Value::Null),
        sources: device
            .sources
            .iter()
            .map(|src| SourceSummary {
                name: src.name.clone(),
                copies: src.centers.len(),
                flux_w: src.total_power_w(),
                flux_lm: src.total_power_w() * src.luminous_efficacy(),
                luminous_efficacy_lm_per_w: src.luminous_efficacy(),
                ray_file: match &src.emitter {
                    crate::sources::Emitter::RayFile { rays, .. } => Some(format!(
                        "{} ({}, {} rays)",
                        rays.file,
                        rays.format.name(),
                        rays.len()
                    )),
                    _ => None,
                },
            })
            .collect(),
        flux: Flux::new(
            flux_terms(scene, r, Unit::W),
            flux_terms(scene, r, Unit::Lm),
        ),
        emitting_face: r.emitting_face.map(|f| scene.faces[f].name.clone()),
        efficiency: r.emitting_face.map(|_| efficiency_w(r)),
        efficiency_lm: r.emitting_face.map(|_| s.get(l.efficiency(Unit::Lm))),
        counters: CounterSummary {
            segments: r.counters.segments,
            truncated_rays: r.counters.truncated_rays,
            leaked_rays: r.counters.leaks,
            deposits: r.counters.deposits,
            backward_paths: r.counters.backward_paths,
        },
        far_field: far_fields(device, r),
        geometry: geometry(device, scene),
        luminance_maps: map_summaries(r),
        cameras: camera_summaries(r, images),
        illuminance_maps: super::illuminance::illuminance_summaries(r),
        film_stacks: super::films::stack_summaries(&scene.stacks, r),
        colour: ColourSummary {
            emitted: colour(r, l.emitted(Unit::W), l.emitted_xy()),
            emitting_face: r
                .emitting_face
                .map(|f| colour(r, l.escaped(Unit::W, f), l.emitting_face_xy())),
        },
    }
}
