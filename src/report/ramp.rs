//! The one colour ramp of every map, plot and image legend.

use plotters::style::RGBColor;

/// Viridis-like colour ramp (5 anchors, linear in between).
pub(crate) fn ramp(t: f64) -> RGBColor {
    const A: [(f64, [f64; 3]); 5] = [
        (0.0, [68., 1., 84.]),
        (0.25, [59., 82., 139.]),
        (0.5, [33., 145., 140.]),
        (0.75, [94., 201., 98.]),
        (1.0, [253., 231., 37.]),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = A.iter().position(|a| a.0 >= t).unwrap_or(4).max(1);
    let (t0, c0) = A[k - 1];
    let (t1, c1) = A[k];
    let f = (t - t0) / (t1 - t0);
    let c = |i: usize| (c0[i] + (c1[i] - c0[i]) * f) as u8;
    RGBColor(c(0), c(1), c(2))
}
