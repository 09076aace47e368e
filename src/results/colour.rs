//! The colour of a face map, from its primary estimator's X, Y, Z per cell
//! and batch: per cell CIE 1931 (x, y) and CIE 1976 (u′, v′), and the
//! CCT, and the colour-uniformity figures of a backlight review: the largest Δu′v′
//! between two cells, from the map's mean colour, and between two of the
//! 9 or 13 sampled points. Chromaticities are ratios of batch means, with
//! jackknife SEs; the largest Δu′v′ is an extreme of noisy cells, biased
//! high by their noise, and is also given bias-corrected (bootstrap, as the
//! luminance uniformity's extremes: results/uniformity.rs).

use serde::{Deserialize, Serialize};

use super::uniformity::sample_cells;
use crate::run::RunResult;
use crate::sampling::Rng;
use crate::spectral::colour::{cct, uv1976};
use crate::tally::map::MapGeom;
use crate::tally::resample::{EXTREME, over_batches};
use crate::tally::{Estimate, Estimator};

/// summary.json `luminance_maps[].colour`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MapColour {
    /// The estimator whose X, Y, Z the figures are of.
    pub estimator: Estimator,
    /// Its per-cell CSV (x, y, u′, v′ and Δu′v′ from the mean, each ± SE).
    pub file: String,
    /// The map's mean colour: the chromaticity of its cells' summed XYZ.
    pub mean: MeanColour,
    /// Largest Δu′v′ between any two cells (cells with light).
    pub max_duv_between_cells: Estimate,
    /// Largest Δu′v′ of a cell from the map's mean colour.
    pub max_duv_from_mean: Estimate,
    /// Largest Δu′v′ between two of the 9 (13) sampled points
    /// (`uniformity.sample_points_uv`).
    pub max_duv_9_point: Estimate,
    pub max_duv_13_point: Estimate,
    pub error_method: String,
    /// The four largest-Δu′v′ figures less the bias their cells' noise gives.
    pub bias_corrected: ColourBiasCorrected,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MeanColour {
    pub x: Estimate,
    pub y: Estimate,
    pub u_prime: Estimate,
    pub v_prime: Estimate,
    /// CCT (K) and Duv of the mean colour where defined (1000–100000 K,
    /// |Duv| ≤ 0.05; CIE 015:2018 §9.5), CCT ± its jackknife SE.
    pub cct_k: Option<Estimate>,
    pub duv: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColourBiasCorrected {
    pub max_duv_between_cells: Estimate,
    pub max_duv_from_mean: Estimate,
    pub max_duv_9_point: Estimate,
    pub max_duv_13_point: Estimate,
    pub method: String,
}

impl MapColour {
    /// The Δu′v′ figures under their summary.json names, in report order.
    pub fn named(&self) -> [(&'static str, Estimate, Estimate); 4] {
        let b = &self.bias_corrected;
        [
            (
                "max_duv_between_cells",
                self.max_duv_between_cells,
                b.max_duv_between_cells,
            ),
            (
                "max_duv_from_mean",
                self.max_duv_from_mean,
                b.max_duv_from_mean,
            ),
            ("max_duv_9_point", self.max_duv_9_point, b.max_duv_9_point),
            (
                "max_duv_13_point",
                self.max_duv_13_point,
                b.max_duv_13_point,
            ),
        ]
    }
}

/// One cell's colour (a row of the colour CSV); NaN where the cell is dark.
#[derive(Clone, Copy, Debug)]
pub struct CellColour {
    pub x: Estimate,
    pub y: Estimate,
    pub u_prime: Estimate,
    pub v_prime: Estimate,
    pub duv_from_mean: Estimate,
    /// CCT (K) and Duv where defined (1000–100000 K, |Duv| ≤ 0.05).
    pub cct_k: Estimate,
    pub duv: Estimate,
}

/// A map's batches as [X of every cell | Y | Z] (lm-scaled tristimulus per
/// mm² sr): what `RunResult::map_colour_batches` holds.
struct Xyz<'a> {
    map: &'a [f64],
    cells: usize,
}

impl Xyz<'_> {
    fn cell(&self, c: usize) -> [f64; 3] {
        let n = self.cells;
        [self.map[c], self.map[n + c], self.map[2 * n + c]]
    }

    fn total(&self) -> [f64; 3] {
        (0..self.cells).fold([0.0; 3], |t, c| {
            let v = self.cell(c);
            [t[0] + v[0], t[1] + v[1], t[2] + v[2]]
        })
    }

    /// u′v′ of each cell (None: no light).
    fn uv(&self) -> Vec<Option<(f64, f64)>> {
        (0..self.cells).map(|c| uv1976(self.cell(c))).collect()
    }
}

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

/// The largest distance between two of the points: the diameter of their
/// convex hull (Andrew's monotone chain), O(n log n + h²).
pub fn diameter(points: &[(f64, f64)]) -> f64 {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    p.dedup();
    if p.len() < 2 {
        return 0.0;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let mut best: f64 = 0.0;
    for (i, &a) in hull.iter().enumerate() {
        for &b in &hull[i + 1..] {
            best = best.max(dist(a, b));
        }
    }
    best
}

/// Mean x, y, u′, v′, the four largest-Δu′v′ figures, then the mean
/// colour's CCT and Duv (NaN where undefined), of one map.
fn figures(xyz: &Xyz, nine: &[usize], thirteen: &[usize]) -> Vec<f64> {
    let t = xyz.total();
    let s = t[0] + t[1] + t[2];
    let mean = uv1976(t).unwrap_or((f64::NAN, f64::NAN));
    let c = cct(t);
    let uv = xyz.uv();
    let lit: Vec<(f64, f64)> = uv.iter().flatten().copied().collect();
    let from_mean = lit.iter().map(|&p| dist(p, mean)).fold(0.0, f64::max);
    let among = |cells: &[usize]| {
        let pts: Vec<(f64, f64)> = cells.iter().filter_map(|&c| uv[c]).collect();
        diameter(&pts)
    };
    vec![
        t[0] / s,
        t[1] / s,
        mean.0,
        mean.1,
        diameter(&lit),
        from_mean,
        among(nine),
        among(thirteen),
        c.map_or(f64::NAN, |c| c.cct_k),
        c.map_or(f64::NAN, |c| c.duv),
    ]
}

/// Values per cell in `per_cell`.
const PER_CELL: usize = 7;

/// Per cell: x, y, u′, v′, Δu′v′ from the map's mean colour, CCT and Duv.
fn per_cell(xyz: &Xyz) -> Vec<f64> {
    let mean = uv1976(xyz.total()).unwrap_or((f64::NAN, f64::NAN));
    let mut out = Vec::with_capacity(PER_CELL * xyz.cells);
    for c in 0..xyz.cells {
        let v = xyz.cell(c);
        let s = v[0] + v[1] + v[2];
        let (x, y) = if s > 0.0 {
            (v[0] / s, v[1] / s)
        } else {
            (f64::NAN, f64::NAN)
        };
        let uv = uv1976(v).unwrap_or((f64::NAN, f64::NAN));
        let c = cct(v);
        out.extend([
            x,
            y,
            uv.0,
            uv.1,
            dist(uv, mean),
            c.map_or(f64::NAN, |c| c.cct_k),
            c.map_or(f64::NAN, |c| c.duv),
        ]);
    }
    out
}

/// The colour figures of map `m`. The bootstrap draws from the stream
/// (seed, u64::MAX − 1024 − m, 0) (the luminance uniformity's is u64::MAX − m).
pub fn map_colour(g: &MapGeom, r: &RunResult, m: usize) -> MapColour {
    let (nu, nv) = (g.cells[0], g.cells[1]);
    let cells = nu * nv;
    let (nine, thirteen) = (sample_cells(9, nu, nv), sample_cells(13, nu, nv));
    let mut rng = Rng::stream(r.seed, u64::MAX - 1024 - m as u64, 0);
    let fig = over_batches(
        &r.map_colour_batches[m],
        |map| figures(&Xyz { map, cells }, &nine, &thirteen),
        Some(&mut rng),
    );
    let at = |k: usize| fig.raw(k);
    MapColour {
        estimator: g.estimators.primary(),
        file: super::files::file_name(super::files::Output::Colour, &g.name, "csv"),
        mean: MeanColour {
            x: at(0),
            y: at(1),
            u_prime: at(2),
            v_prime: at(3),
            cct_k: fig.full[8].is_finite().then(|| at(8)),
            duv: fig.full[9].is_finite().then_some(fig.full[9]),
        },
        max_duv_between_cells: at(4),
        max_duv_from_mean: at(5),
        max_duv_9_point: at(6),
        max_duv_13_point: at(7),
        error_method: "chromaticities of the batch-mean X, Y, Z; jackknife over batches".into(),
        bias_corrected: ColourBiasCorrected {
            max_duv_between_cells: fig.corrected(4, EXTREME),
            max_duv_from_mean: fig.corrected(5, EXTREME),
            max_duv_9_point: fig.corrected(6, EXTREME),
            max_duv_13_point: fig.corrected(7, EXTREME),
            method: "bootstrap over batches (256 resamples): raw − bias, bias = (mean of \
                     resamples − raw)/(√2 − 1); SE = √(SD of resamples² + bias²)"
                .into(),
        },
    }
}

/// Each cell's colour of map `m` (the colour CSV), jackknife SEs.
pub fn cell_colours(g: &MapGeom, r: &RunResult, m: usize) -> Vec<CellColour> {
    let cells = g.cells[0] * g.cells[1];
    let cell = over_batches(
        &r.map_colour_batches[m],
        |map| per_cell(&Xyz { map, cells }),
        None,
    );
    (0..cells)
        .map(|c| {
            let at = |q: usize| cell.raw(PER_CELL * c + q);
            CellColour {
                x: at(0),
                y: at(1),
                u_prime: at(2),
                v_prime: at(3),
                duv_from_mean: at(4),
                cct_k: at(5),
                duv: at(6),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_diameter_is_the_largest_pairwise_distance() {
        let mut rng = Rng::stream(3, 0, 0);
        for n in [1, 2, 3, 7, 50, 300] {
            let pts: Vec<(f64, f64)> = (0..n).map(|_| (rng.uniform(), rng.uniform())).collect();
            let brute = pts
                .iter()
                .flat_map(|&a| pts.iter().map(move |&b| dist(a, b)))
                .fold(0.0, f64::max);
            assert!((diameter(&pts) - brute).abs() < 1e-15, "{n} points");
        }
        // Collinear and repeated points.
        let line = [(0.0, 0.0), (1.0, 1.0), (0.5, 0.5), (1.0, 1.0)];
        assert!((diameter(&line) - 2f64.sqrt()).abs() < 1e-15);
    }

    /// Equal-energy white (X = Y = Z) is at x = y = 1/3, u′ = 4/19, v′ = 9/19.
    #[test]
    fn equal_energy_white() {
        let (u, v) = uv1976([1.0, 1.0, 1.0]).unwrap();
        assert!((u - 4.0 / 19.0).abs() < 1e-15 && (v - 9.0 / 19.0).abs() < 1e-15);
        let f = figures(
            &Xyz {
                map: &[2.0, 1.0, 2.0, 1.0, 2.0, 1.0],
                cells: 2,
            },
            &[0],
            &[0, 1],
        );
        assert!((f[0] - 1.0 / 3.0).abs() < 1e-15 && f[4] == 0.0 && f[7] == 0.0);
    }
}
