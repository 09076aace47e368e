//! A printable dot layout from a coverage pattern (optics/coverage.rs): dots
//! on a square or hexagonal grid of a given pitch over the face, each dot's
//! diameter giving its grid cell the local coverage, c·A_cell = π d²/4
//! (A_cell = p² square, p²√3/2 hexagonal). Dots that would fall below the
//! smallest printable diameter are left out, those above the largest are
//! clamped to it; both are counted and the coverage actually printed is
//! reported beside the target, per cell of the coverage table.

use crate::Error;
use crate::optics::{CoveragePattern, Finish, Printing};
use crate::scene::Scene;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grid {
    Square,
    /// Rows p√3/2 apart, every other row offset by p/2.
    Hex,
}

#[derive(Clone, Copy, Debug)]
pub struct LayoutSpec {
    pub grid: Grid,
    pub pitch_mm: f64,
    pub min_diameter_mm: f64,
    pub max_diameter_mm: f64,
}

/// One dot: its centre in face coordinates (mm from the face's origin along
/// u and v), its diameter, and the coverage it was sized for.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dot {
    pub u_mm: f64,
    pub v_mm: f64,
    pub diameter_mm: f64,
    pub target: f64,
}

#[derive(Clone, Debug)]
pub struct DotLayout {
    pub dots: Vec<Dot>,
    /// The face's frame: its origin (world mm) and unit axes u, v; dots sit
    /// at origin + u_mm·u + v_mm·v.
    pub origin: glam::DVec3,
    pub u: glam::DVec3,
    pub v: glam::DVec3,
    pub size_mm: [f64; 2],
    /// Grid sites left without a dot (below the smallest diameter).
    pub dropped: usize,
    /// Dots clamped to the largest diameter.
    pub clamped: usize,
    /// Over the face: the coverage table's mean, what the grid sites ask
    /// for (each standing for its grid cell; sites cover only whole grid
    /// cells, so a strip along the far edges asks for none), and what the
    /// dots print.
    pub target_mean: f64,
    pub sampled_mean: f64,
    pub printed_mean: f64,
    /// Per cell of the coverage table (first index fastest): the coverage
    /// the dots centred in it print over its area, and the coverage its grid
    /// sites ask for (the pattern as the tracer interpolates it, sampled at
    /// the sites, each standing for its grid cell) — they differ by what was
    /// dropped or clamped.
    pub printed_cells: Vec<f64>,
    pub sampled_cells: Vec<f64>,
}

pub fn layout(p: &CoveragePattern, spec: &LayoutSpec) -> DotLayout {
    let size = [p.u.length(), p.v.length()];
    let pitch = spec.pitch_mm;
    let (row, cell_area) = match spec.grid {
        Grid::Square => (pitch, pitch * pitch),
        Grid::Hex => (pitch * 3f64.sqrt() / 2.0, pitch * pitch * 3f64.sqrt() / 2.0),
    };
    let [nu, nv] = p.cells;
    let mut printed_cells = vec![0.0; nu * nv];
    let mut sampled_cells = vec![0.0; nu * nv];
    let (mut dots, mut dropped, mut clamped) = (Vec::new(), 0, 0);
    let rows = (size[1] / row + 1e-9).floor() as usize;
    for j in 0..rows {
        let v = (j as f64 + 0.5) * row;
        let shift = if spec.grid == Grid::Hex && j % 2 == 1 {
            0.5
        } else {
            0.0
        };
        let mut i = 0;
        loop {
            let u = (i as f64 + 0.5 + shift) * pitch;
            if u + 0.5 * pitch > size[0] + 1e-9 {
                break;
            }
            i += 1;
            let (s, t) = (u / size[0], v / size[1]);
            let c = p.at_uv(s, t);
            let cell = table_cell(p, s, t);
            sampled_cells[cell] += c * cell_area;
            let mut d = 2.0 * (c * cell_area / std::f64::consts::PI).sqrt();
            if d < spec.min_diameter_mm {
                dropped += 1;
                continue;
            }
            if d > spec.max_diameter_mm {
                d = spec.max_diameter_mm;
                clamped += 1;
            }
            printed_cells[cell] += std::f64::consts::PI * d * d / 4.0;
            dots.push(Dot {
                u_mm: u,
                v_mm: v,
                diameter_mm: d,
                target: c,
            });
        }
    }
    summarize(p, dots, dropped, clamped, printed_cells, sampled_cells)
}

/// The table cell holding face fractions (s, t).
fn table_cell(p: &CoveragePattern, s: f64, t: f64) -> usize {
    let [nu, nv] = p.cells;
    ((t * nv as f64) as usize).min(nv - 1) * nu + ((s * nu as f64) as usize).min(nu - 1)
}

/// A layout's figures from its dots and the areas (mm²) printed and asked
/// per table cell: means over the face, and per cell as coverages.
fn summarize(
    p: &CoveragePattern,
    dots: Vec<Dot>,
    dropped: usize,
    clamped: usize,
    mut printed_cells: Vec<f64>,
    mut sampled_cells: Vec<f64>,
) -> DotLayout {
    let size = [p.u.length(), p.v.length()];
    let face_area = size[0] * size[1];
    let printed_mean = printed_cells.iter().sum::<f64>() / face_area;
    let sampled_mean = sampled_cells.iter().sum::<f64>() / face_area;
    let per_cell = face_area / (p.cells[0] * p.cells[1]) as f64;
    for x in printed_cells.iter_mut().chain(sampled_cells.iter_mut()) {
        *x /= per_cell;
    }
    DotLayout {
        dots,
        origin: p.origin,
        u: p.u.normalize(),
        v: p.v.normalize(),
        size_mm: size,
        dropped,
        clamped,
        target_mean: p.values.iter().sum::<f64>() / p.values.len() as f64,
        sampled_mean,
        printed_mean,
        printed_cells,
        sampled_cells,
    }
}

/// Dots of one diameter d whose spacing follows the coverage: error
/// diffusion (Floyd–Steinberg weights 7, 3, 5, 1 over 16, serpentine rows)
/// over a square lattice of pitch d, each site asking for c·d²/(πd²/4) =
/// 4c/π of a dot; a site takes a dot where what it asks plus the error
/// carried to it reaches ½. Dots on neighbouring sites touch and never
/// overlap, so at most π/4 of the face can be printed: sites asking more
/// than one dot are clamped and counted. The error carried keeps the count
/// of dots in any region within a few of what its coverage asks, and the
/// spacing varies smoothly with c (about d·√(π/4c)); the placement is not
/// periodic, so no moiré with a pixel grid and no channelling of specular
/// rays by a regular grid (devices/README.md).
pub fn diffused(p: &CoveragePattern, diameter_mm: f64) -> DotLayout {
    let size = [p.u.length(), p.v.length()];
    let d = diameter_mm;
    let (ni, nj) = (
        (size[0] / d + 1e-9).floor() as usize,
        (size[1] / d + 1e-9).floor() as usize,
    );
    let [nu, nv] = p.cells;
    let mut printed_cells = vec![0.0; nu * nv];
    let mut sampled_cells = vec![0.0; nu * nv];
    let (mut dots, mut clamped) = (Vec::new(), 0);
    let dot_area = std::f64::consts::PI * d * d / 4.0;
    // Error carried into this row and the next. The first row starts from a
    // zero-mean spread of errors (the fractional parts of k·φ, minus ½):
    // from zero, a row asking less than 9/16 of a dot per site would place
    // none and hand its whole demand to the second.
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let mut this: Vec<f64> = (0..ni + 2)
        .map(|k| (k as f64 * golden).fract() - 0.5)
        .collect();
    let mut next = vec![0.0; ni + 2];
    for j in 0..nj {
        let v = (j as f64 + 0.5) * d;
        let forward = j % 2 == 0;
        for k in 0..ni {
            let i = if forward { k } else { ni - 1 - k };
            let u = (i as f64 + 0.5) * d;
            let (s, t) = (u / size[0], v / size[1]);
            let c = p.at_uv(s, t);
            let cell = table_cell(p, s, t);
            sampled_cells[cell] += c * d * d;
            let mut ask = c * d * d / dot_area;
            if ask > 1.0 {
                ask = 1.0;
                clamped += 1;
            }
            let want = ask + this[i + 1];
            let placed = if want >= 0.5 { 1.0 } else { 0.0 };
            if placed > 0.0 {
                printed_cells[cell] += dot_area;
                dots.push(Dot {
                    u_mm: u,
                    v_mm: v,
                    diameter_mm: d,
                    target: c,
                });
            }
            let e = want - placed;
            // Ahead in this row, and the three below (toward the scan's
            // direction); a share that would fall off the face's side goes
            // to the site below instead, so no error leaves a row but the last.
            let (ahead, behind) = if forward { (i + 2, i) } else { (i, i + 2) };
            let on = |slot: usize| slot.clamp(1, ni);
            if k + 1 < ni {
                this[ahead] += e * 7.0 / 16.0;
            } else {
                next[i + 1] += e * 7.0 / 16.0;
            }
            next[on(behind)] += e * 3.0 / 16.0;
            next[i + 1] += e * 5.0 / 16.0;
            next[on(ahead)] += e * 1.0 / 16.0;
        }
        std::mem::swap(&mut this, &mut next);
        next.fill(0.0);
    }
    summarize(p, dots, 0, clamped, printed_cells, sampled_cells)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// Error diffusion prints what the table asks, cell by cell, with dots
    /// of one diameter that never overlap, and a region's dot count tracks
    /// its coverage; what cannot be printed (c > π/4) is clamped, counted.
    #[test]
    fn fixed_diameter_dots_follow_the_coverage_by_their_spacing() {
        let p = CoveragePattern {
            origin: DVec3::ZERO,
            u: DVec3::new(40.0, 0.0, 0.0),
            v: DVec3::new(0.0, 20.0, 0.0),
            cells: [4, 1],
            values: vec![0.05, 0.2, 0.4, 0.7],
        };
        let d = 0.1;
        let l = diffused(&p, d);
        assert!(l.dots.iter().all(|x| x.diameter_mm == d));
        assert_eq!(l.clamped, 0);
        // Error diffusion moves each dot's quantization error to its
        // neighbours: a cell can gain or lose at most about half a dot per
        // lattice row crossing its side boundaries (200 rows here), and the
        // face loses at most the last row's error (half a dot per column).
        let dot_area = std::f64::consts::PI * d * d / 4.0;
        for (k, (a, b)) in l.printed_cells.iter().zip(&l.sampled_cells).enumerate() {
            let off_dots = (a - b) * 200.0 / dot_area;
            assert!(off_dots.abs() <= 100.0, "cell {k}: printed {a}, asked {b}");
            assert!((a - b).abs() < 0.02 * b, "cell {k}: printed {a}, asked {b}");
        }
        let off_dots = (l.printed_mean - l.sampled_mean) * 800.0 / dot_area;
        assert!(off_dots.abs() <= 200.0, "{off_dots}");
        // No two dots overlap (lattice sites: distinct centres ≥ d apart).
        let mut sites: Vec<(i64, i64)> = l
            .dots
            .iter()
            .map(|x| ((x.u_mm / d) as i64, (x.v_mm / d) as i64))
            .collect();
        sites.sort_unstable();
        sites.dedup();
        assert_eq!(sites.len(), l.dots.len());
        // Beyond π/4: clamped and counted.
        let full = CoveragePattern {
            values: vec![0.9],
            cells: [1, 1],
            ..p
        };
        let l = diffused(&full, d);
        assert!(l.clamped > 0 && (l.printed_mean - std::f64::consts::PI / 4.0).abs() < 1e-3);
    }

    fn uniform(c: f64, size: [f64; 2]) -> CoveragePattern {
        CoveragePattern {
            origin: DVec3::ZERO,
            u: DVec3::new(size[0], 0.0, 0.0),
            v: DVec3::new(0.0, size[1], 0.0),
            cells: [1, 1],
            values: vec![c],
        }
    }

    #[test]
    fn a_uniform_coverage_is_printed_exactly_on_a_whole_square_grid() {
        let spec = LayoutSpec {
            grid: Grid::Square,
            pitch_mm: 0.5,
            min_diameter_mm: 0.01,
            max_diameter_mm: 0.5,
        };
        let l = layout(&uniform(0.3, [20.0, 10.0]), &spec);
        assert_eq!(l.dots.len(), 40 * 20);
        assert!((l.printed_mean - 0.3).abs() < 1e-12, "{}", l.printed_mean);
        assert_eq!((l.dropped, l.clamped), (0, 0));
    }

    #[test]
    fn hexagonal_dots_print_the_coverage_of_the_rows_they_fill() {
        let spec = LayoutSpec {
            grid: Grid::Hex,
            pitch_mm: 0.5,
            min_diameter_mm: 0.01,
            max_diameter_mm: 0.5,
        };
        let l = layout(&uniform(0.3, [20.0, 10.0]), &spec);
        // Rows fill floor(V/h)·h of the height; odd rows hold one dot fewer.
        let h = 0.5 * 3f64.sqrt() / 2.0;
        let rows = (10.0 / h).floor();
        let per_dot = 0.3 * 0.5 * h;
        let n = l.dots.len() as f64;
        assert_eq!(n, (rows / 2.0).ceil() * 40.0 + (rows / 2.0).floor() * 39.0);
        assert!((l.printed_mean - n * per_dot / 200.0).abs() < 1e-12);
        assert!((l.printed_mean - 0.3).abs() < 0.02);
    }

    #[test]
    fn dots_below_the_printable_minimum_are_dropped_and_large_ones_clamped() {
        let p = CoveragePattern {
            origin: DVec3::ZERO,
            u: DVec3::new(10.0, 0.0, 0.0),
            v: DVec3::new(0.0, 10.0, 0.0),
            cells: [2, 1],
            values: vec![0.001, 0.9],
        };
        let spec = LayoutSpec {
            grid: Grid::Square,
            pitch_mm: 1.0,
            min_diameter_mm: 0.1,
            max_diameter_mm: 0.8,
        };
        let l = layout(&p, &spec);
        // c = 0.001 needs d = 0.036 mm < 0.1: dropped where the coverage is that low.
        assert!(l.dropped > 0 && l.clamped > 0);
        assert!(l.dots.iter().all(|d| (0.1..=0.8).contains(&d.diameter_mm)));
        assert!(
            l.printed_cells[1] < 0.9 && l.printed_cells[1] > 0.4,
            "{:?}",
            l.printed_cells
        );
    }
}

/// The coverage table printed on face `name` ("<body>.<face>"), for a dot
/// layout: the face must carry printed dots given as a coverage table.
pub fn coverage_of<'a>(scene: &'a Scene, name: &str) -> Result<&'a CoveragePattern, Error> {
    let dotted: Vec<&str> = scene
        .faces
        .iter()
        .filter(|f| matches!(f.finish, Finish::Dots { .. }))
        .map(|f| f.name.as_str())
        .collect();
    let listed = || {
        if dotted.is_empty() {
            "(none)".to_string()
        } else {
            dotted.join(", ")
        }
    };
    let option = format!("--face {name:?}");
    let face = scene.faces.iter().find(|f| f.name == name).ok_or_else(|| {
        Error::option(
            &option,
            format!("no such face; faces with printed dots: {}", listed()),
        )
    })?;
    let Finish::Dots { pattern, .. } = face.finish else {
        return Err(Error::option(
            &option,
            format!(
                "is {}, not printed dots; faces with printed dots: {}",
                face.finish.describe(),
                listed()
            ),
        ));
    };
    match &scene.patterns[pattern as usize] {
        Printing::Coverage(c) => Ok(c),
        Printing::Dots(d) => Err(Error::option(
            &option,
            format!(
                "is printed with the {} dots of {} already: a layout is made from a coverage table",
                d.dots.len(),
                d.file
            ),
        )),
    }
}
