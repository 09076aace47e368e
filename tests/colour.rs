//! A face map's colour (results/colour.rs) against what physics fixes: a
//! guide whose every property is the same at every wavelength shows the
//! source's colour in every cell, within each cell's error bar; a guide
//! scattering ∝ λ⁻⁴ turns yellower away from its LED, and two independent
//! estimators (point–point with its kernel, the kernel-free column) agree
//! on each cell's colour within the bars.

mod common;

use common::*;
use lightguide::results::colour::{CellColour, cell_colours};

fn slab(sigma_s: &str, size: [f64; 3], cells: [usize; 2], estimator: &str, seed: u64) -> String {
    let [lx, ly, lz] = size;
    format!(
        r#"{{
      "name": "colour", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [{lx}, {ly}, {lz}] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [{x}, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [{ly}, {lz}],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "white_led", "variant": "cool" }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [{cu}, {cv}], "estimator": "{estimator}", "queries_per_cell": 32 }} ],
      "simulation": {{ "rays": 600000, "batches": 20, "seed": {seed} }}
    }}"#,
        x = -lx / 2.0 - 0.1,
        cu = cells[0],
        cv = cells[1],
    )
}

fn cells_of(run: &Run) -> Vec<CellColour> {
    cell_colours(&run.result.maps[0], &run.result, 0)
}

/// CIE 1976 u′v′ from CIE 1931 x, y.
fn uv_of(x: f64, y: f64) -> (f64, f64) {
    let d = -2.0 * x + 12.0 * y + 3.0;
    (4.0 * x / d, 9.0 * y / d)
}

#[test]
fn a_grey_guide_shows_the_sources_colour_in_every_cell() {
    let run = run_json(&slab("0.05", [60.0, 40.0, 4.0], [6, 4], "point", 11), 2);
    let summary = lightguide::results::Results::new(&run.device, &run.scene, &run.result).summary;
    let e = &summary.colour.emitted;
    let (u0, v0) = uv_of(e.x.mean, e.y.mean);
    let cells = cells_of(&run);
    // χ² per cell of u′, v′ and CCT against the source's (its own SE is
    // 1e-4 of the cells': left out).
    let chi2 = |f: &dyn Fn(&CellColour) -> (f64, f64)| {
        cells
            .iter()
            .map(|c| {
                let (v, se) = f(c);
                (v / se).powi(2)
            })
            .sum::<f64>()
            / cells.len() as f64
    };
    let chi_u = chi2(&|c| (c.u_prime.mean - u0, c.u_prime.std_err));
    let chi_v = chi2(&|c| (c.v_prime.mean - v0, c.v_prime.std_err));
    let t0 = e.cct_k.expect("a white LED has a CCT");
    let chi_t = chi2(&|c| (c.cct_k.mean - t0, c.cct_k.std_err));
    // 24 cells: χ²/cell of an honest bar lies in 0.45…1.8 at ~99 %.
    for (name, chi) in [("u′", chi_u), ("v′", chi_v), ("CCT", chi_t)] {
        assert!((0.45..1.8).contains(&chi), "{name}: χ² per cell {chi}");
    }
    // The map's mean colour is the source's within its error.
    let m = summary.luminance_maps[0].colour.as_ref().expect("colour");
    assert!((m.mean.u_prime.mean - u0).abs() < 4.0 * m.mean.u_prime.std_err + 1e-5);
    assert!((m.mean.v_prime.mean - v0).abs() < 4.0 * m.mean.v_prime.std_err + 1e-5);
    // Every true Δu′v′ is 0: the raw extremes read the noise (the largest
    // between two cells 0.0045 ± 0.0011 here, its bar missing 0), the
    // bias-corrected ones cover 0.
    let between = m.max_duv_between_cells;
    assert!(between.mean > 2.0 * between.std_err, "{between:?}");
    for (name, _, corrected) in m.named() {
        assert!(
            corrected.mean.abs() < 3.0 * corrected.std_err,
            "{name}: {corrected:?}"
        );
    }
}

#[test]
fn a_rayleigh_guide_yellows_away_from_its_led_and_the_estimators_agree() {
    // σ_s = 0.06 (555/λ)⁴ /mm tabulated every 20 nm.
    let (l, s): (Vec<String>, Vec<String>) = (380..=780)
        .step_by(20)
        .map(|l| {
            (
                l.to_string(),
                format!("{:.6}", 0.06 * (555.0 / l as f64).powi(4)),
            )
        })
        .unzip();
    let sigma = format!(
        r#"{{ "lambda_nm": [{}], "per_mm": [{}] }}"#,
        l.join(", "),
        s.join(", ")
    );
    let size = [100.0, 20.0, 4.0];
    let point = cells_of(&run_json(&slab(&sigma, size, [10, 1], "point", 3), 2));
    let column = cells_of(&run_json(&slab(&sigma, size, [10, 1], "column", 4), 2));
    let mut chi2 = 0.0;
    for (a, b) in point.iter().zip(&column) {
        for (x, y) in [(a.u_prime, b.u_prime), (a.v_prime, b.v_prime)] {
            chi2 += (x.mean - y.mean).powi(2) / (x.std_err.powi(2) + y.std_err.powi(2));
        }
    }
    chi2 /= 20.0;
    assert!(
        (0.3..2.0).contains(&chi2),
        "point against column: χ² per value {chi2}"
    );
    // Blue leaves first: the far end is yellower (larger u′ and v′).
    let (near, far) = (&column[1], &column[9]);
    for (name, a, b) in [
        ("u′", near.u_prime, far.u_prime),
        ("v′", near.v_prime, far.v_prime),
    ] {
        let gap = b.mean - a.mean;
        assert!(
            gap > 4.0 * (a.std_err.powi(2) + b.std_err.powi(2)).sqrt(),
            "{name}: near {a:?}, far {b:?}"
        );
    }
}
