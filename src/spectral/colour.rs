//! Colorimetry: CIE 1931 XYZ, chromaticity (x, y), CIE 1960 (u, v), and the
//! correlated colour temperature with Duv: the temperature of the nearest
//! point of the Planckian locus in (u, v) (CIE 015:2018 §9.5), found by a
//! coarse search over a log-spaced table then golden-section refinement, with
//! the locus computed from the same colour-matching functions (this is what
//! Ohno 2013 approximates by its cascade).

use super::cie::xyz_bar;
use super::spectrum::planck;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Chromaticity {
    pub x: f64,
    pub y: f64,
}

pub fn chromaticity(xyz: [f64; 3]) -> Option<Chromaticity> {
    let s = xyz[0] + xyz[1] + xyz[2];
    (s > 0.0).then(|| Chromaticity {
        x: xyz[0] / s,
        y: xyz[1] / s,
    })
}

/// CIE 1960 UCS: u = 4X/(X + 15Y + 3Z), v = 6Y/(X + 15Y + 3Z).
pub fn uv1960(xyz: [f64; 3]) -> (f64, f64) {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    (4.0 * xyz[0] / d, 6.0 * xyz[1] / d)
}

/// CIE 1976 UCS (CIE 015:2018 eq. 8.12–8.13): u′ = 4X/(X + 15Y + 3Z),
/// v′ = 9Y/(X + 15Y + 3Z); None for black.
pub fn uv1976(xyz: [f64; 3]) -> Option<(f64, f64)> {
    let d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    (d > 0.0).then(|| (4.0 * xyz[0] / d, 9.0 * xyz[1] / d))
}

/// Blackbody (u, v) at T by 1 nm sums over 360–830 nm.
fn planck_uv(t: f64) -> (f64, f64) {
    let mut xyz = [0.0; 3];
    for l in 360..=830 {
        let p = planck(l as f64, t);
        let c = xyz_bar(l as f64);
        for k in 0..3 {
            xyz[k] += p * c[k];
        }
    }
    uv1960(xyz)
}

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Cct {
    pub cct_k: f64,
    /// Signed distance from the locus in (u, v), positive above it.
    pub duv: f64,
}

/// CCT and Duv of a colour; None outside 1000–100000 K or |Duv| > 0.05.
pub fn cct(xyz: [f64; 3]) -> Option<Cct> {
    let (u, v) = uv1960(xyz);
    let dist = |t: f64| {
        let (a, b) = planck_uv(t);
        ((u - a).powi(2) + (v - b).powi(2)).sqrt()
    };
    let n = 200;
    let ts: Vec<f64> = (0..=n)
        .map(|i| 1000.0 * 100f64.powf(i as f64 / n as f64))
        .collect();
    let (mut best, mut bd) = (0, f64::INFINITY);
    for (i, &t) in ts.iter().enumerate() {
        let d = dist(t);
        if d < bd {
            bd = d;
            best = i;
        }
    }
    // Golden-section search in ln T around the coarse minimum.
    let (mut a, mut b) = (ts[best.saturating_sub(1)].ln(), ts[(best + 1).min(n)].ln());
    let g = 0.618_033_988_749_895;
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if dist(c.exp()) < dist(d.exp()) {
            b = d;
        } else {
            a = c;
        }
    }
    let t = (0.5 * (a + b)).exp();
    let (pu, pv) = planck_uv(t);
    let duv = ((u - pu).powi(2) + (v - pv).powi(2)).sqrt() * if v >= pv { 1.0 } else { -1.0 };
    (duv.abs() <= 0.05 && (1000.0..=100_000.0).contains(&t)).then_some(Cct { cct_k: t, duv })
}
