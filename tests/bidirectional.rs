//! The bidirectional estimators (docs/method.md §3) on luminance maps: point–point,
//! point–beam and the forward-only estimate agree cell by cell on an edge-lit
//! slab at two concentrations, and single scattering from a thin, index-
//! matched, isotropic slab under a collimated beam matches its closed form.

mod common;

use common::*;
use lightguide::tally::Estimator;
use lightguide::tally::{Estimate, Unit};

fn edge_lit(sigma_s: f64, rays: u64) -> String {
    format!(
        r#"{{
      "name": "edge-lit", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [4, 2], "estimator": "both", "forward_cone_deg": 15, "queries_per_cell": 16 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 12 }}
    }}"#
    )
}

#[test]
fn point_beam_and_forward_only_maps_agree() {
    for (sigma_s, rays) in [(0.03, 300_000u64), (0.3, 200_000)] {
        let run = run_json(&edge_lit(sigma_s, rays), 0);
        let est = assert_estimators_agree(&run, 8, &format!("σ_s {sigma_s}"));
        for (c, &[_, b, f]) in est.iter().enumerate() {
            // The cells nearest the LED carry a clear signal (the test is not vacuous).
            if c % 4 == 0 {
                assert!(
                    b.mean > 10.0 * b.std_err && f.mean > 5.0 * f.std_err,
                    "cell {c} has signal: {b:?} {f:?}"
                );
            }
        }
    }
}

#[test]
fn single_scattering_from_a_thin_isotropic_slab_matches_the_closed_form() {
    // Collimated beam, irradiance E, down into a 1 mm index-matched slab with
    // σ_s = 0.01, σ_a = 0.49 (albedo 0.02: multiple scattering ≲ 0.5 %). The
    // radiance leaving the top face straight up is single backscattering:
    // L = E p(π) σ_s (1 − e^(−2 σ_t d)) / (2 σ_t), p = 1/(4π).
    let (ss, sa, d, radius) = (0.01f64, 0.49f64, 1.0f64, 30.0f64);
    for estimator in ["point", "beam"] {
        let json = format!(
            r#"{{
          "name": "thin", "ambient": "vacuum",
          "media": {{ "m": {{ "sigma_s": {ss}, "sigma_a": {sa}, "phase": {{ "type": "isotropic" }} }} }},
          "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, {d}] }}, "material": "vacuum", "medium": "m" }} ],
          "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 5], "direction": [0, 0, -1], "radius": {radius},
                         "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
          "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [10, 10], "radius_mm": 2, "progressive_alpha": 1, "estimator": "{estimator}", "forward_cone_deg": 0, "queries_per_cell": 8 }} ],
          "simulation": {{ "rays": 400000, "batches": 20, "seed": 3 }}
        }}"#
        );
        let run = run_json(&json, 0);
        let st = ss + sa;
        let e_irr = 1.0 / (std::f64::consts::PI * radius * radius);
        let exact =
            e_irr / (4.0 * std::f64::consts::PI) * ss * (1.0 - (-2.0 * st * d).exp()) / (2.0 * st);
        let est = if estimator == "point" {
            Estimator::Point
        } else {
            Estimator::Beam
        };
        // The four central cells (10 mm, well inside the 30 mm beam), averaged.
        let Estimate {
            mean: m,
            std_err: se,
        } = cells_mean(&run, 0, est, &[44, 45, 54, 55]);
        eprintln!(
            "{estimator}: {m:.6e} ± {se:.2e} vs single scattering {exact:.6e} ({:+.2} %)",
            100.0 * (m / exact - 1.0)
        );
        assert!(
            (m - exact).abs() <= 4.0 * se + 0.01 * exact,
            "{estimator}: {m} ± {se} vs {exact}"
        );
        assert!(
            se < 0.01 * exact,
            "the test must be sharp: SE {se} vs {exact}"
        );
    }
}

#[test]
fn rayleigh_like_medium_colour_matches_the_forward_only_estimate() {
    // σ_s ∝ λ⁻⁴ (blue scatters most) under a cool-white edge LED, Rayleigh
    // phase matrix (Stokes traced): the map's chromaticity from the point–point
    // estimator must equal the forward-only estimate's, with the backward
    // throughput re-evaluated at each photon's wavelength.
    let table: Vec<(f64, f64)> = (0..=8)
        .map(|k| {
            let l = 380.0 + 50.0 * k as f64;
            (l, 0.05 * (550.0 / l).powi(4))
        })
        .collect();
    let lams = table
        .iter()
        .map(|t| format!("{}", t.0))
        .collect::<Vec<_>>()
        .join(", ");
    let vals = table
        .iter()
        .map(|t| format!("{:.6}", t.1))
        .collect::<Vec<_>>()
        .join(", ");
    let json = format!(
        r#"{{
      "name": "blue", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": {{ "lambda_nm": [{lams}], "per_mm": [{vals}] }}, "sigma_a": 0.001, "phase": {{ "type": "rayleigh" }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [60, 40, 4] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [40, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "white_led", "variant": "cool" }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [1, 1], "estimator": "point", "forward_cone_deg": 20, "queries_per_cell": 256 }} ],
      "simulation": {{ "rays": 500000, "batches": 20, "seed": 21 }}
    }}"#
    );
    let run = run_json(&json, 0);
    assert!(run.result.plan.polarized());
    let l = &run.result.layout;
    // Per-batch chromaticity of each estimator's single cell, from the batch
    // means of X, Y, Z (ratio of means; SE by the delta method from the
    // batch spreads, conservatively ignoring correlations).
    let xy = |e: Estimator| {
        let get = |u: Unit| run.result.stats.get(l.map(0, e, u, 0));
        let (x, y, z) = (get(Unit::X), get(Unit::Lm), get(Unit::Z));
        let s = x.mean + y.mean + z.mean;
        let cx = x.mean / s;
        let se = (x.std_err / s)
            .hypot(cx * (x.std_err.powi(2) + y.std_err.powi(2) + z.std_err.powi(2)).sqrt() / s);
        (cx, y.mean / s, se)
    };
    let (px, py, pse) = xy(Estimator::Point);
    let (fx, fy, fse) = xy(Estimator::Forward);
    let source =
        lightguide::spectral::colour::chromaticity(run.device.sources[0].spectrum.xyz_per_w())
            .unwrap();
    eprintln!(
        "point ({px:.4}, {py:.4}) ± {pse:.4}, forward ({fx:.4}, {fy:.4}) ± {fse:.4}, source ({:.4}, {:.4})",
        source.x, source.y
    );
    assert!(
        (px - fx).abs() <= 4.0 * pse.hypot(fse) + 2e-3,
        "x: {px} vs {fx}"
    );
    assert!(
        (py - fy).abs() <= 4.0 * pse.hypot(fse) + 2e-3,
        "y: {py} vs {fy}"
    );
    // And the scattered light is bluer than the source (the test can fail).
    assert!(
        px < source.x - 0.01,
        "scattered light is bluer: {px} vs {}",
        source.x
    );
}

#[test]
fn a_distant_camera_sees_the_luminance_the_face_map_measures() {
    // A camera 500 mm above the slab looking straight down, 10×10 pixels of
    // 5 mm at the face, next to a 5 mm luminance map of the same face: the
    // central 2×2 pixels and cells cover the same 10 × 10 mm and view it
    // within 0.6° of the normal, so their luminances agree within error.
    let json = r#"{
      "name": "cam", "ambient": "vacuum",
      "materials": { "n149": { "type": "constant", "n": 1.49 } },
      "media": { "m": { "sigma_s": 0.03, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
      "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "n149", "medium": "m" } ],
      "sources": [ { "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
      "observers": [
        { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [20, 12], "estimator": "point", "forward_cone_deg": 0, "queries_per_cell": 16 },
        { "type": "camera", "name": "above", "position": [0, 0, 502], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov_deg": 5.7248,
          "resolution": [10, 10], "radius_mm": 2.5, "queries_per_pixel": 16, "estimator": "point" }
      ],
      "simulation": { "rays": 300000, "batches": 20, "seed": 5 }
    }"#;
    let run = run_json(json, 0);
    // Map cells (9, 5), (10, 5), (9, 6), (10, 6); camera pixels (4..5, 4..5).
    let Estimate {
        mean: map,
        std_err: map_se,
    } = cells_mean(
        &run,
        0,
        Estimator::Point,
        &[5 * 20 + 9, 5 * 20 + 10, 6 * 20 + 9, 6 * 20 + 10],
    );
    let Estimate {
        mean: cam,
        std_err: cam_se,
    } = cells_mean(
        &run,
        1,
        Estimator::Point,
        &[4 * 10 + 4, 4 * 10 + 5, 5 * 10 + 4, 5 * 10 + 5],
    );
    eprintln!("map {map:.4e} ± {map_se:.1e}, camera {cam:.4e} ± {cam_se:.1e}");
    assert!(
        (map - cam).abs() <= 4.0 * map_se.hypot(cam_se) + 0.01 * map,
        "map {map} ± {map_se} vs camera {cam} ± {cam_se}"
    );
    assert!(cam > 20.0 * cam_se);
}

#[test]
fn a_lambertian_plate_under_a_collimated_beam_has_luminance_rho_e_over_pi() {
    // Surface estimator (eq. 2): no medium at all; a white plate (ρ = 0.8)
    // lit at normal incidence with irradiance E looks the same from every
    // direction: L = ρ E / π, from the normal and from 45°.
    let (rho, radius) = (0.8f64, 40.0f64);
    for view in ["[0, 0, 1]", "[0.7071068, 0, 0.7071068]"] {
        let json = format!(
            r#"{{
          "name": "plate", "ambient": "vacuum",
          "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 2] }}, "finish": {{ "type": "lambertian", "reflectance": {rho} }} }} ],
          "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "radius": {radius},
                         "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
          "observers": [ {{ "type": "luminance_map", "name": "top", "face": "plate.+z", "view": {view}, "cells": [10, 10], "radius_mm": 3, "forward_cone_deg": 0, "queries_per_cell": 8 }} ],
          "simulation": {{ "rays": 400000, "batches": 20, "seed": 9 }}
        }}"#
        );
        let run = run_json(&json, 0);
        let e_irr = 1.0 / (std::f64::consts::PI * radius * radius);
        let exact = rho * e_irr / std::f64::consts::PI;
        let Estimate {
            mean: m,
            std_err: se,
        } = cells_mean(&run, 0, Estimator::Point, &[44, 45, 54, 55]);
        eprintln!("view {view}: {m:.5e} ± {se:.1e} vs ρE/π = {exact:.5e}");
        assert!(
            (m - exact).abs() <= 4.0 * se + 1e-3 * exact,
            "view {view}: {m} ± {se} vs {exact}"
        );
        assert!(se < 0.02 * exact);
    }
}
