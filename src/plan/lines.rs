//! The plan's lines for ray-file sources and for luminance maps and cameras.

use crate::device::Device;
use crate::scene::Scene;
use crate::spectral::LAMBDA_REF;
use crate::tally::map::MapGeom;

/// The plan's line for each ray-file source, with a note where the file's
/// header and its rays disagree on the total flux.
pub(super) fn ray_file_lines(device: &Device) -> Vec<(String, Option<String>)> {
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
        let note = rays
            .header_flux
            .filter(|h| (h - rays.rays_flux).abs() > 0.01 * h)
            .map(|h| format!(
                "source {:?}: the ray file's header states {h} {unit} but its rays sum to {} {unit}; the header's total is emitted unless flux is given",
                s.name, rays.rays_flux
            ));
        out.push((line, note));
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
