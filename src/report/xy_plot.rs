//! A line plot with error bars (PNG, plotters): sweeps' outputs against a
//! parameter, linear or logarithmic x.

use plotters::prelude::*;

use super::plot::{encode_png, ensure_font};
use crate::Error;

pub struct XySeries {
    pub name: String,
    /// (x, y, SE); NaN SE: no bar.
    pub points: Vec<(f64, f64, f64)>,
}

/// Series colours shared by the line plots.
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(30, 80, 200),
    RGBColor(200, 30, 30),
    RGBColor(40, 150, 40),
    RGBColor(230, 140, 0),
    RGBColor(130, 40, 160),
    RGBColor(90, 90, 90),
];

pub fn xy_png(
    title: &str,
    x_label: &str,
    y_label: &str,
    log_x: bool,
    series: &[XySeries],
) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::image(format!("plot {title:?}"), x);
    let pts = || {
        series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    };
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in pts() {
        let err = if p.2.is_finite() { p.2 } else { 0.0 };
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1 - err);
        y1 = y1.max(p.1 + err);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (1.0, 2.0, 0.0, 1.0);
    }
    if !(x1 > x0) {
        x1 = x0 * 2.0 + 1.0;
    }
    let pad = 0.08 * (y1 - y0).max(1e-12 * y1.abs().max(1.0));
    let (y0, y1) = (y0 - pad, y1 + pad);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        // The legend has its own column right of the plot: it never hides a curve.
        let legend_w = if series.len() > 1 || series.iter().any(|s| !s.name.is_empty()) {
            230
        } else {
            0
        };
        let (plot, legend) = root.split_horizontally(w - legend_w);
        for (k, s) in series.iter().enumerate() {
            let c = COLOURS[k % COLOURS.len()];
            let y = 60 + 22 * k as i32;
            legend
                .draw(&PathElement::new(
                    vec![(8, y), (30, y)],
                    ShapeStyle::from(&c).stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?;
            match (k / COLOURS.len()) % 3 {
                0 => legend.draw(&Circle::new((19, y), 4, c.filled())),
                1 => legend.draw(&TriangleMarker::new((19, y), 6, c.filled())),
                _ => legend.draw(&Cross::new((19, y), 5, c)),
            }
            .map_err(|x| e(x.to_string()))?;
            legend
                .draw(&Text::new(s.name.clone(), (36, y - 7), ("sans-serif", 13)))
                .map_err(|x| e(x.to_string()))?;
        }
        let mut b = ChartBuilder::on(&plot);
        b.caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut ch = $chart;
                ch.configure_mesh()
                    .light_line_style(WHITE)
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|x| e(x.to_string()))?;
                for (k, s) in series.iter().enumerate() {
                    let c = COLOURS[k % COLOURS.len()];
                    let ok: Vec<(f64, f64, f64)> = s
                        .points
                        .iter()
                        .copied()
                        .filter(|p| p.0.is_finite() && p.1.is_finite())
                        .collect();
                    ch.draw_series(LineSeries::new(
                        ok.iter().map(|p| (p.0, p.1)),
                        ShapeStyle::from(&c).stroke_width(2),
                    ))
                    .map_err(|x| e(x.to_string()))?;
                    // Past the palette, the marker tells series of one colour apart.
                    match (k / COLOURS.len()) % 3 {
                        0 => ch
                            .draw_series(ok.iter().map(|p| Circle::new((p.0, p.1), 4, c.filled()))),
                        1 => ch.draw_series(
                            ok.iter()
                                .map(|p| TriangleMarker::new((p.0, p.1), 6, c.filled())),
                        ),
                        _ => ch.draw_series(ok.iter().map(|p| Cross::new((p.0, p.1), 5, c))),
                    }
                    .map_err(|x| e(x.to_string()))?;
                    ch.draw_series(
                        ok.iter()
                            .filter(|p| p.2.is_finite())
                            .map(|p| PathElement::new(vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)], c)),
                    )
                    .map_err(|x| e(x.to_string()))?;
                }
            }};
        }
        if log_x {
            draw!(
                b.build_cartesian_2d((x0 / 1.2..x1 * 1.2).log_scale(), y0..y1)
                    .map_err(|x| e(x.to_string()))?
            );
        } else {
            let dx = 0.05 * (x1 - x0);
            draw!(
                b.build_cartesian_2d(x0 - dx..x1 + dx, y0..y1)
                    .map_err(|x| e(x.to_string()))?
            );
        }
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}
