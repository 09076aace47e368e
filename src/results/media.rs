//! What each medium amounts to per wavelength: the table behind
//! `lightguide media` (text or JSON; report/media.rs writes the text).

use std::path::Path;

use serde::Serialize;

use crate::device::Device;
use crate::media::Medium;

#[derive(Serialize, Debug)]
pub struct MediumRow {
    pub lambda_nm: f64,
    pub sigma_s_per_mm: f64,
    pub sigma_a_per_mm: f64,
    pub sigma_t_per_mm: f64,
    pub albedo: f64,
    pub g: f64,
    pub mean_free_path_mm: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub number_density_per_mm3: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size_parameter: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_index: Option<[f64; 2]>,
}

#[derive(Serialize, Debug)]
pub struct MediumReport {
    pub name: String,
    pub phase: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub host: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub volume_fraction: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_radius_um: Option<f64>,
    pub rows: Vec<MediumRow>,
}

pub fn media_report(media: &[Medium]) -> Vec<MediumReport> {
    media
        .iter()
        .map(|m| {
            let rows = match &m.particles {
                Some(pm) => pm
                    .nodes
                    .iter()
                    .map(|o| {
                        let sa = m.sigma_a.at(o.lambda_nm);
                        let st = o.sigma_s + sa;
                        MediumRow {
                            lambda_nm: o.lambda_nm,
                            sigma_s_per_mm: o.sigma_s,
                            sigma_a_per_mm: sa,
                            sigma_t_per_mm: st,
                            albedo: if st > 0.0 { o.sigma_s / st } else { 0.0 },
                            g: o.g,
                            mean_free_path_mm: 1.0 / st,
                            number_density_per_mm3: Some(o.number_density),
                            size_parameter: Some(o.size_parameter),
                            relative_index: Some([o.m.re, o.m.im]),
                        }
                    })
                    .collect(),
                None => (0..=8)
                    .map(|i| {
                        let l = 380.0 + 50.0 * i as f64;
                        let l = if i == 8 { 780.0 } else { l };
                        let at = m.at(l);
                        MediumRow {
                            lambda_nm: l,
                            sigma_s_per_mm: m.sigma_s.at(l),
                            sigma_a_per_mm: m.sigma_a.at(l),
                            sigma_t_per_mm: at.sigma_t,
                            albedo: at.albedo,
                            g: m.phase.mean_cosine(l),
                            mean_free_path_mm: 1.0 / at.sigma_t,
                            number_density_per_mm3: None,
                            size_parameter: None,
                            relative_index: None,
                        }
                    })
                    .collect(),
            };
            MediumReport {
                name: m.name.clone(),
                phase: m.phase.describe(),
                host: m.particles.as_ref().map(|p| p.host_name.clone()),
                volume_fraction: m.particles.as_ref().map(|p| p.particles.volume_fraction),
                median_radius_um: m.particles.as_ref().map(|p| p.particles.median_radius_um()),
                rows,
            }
        })
        .collect()
}

/// The table of every medium of the device file at `path`.
pub fn media_of_file(path: &Path) -> Result<Vec<MediumReport>, crate::Error> {
    let d = Device::load(path)?;
    let media = crate::scene::build_media(&d, &path.display().to_string())?;
    Ok(media_report(&media))
}
