//! A face's luminance against viewing angle: CSV of both planes (luminance,
//! u′, v′ and Δu′v′ from the normal, each ± SE) and a plot of the luminance
//! (the curves themselves are results/viewing.rs).

use plotters::prelude::*;

use super::plot::{encode_png, ensure_font};
use super::ramp::ramp;
use super::xy_plot::{XySeries, xy_png};
use crate::Error;
use crate::results::viewing::{Conoscope, PlaneCurve, ViewingAngle};

pub fn csv(v: &ViewingAngle, batches: u32) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# luminance of face {} against viewing angle (θ from its outward normal; negative θ on the half-plane at phi_deg[0]); horizontal: the plane of phi_zero, vertical: the plane ⊥ it; {}; std_err over {batches} batches\n",
        v.face, v.method
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("viewing-angle CSV", x);
        w.write_record([
            "plane",
            "theta_deg",
            "luminance_cd_m2",
            "luminance_cd_m2_std_err",
            "u_prime",
            "u_prime_std_err",
            "v_prime",
            "v_prime_std_err",
            "duv_from_normal",
            "duv_from_normal_std_err",
        ])
        .map_err(e)?;
        for (name, c) in [("horizontal", &v.horizontal), ("vertical", &v.vertical)] {
            for (i, t) in c.theta_deg.iter().enumerate() {
                let mut row = vec![name.to_string(), format!("{t}")];
                for x in [
                    c.luminance_cd_m2[i],
                    c.u_prime[i],
                    c.v_prime[i],
                    c.duv_from_normal[i],
                ] {
                    row.push(csv_cell(x.mean));
                    row.push(csv_cell(x.std_err));
                }
                w.write_record(&row).map_err(e)?;
            }
        }
        w.flush().map_err(|x| Error::csv("viewing-angle CSV", x))?;
    }
    Ok(out)
}

fn series(name: &str, c: &PlaneCurve) -> XySeries {
    XySeries {
        name: name.into(),
        points: c
            .theta_deg
            .iter()
            .zip(&c.luminance_cd_m2)
            .map(|(t, l)| (*t, l.mean, l.std_err))
            .collect(),
    }
}

pub fn png(device_name: &str, v: &ViewingAngle) -> Result<Vec<u8>, Error> {
    xy_png(
        &format!(
            "{device_name}: luminance of {} against viewing angle",
            v.face
        ),
        "viewing angle θ (°)",
        "luminance (cd/m², face average)",
        false,
        &[
            series("horizontal", &v.horizontal),
            series("vertical", &v.vertical),
        ],
    )
}

/// A CSV cell: the number, or empty where there is none (NaN).
fn csv_cell(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6e}")
    } else {
        String::new()
    }
}

/// The conoscope as CSV: one row per far-field bin out to 80°.
pub fn conoscope_csv(v: &ViewingAngle, c: &Conoscope, batches: u32) -> Result<Vec<u8>, Error> {
    let mut out = format!(
        "# conoscope of face {}: luminance and colour in every far-field bin (θ from the outward normal, φ from phi_zero toward axis × phi_zero; the normal's cap repeats in every φ); {}; std_err over {batches} batches\n",
        v.face, v.method
    )
    .into_bytes();
    {
        let mut w = csv::Writer::from_writer(&mut out);
        let e = |x: csv::Error| Error::csv("conoscope CSV", x);
        w.write_record([
            "theta_deg",
            "phi_deg",
            "luminance_cd_m2",
            "luminance_cd_m2_std_err",
            "u_prime",
            "u_prime_std_err",
            "v_prime",
            "v_prime_std_err",
        ])
        .map_err(e)?;
        for (j, t) in c.theta_deg.iter().enumerate() {
            for (k, p) in c.phi_deg.iter().enumerate() {
                let mut row = vec![format!("{t}"), format!("{p}")];
                for x in [c.luminance_cd_m2[j][k], c.u_prime[j][k], c.v_prime[j][k]] {
                    row.push(csv_cell(x.mean));
                    row.push(csv_cell(x.std_err));
                }
                w.write_record(&row).map_err(e)?;
            }
        }
        w.flush().map_err(|x| Error::csv("conoscope CSV", x))?;
    }
    Ok(out)
}

/// The conoscope as a polar picture, as a conoscopic instrument shows it:
/// θ radial (the normal at the centre, 80° at the rim), φ counter-clockwise
/// from phi_zero to the right; each bin filled with its luminance (0 … max).
pub fn conoscope_png(device_name: &str, v: &ViewingAngle, c: &Conoscope) -> Result<Vec<u8>, Error> {
    ensure_font();
    let (w, h) = (860u32, 720u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let e = |x: String| Error::image("conoscope plot", x);
    let vmax = c
        .luminance_cd_m2
        .iter()
        .flatten()
        .map(|x| x.mean)
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max)
        .max(1e-300);
    let step_t = c.theta_deg.get(1).copied().unwrap_or(80.0);
    let step_p = 360.0 / c.phi_deg.len() as f64;
    let rim = *c.theta_deg.last().unwrap_or(&80.0) + 0.5 * step_t;
    let (cx, cy, rad) = (340.0, 370.0, 300.0);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        for py in 0..h as i32 {
            for px in 0..(cx + rad + 2.0) as i32 {
                let (dx, dy) = (px as f64 - cx, cy - py as f64);
                let r = (dx * dx + dy * dy).sqrt() / rad * rim;
                if r > rim {
                    continue;
                }
                let j = ((r / step_t + 0.5).floor() as usize).min(c.theta_deg.len() - 1);
                let phi = dy.atan2(dx).to_degrees().rem_euclid(360.0);
                let k = ((phi / step_p + 0.5).floor() as usize) % c.phi_deg.len();
                let l = c.luminance_cd_m2[j][k].mean;
                let col = if l.is_finite() {
                    ramp(l / vmax)
                } else {
                    RGBColor(200, 200, 200)
                };
                root.draw_pixel((px, py), &col)
                    .map_err(|x| e(x.to_string()))?;
            }
        }
        let grey = RGBColor(230, 230, 230);
        for t in [20.0, 40.0, 60.0, 80.0] {
            if t > rim {
                continue;
            }
            let rr = t / rim * rad;
            let pts: Vec<(i32, i32)> = (0..=360)
                .map(|a| {
                    let a = (a as f64).to_radians();
                    ((cx + rr * a.cos()) as i32, (cy - rr * a.sin()) as i32)
                })
                .collect();
            root.draw(&PathElement::new(pts, grey))
                .map_err(|x| e(x.to_string()))?;
            root.draw(&Text::new(
                format!("{t}°"),
                ((cx + rr * 0.71) as i32 + 3, (cy - rr * 0.71) as i32),
                ("sans-serif", 13).into_font().color(&WHITE),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        for a in (0..360).step_by(45) {
            let ar = (a as f64).to_radians();
            root.draw(&PathElement::new(
                vec![
                    (cx as i32, cy as i32),
                    ((cx + rad * ar.cos()) as i32, (cy - rad * ar.sin()) as i32),
                ],
                grey,
            ))
            .map_err(|x| e(x.to_string()))?;
            root.draw(&Text::new(
                format!("φ {a}°"),
                (
                    (cx + (rad + 22.0) * ar.cos()) as i32 - 16,
                    (cy - (rad + 14.0) * ar.sin()) as i32 - 6,
                ),
                ("sans-serif", 13),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        root.draw(&Text::new(
            format!(
                "{device_name}: conoscope of {} (cd/m², face average per bin)",
                v.face
            ),
            (15, 12),
            ("sans-serif", 18),
        ))
        .map_err(|x| e(x.to_string()))?;
        // Colour bar.
        let (bx, by, bh) = (730i32, 80i32, 560i32);
        for k in 0..bh {
            let t = 1.0 - k as f64 / bh as f64;
            root.draw(&Rectangle::new(
                [(bx, by + k), (bx + 24, by + k + 1)],
                ramp(t).filled(),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        for (t, label) in [(1.0, vmax), (0.5, 0.5 * vmax), (0.0, 0.0)] {
            root.draw(&Text::new(
                super::format::num(label),
                (bx + 30, by + ((1.0 - t) * bh as f64) as i32 - 6),
                ("sans-serif", 13),
            ))
            .map_err(|x| e(x.to_string()))?;
        }
        root.draw(&Text::new("cd/m²", (bx - 4, by - 24), ("sans-serif", 14)))
            .map_err(|x| e(x.to_string()))?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    encode_png(&buf, w, h)
}
