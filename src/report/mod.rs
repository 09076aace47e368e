//! Reports: summary.json, goniometric.csv, the polar intensity plot. Every
//! file is written to a temporary name and renamed when complete, and only
//! after the run has finished, so a failed run never leaves partial output.

pub mod camera;
pub mod colour;
pub mod design;
pub mod dot_layout;
pub mod files;
pub mod films;
pub mod format;
pub mod goniometric;
pub mod html;
pub mod illuminance;
pub mod luminance;
pub mod media;
pub mod pdf;
pub mod photometric;
pub mod plot;
pub mod ramp;
pub mod svg;
pub mod viewing;
pub mod xy_plot;

use std::path::Path;

use crate::Error;
use crate::device::Device;
use crate::run::RunResult;
use crate::scene::Scene;

pub use crate::results::far_field_stem;

/// What `write_all` wrote: the file names, and the run's warnings (in
/// summary.json; the caller prints them).
pub struct Written {
    pub files: Vec<String>,
    pub warnings: Vec<String>,
}

/// Write every output of a run into `dir` (created if needed).
pub fn write_all(
    dir: &Path,
    device: &Device,
    scene: &Scene,
    result: &RunResult,
) -> Result<Written, Error> {
    // Build everything in memory first: nothing touches the disk if a step fails.
    let mut outputs: Vec<(String, Vec<u8>)> = Vec::new();
    let warnings = crate::warnings::all(device, scene, result);
    let text = crate::results::summary(device, scene, result, &warnings)
        .to_json()
        .map_err(|e| Error::json("summary.json", e))?;
    outputs.push(("summary.json".into(), text.into_bytes()));
    for (k, ff) in device.far_fields.iter().enumerate() {
        let stem = far_field_stem("goniometric", k, &ff.name);
        outputs.push((
            format!("{stem}.csv"),
            goniometric::csv(ff, &result.far_fields[k], result, k)?,
        ));
        let cstem = far_field_stem("colour_over_angle", k, &ff.name);
        outputs.push((
            format!("{cstem}.csv"),
            goniometric::colour_csv(ff, &result.far_fields[k], result, k)?,
        ));
        if let Some(v) = crate::results::viewing::viewing_angle(device, result, k) {
            outputs.push((v.file.clone(), viewing::csv(&v, result.batches)?));
            outputs.push((
                v.file.replace(".csv", ".png"),
                viewing::png(&device.name, &v)?,
            ));
            if let Some(c) = &v.conoscope {
                outputs.push((
                    c.file.clone(),
                    viewing::conoscope_csv(&v, c, result.batches)?,
                ));
                outputs.push((
                    c.file.replace(".csv", ".png"),
                    viewing::conoscope_png(&device.name, &v, c)?,
                ));
            }
        }
        let phot = photometric::from_far_field(ff, &result.far_fields[k], result, k);
        let m = result.stats.means();
        let l = &result.layout;
        let emitted_lm = m[l.emitted(crate::tally::Unit::Lm)];
        let cct = crate::spectral::colour::cct(l.xyz(m, l.emitted(crate::tally::Unit::W)))
            .map(|c| c.cct_k);
        // Electrical input power is unknown to an optical simulation: 0.
        outputs.push((
            format!("{stem}.ies"),
            photometric::ies(device, ff, &phot, emitted_lm, 0.0).into_bytes(),
        ));
        outputs.push((
            format!("{stem}.ldt"),
            photometric::ldt(
                device,
                ff,
                &format!("{stem}.ldt"),
                &phot,
                emitted_lm,
                0.0,
                cct,
            )
            .into_bytes(),
        ));
        if result.plan.polarized() {
            let pstem = far_field_stem("polarization", k, &ff.name);
            outputs.push((
                format!("{pstem}.png"),
                plot::dolp_png(&device.name, ff, &result.far_fields[k], result, k)?,
            ));
        }
        outputs.push((
            format!("{stem}.png"),
            plot::polar_png(&device.name, ff, &result.far_fields[k], result, k)?,
        ));
    }
    for (m, g) in result.maps.iter().enumerate() {
        if g.face_grid().is_some() {
            outputs.push((
                format!("luminance-{}.csv", g.name),
                luminance::csv(g, result, m)?,
            ));
            outputs.push((
                format!("luminance-{}.png", g.name),
                luminance::png(&device.name, g, result, m)?,
            ));
            if result.plan.gives_colour() {
                let cells = crate::results::colour::cell_colours(g, result, m);
                outputs.push((
                    format!("colour-{}.csv", g.name),
                    colour::csv(g, &cells, result.batches)?,
                ));
                outputs.push((
                    format!("colour-{}.png", g.name),
                    colour::png(&device.name, g, &cells)?,
                ));
            }
        } else {
            let img = camera::Image::from_run(g, result, m);
            outputs.push((format!("camera-{}.png", g.name), camera::png(&img)?));
            outputs.push((format!("camera-{}.exr", g.name), camera::exr(&img)?));
        }
    }
    for k in 0..result.illuminance.len() {
        let (csv, png) =
            crate::results::illuminance::illuminance_files(&result.illuminance[k].name);
        outputs.push((csv, illuminance::csv(result, k)?));
        outputs.push((png, illuminance::png(&device.name, result, k)?));
    }
    files::replace_run_outputs(dir, &outputs)?;
    Ok(Written {
        files: outputs.into_iter().map(|(n, _)| n).collect(),
        warnings,
    })
}
