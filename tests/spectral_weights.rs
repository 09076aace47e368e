//! A query's weight is exact at each photon's own wavelength (docs/method.md
//! §3): the media along the backward path are evaluated at λ, not
//! interpolated between wavelength nodes. At 555 nm, midway between the nodes
//! 530 and 580 nm, a filter whose absorption is tabulated 0 → 0.4 /mm over
//! 530…580 nm is the same device as one with σ_a = 0.2 /mm throughout; the
//! maps must agree to rounding. (Interpolating the path weight between the
//! nodes read the tabulated filter 1.55 × too bright.)

mod common;

use common::*;
use lightguide::tally::{Estimator, Unit};

fn filtered_slab(sigma_a: &str, wavelength_nm: f64) -> String {
    format!(
        r#"{{
      "name": "filter", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{
        "m": {{ "sigma_s": 0.03, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }},
        "f": {{ "sigma_s": 1e-6, "sigma_a": {sigma_a}, "phase": {{ "type": "isotropic" }} }}
      }},
      "bodies": [
        {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }},
        {{ "name": "filter", "shape": {{ "type": "box", "center": [0, 0, 4.5], "size": [100, 60, 5] }}, "material": "n149", "medium": "f" }}
      ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": {wavelength_nm} }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "filter.+z", "cells": [4, 2], "estimator": "both", "forward_cone_deg": 15, "queries_per_cell": 8 }} ],
      "simulation": {{ "rays": 100000, "batches": 10, "seed": 5 }}
    }}"#
    )
}

#[test]
fn a_filter_tabulated_between_the_nodes_reads_its_value_at_the_photons_wavelength() {
    let tabulated = run_json(
        &filtered_slab(r#"{ "lambda_nm": [530, 580], "per_mm": [0, 0.4] }"#, 555.0),
        2,
    );
    let constant = run_json(&filtered_slab("0.2", 555.0), 2);
    let l = &tabulated.result.layout;
    for est in [Estimator::Point, Estimator::Beam] {
        for c in 0..8 {
            let a = tabulated.result.stats.get(l.map(0, est, Unit::W, c));
            let b = constant.result.stats.get(l.map(0, est, Unit::W, c));
            // There is light to compare (the filter passes e^(−1) at normal incidence).
            assert!(b.mean > 5.0 * b.std_err, "{est:?} cell {c}: {b:?}");
            assert!(
                ((a.mean - b.mean) / b.mean).abs() < 1e-9,
                "{est:?} cell {c}: tabulated {a:?}, constant {b:?} (ratio {})",
                a.mean / b.mean
            );
        }
    }
}

/// A medium clear at 555 nm (where the backward pass draws its forced
/// collisions) but scattering at the photon's 600 nm still gets its queries:
/// point and beam agree with the forward-only estimate. (Before, no query was
/// made where σ_t(555 nm) = 0, so both read zero.)
#[test]
fn a_medium_clear_at_555_nm_is_still_seen_at_other_wavelengths() {
    let json = r#"{
      "name": "clear-at-555", "ambient": "vacuum",
      "materials": { "n149": { "type": "constant", "n": 1.49 } },
      "media": { "m": { "sigma_s": { "lambda_nm": [500, 555, 610], "per_mm": [0.05, 0, 0.05] }, "sigma_a": 0,
                        "phase": { "type": "hg", "g": 0.7 } } },
      "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "n149", "medium": "m" } ],
      "sources": [ { "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 600 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [4, 2], "estimator": "both", "forward_cone_deg": 15, "queries_per_cell": 16 } ],
      "simulation": { "rays": 300000, "batches": 20, "seed": 21 }
    }"#;
    let run = run_json(json, 2);
    let est = assert_estimators_agree(&run, 8, "σ_t(555 nm) = 0");
    for (c, [p, _, _]) in est.iter().enumerate() {
        if c % 4 == 0 {
            assert!(p.mean > 10.0 * p.std_err, "cell {c} has signal: {p:?}");
        }
    }
}
