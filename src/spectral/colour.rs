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

/// The Planckian locus in CIE 1960 (u, v) at LOCUS_POINTS temperatures
/// spaced evenly in ln T over 1000–100000 K, computed once (by 1 nm sums).
const LOCUS_POINTS: usize = 2001;
const LN_T0: f64 = 6.907_755_278_982_137; // ln 1000

fn locus() -> &'static [(f64, f64)] {
    static LOCUS: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    LOCUS.get_or_init(|| {
        (0..LOCUS_POINTS)
            .map(|i| planck_uv((LN_T0 + locus_step() * i as f64).exp()))
            .collect()
    })
}

fn locus_step() -> f64 {
    100f64.ln() / (LOCUS_POINTS - 1) as f64
}

/// The locus at ln T = x: Catmull–Rom cubic between the table's points
/// (error ~1e-11 in u, v at this spacing; the unit test checks CCT and Duv
/// against the locus summed at every T).
fn locus_at(x: f64) -> (f64, f64) {
    let table = locus();
    let f = ((x - LN_T0) / locus_step()).clamp(0.0, (LOCUS_POINTS - 1) as f64);
    let i = (f.floor() as usize).min(LOCUS_POINTS - 2);
    let t = f - i as f64;
    let p = |k: isize| table[(i as isize + k).clamp(0, LOCUS_POINTS as isize - 1) as usize];
    let (p0, p1, p2, p3) = (p(-1), p(0), p(1), p(2));
    let cr = |a: f64, b: f64, c: f64, d: f64| {
        0.5 * (2.0 * b
            + (c - a) * t
            + (2.0 * a - 5.0 * b + 4.0 * c - d) * t * t
            + (3.0 * b - a - 3.0 * c + d) * t * t * t)
    };
    (cr(p0.0, p1.0, p2.0, p3.0), cr(p0.1, p1.1, p2.1, p3.1))
}

/// CCT and Duv of a colour; None outside 1000–100000 K or |Duv| > 0.05.
/// The nearest point of the tabulated locus, then golden-section search in
/// ln T on its interpolant.
pub fn cct(xyz: [f64; 3]) -> Option<Cct> {
    let (u, v) = uv1960(xyz);
    let dist = |x: f64| {
        let (a, b) = locus_at(x);
        ((u - a).powi(2) + (v - b).powi(2)).sqrt()
    };
    let table = locus();
    let best = (0..LOCUS_POINTS)
        .min_by(|&i, &j| {
            let d = |k: usize| (u - table[k].0).powi(2) + (v - table[k].1).powi(2);
            d(i).total_cmp(&d(j))
        })
        .unwrap_or(0);
    let h = locus_step();
    let (mut a, mut b) = (
        LN_T0 + h * best.saturating_sub(1) as f64,
        LN_T0 + h * (best + 1).min(LOCUS_POINTS - 1) as f64,
    );
    let g = 0.618_033_988_749_895;
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if dist(c) < dist(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let x = 0.5 * (a + b);
    let t = x.exp();
    let (pu, pv) = locus_at(x);
    let duv = ((u - pu).powi(2) + (v - pv).powi(2)).sqrt() * if v >= pv { 1.0 } else { -1.0 };
    (duv.abs() <= 0.05 && (1000.0..=100_000.0 * (1.0 + 1e-12)).contains(&t))
        .then_some(Cct { cct_k: t, duv })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The search of the summed locus this replaced: 201 coarse points and
    /// 80 golden-section steps, each summing Planck's law over 360–830 nm.
    fn cct_summed(xyz: [f64; 3]) -> (f64, f64) {
        let (u, v) = uv1960(xyz);
        let dist = |t: f64| {
            let (a, b) = planck_uv(t);
            ((u - a).powi(2) + (v - b).powi(2)).sqrt()
        };
        let ts: Vec<f64> = (0..=200)
            .map(|i| 1000.0 * 100f64.powf(i as f64 / 200.0))
            .collect();
        let best = (0..=200)
            .min_by(|&i, &j| dist(ts[i]).total_cmp(&dist(ts[j])))
            .unwrap();
        let (mut a, mut b) = (
            ts[best.saturating_sub(1)].ln(),
            ts[(best + 1).min(200)].ln(),
        );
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
        (t, duv)
    }

    #[test]
    fn the_tabulated_locus_gives_the_summed_cct_and_duv() {
        let mut worst: (f64, f64) = (0.0, 0.0);
        for &t in &[
            1200.0, 2000.0, 2856.0, 3500.0, 4000.0, 5000.0, 6500.0, 9300.0, 20000.0, 60000.0,
        ] {
            let (u0, v0) = planck_uv(t);
            for duv in [-0.03, -0.01, 0.0, 0.004, 0.02] {
                // A colour off the locus by about duv (along v), as XYZ.
                let (u, v) = (u0, v0 + duv);
                let (x, y) = (
                    3.0 * u / (2.0 * u - 8.0 * v + 4.0),
                    2.0 * v / (2.0 * u - 8.0 * v + 4.0),
                );
                let xyz = [x / y, 1.0, (1.0 - x - y) / y];
                let got = cct(xyz).expect("inside the range");
                let (t_ref, duv_ref) = cct_summed(xyz);
                worst.0 = worst.0.max((got.cct_k / t_ref - 1.0).abs());
                worst.1 = worst.1.max((got.duv - duv_ref).abs());
            }
        }
        assert!(
            worst.0 < 1e-6 && worst.1 < 1e-8,
            "worst relative CCT {:e}, Duv {:e}",
            worst.0,
            worst.1
        );
    }
}
