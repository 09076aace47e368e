//! The run plan: what this run needs, decided once at load from the scene
//! and the requested outputs (docs/method.md §6), printed at start-up and stored
//! in summary.json.

use serde::Serialize;

use crate::device::{AbsorptionMode, Device, PolarizationMode};
use crate::scene::Scene;

#[derive(Clone, Debug, Serialize)]
pub struct Plan {
    pub forward_pass: bool,
    /// Skipped: no observer needs query points (luminance maps and cameras arrive with issue 4).
    pub backward_pass: bool,
    /// Bodies whose interior is a scattering/absorbing medium (free-flight code runs only there).
    pub volume_transport: Vec<String>,
    /// Whether forward rays carry Stokes vectors, and why.
    pub polarized: bool,
    pub polarization: String,
    /// "sampled" (continuous λ from each source spectrum) or "monochromatic λ nm".
    pub spectral: String,
    pub dispersion: bool,
    pub mesh_bvh: Vec<String>,
    pub absorption: AbsorptionMode,
    pub max_events: u32,
    pub far_fields: Vec<String>,
    /// Luminance maps: estimators, radius, σ_t·R.
    pub luminance_maps: Vec<String>,
    pub notes: Vec<String>,
}

impl Plan {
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
            format!("monochromatic {} nm (no spectral sampling)", lambdas[0].0)
        } else {
            "sampled: one continuous wavelength per ray".into()
        };
        let dispersion = device.ambient.is_dispersive()
            || device
                .bodies
                .iter()
                .any(|b| b.index.as_ref().is_some_and(|m| m.is_dispersive()));
        let mesh_bvh = device
            .bodies
            .iter()
            .filter_map(|b| match &b.shape {
                crate::device::Shape::Mesh { mesh, .. } => {
                    Some(format!("{} ({} triangles)", b.name, mesh.triangle_count()))
                }
                _ => None,
            })
            .collect();
        let mut notes = Vec::new();
        // Polarization (docs/method.md §5–6): what in the device needs it.
        let mut needs = Vec::new();
        for m in &device.media {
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
        for f in &device.far_fields {
            if !f.analysers.is_empty() {
                needs.push(format!("analysers on far field {:?}", f.name));
            }
        }
        let (polarized, polarization) = match device.simulation.polarization {
            PolarizationMode::On => (true, "Stokes vectors (simulation.polarization = on)".to_string()),
            PolarizationMode::Off => {
                if !needs.is_empty() {
                    notes.push(format!("polarization is off although the device has {}: results approximate them", needs.join(", ")));
                }
                (false, "scalar (off: Fresnel reflectance (Rs+Rp)/2, scattering from p(θ) alone)".to_string())
            }
            PolarizationMode::Auto if needs.is_empty() => (
                false,
                "scalar (auto: nothing polarizing; Fresnel reflectance (Rs+Rp)/2, an approximation below 1e-3 for depolarizing scatterers)".to_string(),
            ),
            PolarizationMode::Auto => (true, format!("Stokes vectors (auto: {})", needs.join(", "))),
        };
        for b in &device.bodies {
            if let crate::device::Shape::Mesh { mesh, file } = &b.shape {
                if mesh.degenerate > 0 {
                    notes.push(format!(
                        "{}: {} zero-area triangles in {} ignored",
                        b.name, mesh.degenerate, file
                    ));
                }
            }
        }
        if device.emitting_face.is_none() {
            notes.push("no emitting_face given: efficiency is not computed".into());
        }
        let luminance_maps: Vec<String> = crate::run::map_geometry(device, scene)
            .iter()
            .map(|g| {
                let sigma = match g.face_def() {
                    Some(def) => scene.regions[scene.bodies[def.face.body].region as usize]
                        .medium
                        .map(|k| scene.media[k].at(crate::transport::backward::LAMBDA_REF).sigma_t),
                    None => scene.media.iter().map(|m| m.at(crate::transport::backward::LAMBDA_REF).sigma_t).reduce(f64::max),
                };
                let est = match (g.point, g.beam) {
                    (true, true) => "point–point and point–beam",
                    (true, false) => "point–point",
                    (false, true) => "point–beam",
                    (false, false) => "forward-only (no backward pass)",
                };
                format!(
                    "{} {} ({}×{} {}, {} queries each per batch, R = {:.4} mm, σ_t·R = {}): {est}{}",
                    if g.face_def().is_some() { "map" } else { "camera" },
                    g.name,
                    g.cells[0],
                    g.cells[1],
                    if g.face_def().is_some() { "cells" } else { "pixels" },
                    g.queries,
                    g.radius_mm,
                    sigma.map_or("-".to_string(), |s| format!("{:.3}", s * g.radius_mm)),
                    match (g.cone, g.face_def()) {
                        (Some(_), Some(d)) => format!(", forward-only within {}°", d.forward_cone_deg),
                        _ => String::new(),
                    }
                )
            })
            .collect();
        if !luminance_maps.is_empty() {
            notes.push("luminance maps and cameras: progressive radius R²(b+1) = R²(b)(b + α)/(b + 1) over batches (α = 1: fixed); R above is the first batch's".into());
        }
        Plan {
            forward_pass: true,
            backward_pass: !luminance_maps.is_empty(),
            luminance_maps,
            volume_transport,
            polarized,
            polarization,
            spectral,
            dispersion,
            mesh_bvh,
            absorption: device.simulation.absorption,
            max_events: device.simulation.max_events,
            far_fields: device.far_fields.iter().map(|f| f.name.clone()).collect(),
            notes,
        }
    }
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
        if self.mesh_bvh.is_empty() {
            writeln!(f, "  mesh BVH          skipped (boxes only)")?;
        } else {
            writeln!(f, "  mesh BVH          {}", list(&self.mesh_bvh))?;
        }
        writeln!(
            f,
            "  absorption        {:?}, max {} events per ray",
            self.absorption, self.max_events
        )?;
        writeln!(f, "  far field         {}", list(&self.far_fields))?;
        for n in &self.notes {
            writeln!(f, "  note: {n}")?;
        }
        Ok(())
    }
}
