//! A face map's colour: per-cell CSV (x, y, u′, v′, Δu′v′ from the map's
//! mean colour, CCT and Duv, each ± SE) and a picture of Δu′v′ from the mean with the
//! measuring points (the figures themselves are results/colour.rs).

use super::luminance::{GridMarks, grid_png};
use crate::Error;
use crate::results::colour::CellColour;
use crate::results::luminance::LuminanceTable;

pub fn csv(t: &LuminanceTable, cells: &[CellColour]) -> Result<Vec<u8>, Error> {
    let batches = t.batches;
    let mut out = format!(
        "# colour of luminance map {:?}: CIE 1931 x, y and CIE 1976 u', v' of each cell's X, Y, Z ({} estimator), its distance in u'v' from the map's mean colour, and its CCT (K) and Duv where defined (1000-100000 K, |Duv| <= 0.05); std_err: jackknife over {batches} batches; empty where a cell has no light\n",
        t.name, t.primary,
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("colour CSV", x);
        let mut head = vec!["i".to_string(), "j".into()];
        for q in [
            "x",
            "y",
            "u_prime",
            "v_prime",
            "duv_from_mean",
            "cct_k",
            "duv",
        ] {
            head.push(q.into());
            head.push(format!("{q}_std_err"));
        }
        w.write_record(&head).map_err(e)?;
        let num = |v: f64, p: usize| {
            if v.is_finite() {
                format!("{v:.p$}")
            } else {
                String::new()
            }
        };
        for (c, cell) in cells.iter().enumerate() {
            let mut row = vec![format!("{}", c % t.cells[0]), format!("{}", c / t.cells[0])];
            for v in [
                cell.x,
                cell.y,
                cell.u_prime,
                cell.v_prime,
                cell.duv_from_mean,
            ] {
                row.push(num(v.mean, 6));
                row.push(num(v.std_err, 6));
            }
            for (v, p) in [(cell.cct_k, 1), (cell.duv, 6)] {
                row.push(num(v.mean, p));
                row.push(num(v.std_err, p));
            }
            w.write_record(&row).map_err(e)?;
        }
        w.flush().map_err(|x| Error::csv("colour CSV", x))?;
    }
    Ok(out)
}

/// Δu′v′ of each cell from the map's mean colour (dark cells at 0).
pub fn png(device_name: &str, t: &LuminanceTable, cells: &[CellColour]) -> Result<Vec<u8>, Error> {
    let vals: Vec<f64> = cells
        .iter()
        .map(|c| {
            let d = c.duv_from_mean.mean;
            if d.is_finite() { d } else { 0.0 }
        })
        .collect();
    grid_png(
        &format!("{device_name}: Δu′v′ from the mean colour of {}", t.name),
        "Δu′v′",
        [0.0, 0.0],
        t.size_mm,
        t.cells,
        &vals,
        &GridMarks::sampled("u (mm, face coordinates)"),
    )
}
