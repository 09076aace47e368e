//! Luminance maps: per-cell CSV (every estimator that ran, mean ± SE) and a
//! false-colour PNG with a colour bar and the measuring points (the
//! uniformity figures themselves are results/uniformity.rs).

use plotters::prelude::*;

use super::plot::{encode_png, ensure_font};
use super::ramp::ramp;
use crate::Error;
use crate::results::luminance::LuminanceTable;
use crate::stats::sample_points::sample_points;

pub fn csv(t: &LuminanceTable) -> Result<Vec<u8>, Error> {
    let view = t.view;
    let mut out = format!(
        "# luminance map {:?} of face {} seen along ({}, {}, {}); cells {}x{}; luminance cd/m2, radiance W/(m2 sr), std_err over {} batches; estimators: {}\n",
        t.name,
        t.face,
        view.x,
        view.y,
        view.z,
        t.cells[0],
        t.cells[1],
        t.batches,
        t.estimators.join(", ")
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("luminance CSV", x);
        let mut head = vec![
            "i".to_string(),
            "j".into(),
            "x_mm".into(),
            "y_mm".into(),
            "z_mm".into(),
        ];
        for name in &t.estimators {
            for q in [
                "luminance_cd_m2",
                "luminance_cd_m2_std_err",
                "radiance_w_m2_sr",
                "radiance_w_m2_sr_std_err",
            ] {
                head.push(format!("{name}_{q}"));
            }
        }
        w.write_record(&head).map_err(e)?;
        for (c, (p, cell)) in t.centres.iter().zip(&t.values).enumerate() {
            let mut row = vec![
                format!("{}", c % t.cells[0]),
                format!("{}", c / t.cells[0]),
                format!("{:.4}", p.x),
                format!("{:.4}", p.y),
                format!("{:.4}", p.z),
            ];
            for v in cell.iter().flatten() {
                row.push(format!("{:.6e}", v.mean));
                row.push(format!("{:.3e}", v.std_err));
            }
            w.write_record(&row).map_err(e)?;
        }
        w.flush().map_err(|x| Error::csv("luminance CSV", x))?;
    }
    Ok(out)
}

pub fn png(device_name: &str, t: &LuminanceTable) -> Result<Vec<u8>, Error> {
    // Face coordinates, as the HTML report and luminance-*.csv give them:
    // mm from the face's minimum corner along its u and v axes.
    grid_png(
        &format!("{device_name}: luminance of {} (cd/m²)", t.name),
        "cd/m²",
        [0.0, 0.0],
        t.size_mm,
        t.cells,
        &t.primary_cd_m2(),
        &GridMarks::sampled("u (mm, face coordinates)"),
    )
}

/// Axis names and the measuring points (fractions of the face) drawn on a grid picture.
pub struct GridMarks {
    pub axes: [&'static str; 2],
    /// The VESA 9 points (drawn as rings) and the 4 more of the 13-point layout (crosses).
    pub points9: Vec<[f64; 2]>,
    pub points13: Vec<[f64; 2]>,
}

impl GridMarks {
    /// Axes u (named `u_axis`) and v in mm, with the 9 and 13 measuring points.
    pub fn sampled(u_axis: &'static str) -> GridMarks {
        GridMarks {
            axes: [u_axis, "v (mm)"],
            points9: sample_points(9),
            points13: sample_points(13)[9..].to_vec(),
        }
    }

    /// Plain mm axes, no points.
    pub fn mm() -> GridMarks {
        GridMarks {
            axes: ["mm", "mm"],
            points9: Vec::new(),
            points13: Vec::new(),
        }
    }
}

/// A grid of cells coloured by value (0 … max) with a colour bar whose
/// range is written under it: cell (i, j) = values[j·nu + i] covers
/// [o + i·l/nu, o + (i+1)·l/nu] on each axis (mm); `marks` names the axes and
/// places measuring points.
pub fn grid_png(
    title: &str,
    unit: &str,
    origin: [f64; 2],
    size: [f64; 2],
    cells: [usize; 2],
    vals: &[f64],
    marks: &GridMarks,
) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (1000u32, 640u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::image(format!("plot {title:?}"), x);
    let [nu, nv] = cells;
    if vals.len() != nu * nv {
        return Err(e(format!("{} values for {nu}×{nv} cells", vals.len())));
    }
    let vmax = vals.iter().copied().fold(0.0, f64::max).max(1e-300);
    let ([ou, ov], [lu, lv]) = (origin, size);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (left, right) = root.split_horizontally(w - 140);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(ou..ou + lu, ov..ov + lv)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(marks.axes[0])
            .y_desc(marks.axes[1])
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series((0..nu * nv).map(|c| {
                let (i, j) = (c % nu, c / nu);
                let x0 = ou + lu * i as f64 / nu as f64;
                let y0 = ov + lv * j as f64 / nv as f64;
                Rectangle::new(
                    [(x0, y0), (x0 + lu / nu as f64, y0 + lv / nv as f64)],
                    ramp(vals[c] / vmax).filled(),
                )
            }))
            .map_err(|x| e(x.to_string()))?;
        let at = |p: &[f64; 2]| (ou + p[0] * lu, ov + p[1] * lv);
        chart
            .draw_series(
                marks
                    .points9
                    .iter()
                    .map(|p| Circle::new(at(p), 7, ShapeStyle::from(&BLACK).stroke_width(2))),
            )
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(
                marks
                    .points13
                    .iter()
                    .map(|p| Cross::new(at(p), 6, ShapeStyle::from(&BLACK).stroke_width(2))),
            )
            .map_err(|x| e(x.to_string()))?;
        if !marks.points9.is_empty() {
            root.draw(&Text::new(
                "○ VESA 9 points   × the 4 more of the 13-point layout",
                (20, h as i32 - 18),
                ("sans-serif", 13),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        // Colour bar, with its range written out.
        root.draw(&Text::new(
            format!("0 … {} {unit}", super::format::num(vmax)),
            ((w - 135) as i32, h as i32 - 30),
            ("sans-serif", 13),
        ))
        .map_err(|x| e(x.to_string()))?;
        let mut bar = ChartBuilder::on(&right)
            .margin_top(50)
            .margin_bottom(55)
            .margin_right(10)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..1.0, 0.0..vmax)
            .map_err(|x| e(x.to_string()))?;
        bar.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(unit)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        bar.draw_series((0..100).map(|k| {
            let (a, b) = (vmax * k as f64 / 100.0, vmax * (k + 1) as f64 / 100.0);
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                ramp((k as f64 + 0.5) / 100.0).filled(),
            )
        }))
        .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}
