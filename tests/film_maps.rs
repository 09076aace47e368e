//! Luminance maps through a film stack (transport/films.rs walked backward,
//! transport/backward_films.rs): the bidirectional estimators (point–point,
//! point–beam, ray), whose paths cross the stack from the viewer, against
//! the forward-only estimate, whose photons cross it from the guide, cell by
//! cell on the same map — two independent walks of the same stack. The
//! forward estimate averages a cone about the view; the cones are kept
//! where the stack's output is smooth in angle (a diffuser film beneath),
//! 4° where it is not (a polarizer straight over a Rayleigh guide, whose
//! light is polarized by an amount that turns with angle).
//!
//! Cases: an absorbing polarizer over a polarization-keeping guide at 0°
//! and at 90° (the two differ twofold: a backward path that lost the
//! observer's Mueller row would read their mean for both), whose sum is the
//! polarizer's T_pass times the bare guide's map (Malus, summed over two
//! crossed axes); a diffuser film, a DBEF and a rear polarizer (paths
//! reflected by the DBEF, scattered in the diffuser, sent back through the
//! face); the same with a prism film.

mod common;

use common::*;
use lightguide::tally::{Estimate, Estimator, Unit};

const POL_0: &str = r#"{ "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": 0.9 }"#;
const POL_90: &str = r#"{ "type": "absorbing_polarizer", "axis_deg": 90, "t_pass": 0.9 }"#;
const DIFFUSER: &str = r#"{ "type": "diffuser", "thickness_mm": 0.2, "sigma_s": 20, "sigma_a": 0.02, "g": 0, "material": "pc" }"#;
const DBEF: &str =
    r#"{ "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.92, "r_block": 0.96 }"#;
const PRISM: &str =
    r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 90, "material": "pc" }"#;

/// A 40 × 30 × 3 mm guide (n 1.49, σ_s 0.05 /mm of `phase`) lit from its −x
/// edge, a mirror under it, `films` (JSON list, or none) over its top; two
/// maps of the top (4 × 3 cells): point + beam + forward, and ray + forward.
fn guide(phase: &str, films: Option<&str>, cone_deg: f64, rays: u64) -> String {
    let films = films.map_or(String::new(), |f| {
        format!(r#", "films": {{ "+z": [{f}] }}"#)
    });
    let map = |name: &str, est: &str| {
        format!(
            r#"{{ "type": "luminance_map", "name": "{name}", "face": "guide.+z", "cells": [4, 3], "estimator": "{est}", "forward_cone_deg": {cone_deg}, "queries_per_cell": 16 }}"#
        )
    };
    format!(
        r#"{{ "name": "film-map", "ambient": "air",
  "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
  "media": {{ "m": {{ "sigma_s": 0.05, "sigma_a": 0.001, "phase": {phase} }} }},
  "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [40, 30, 3] }}, "material": "n149", "medium": "m",
      "faces": {{ "-z": {{ "type": "mirror", "reflectance": 0.95 }} }} {films} }} ],
  "sources": [ {{ "type": "led", "name": "edge", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [30, 3],
      "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {pb}, {ray} ],
  "simulation": {{ "rays": {rays}, "batches": 20, "seed": 7 }} }}"#,
        pb = map("pb", "both"),
        ray = map("ray", "ray"),
    )
}

const CELLS: usize = 12;

fn cell(run: &Run, m: usize, e: Estimator, c: usize) -> Estimate {
    run.result
        .stats
        .get(run.result.layout.map(m, e, Unit::W, c))
}

fn map_mean(run: &Run, m: usize, e: Estimator) -> Estimate {
    cells_mean(run, m, e, &(0..CELLS).collect::<Vec<_>>())
}

/// Point, beam and ray against the forward-only estimate, cell by cell
/// (within 4 joint SE) and over the map (χ² per cell below 2.5, the map
/// means within 4 joint SE); returns the ray map's mean.
fn backward_agrees_with_forward(run: &Run, what: &str) -> Estimate {
    let mut means = Vec::new();
    for (m, e) in [
        (0, Estimator::Point),
        (0, Estimator::Beam),
        (1, Estimator::Ray),
    ] {
        let mut chi2 = 0.0;
        for c in 0..CELLS {
            let (b, f) = (cell(run, m, e, c), cell(run, m, Estimator::Forward, c));
            let var = b.std_err.powi(2) + f.std_err.powi(2);
            assert!(
                (b.mean - f.mean).abs() <= 4.0 * var.sqrt(),
                "{what}, {e:?} cell {c}: {b:?} vs forward {f:?}"
            );
            chi2 += (b.mean - f.mean).powi(2) / var;
        }
        let (b, f) = (map_mean(run, m, e), map_mean(run, m, Estimator::Forward));
        eprintln!(
            "{what}: {e:?} map mean {:.4e} ± {:.2e}, forward {:.4e} ± {:.2e}, χ²/cell {:.2}",
            b.mean,
            b.std_err,
            f.mean,
            f.std_err,
            chi2 / CELLS as f64
        );
        assert!(chi2 / (CELLS as f64) < 2.5, "{what}, {e:?}: χ²/cell {chi2}");
        assert!(
            (b.mean - f.mean).abs() <= 4.0 * (b.std_err.powi(2) + f.std_err.powi(2)).sqrt(),
            "{what}, {e:?} map mean: {b:?} vs forward {f:?}"
        );
        // The map carries signal (the comparison is not vacuous).
        assert!(b.mean > 20.0 * b.std_err, "{what}, {e:?}: {b:?}");
        means.push(b);
    }
    means[2]
}

#[test]
fn a_polarizer_over_a_polarization_keeping_guide_is_read_alike_both_ways() {
    let rays = env_u64("FILM_MAP_RAYS", 1_200_000);
    let rayleigh = r#"{ "type": "rayleigh" }"#;
    let at_0 = run_json(&guide(rayleigh, Some(POL_0), 4.0, rays), 0);
    let l_0 = backward_agrees_with_forward(&at_0, "polarizer at 0°");
    let at_90 = run_json(&guide(rayleigh, Some(POL_90), 4.0, rays), 0);
    let l_90 = backward_agrees_with_forward(&at_90, "polarizer at 90°");
    // The guide's light is polarized across its axis: the two differ.
    let (f_0, f_90) = (
        map_mean(&at_0, 1, Estimator::Forward),
        map_mean(&at_90, 1, Estimator::Forward),
    );
    assert!(
        f_90.mean - f_0.mean > 6.0 * (f_0.std_err.powi(2) + f_90.std_err.powi(2)).sqrt(),
        "forward: {f_0:?} at 0°, {f_90:?} at 90°"
    );
    // Malus over two crossed axes: L_0 + L_90 = T_pass L_bare, L_bare
    // from the ray estimator on the bare guide (its own run).
    let bare = run_json(&guide(rayleigh, None, 4.0, rays / 2), 0);
    let l_bare = map_mean(&bare, 1, Estimator::Ray);
    let sum = l_0.mean + l_90.mean;
    let se = (l_0.std_err.powi(2) + l_90.std_err.powi(2) + (0.9 * l_bare.std_err).powi(2)).sqrt();
    eprintln!(
        "L_0 + L_90 = {sum:.4e} against 0.9 × bare {:.4e} (± {se:.2e})",
        0.9 * l_bare.mean
    );
    assert!((sum - 0.9 * l_bare.mean).abs() <= 4.0 * se);
}

#[test]
fn a_recycling_stack_is_read_alike_both_ways() {
    let rays = env_u64("FILM_MAP_RAYS", 1_200_000) / 8;
    let hg = r#"{ "type": "hg", "g": 0.5 }"#;
    for (what, films) in [
        (
            "diffuser, DBEF, polarizer",
            format!("{DIFFUSER}, {DBEF}, {POL_0}"),
        ),
        (
            "diffuser, prism film, DBEF, polarizer",
            format!("{DIFFUSER}, {PRISM}, {DBEF}, {POL_0}"),
        ),
    ] {
        let run = run_json(&guide(hg, Some(&films), 8.0, rays), 0);
        backward_agrees_with_forward(&run, what);
    }
}

#[test]
fn observers_through_tabulated_polarizers_and_column_maps_under_films_are_refused() {
    let hg = r#"{ "type": "hg", "g": 0.5 }"#;
    let tabulated = r#"{ "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": { "lambda_nm": [400, 700], "values": [0.8, 0.9] } }"#;
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // The device run through the binary: it must fail, naming `what`, and
    // write nothing.
    let refused = |name: &str, json: String, what: &[&str]| {
        let dev = dir.join(name);
        std::fs::write(&dev, json).unwrap();
        let out_dir = dir.join(format!("{name}-out"));
        let out = lg(&[
            "simulate",
            dev.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{name}");
        assert!(what.iter().all(|w| err.contains(w)), "{name}: {err}");
        assert!(!out_dir.join("summary.json").exists());
    };
    refused(
        "tabulated.json",
        guide(hg, Some(tabulated), 8.0, 1000),
        &["observers[0]", "tabulated"],
    );
    refused(
        "column.json",
        guide(hg, Some(POL_0), 8.0, 1000)
            .replace(r#""estimator": "both""#, r#""estimator": "column""#),
        &["observers[0]", "film stack"],
    );
}
