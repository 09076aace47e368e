//! An illuminance map's outputs: illuminance-<name>.csv (per cell the
//! irradiance W/m² and illuminance lx, each ± SE) and its picture.

use super::luminance::{GridMarks, grid_png};
use crate::Error;
use crate::results::illuminance::lux;
use crate::run::RunResult;
use crate::tally::Unit;

pub fn csv(r: &RunResult, k: usize) -> Result<Vec<u8>, Error> {
    let t = &r.illuminance[k];
    let a = t.cell_area();
    let mut out = format!(
        "# illuminance map {}: light arriving at the rectangle (normal of its lit side {:?}), per cell of {a:.4} mm², counted where each forward ray arrives (kernel-free); std_err over {} batches; x, y, z: cell centre (mm)\n",
        t.name,
        t.normal.to_array(),
        r.batches
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("illuminance CSV", x);
        w.write_record([
            "i",
            "j",
            "x_mm",
            "y_mm",
            "z_mm",
            "irradiance_w_m2",
            "irradiance_w_m2_std_err",
            "illuminance_lx",
            "illuminance_lx_std_err",
        ])
        .map_err(e)?;
        let [nu, nv] = t.cells;
        for j in 0..nv {
            for i in 0..nu {
                let c = j * nu + i;
                let p = t.origin
                    + (i as f64 + 0.5) / nu as f64 * t.size[0] * t.u_hat
                    + (j as f64 + 0.5) / nv as f64 * t.size[1] * t.v_hat;
                let mut row = vec![
                    i.to_string(),
                    j.to_string(),
                    format!("{:.4}", p.x),
                    format!("{:.4}", p.y),
                    format!("{:.4}", p.z),
                ];
                for u in [Unit::W, Unit::Lm] {
                    let s = r.stats.get(r.layout.illuminance(k, u, c));
                    row.push(format!("{:.6e}", lux(s.mean, a)));
                    row.push(format!("{:.6e}", lux(s.std_err, a)));
                }
                w.write_record(&row).map_err(e)?;
            }
        }
        w.flush().map_err(|x| Error::csv("illuminance CSV", x))?;
    }
    Ok(out)
}

pub fn png(device_name: &str, r: &RunResult, k: usize) -> Result<Vec<u8>, Error> {
    let t = &r.illuminance[k];
    let a = t.cell_area();
    let vals: Vec<f64> = (0..t.n_cells())
        .map(|c| lux(r.stats.get(r.layout.illuminance(k, Unit::Lm, c)).mean, a))
        .collect();
    grid_png(
        &format!("{device_name}: illuminance on {} (lx)", t.name),
        "lx",
        [0.0, 0.0],
        t.size,
        t.cells,
        &vals,
        &GridMarks::sampled("u (mm, rectangle coordinates)"),
    )
}
