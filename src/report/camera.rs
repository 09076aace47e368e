//! Rendered camera images: the per-pixel spectral tallies (CIE X, Y, Z in
//! cd/m² scale) to a linear HDR OpenEXR (linear sRGB/Rec. 709 primaries, D65,
//! scaled so that Y = 0.2126 R + 0.7152 G + 0.0722 B is the luminance in
//! cd/m²) and a tone-mapped sRGB PNG. Tone map: a linear exposure that puts
//! the 99.5th-percentile luminance at 1, clipped, then the sRGB transfer
//! function (IEC 61966-2-1); out-of-gamut negatives are clipped to 0.

use serde_json::{Value, json};

use super::plot::encode_png;
use crate::Error;
use crate::run::{RunResult, primary_estimator};
use crate::tally::Unit;
use crate::tally::map::{MapGeom, View};

pub struct Image {
    pub width: usize,
    pub height: usize,
    /// Linear sRGB in cd/m² scale, row 0 at the top.
    pub rgb: Vec<[f32; 3]>,
    /// Luminance cd/m² and its standard error per pixel.
    pub luminance: Vec<f64>,
    pub luminance_se: Vec<f64>,
    pub exposure: f64,
}

/// XYZ → linear sRGB (IEC 61966-2-1, D65).
fn xyz_to_rgb(x: f64, y: f64, z: f64) -> [f64; 3] {
    [
        3.2406 * x - 1.5372 * y - 0.4986 * z,
        -0.9689 * x + 1.8758 * y + 0.0415 * z,
        0.0557 * x - 0.2040 * y + 1.0570 * z,
    ]
}

fn srgb_oetf(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

impl Image {
    pub fn from_run(g: &MapGeom, r: &RunResult, m: usize) -> Image {
        let [w, h] = g.cells;
        let est = primary_estimator(g);
        let k = 1e6; // per mm² → per m²
        let get = |u: Unit, c: usize| r.stats.get(r.layout.map(m, est, u, c));
        let mut rgb = Vec::with_capacity(w * h);
        let mut lum = Vec::with_capacity(w * h);
        let mut lum_se = Vec::with_capacity(w * h);
        for c in 0..w * h {
            let (x, y, z) = (
                get(Unit::X, c).mean * k,
                get(Unit::Lm, c),
                get(Unit::Z, c).mean * k,
            );
            let v = xyz_to_rgb(x, y.mean * k, z);
            rgb.push([v[0] as f32, v[1] as f32, v[2] as f32]);
            lum.push(y.mean * k);
            lum_se.push(y.std_err * k);
        }
        let mut sorted: Vec<f64> = lum.iter().copied().filter(|v| v.is_finite()).collect();
        sorted.sort_by(|a, b| a.total_cmp(b));
        let p = sorted
            .get(((sorted.len() as f64 * 0.995) as usize).min(sorted.len().saturating_sub(1)))
            .copied()
            .unwrap_or(0.0);
        Image {
            width: w,
            height: h,
            rgb,
            luminance: lum,
            luminance_se: lum_se,
            exposure: if p > 0.0 { 1.0 / p } else { 1.0 },
        }
    }
}

pub fn png(img: &Image) -> Result<Vec<u8>, Error> {
    let mut buf = Vec::with_capacity(img.width * img.height * 3);
    for px in &img.rgb {
        for c in px {
            buf.push((255.0 * srgb_oetf(*c as f64 * img.exposure) + 0.5) as u8);
        }
    }
    encode_png(&buf, img.width as u32, img.height as u32)
}

pub fn exr(img: &Image) -> Result<Vec<u8>, crate::Error> {
    use exr::prelude::*;
    let (w, h) = (img.width, img.height);
    let channels = SpecificChannels::rgb(|p: Vec2<usize>| {
        let v = img.rgb[p.y() * w + p.x()];
        (v[0], v[1], v[2])
    });
    let image = exr::image::Image::from_channels((w, h), channels);
    let mut out = std::io::Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut out)
        .map_err(|e| crate::Error::Output(format!("EXR: {e}")))?;
    Ok(out.into_inner())
}

pub fn summary(r: &RunResult) -> Vec<Value> {
    r.maps
        .iter()
        .enumerate()
        .filter_map(|(m, g)| {
            let View::Camera(cam) = &g.view else { return None };
            let img = Image::from_run(g, r, m);
            let n = img.luminance.len() as f64;
            let mean = img.luminance.iter().sum::<f64>() / n;
            let rel = img.luminance.iter().zip(&img.luminance_se).filter(|(l, _)| **l > 0.0).map(|(l, s)| s / l).sum::<f64>() / n;
            let estimators: Vec<&str> = g.estimators.running().map(|e| e.name()).collect();
            Some(json!({
                "name": g.name,
                "image": format!("camera-{}.png", g.name),
                "hdr": format!("camera-{}.exr", g.name),
                "resolution": cam.resolution,
                "position": cam.position.to_array(),
                "radius_mm": g.radius_mm,
                "radius_schedule": super::luminance::radius_schedule(g, r),
                "estimators": estimators,
                "mean_luminance_cd_m2": mean,
                "mean_relative_std_err": rel,
                "tone_map": "linear exposure: 99.5th-percentile luminance to 1, clipped, sRGB transfer function",
            }))
        })
        .collect()
}
