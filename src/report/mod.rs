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

use crate::results::{Output, file_name};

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
        let name = |what, ext| file_name(what, &ff.name, ext);
        outputs.push((
            name(Output::Goniometric, "csv"),
            goniometric::csv(ff, table)?,
        ));
        outputs.push((
            name(Output::ColourOverAngle, "csv"),
            goniometric::colour_csv(ff, table)?,
        ));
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
        // The IES/LDT headers take the emitted flux and its CCT from the summary.
        let s = &results.summary;
        let (emitted_lm, cct) = (s.flux.emitted_lm.mean, s.colour.emitted.cct_k);
        // Electrical input power is unknown to an optical simulation: 0.
        outputs.push((
            name(Output::Goniometric, "ies"),
            photometric::ies(device, ff, &phot, emitted_lm, 0.0).into_bytes(),
        ));
        outputs.push((
            name(Output::Goniometric, "ldt"),
            photometric::ldt(
                device,
                ff,
                &name(Output::Goniometric, "ldt"),
                &phot,
                emitted_lm,
                0.0,
                cct,
            )
            .into_bytes(),
        ));
        if results.polarized {
            outputs.push((
                name(Output::Polarization, "png"),
                plot::dolp_png(&device.name, ff, table)?,
            ));
        }
        outputs.push((
            name(Output::Goniometric, "png"),
            plot::polar_png(&device.name, ff, table)?,
        ));
    }
    for f in &results.maps {
        match f {
            MapFigures::Face {
                table: t,
                colour: c,
            } => {
                outputs.push((
                    file_name(Output::Luminance, &t.name, "csv"),
                    luminance::csv(t)?,
                ));
                outputs.push((
                    file_name(Output::Luminance, &t.name, "png"),
                    luminance::png(&device.name, t)?,
                ));
                if let Some(cells) = c {
                    outputs.push((
                        file_name(Output::Colour, &t.name, "csv"),
                        colour::csv(t, cells)?,
                    ));
                    outputs.push((
                        file_name(Output::Colour, &t.name, "png"),
                        colour::png(&device.name, t, cells)?,
                    ));
                }
            }
            MapFigures::Camera { name, image } => {
                outputs.push((file_name(Output::Camera, name, "png"), camera::png(image)?));
                outputs.push((file_name(Output::Camera, name, "exr"), camera::exr(image)?));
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
