//! The column estimator (tally/scorers/column.rs): kernel-free face maps of
//! a box with a medium, against the point–beam estimator of an independent
//! run cell by cell (χ² per cell near 1) and on the map's mean, seen along
//! the normal and obliquely, over a Fresnel or a mirror back face; and the
//! devices it cannot see are refused by name.

mod common;

use common::*;
use lightguide::tally::{Estimator, Unit};

fn slab(estimator: &str, view: [f64; 3], bottom: &str, rays: u64) -> String {
    format!(
        r#"{{
      "name": "slab", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": 0.03, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m"{bottom} }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "view": [{}, {}, {}], "cells": [10, 6], "estimator": "{estimator}",
                       "forward_cone_deg": 0, "radius_mm": 2, "queries_per_cell": 16 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 3 }}
    }}"#,
        view[0], view[1], view[2]
    )
}

/// Column against point–beam (independent runs): χ² per cell and the maps' means.
fn agree(view: [f64; 3], bottom: &str, what: &str) {
    let col = run_json(&slab("column", view, bottom, 1_000_000), 0);
    let beam = run_json(&slab("beam", view, bottom, 400_000), 0);
    let get =
        |r: &Run, e: Estimator, c: usize| r.result.stats.get(r.result.layout.map(0, e, Unit::W, c));
    let cells = 60;
    let (mut chi2, mut sc, mut sb, mut vc, mut vb, mut rel) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for c in 0..cells {
        let (a, b) = (
            get(&col, Estimator::Column, c),
            get(&beam, Estimator::Beam, c),
        );
        chi2 += (a.mean - b.mean).powi(2) / (a.std_err.powi(2) + b.std_err.powi(2)) / cells as f64;
        sc += a.mean;
        sb += b.mean;
        vc += a.std_err.powi(2);
        vb += b.std_err.powi(2);
        rel += a.std_err / a.mean / cells as f64;
    }
    let tol = 4.0 * (vc + vb).sqrt();
    eprintln!(
        "{what}: χ² per cell {chi2:.2}; map sums column {sc:.5e}, beam {sb:.5e} ({:+.2} % ± {:.2} %); column's mean relative SE per cell {:.4}",
        100.0 * (sc / sb - 1.0),
        100.0 * (vc + vb).sqrt() / sb,
        rel
    );
    assert!(chi2 < 1.6, "{what}: χ² per cell {chi2}");
    assert!((sc - sb).abs() <= tol, "{what}: {sc} vs {sb} ± {tol}");
}

#[test]
fn the_column_estimator_agrees_with_point_beam_seen_along_the_normal() {
    agree([0.0, 0.0, 1.0], "", "normal view");
}

#[test]
fn the_column_estimator_agrees_with_point_beam_seen_obliquely_over_a_mirror() {
    // 40° off the normal in the x–z plane, toward the LED: chains that turn
    // at the ±x ends and the mirror back face.
    let (s, c) = (40f64.to_radians().sin(), 40f64.to_radians().cos());
    agree(
        [-s, 0.0, c],
        r#", "faces": { "-z": { "type": "mirror", "reflectance": 0.9 } }"#,
        "oblique view, mirror back",
    );
}

#[test]
fn the_column_estimator_is_refused_where_it_cannot_see() {
    let diffuse = slab(
        "column",
        [0.0, 0.0, 1.0],
        r#", "faces": { "-z": { "type": "lambertian", "reflectance": 0.9 } }"#,
        1000,
    );
    let dev = lightguide::device::Device::from_json(&diffuse, "d.json", std::path::Path::new("."))
        .unwrap();
    let e = lightguide::scene::Scene::build(&dev, "d.json").unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("observers[0].estimator") && msg.contains("diffuse"),
        "{msg}"
    );
    // A camera cannot ask for it.
    let map = &slab("column", [0.0, 0.0, 1.0], "", 1000);
    let at = map.find(r#"{ "type": "luminance_map""#).unwrap();
    let end = at + map[at..].find("} ]").unwrap() + 1;
    let cam = format!(
        "{}{}{}",
        &map[..at],
        r#"{ "type": "camera", "name": "top", "position": [0, 0, 100], "look_at": [0, 0, 0], "fov_deg": 30, "resolution": [8, 8], "estimator": "column" }"#,
        &map[end..]
    );
    let e = lightguide::device::Device::from_json(&cam, "c.json", std::path::Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("observers[0].estimator") && e.contains("face maps only"),
        "{e}"
    );
}
