//! Rendered camera images: the per-pixel spectral tallies (CIE X, Y, Z in
//! cd/m² scale) to a linear HDR OpenEXR (linear sRGB/Rec. 709 primaries, D65,
//! scaled so that Y = 0.2126 R + 0.7152 G + 0.0722 B is the luminance in
//! cd/m²) and a tone-mapped sRGB PNG. Tone map: a linear exposure that puts
//! the 99.5th-percentile luminance at 1, clipped, then the sRGB transfer
//! function (IEC 61966-2-1); out-of-gamut negatives are clipped to 0.

use super::plot::encode_png;
use crate::Error;
pub use crate::results::image::Image;

fn srgb_oetf(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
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
        .map_err(|e| crate::Error::image("EXR", e))?;
    Ok(out.into_inner())
}
