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
use crate::results::{MapFigures, Results};

pub use crate::results::far_field_stem;

/// What `write_all` wrote: the file names, and the run's warnings (in
/// summary.json; the caller prints them).
pub struct Written {
    pub files: Vec<String>,
    pub warnings: Vec<String>,
}

/// Write every output of a run into `dir` (created if needed).
pub fn write_all(dir: &Path, device: &Device, results: &Results) -> Result<Written, Error> {
    // Build everything in memory first: nothing touches the disk if a step fails.
    let mut outputs: Vec<(String, Vec<u8>)> = Vec::new();
    let text = results
        .summary
        .to_json()
        .map_err(|e| Error::json("summary.json", e))?;
    outputs.push(("summary.json".into(), text.into_bytes()));
    let batches = results.summary.batches;
    for (k, (ff, table)) in device
        .far_fields
        .iter()
        .zip(&results.far_fields)
        .enumerate()
    {
        let stem = far_field_stem("goniometric", k, &ff.name);
        outputs.push((format!("{stem}.csv"), goniometric::csv(ff, table)?));
        let cstem = far_field_stem("colour_over_angle", k, &ff.name);
        outputs.push((format!("{cstem}.csv"), goniometric::colour_csv(ff, table)?));
        if let Some(v) = &results.summary.far_field[k].viewing_angle {
            outputs.push((v.file.clone(), viewing::csv(v, batches)?));
            outputs.push((
                v.file.replace(".csv", ".png"),
                viewing::png(&device.name, v)?,
            ));
            if let Some(c) = &v.conoscope {
                outputs.push((c.file.clone(), viewing::conoscope_csv(v, c, batches)?));
                outputs.push((
                    c.file.replace(".csv", ".png"),
                    viewing::conoscope_png(&device.name, v, c)?,
                ));
            }
        }
        let phot = table.photometry();
        let (emitted_lm, cct) = (results.emitted_lm, results.emitted_cct_k);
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
        if results.polarized {
            let pstem = far_field_stem("polarization", k, &ff.name);
            outputs.push((
                format!("{pstem}.png"),
                plot::dolp_png(&device.name, ff, table)?,
            ));
        }
        outputs.push((
            format!("{stem}.png"),
            plot::polar_png(&device.name, ff, table)?,
        ));
    }
    for f in &results.maps {
        match f {
            MapFigures::Face {
                table: t,
                colour: c,
            } => {
                outputs.push((format!("luminance-{}.csv", t.name), luminance::csv(t)?));
                outputs.push((
                    format!("luminance-{}.png", t.name),
                    luminance::png(&device.name, t)?,
                ));
                if let Some(cells) = c {
                    outputs.push((format!("colour-{}.csv", t.name), colour::csv(t, cells)?));
                    outputs.push((
                        format!("colour-{}.png", t.name),
                        colour::png(&device.name, t, cells)?,
                    ));
                }
            }
            MapFigures::Camera { name, image } => {
                outputs.push((format!("camera-{name}.png"), camera::png(image)?));
                outputs.push((format!("camera-{name}.exr"), camera::exr(image)?));
            }
        }
    }
    for t in &results.illuminance {
        let (csv, png) = crate::results::illuminance::illuminance_files(&t.name);
        outputs.push((csv, illuminance::csv(t)?));
        outputs.push((png, illuminance::png(&device.name, t)?));
    }
    files::replace_run_outputs(dir, &outputs)?;
    Ok(Written {
        files: outputs.into_iter().map(|(n, _)| n).collect(),
        warnings: results.summary.warnings.clone(),
    })
}
