//! A face map's luminance per cell, computed once from the tallies: every
//! estimator that ran, luminance (cd/m²) and radiance (W/(m² sr)), each ±
//! SE, with the cell centres. luminance-*.csv, its picture and the colour
//! map's files format it.

use glam::DVec3;

use super::uniformity::PER_MM2_TO_PER_M2;
use crate::run::RunResult;
use crate::stats::Estimate;
use crate::tally::Unit;
use crate::tally::map::MapGeom;

#[derive(Clone, Debug)]
pub struct LuminanceTable {
    pub name: String,
    /// The face's name, "<body>.<face>".
    pub face: String,
    /// The viewing direction (toward the face).
    pub view: DVec3,
    pub cells: [usize; 2],
    /// The face's size along its u and v axes (mm).
    pub size_mm: [f64; 2],
    /// The estimators that ran, the primary one first where it leads.
    pub estimators: Vec<&'static str>,
    /// The estimator the picture, the colour and the figures use.
    pub primary: &'static str,
    pub batches: u32,
    /// Cell centres in world mm, cell c = j·nu + i.
    pub centres: Vec<DVec3>,
    /// Per cell, per estimator (in `estimators`' order): luminance cd/m² and
    /// radiance W/(m² sr).
    pub values: Vec<Vec<[Estimate; 2]>>,
}

impl LuminanceTable {
    /// Map m of run `r`, on the face named `face`; None for a camera.
    pub fn of(g: &MapGeom, r: &RunResult, m: usize, face: &str) -> Option<LuminanceTable> {
        let def = g.face_grid()?;
        let [nu, nv] = g.cells;
        let running: Vec<_> = g.estimators.running().collect();
        let primary = g.estimators.primary();
        let cell = |c: usize, est, u| r.stats.get(r.layout.map(m, est, u, c));
        let centres = (0..nu * nv)
            .map(|c| {
                let (i, j) = (c % nu, c / nu);
                def.origin
                    + def.u * ((i as f64 + 0.5) / nu as f64)
                    + def.v * ((j as f64 + 0.5) / nv as f64)
            })
            .collect();
        let values = (0..nu * nv)
            .map(|c| {
                running
                    .iter()
                    .map(|&est| {
                        [Unit::Lm, Unit::W].map(|u| cell(c, est, u).scaled(PER_MM2_TO_PER_M2))
                    })
                    .collect()
            })
            .collect();
        Some(LuminanceTable {
            name: g.name.clone(),
            face: face.to_string(),
            view: def.view,
            cells: g.cells,
            size_mm: [def.u.length(), def.v.length()],
            estimators: running.iter().map(|e| e.name()).collect(),
            primary: primary.name(),
            batches: r.batches,
            centres,
            values,
        })
    }

    /// Per cell, the primary estimator's mean luminance (cd/m²).
    pub fn primary_cd_m2(&self) -> Vec<f64> {
        let k = self
            .estimators
            .iter()
            .position(|e| *e == self.primary)
            .unwrap_or(0);
        self.values.iter().map(|cell| cell[k][0].mean).collect()
    }
}
