//! The ray estimator (tally/ray_queries.rs, docs/method.md eq. 3b): the
//! observer's rays as queries, photons within R of them, the disc about
//! each photon cut to its box. Against the kernel-free column estimator of
//! an independent run, cell by cell, on the slab where point–point's sphere
//! reads low (σ_s 0.3/mm, R = 2.5 mm fixed: σ_t R 0.75, the sphere cut by
//! both faces of the 4 mm slab); seen along the normal, obliquely over a
//! mirror, and through a graded concentration; and refused by name where
//! its kernel does not hold.

mod common;

use common::*;
use lightguide::tally::{Estimator, Unit};

fn slab(estimator: &str, view: [f64; 3], extra: &str, rays: u64, seed: u64) -> String {
    format!(
        r#"{{
      "name": "slab", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": 0.3, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }}{extra} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "view": [{}, {}, {}], "cells": [10, 6], "estimator": "{estimator}",
                       "forward_cone_deg": 0, "radius_mm": 2.5, "progressive_alpha": 1, "queries_per_cell": 16 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": {seed} }}
    }}"#,
        view[0], view[1], view[2]
    )
}

struct Compared {
    chi2: f64,
    /// Map sums a/b − 1 and its SE.
    rel: f64,
    rel_se: f64,
}

fn compare(a: &Run, ea: Estimator, b: &Run, eb: Estimator) -> Compared {
    let get =
        |r: &Run, e: Estimator, c: usize| r.result.stats.get(r.result.layout.map(0, e, Unit::W, c));
    let cells = 60;
    let (mut chi2, mut sa, mut sb, mut va, mut vb) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for c in 0..cells {
        let (x, y) = (get(a, ea, c), get(b, eb, c));
        chi2 += (x.mean - y.mean).powi(2) / (x.std_err.powi(2) + y.std_err.powi(2)) / cells as f64;
        sa += x.mean;
        sb += y.mean;
        va += x.std_err.powi(2);
        vb += y.std_err.powi(2);
    }
    Compared {
        chi2,
        rel: sa / sb - 1.0,
        rel_se: (va / (sa * sa) + vb / (sb * sb)).sqrt() * sa / sb,
    }
}

fn check(view: [f64; 3], extra: &str, what: &str) -> Compared {
    let col = run_json(&slab("column", view, extra, 3_000_000, 11), 0);
    let ray = run_json(&slab("ray", view, extra, 3_000_000, 12), 0);
    let c = compare(&ray, Estimator::Ray, &col, Estimator::Column);
    eprintln!(
        "{what}: ray against column: χ² per cell {:.2}, map {:+.2} % ± {:.2} %",
        c.chi2,
        100.0 * c.rel,
        100.0 * c.rel_se
    );
    // 20 batches: E[χ²] ≈ (19/17) for the estimated SEs; the floor 0.3 %
    // stands for the transverse smoothing (R²/8 ∇²⊥ beside the lit edge).
    assert!(c.chi2 < 1.5, "{what}: χ² per cell {}", c.chi2);
    assert!(
        c.rel.abs() <= 4.0 * c.rel_se + 0.003,
        "{what}: {:+.4} ± {:.4}",
        c.rel,
        c.rel_se
    );
    c
}

#[test]
fn the_ray_estimator_agrees_with_column_where_point_point_reads_low() {
    let c = check([0.0, 0.0, 1.0], "", "normal view");
    // Point–point with the same sphere on the same photons' statistics:
    // biased low by more than its error bar (about −2 % at R 2.5 mm).
    let col = run_json(&slab("column", [0.0, 0.0, 1.0], "", 3_000_000, 11), 0);
    let point = run_json(&slab("point", [0.0, 0.0, 1.0], "", 3_000_000, 12), 0);
    let p = compare(&point, Estimator::Point, &col, Estimator::Column);
    eprintln!(
        "normal view: point against column: χ² per cell {:.2}, map {:+.2} % ± {:.2} %",
        p.chi2,
        100.0 * p.rel,
        100.0 * p.rel_se
    );
    assert!(
        p.rel < -4.0 * p.rel_se,
        "point {:+.4} ± {:.4}",
        p.rel,
        p.rel_se
    );
    assert!(c.rel.abs() < p.rel.abs());
}

#[test]
fn the_ray_estimator_agrees_with_column_seen_obliquely() {
    let (s, c) = (40f64.to_radians().sin(), 40f64.to_radians().cos());
    check([-s, 0.0, c], "", "40° toward the LED");
}

#[test]
fn the_ray_estimator_follows_a_graded_concentration() {
    check(
        [0.0, 0.0, 1.0],
        r#", "profile": { "axis": "x", "from_mm": -50, "to_mm": 50, "values": [0.5, 1.0, 2.0, 3.0] }"#,
        "graded along x",
    );
}

#[test]
fn the_ray_estimator_is_refused_where_its_kernel_does_not_hold() {
    let mut d: serde_json::Value =
        serde_json::from_str(&slab("ray", [0.0, 0.0, 1.0], "", 1000, 1)).unwrap();
    d["bodies"].as_array_mut().unwrap().push(serde_json::json!({
        "name": "plate", "shape": { "type": "box", "center": [0, 0, 0], "size": [30, 60, 0.1] },
        "material": "n149"
    }));
    let dev =
        lightguide::device::Device::from_json(&d.to_string(), "d.json", std::path::Path::new("."))
            .unwrap();
    let err = match lightguide::scene::Scene::build(&dev, "d.json") {
        Ok(_) => panic!("a slab holding a plate was accepted for \"ray\""),
        Err(e) => e.to_string(),
    };
    assert!(
        err.contains("observers[0].estimator") && err.contains("\"ray\"") && err.contains("plate"),
        "{err}"
    );
}

/// Printed dots under the guide: their light comes through the surface
/// queries, which score into the ray estimator's map as into the others'.
#[test]
fn the_ray_estimator_sees_printed_dots_as_point_point_does() {
    let dev = |estimator: &str, seed: u64| {
        format!(
            r#"{{ "name": "dots", "ambient": "air",
  "media": {{ "m": {{ "sigma_s": 0.01, "sigma_a": 0.0005, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
  "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [80, 20, 3] }}, "material": "pmma", "medium": "m",
                "faces": {{ "+x": {{ "type": "mirror", "reflectance": 0.95 }}, "-z": {{ "type": "dots", "reflectance": 0.9, "coverage": 0.05 }} }} }} ],
  "sources": [ {{ "type": "led", "name": "e", "position": [-40.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [20, 3],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [8, 2], "queries_per_cell": 8,
                    "estimator": "{estimator}", "forward_cone_deg": 0 }} ],
  "simulation": {{ "rays": 1200000, "batches": 40, "seed": {seed} }} }}"#
        )
    };
    let ray = run_json(&dev("ray", 5), 0);
    let point = run_json(&dev("point", 6), 0);
    let get =
        |r: &Run, e: Estimator, c: usize| r.result.stats.get(r.result.layout.map(0, e, Unit::W, c));
    let (mut chi2, mut sr, mut sp, mut v) = (0.0, 0.0, 0.0, 0.0);
    for c in 0..16 {
        let (a, b) = (
            get(&ray, Estimator::Ray, c),
            get(&point, Estimator::Point, c),
        );
        chi2 += (a.mean - b.mean).powi(2) / (a.std_err.powi(2) + b.std_err.powi(2)) / 16.0;
        sr += a.mean;
        sp += b.mean;
        v += a.std_err.powi(2) + b.std_err.powi(2);
    }
    eprintln!(
        "dots: ray against point χ² per cell {chi2:.2}, map {:+.2} % ± {:.2} %",
        100.0 * (sr / sp - 1.0),
        100.0 * v.sqrt() / sp
    );
    // 16 cells whose batch means are skewed by the dots' rare bright
    // arrivals: the χ² of estimated SEs spreads widely (1.46 in a 6e6-ray
    // run); the map's sum is the sharp check (a missing surface term read
    // it 3.2× low).
    assert!(chi2 < 2.5, "χ² per cell {chi2}");
    assert!(
        (sr - sp).abs() <= 4.0 * v.sqrt() + 0.01 * sp,
        "{sr} vs {sp}"
    );
}
