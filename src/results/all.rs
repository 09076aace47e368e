//! Every figure of a run, computed once from its tallies after the run:
//! summary.json's record, each far field's table, each map's luminance and
//! colour, each camera's image, each illuminance map's cells. The writers
//! (report/) and the console only format it.

use super::colour::{CellColour, cell_colours};
use super::far_field::FarFieldTable;
use super::illuminance::IlluminanceTable;
use super::image::Image;
use super::luminance::LuminanceTable;
use super::summary::Summary;
use crate::device::Device;
use crate::run::RunResult;
use crate::scene::Scene;

/// A luminance map's figures (its colour where wavelengths are sampled), or
/// a camera's image.
pub enum MapFigures {
    Face {
        table: LuminanceTable,
        colour: Option<Vec<CellColour>>,
    },
    Camera {
        name: String,
        image: Image,
    },
}

pub struct Results {
    /// summary.json, the run's warnings included.
    pub summary: Summary,
    pub far_fields: Vec<FarFieldTable>,
    /// One per luminance map and camera, in the device's order.
    pub maps: Vec<MapFigures>,
    pub illuminance: Vec<IlluminanceTable>,
    /// Whether rays carried Stokes vectors (the DoLP plots).
    pub polarized: bool,
}

impl Results {
    pub fn new(device: &Device, scene: &Scene, r: &RunResult) -> Results {
        let warnings = crate::warnings::all(device, scene, r);
        let maps: Vec<MapFigures> = r
            .maps
            .iter()
            .enumerate()
            .map(|(m, g)| {
                // A camera has no face (its id is out of range).
                let face = scene
                    .faces
                    .get(g.face as usize)
                    .map_or("", |f| f.name.as_str());
                match LuminanceTable::of(g, r, m, face) {
                    Some(table) => MapFigures::Face {
                        table,
                        colour: r.plan.gives_colour().then(|| cell_colours(g, r, m)),
                    },
                    None => MapFigures::Camera {
                        name: g.name.clone(),
                        image: Image::from_run(g, r, m),
                    },
                }
            })
            .collect();
        let images: Vec<Option<&Image>> = maps
            .iter()
            .map(|f| match f {
                MapFigures::Camera { image, .. } => Some(image),
                MapFigures::Face { .. } => None,
            })
            .collect();
        let summary = super::collect::summary(device, scene, r, &warnings, &images);
        Results {
            far_fields: device
                .far_fields
                .iter()
                .enumerate()
                .map(|(k, ff)| FarFieldTable::of(ff, &r.far_fields[k], r, k))
                .collect(),
            illuminance: (0..r.illuminance.len())
                .map(|k| IlluminanceTable::of(r, k))
                .collect(),
            polarized: r.plan.polarized(),
            summary,
            maps,
        }
    }
}
