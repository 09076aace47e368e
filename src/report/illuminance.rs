//! An illuminance map's outputs: illuminance-<name>.csv (per cell the
//! irradiance W/m² and illuminance lx, each ± SE) and its picture.

use super::luminance::{GridMarks, grid_png};
use crate::Error;
use crate::results::illuminance::IlluminanceTable;

pub fn csv(t: &IlluminanceTable) -> Result<Vec<u8>, Error> {
    let a = t.cell_area_mm2;
    let mut out = format!(
        "# illuminance map {}: light arriving at the rectangle (normal of its lit side {:?}), per cell of {a:.4} mm², counted where each forward ray arrives (kernel-free); std_err over {} batches; x, y, z: cell centre (mm)\n",
        t.name,
        t.normal.to_array(),
        t.batches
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
        let nu = t.cells[0];
        for (c, p) in t.centres.iter().enumerate() {
            let mut row = vec![
                (c % nu).to_string(),
                (c / nu).to_string(),
                format!("{:.4}", p.x),
                format!("{:.4}", p.y),
                format!("{:.4}", p.z),
            ];
            for s in [t.irradiance_w_m2[c], t.illuminance_lx[c]] {
                row.push(format!("{:.6e}", s.mean));
                row.push(format!("{:.6e}", s.std_err));
            }
            w.write_record(&row).map_err(e)?;
        }
        w.flush().map_err(|x| Error::csv("illuminance CSV", x))?;
    }
    Ok(out)
}

pub fn png(device_name: &str, t: &IlluminanceTable) -> Result<Vec<u8>, Error> {
    let vals: Vec<f64> = t.illuminance_lx.iter().map(|e| e.mean).collect();
    grid_png(
        &format!("{device_name}: illuminance on {} (lx)", t.name),
        "lx",
        [0.0, 0.0],
        t.size_mm,
        t.cells,
        &vals,
        &GridMarks::sampled("u (mm, rectangle coordinates)"),
    )
}
