//! Polar intensity plot (PNG) of a far-field observer: the C0–C180 and
//! C90–C270 planes, intensity in cd, the observer axis pointing up. Drawn
//! with plotters into memory (ab_glyph text with the bundled DejaVu Sans,
//! no system fonts), encoded with the png crate.

use std::sync::OnceLock;

use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::Error;
use crate::device::FarFieldDef;
use crate::results::far_field::FarFieldTable;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Register the bundled font once under "sans-serif".
pub fn ensure_font() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// Encode an RGB8 buffer as PNG.
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, Error> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let e = |x: png::EncodingError| Error::image("PNG encoding", x);
        let mut wr = enc.write_header().map_err(e)?;
        wr.write_image_data(rgb).map_err(e)?;
    }
    Ok(out)
}

pub fn polar_png(
    device_name: &str,
    def: &FarFieldDef,
    t: &FarFieldTable,
) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (800u32, 800u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let intensity = |j: usize, kphi: usize| -> f64 { t.bin(j, kphi).intensity_cd.mean };
    let kp = |deg: f64| ((deg / def.phi_step_deg).round() as usize) % t.n_phi;
    let planes = [
        (kp(0.0), kp(180.0), "C0–C180", RGBColor(200, 30, 30)),
        (kp(90.0), kp(270.0), "C90–C270", RGBColor(30, 80, 200)),
    ];
    let mut curves = Vec::new();
    let mut imax: f64 = 0.0;
    for &(a, b, name, color) in &planes {
        let mut pts = Vec::new();
        // From θ = 180 on the negative side up through 0 and down the positive side.
        for j in (0..t.n_theta).rev() {
            let th = (j as f64 * def.theta_step_deg).to_radians();
            let i = intensity(j, b);
            pts.push((-i * th.sin(), i * th.cos()));
            imax = imax.max(i);
        }
        for j in 0..t.n_theta {
            let th = (j as f64 * def.theta_step_deg).to_radians();
            let i = intensity(j, a);
            pts.push((i * th.sin(), i * th.cos()));
            imax = imax.max(i);
        }
        curves.push((pts, name, color));
    }
    if !(imax > 0.0) || !imax.is_finite() {
        imax = 1.0;
    }
    let e = |x: String| Error::image("polar plot", x);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let rr = imax * 1.1;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{device_name}: intensity (cd), far field {:?}", def.name),
                ("sans-serif", 22),
            )
            .margin(20)
            .build_cartesian_2d(-rr..rr, -rr..rr)
            .map_err(|x| e(x.to_string()))?;
        let grey = RGBColor(200, 200, 200);
        for f in [0.25, 0.5, 0.75, 1.0] {
            let rad = imax * f;
            let circle: Vec<(f64, f64)> = (0..=180)
                .map(|t| {
                    let a = t as f64 * std::f64::consts::PI / 90.0;
                    (rad * a.cos(), rad * a.sin())
                })
                .collect();
            chart
                .draw_series(LineSeries::new(circle, &grey))
                .map_err(|x| e(x.to_string()))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{:.3}", rad),
                    (0.0, rad),
                    ("sans-serif", 14).into_font(),
                )))
                .map_err(|x| e(x.to_string()))?;
        }
        for deg in (0..360).step_by(30) {
            let a = (deg as f64).to_radians();
            chart
                .draw_series(LineSeries::new(
                    vec![(0.0, 0.0), (imax * a.sin(), imax * a.cos())],
                    &grey,
                ))
                .map_err(|x| e(x.to_string()))?;
            let lab = if deg <= 180 { deg } else { 360 - deg };
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{lab}°"),
                    (1.04 * imax * a.sin(), 1.04 * imax * a.cos()),
                    ("sans-serif", 14).into_font(),
                )))
                .map_err(|x| e(x.to_string()))?;
        }
        for (pts, name, color) in curves {
            chart
                .draw_series(LineSeries::new(
                    pts,
                    ShapeStyle::from(&color).stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        ShapeStyle::from(&color).stroke_width(2),
                    )
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}

/// Degree of linear polarization over θ in the C0/C180 and C90/C270 planes
/// (signed θ: negative on the 180°/270° side), with ±1 SE bars.
pub fn dolp_png(device_name: &str, def: &FarFieldDef, t: &FarFieldTable) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::image("DoLP plot", x);
    let kp = |deg: f64| ((deg / def.phi_step_deg).round() as usize) % t.n_phi;
    let planes = [
        (kp(0.0), kp(180.0), "C0–C180", RGBColor(200, 30, 30)),
        (kp(90.0), kp(270.0), "C90–C270", RGBColor(30, 80, 200)),
    ];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{device_name}: degree of linear polarization, far field {:?}",
                    def.name
                ),
                ("sans-serif", 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-180.0..180.0, 0.0..1.0)
            .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("θ (deg), negative: C180 / C270 side")
            .y_desc("DoLP")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for (a, b, name, color) in planes {
            let mut pts = Vec::new();
            for j in (1..t.n_theta).rev() {
                pts.push((-(j as f64) * def.theta_step_deg, b, j));
            }
            for j in 0..t.n_theta {
                pts.push((j as f64 * def.theta_step_deg, a, j));
            }
            let vals: Vec<(f64, f64, f64)> = pts
                .iter()
                .filter_map(|&(th, kphi, j)| {
                    let est = t.bin(j, kphi).dolp;
                    est.mean.is_finite().then_some((th, est.mean, est.std_err))
                })
                .collect();
            chart
                .draw_series(LineSeries::new(
                    vals.iter().map(|v| (v.0, v.1)),
                    ShapeStyle::from(&color).stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(
                        vec![(x, y), (x + 20, y)],
                        ShapeStyle::from(&color).stroke_width(2),
                    )
                });
            chart
                .draw_series(vals.iter().map(|v| {
                    PathElement::new(
                        vec![(v.0, (v.1 - v.2).max(0.0)), (v.0, (v.1 + v.2).min(1.0))],
                        color,
                    )
                }))
                .map_err(|x| e(x.to_string()))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}
