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

/// A monochromatic scene is traced backward at its own wavelength: in a
/// dispersive guide (polycarbonate, n(450) ≈ 1.603 against n(555) ≈ 1.586)
/// viewed 60° off the normal, every query looks along the direction that
/// Snell's law gives at 450 nm (before, the backward geometry was that of
/// 555 nm whatever the source: 0.36° off here).
#[test]
fn a_monochromatic_scene_is_traced_backward_at_its_own_wavelength() {
    use lightguide::optics::fresnel::inner_view;
    let json = r#"{
      "name": "pc", "ambient": "vacuum",
      "media": { "m": { "sigma_s": 0.05, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
      "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [40, 40, 4] }, "material": "pc", "medium": "m" } ],
      "sources": [ { "type": "led", "name": "edge", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [40, 4],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 450 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "luminance_map", "name": "top", "face": "slab.+z", "view": [0.8660254037844386, 0, 0.5], "cells": [4, 4],
                       "estimator": "point", "queries_per_cell": 4 } ],
      "simulation": { "rays": 1000, "batches": 2, "seed": 5 }
    }"#;
    let device = lightguide::device::Device::from_json(json, "pc.json", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"));
    let scene =
        lightguide::scene::Scene::build(&device, "pc.json").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.lambda_ref, 450.0);
    let geoms = lightguide::plan::map_geometry(&device, &scene);
    let maps = lightguide::transport::backward::visibility_maps(&scene, &geoms, 5, 0, false);
    let n = |l: f64| scene.index_at(1, l);
    let view = glam::DVec3::new(0.8660254037844386, 0.0, 0.5);
    // wo, toward the observer: the inner direction that refracts into the view.
    let want = inner_view(view, glam::DVec3::Z, n(450.0), 1.0).unwrap();
    let at_555 = inner_view(view, glam::DVec3::Z, n(555.0), 1.0).unwrap();
    assert!(
        want.angle_between(at_555).to_degrees() > 0.3,
        "the index disperses"
    );
    // Reflections off the box's faces flip components of the direction, so
    // every leg of every chain runs along ±want in each axis.
    let queries = &maps[0].queries;
    assert!(queries.len() > 10, "{} queries", queries.len());
    for q in queries {
        assert!(
            (q.wo.abs() - want.abs()).length() < 1e-12,
            "query looks along {:?}, Snell at 450 nm gives {:?}",
            q.wo,
            want
        );
    }
}
