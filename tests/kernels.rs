//! The volume kernels' support (docs/method.md §3, src/transport/kernel.rs):
//! a query divides by the measure of exactly the set its scorers count
//! photons in, sphere ∩ its region, also where a child body or another
//! boundary cuts the sphere; and a thin child plate of the slab's own glass
//! and medium, which changes nothing physically, changes the map by nothing.

mod common;

use common::*;
use glam::DVec3;
use lightguide::device::Device;
use lightguide::scene::Scene;
use lightguide::tally::Estimator;
use lightguide::tally::map::Radii;
use lightguide::transport::kernel::query_volumes;

/// The edge-lit slab 60 × 60 × 10 mm, with (`plate`) a child plate 30 × 60 ×
/// 0.1 mm at mid-depth over x ∈ [0, 30]: its own region, of the slab's glass
/// and medium (so invisible to the light), or without it.
fn plate_slab(radius: f64, rays: u64, plate: bool) -> String {
    let plate = if plate {
        r#",
        { "name": "plate", "shape": { "type": "box", "center": [15, 0, 0], "size": [30, 60, 0.1] }, "material": "n149", "medium": "m" }"#
    } else {
        ""
    };
    format!(
        r#"{{
      "name": "plate", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": 0.02, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [
        {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [60, 60, 10] }}, "material": "n149", "medium": "m" }}{plate}
      ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 10],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [6, 3], "radius_mm": {radius}, "progressive_alpha": 1,
                       "estimator": "both", "forward_cone_deg": 0, "queries_per_cell": 16 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 5 }}
    }}"#
    )
}

#[test]
fn a_query_divides_by_the_measure_of_the_set_it_scores() {
    let device = Device::from_json(
        &plate_slab(3.0, 1000, true),
        "plate.json",
        std::path::Path::new("."),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let scene = Scene::build(&device, "plate.json").unwrap_or_else(|e| panic!("{e}"));
    let r = 3.0;
    let radii = Radii {
        volume: r,
        area: 0.6 * r,
    };
    let mut rng = lightguide::sampling::Rng::stream(9, 0, 0);
    // Queries of the slab's region just above and below the plate, by its
    // edge, and in a corner of the slab beside it.
    for pos in [
        DVec3::new(15.0, 0.0, 0.3),
        DVec3::new(15.0, 0.0, -1.5),
        DVec3::new(0.5, 10.0, 0.8),
        DVec3::new(29.0, 29.0, 4.0),
    ] {
        let region = scene.region_of_point(pos);
        let got = query_volumes(&scene, region, pos, radii);
        // Monte Carlo: the share of a cube's points inside the sphere and
        // in the query's region (what the scorers count).
        for (k, rr) in [radii.volume, radii.area].into_iter().enumerate() {
            let n = 200_000;
            let mut hits = 0usize;
            for _ in 0..n {
                let x = pos
                    + rr * DVec3::new(
                        2.0 * rng.uniform() - 1.0,
                        2.0 * rng.uniform() - 1.0,
                        2.0 * rng.uniform() - 1.0,
                    );
                if (x - pos).length_squared() < rr * rr && scene.region_of_point(x) == region {
                    hits += 1;
                }
            }
            let p = hits as f64 / n as f64;
            let cube = 8.0 * rr.powi(3);
            let (mc, se) = (cube * p, cube * (p * (1.0 - p) / n as f64).sqrt());
            eprintln!(
                "at {pos}, R {rr}: kernel {:.4} mm³, Monte Carlo {mc:.4} ± {se:.4}",
                got[k]
            );
            // The rule's own error (512 directions): ≤ 0.4 % at a wall.
            assert!(
                (got[k] - mc).abs() <= 4.0 * se + 0.005 * mc,
                "at {pos}, R {rr}: kernel {} vs {mc} ± {se}",
                got[k]
            );
        }
    }
}

#[test]
fn a_thin_child_plate_of_the_slabs_own_medium_changes_the_map_by_nothing() {
    // The issue's case (R = 2 mm, fixed): query spheres of the slab cut by
    // the plate divided by the part visible from their centre but scored
    // the photons behind the plate too, reading the cells over the plate
    // +8 to +11 % high against the forward-only estimate.
    let with = run_json(&plate_slab(2.0, 600_000, true), 0);
    let without = run_json(&plate_slab(2.0, 600_000, false), 0);
    // Cells over the plate (x ∈ [0, 30]: columns 3–5) and beside it (0–2).
    let over: Vec<usize> = (0..3)
        .flat_map(|j| (3..6).map(move |i| j * 6 + i))
        .collect();
    let beside: Vec<usize> = (0..3)
        .flat_map(|j| (0..3).map(move |i| j * 6 + i))
        .collect();
    for (name, set) in [("over the plate", &over), ("beside it", &beside)] {
        for est in [Estimator::Point, Estimator::Beam] {
            let (a, b) = (
                cells_mean(&with, 0, est, set),
                cells_mean(&without, 0, est, set),
            );
            let tol = 4.0 * (a.std_err.powi(2) + b.std_err.powi(2)).sqrt();
            eprintln!(
                "{name}, {}: with the plate {:.4e} ± {:.1e}, without {:.4e} ± {:.1e} ({:+.2} %)",
                est.name(),
                a.mean,
                a.std_err,
                b.mean,
                b.std_err,
                100.0 * (a.mean / b.mean - 1.0)
            );
            assert!(b.std_err < 0.01 * b.mean, "the test must be sharp: {b:?}");
            assert!(
                (a.mean - b.mean).abs() <= tol,
                "{name}, {}: with the plate {a:?}, without {b:?}",
                est.name()
            );
        }
    }
}
