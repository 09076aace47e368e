//! Write a TM-25 ray file of a model white side-view LED: the file bundled as
//! devices/rays/white-side-led.tm25ray, which devices/measured-led-guide.json
//! places on a guide's edge.
//!
//!     cargo run --release --example ray_file -- devices/rays/white-side-led.tm25ray
//!
//! A measured file would come from a near-field goniophotometer; this one is
//! drawn from a model with the property such files exist to carry: colour
//! that changes with angle. The emitting face is 3.0 × 1.0 mm (x, y) at z = 0,
//! light leaves toward +z; 30 % of the flux is the blue chip's (450 nm, FWHM
//! 20 nm) in a cos²θ beam, 70 % the phosphor's (560 nm, FWHM 110 nm) in a
//! Lambertian one, so the light turns yellower away from the axis (the
//! "yellow ring" of phosphor-converted LEDs). 20 000 rays of equal flux,
//! 0.1 W in all, a wavelength per ray; the same bytes on every run.

use lightguide::sampling::Rng;
use lightguide::sources::ray_file::{FileRay, FileSpectrum, tm25};

const RAYS: usize = 20_000;
const FLUX_W: f64 = 0.1;

/// A normal deviate (Box–Muller).
fn normal(rng: &mut Rng) -> f64 {
    let (u1, u2) = (rng.uniform_open0(), rng.uniform());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

fn main() {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: ray_file OUT.tm25ray");
        std::process::exit(2);
    };
    let mut rng = Rng::stream(2026, 25, 0);
    let rays: Vec<FileRay> = (0..RAYS)
        .map(|_| {
            let blue = rng.uniform() < 0.3;
            // cosⁿθ beam: cos θ = u^(1/(n+1)) (n = 2 blue, 1 phosphor).
            let n = if blue { 2.0 } else { 1.0 };
            let cos_t = rng.uniform_open0().powf(1.0 / (n + 1.0));
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            let phi = 2.0 * std::f64::consts::PI * rng.uniform();
            let (peak, fwhm) = if blue { (450.0, 20.0) } else { (560.0, 110.0) };
            let lambda = (peak + fwhm / 2.3548 * normal(&mut rng)).clamp(380.0, 780.0);
            FileRay {
                pos: [
                    ((rng.uniform() - 0.5) * 3.0) as f32,
                    ((rng.uniform() - 0.5) * 1.0) as f32,
                    0.0,
                ],
                dir: [
                    (sin_t * phi.cos()) as f32,
                    (sin_t * phi.sin()) as f32,
                    cos_t as f32,
                ],
                flux: (FLUX_W / RAYS as f64) as f32,
                lambda_nm: Some(lambda as f32),
                table: None,
            }
        })
        .collect();
    let bytes = tm25::write(
        &rays,
        &FileSpectrum::PerRay,
        "model white side-view LED (lightguide example)",
    );
    if let Err(e) = std::fs::write(&out, &bytes) {
        eprintln!("{out}: {e}");
        std::process::exit(1);
    }
    println!("{out}: {RAYS} rays, {FLUX_W} W, {} bytes", bytes.len());
}
