//! A medium whose concentration varies along an axis: unscattered
//! transmission equals exp(−σ ∫m dx) along and across the axis, and the
//! bidirectional estimators (whose backward pass samples the column ∫m dt)
//! agree with the forward-only estimate on a graded edge-lit slab.

mod common;

use common::*;
use lightguide::tally::Estimator;
use lightguide::tally::Unit;

#[test]
fn transmission_follows_the_column_of_the_profile() {
    // Pure absorber, σ_a = 0.1/mm, index-matched 10 mm slab along z; the
    // profile [0.5, 2, 1] over z ∈ [−5, 5] (thirds) and a pencil beam.
    for (axis, x, want_col) in [
        ("z", 0.0, 10.0 * (0.5 + 2.0 + 1.0) / 3.0),
        ("x", 0.0, 10.0 * 2.0),
        ("x", -4.0, 10.0 * 0.5),
    ] {
        let json = format!(
            r#"{{ "name": "graded", "ambient": "vacuum",
  "materials": {{ "n1": {{ "type": "constant", "n": 1.0 }} }},
  "media": {{ "m": {{ "sigma_s": 0.0, "sigma_a": 0.1, "phase": {{ "type": "isotropic" }},
                    "profile": {{ "axis": "{axis}", "from_mm": -5, "to_mm": 5, "values": [0.5, 2, 1] }} }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 10] }}, "material": "n1", "medium": "m" }} ],
  "sources": [ {{ "type": "beam", "name": "b", "position": [{x}, 0, -8], "direction": [0, 0, 1],
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
  "simulation": {{ "rays": 200000, "batches": 20, "seed": 2 }} }}"#
        );
        let run = run_json(&json, 0);
        let t = run.escaped("slab.+z");
        let want = (-0.1f64 * want_col).exp();
        assert!(
            (t.mean - want).abs() <= 4.0 * t.std_err + 1e-4,
            "{axis} at x = {x}: {t:?} vs {want}"
        );
        let (b, _) = run.balance();
        assert!(b.abs() < 1e-9);
    }
}

#[test]
fn estimators_agree_on_a_graded_guide() {
    let json = r#"{
      "name": "graded-edge-lit", "ambient": "vacuum",
      "materials": { "n149": { "type": "constant", "n": 1.49 } },
      "media": { "m": { "sigma_s": 0.03, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 },
                        "profile": { "axis": "x", "from_mm": -50, "to_mm": 50, "values": [0.3, 1, 3, 6] } } },
      "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "n149", "medium": "m" } ],
      "sources": [ { "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [4, 2], "estimator": "both", "forward_cone_deg": 15, "queries_per_cell": 16 } ],
      "simulation": { "rays": 300000, "batches": 20, "seed": 12 }
    }"#;
    let run = run_json(json, 0);
    let est = assert_estimators_agree(&run, 8, "graded guide");
    for (c, [_, b, _]) in est.iter().enumerate() {
        assert!(b.mean > 5.0 * b.std_err, "cell {c} has signal: {b:?}");
    }
    let (l, s) = (&run.result.layout, &run.result.stats);
    // The graded guide is brighter far from the LED than a uniform one would be:
    // the last column of cells (m = 6) outshines the first (m = 0.3).
    let row = |i: usize| {
        s.get(l.map(0, Estimator::Beam, Unit::W, i)).mean
            + s.get(l.map(0, Estimator::Beam, Unit::W, 4 + i)).mean
    };
    assert!(row(3) > row(0), "{} vs {}", row(3), row(0));
}
