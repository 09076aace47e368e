//! Log-log plots of the estimator study: relative RMSE against wall time and
//! against forward rays, a colour per concentration, a marker per estimator.

use plotters::prelude::*;

use super::estimators::Row;
use crate::Error;
use crate::report::plot::{encode_png, ensure_font};
use crate::report::xy_plot::COLOURS;

pub fn estimator_plots(rows: &[Row]) -> Result<Vec<(String, Vec<u8>)>, Error> {
    Ok(vec![
        (
            "rmse_vs_time.png".into(),
            chart(rows, "wall time (s)", |r| r.wall_s)?,
        ),
        (
            "rmse_vs_rays.png".into(),
            chart(rows, "forward rays", |r| r.rays as f64)?,
        ),
    ])
}

fn chart(rows: &[Row], x_desc: &str, x_of: fn(&Row) -> f64) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (1000u32, 680u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::image("bench plot", x);
    let ok: Vec<&Row> = rows
        .iter()
        .filter(|r| r.rmse > 0.0 && r.rmse.is_finite() && x_of(r) > 0.0)
        .collect();
    let bounds = |f: &dyn Fn(&Row) -> f64| {
        let lo = ok.iter().map(|r| f(r)).fold(f64::INFINITY, f64::min);
        let hi = ok.iter().map(|r| f(r)).fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo {
            (lo / 1.5, hi * 1.5)
        } else {
            (1e-3, 1.0)
        }
    };
    let (x0, x1) = bounds(&|r: &Row| x_of(r));
    let (y0, y1) = bounds(&|r: &Row| r.rmse);
    let mut sigmas: Vec<f64> = ok.iter().map(|r| r.sigma_s).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let mut ch = ChartBuilder::on(&root)
            .caption(
                format!("relative RMSE of the top-face luminance map vs {x_desc}"),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|x| e(x.to_string()))?;
        ch.configure_mesh()
            .x_desc(x_desc)
            .y_desc("relative RMSE vs reference")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (k, &s) in sigmas.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            for est in ["point", "beam", "forward", "column"] {
                let mut pts: Vec<(f64, f64)> = ok
                    .iter()
                    .filter(|r| r.sigma_s == s && r.estimator == est)
                    .map(|r| (x_of(r), r.rmse))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let style = match est {
                    "point" => ShapeStyle::from(&colour).stroke_width(2),
                    "beam" => ShapeStyle::from(&colour).stroke_width(1),
                    "column" => ShapeStyle::from(&colour).stroke_width(3),
                    _ => ShapeStyle::from(&colour.mix(0.5)).stroke_width(1),
                };
                ch.draw_series(LineSeries::new(pts.clone(), style))
                    .map_err(|x| e(x.to_string()))?
                    .label(format!("σ_s {s}/mm {est}"))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
                match est {
                    "point" => ch
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 5, colour.filled())))
                        .map(|_| ()),
                    "beam" => ch
                        .draw_series(
                            pts.iter()
                                .map(|&p| TriangleMarker::new(p, 6, colour.filled())),
                        )
                        .map(|_| ()),
                    "column" => ch
                        .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour)))
                        .map(|_| ()),
                    _ => ch
                        .draw_series(pts.iter().map(|&p| Cross::new(p, 5, colour)))
                        .map(|_| ()),
                }
                .map_err(|x| e(x.to_string()))?;
            }
        }
        ch.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .position(SeriesLabelPosition::LowerLeft)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}
