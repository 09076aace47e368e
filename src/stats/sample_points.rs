//! The sampled-uniformity points of a face map (VESA 9 points, the 13-point
//! layout) and the min/max figure over them.

/// Sampled-uniformity points as fractions (u, v) of the face's width and height.
///
/// 9 points: the centres of a 3 × 3 grid of equal rectangles, at 1/6, 1/2 and
/// 5/6 of each side (VESA FPDM 2.0, 306-1). 13 points: those nine plus the four
/// points midway between the centre and the corners, at 1/4 and 3/4 of each
/// side — the 13-point layout of LCD-module data sheets. The FPDM text itself
/// was not available to check the 13-point positions against; they are written
/// here, in summary.json and in the README so a user can see what was measured.
/// Each point reads the map cell that contains it (the measuring spot is one
/// cell; choose cells about the size of the meter's spot).
pub fn sample_points(n: usize) -> Vec<[f64; 2]> {
    let g = [1.0 / 6.0, 0.5, 5.0 / 6.0];
    let mut pts: Vec<[f64; 2]> = g
        .iter()
        .flat_map(|&v| g.iter().map(move |&u| [u, v]))
        .collect();
    if n == 13 {
        for v in [0.25, 0.75] {
            for u in [0.25, 0.75] {
                pts.push([u, v]);
            }
        }
    }
    pts
}

/// The cell (index j·nu + i) under each of the n sampled points.
pub fn sample_cells(n: usize, nu: usize, nv: usize) -> Vec<usize> {
    sample_points(n)
        .into_iter()
        .map(|[fu, fv]| {
            let i = ((fu * nu as f64) as usize).min(nu - 1);
            let j = ((fv * nv as f64) as usize).min(nv - 1);
            j * nu + i
        })
        .collect()
}

/// min/max of a map's values at its sampled points (or of any values).
pub fn min_over_max(values: impl IntoIterator<Item = f64>) -> f64 {
    let (lo, hi) = values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    lo / hi
}

/// min/max over the n sampled points of a map (nu × nv cells): the 9- and
/// 13-point uniformity.
pub fn sampled_min_over_max(map: &[f64], nu: usize, nv: usize, n: usize) -> f64 {
    min_over_max(sample_cells(n, nu, nv).into_iter().map(|c| map[c]))
}
