//! Kernel estimators against a kernel-free one on the same run, over the
//! devices designers build (issue: "Right and fast on the devices designers
//! build"). An edge-lit σ_s 0.03/mm guide over a white reflector sheet a
//! little larger than the guide (0.1 mm air gap), mapped in 5 mm cells by
//! the estimator `auto` chooses (ray), each run also estimating the map
//! forward-only (kernel-free: the flux leaving each cell into a 10° cone).
//! Variants: the bare reflector, mirror edges, black tape on the far edge
//! with an LED row, printed dots under the guide, a diffuser film on top.
//!
//! Before the surface kernel stopped at the outline of the box over it
//! (geometry/face_support.rs), the sheet's queries by the guide's edges
//! averaged in the bright light that the edges throw on the sheet beside
//! the guide: the far-edge column read +22 % (z +10), the lit edge +13 %
//! (χ² per cell 1.8 here, and 1.74 in a 1 % target run, both against the
//! forward-only map's ~6 % cells).

mod common;

use common::*;
use lightguide::tally::{Estimate, Estimator, Unit};

/// The guide over its sheet; `faces` and `films` go into the guide's body,
/// `source` is the LED (or row).
fn device(faces: &str, films: &str, source: &str, rays: u64, seed: u64) -> String {
    format!(
        r#"{{
      "name": "guide-over-sheet", "ambient": "air",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "doped": {{ "sigma_s": 0.03, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [
        {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "doped"{faces}{films} }},
        {{ "name": "sheet", "shape": {{ "type": "box", "center": [0, 0, -2.6], "size": [104, 64, 1] }}, "finish": {{ "type": "lambertian", "reflectance": 0.95 }} }}
      ],
      "sources": [ {source} ],
      "emitting_face": "guide.+z",
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [20, 12], "forward_cone_deg": 10 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": {seed} }}
    }}"#
    )
}

const EDGE_LED: &str = r#"{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
      "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 } }"#;

/// The kernel estimator's map against the forward-only map of the same run:
/// χ² per cell, and per column of cells (the columns across the light's
/// path, where an edge's bias shows) the summed ratio against its
/// tolerance 4·SE + 1 % (the largest |ratio − 1| / tolerance is returned).
fn compare(run: &Run, what: &str) -> (f64, f64) {
    let layout = &run.result.layout;
    let est = run.result.maps[0].estimators.primary();
    assert!(
        est != Estimator::Forward && est != Estimator::Column,
        "{what}: auto chose {est:?}, not a kernel estimator"
    );
    let get = |e: Estimator, c: usize| run.result.stats.get(layout.map(0, e, Unit::W, c));
    let (nu, nv) = (20, 12);
    let mut chi2 = 0.0;
    let mut worst: f64 = 0.0;
    let mut lines = Vec::new();
    for i in 0..nu {
        let (mut a, mut b, mut va, mut vb) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..nv {
            let c = i + nu * j;
            let (x, y) = (get(est, c), get(Estimator::Forward, c));
            chi2 += (x.mean - y.mean).powi(2) / (x.std_err.powi(2) + y.std_err.powi(2));
            a += x.mean;
            b += y.mean;
            va += x.std_err.powi(2);
            vb += y.std_err.powi(2);
        }
        let rel = a / b - 1.0;
        let se = (va / (a * a) + vb / (b * b)).sqrt() * a / b;
        // The floor: the forward-only cone's own bias, its average over 10°
        // where the luminance turns with angle (on this device, 6e7 rays, a
        // 6° and a 3° cone read the lit-edge column −0.2 % ± 0.9 % and
        // −1.2 % ± 1.6 % off the 10° one).
        worst = worst.max(rel.abs() / (4.0 * se + 0.01));
        lines.push(format!("{:+.1}%", 100.0 * rel));
    }
    let chi2 = chi2 / (nu * nv) as f64;
    eprintln!(
        "{what}: {est:?} against forward-only: χ² per cell {chi2:.2}, worst column at {worst:.2} of its tolerance; columns {}",
        lines.join(" ")
    );
    (chi2, worst)
}

fn check(faces: &str, films: &str, source: &str, what: &str) {
    check_with(faces, films, source, what, 6_000_000);
}

fn check_with(faces: &str, films: &str, source: &str, what: &str, rays: u64) {
    let run = run_json(&device(faces, films, source, rays, 3), 0);
    let (chi2, worst) = compare(&run, what);
    // 240 cells of 20 batches: E[χ²] ≈ 19/17 with estimated SEs, its spread
    // ≈ 0.1; a column's summed ratio is a 12-cell mean.
    assert!(chi2 <= 1.3, "{what}: χ² per cell {chi2:.2}");
    assert!(
        worst <= 1.0,
        "{what}: a column off by {worst:.2} of 4·SE + 1 %"
    );
}

/// 2.4e7 rays: the lit-edge column to ±1.2 %, where the LED's light
/// through the 0.1 mm gap lands in the sheet's first half millimetre (5.4×
/// the sheet's irradiance beside it); normalized by each query's own disc
/// that light was under-counted and the column read −6.8 % ± 1.2 % (6e7
/// rays; 6° and 3° cones alike).
#[test]
fn a_guide_over_a_larger_white_sheet_maps_as_the_forward_estimate_does() {
    check_with("", "", EDGE_LED, "sheet", 24_000_000);
}

#[test]
fn mirror_edges_over_the_sheet() {
    let faces = r#", "faces": { "+x": { "type": "mirror", "reflectance": 0.95 }, "+y": { "type": "mirror", "reflectance": 0.95 }, "-y": { "type": "mirror", "reflectance": 0.95 } }"#;
    check(faces, "", EDGE_LED, "mirror edges");
}

#[test]
fn black_tape_and_an_led_row_over_the_sheet() {
    let faces = r#", "faces": { "+x": { "type": "absorber" } }"#;
    let row = r#"{ "type": "led", "name": "row", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [3, 2],
      "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 0.25 },
      "array": { "count": 4, "pitch_mm": 14 } }"#;
    check(faces, "", row, "tape and LED row");
}

#[test]
fn printed_dots_under_the_guide_over_the_sheet() {
    let faces = r#", "faces": { "-z": { "type": "dots", "reflectance": 0.9, "coverage": { "axis": "u", "values": [0.05, 0.1, 0.2, 0.35] } } }"#;
    check(faces, "", EDGE_LED, "printed dots");
}

#[test]
fn a_diffuser_film_on_top_over_the_sheet() {
    let films = r#", "films": { "+z": [ { "type": "diffuser", "thickness_mm": 0.1, "sigma_s": 10, "sigma_a": 0.02, "g": 0.8, "material": "pc" } ] }"#;
    check("", films, EDGE_LED, "diffuser film");
}

/// A camera above a white plate (a mesh) thinner than the surface kernel's
/// radius, lit from above by a collimated beam: every pixel on the lit
/// disc reads ρE/π. The kernel's ball holds the plate's far side too, which
/// faces away and receives nothing from above; counted in the kernel's
/// area it read the plate 0.57 of its luminance here (R 8 mm over 4 mm).
#[test]
fn a_white_plate_thinner_than_the_kernel_reads_rho_e_over_pi() {
    let dir = tempfile::tempdir().unwrap();
    let obj = "v -50 -50 -4\nv 50 -50 -4\nv 50 50 -4\nv -50 50 -4\nv -50 -50 0\nv 50 -50 0\nv 50 50 0\nv -50 50 0\n\
               f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    std::fs::write(dir.path().join("plate.obj"), obj).unwrap();
    let (rho, radius) = (0.8f64, 40.0f64);
    let json = format!(
        r#"{{
      "name": "thin-plate", "ambient": "vacuum",
      "bodies": [ {{ "name": "plate", "shape": {{ "type": "mesh", "file": "plate.obj" }}, "finish": {{ "type": "lambertian", "reflectance": {rho} }} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "radius": {radius},
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "camera", "name": "above", "position": [0, 0, 500], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 4,
                       "resolution": [8, 8], "radius_mm": 8, "progressive_alpha": 1, "queries_per_pixel": 8, "estimator": "point" }} ],
      "simulation": {{ "rays": 400000, "batches": 20, "seed": 9 }}
    }}"#
    );
    let run = run_json_in(
        &json,
        dir.path(),
        lightguide::run::RunOptions {
            threads: Some(0),
            ..Default::default()
        },
    );
    let exact = rho / (std::f64::consts::PI * radius * radius) / std::f64::consts::PI;
    let all: Vec<usize> = (0..64).collect();
    let Estimate {
        mean: m,
        std_err: se,
    } = cells_mean(&run, 0, Estimator::Point, &all);
    eprintln!("thin plate: {m:.5e} ± {se:.1e} vs ρE/π = {exact:.5e}");
    assert!(
        (m - exact).abs() <= 4.0 * se + 1e-3 * exact,
        "{m} ± {se} vs {exact}"
    );
    assert!(se < 0.02 * exact);
}

/// A white plate whose light all lands against one edge (a 0.5 mm beam
/// touching it, well inside one cell and farther than R from the cell's
/// other sides): the cell reads ρΦ/(π A_cell) exactly and its neighbours
/// nothing. Each arrival divides by its own disc's part of the face, so its
/// weights over the evenly spread queries sum to one at the edge too;
/// divided by each query's own part instead, the cell read low.
#[test]
fn light_landing_against_an_edge_is_counted_whole() {
    let rho = 0.8f64;
    let json = format!(
        r#"{{
      "name": "edge-spot", "ambient": "vacuum",
      "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 2] }}, "finish": {{ "type": "lambertian", "reflectance": {rho} }} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [-49.5, -45, 10], "direction": [0, 0, -1], "radius": 0.5,
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "plate.+z", "cells": [10, 10], "radius_mm": 3,
                       "progressive_alpha": 1, "forward_cone_deg": 0, "queries_per_cell": 1024, "estimator": "point" }} ],
      "simulation": {{ "rays": 400000, "batches": 20, "seed": 13 }}
    }}"#
    );
    let run = run_json(&json, 0);
    let exact = rho / (std::f64::consts::PI * 100.0);
    let Estimate { mean, std_err } = cells_mean(&run, 0, Estimator::Point, &[0]);
    let side = cells_mean(&run, 0, Estimator::Point, &[1, 10, 11]);
    eprintln!(
        "edge spot: {mean:.5e} ± {std_err:.1e} vs ρΦ/(πA) = {exact:.5e}; neighbours {:.1e}",
        side.mean
    );
    assert!(
        (mean - exact).abs() <= 4.0 * std_err + 1e-3 * exact,
        "{mean} ± {std_err} vs {exact}"
    );
    assert!(std_err < 0.02 * exact);
    assert_eq!(side.mean, 0.0);
}
