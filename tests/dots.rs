//! Printed dots (a face finish whose coverage varies over the face): full
//! coverage is a Lambertian face, a pencil beam meets a dot with the local
//! (bilinear) coverage, and the bidirectional surface estimator sees the
//! dots' radiance c·ρE/π.

mod common;

use common::*;
use lightguide::tally::Estimator;
use lightguide::tally::Unit;

fn plate(finish: &str, beam_x: f64, radius: f64, observers: &str) -> String {
    // 10 × 10 × 2 mm slab of n = 1 (no Fresnel reflection): a beam from
    // below meets the dotted −z face once; what a dot reflects leaves downward.
    format!(
        r#"{{ "name": "dots", "ambient": "vacuum",
  "materials": {{ "n1": {{ "type": "constant", "n": 1.0 }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 2] }}, "material": "n1",
               "faces": {{ "-z": {finish} }} }} ],
  "sources": [ {{ "type": "beam", "name": "b", "position": [{beam_x}, 0, -5], "direction": [0, 0, 1], "radius": {radius},
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {observers} ],
  "simulation": {{ "rays": 200000, "batches": 20, "seed": 9 }} }}"#
    )
}

#[test]
fn a_pencil_beam_meets_dots_with_the_local_coverage() {
    // Coverage along u (x from −5): cells centred at −2.5 and 2.5 mm.
    let finish = r#"{ "type": "dots", "reflectance": 0.8, "coverage": { "axis": "u", "values": [0.2, 0.8] } }"#;
    for (x, c) in [(0.0, 0.5), (-2.5, 0.2), (-4.5, 0.2), (1.25, 0.65)] {
        let run = run_json(&plate(finish, x, 0.0, ""), 0);
        let absorbed = run
            .result
            .stats
            .get(run.result.layout.absorbed_surface(Unit::W, 0));
        let down = run.escaped("slab.-z");
        let up = run.escaped("slab.+z");
        for (name, got, want) in [
            ("absorbed", absorbed, c * 0.2),
            ("diffuse down", down, c * 0.8),
            ("through", up, 1.0 - c),
        ] {
            // Binomial: SE = √(p(1−p)/N) ≈ 1e-3; the estimate's own SE is the measure.
            assert!(
                (got.mean - want).abs() <= 4.0 * got.std_err + 1e-9,
                "x {x}: {name} {got:?} vs {want}"
            );
        }
        let (b, _) = run.balance();
        assert!(b.abs() < 1e-9);
    }
}

#[test]
fn full_coverage_is_a_lambertian_face() {
    let obs = r#"{ "type": "luminance_map", "name": "bottom", "face": "slab.-z", "cells": [2, 2], "queries_per_cell": 8, "forward_cone_deg": 20 }"#;
    let a = run_json(
        &plate(
            r#"{ "type": "dots", "reflectance": 0.7, "coverage": 1 }"#,
            0.0,
            20.0,
            obs,
        ),
        0,
    );
    let b = run_json(
        &plate(
            r#"{ "type": "lambertian", "reflectance": 0.7 }"#,
            0.0,
            20.0,
            obs,
        ),
        0,
    );
    for face in ["slab.-z", "slab.+z"] {
        let (x, y) = (a.escaped(face), b.escaped(face));
        assert!(
            (x.mean - y.mean).abs() <= 4.0 * (x.std_err.powi(2) + y.std_err.powi(2)).sqrt() + 1e-12,
            "{face}: {x:?} vs {y:?}"
        );
    }
}

#[test]
fn the_surface_estimator_sees_the_dots_radiance() {
    // A wide beam (r = 20 mm ≫ the face) lights the face uniformly,
    // E = Φ/(π r²); half-covered with ρ = 0.8 dots, the face seen from below
    // has L = c ρ E / π (the bare part transmits, n = 1).
    let (c, rho, r) = (0.5, 0.8, 20.0);
    let obs = r#"{ "type": "luminance_map", "name": "bottom", "face": "slab.-z", "cells": [2, 2], "queries_per_cell": 16, "forward_cone_deg": 20 }"#;
    let finish = format!(r#"{{ "type": "dots", "reflectance": {rho}, "coverage": {c} }}"#);
    let run = run_json(&plate(&finish, 0.0, r, obs), 0);
    let pi = std::f64::consts::PI;
    let want = c * rho / (pi * r * r) / pi; // W/(mm² sr)
    let l = &run.result.layout;
    for cell in 0..4 {
        for (name, e) in [
            ("surface estimator", Estimator::Point),
            ("forward-only", Estimator::Forward),
        ] {
            let x = run.result.stats.get(l.map(0, e, Unit::W, cell));
            assert!(
                (x.mean - want).abs() <= 4.0 * x.std_err + 0.01 * want,
                "cell {cell} {name}: {x:?} vs {want}"
            );
        }
    }
}

#[test]
fn dots_are_refused_where_they_cannot_go() {
    for (finish_at, why) in [
        (
            r#""finish": { "type": "dots", "reflectance": 0.8, "coverage": 0.5 }"#,
            "faces",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": 1.5 } }"#,
            "coverage must lie in 0..1",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": { "cells": [2, 2], "values": [0.1] } } }"#,
            "1 values for 2×2 cells",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": { "axis": "w", "values": [0.1] } } }"#,
            "axis",
        ),
    ] {
        let json = format!(
            r#"{{ "name": "d", "bodies": [ {{ "name": "s", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [1, 1, 1] }}, "material": "pmma", {finish_at} }} ],
               "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, -5], "direction": [0, 0, 1], "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ] }}"#
        );
        let e = lightguide::device::Device::from_json(&json, "d.json", std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains(why), "{e}");
    }
}

/// `lightguide dots`: the printable layout of a face's coverage table — as
/// many circles in the SVG as rows in the CSV, their area over the face the
/// coverage the table asks for (a whole square grid samples a uniform
/// table exactly), and a wrong face refused with nothing written.
#[test]
fn dot_layout_prints_the_coverage_the_table_asks_for() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(
        &dev,
        r#"{ "name": "dotted", "ambient": "air",
  "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [40, 20, 2] }, "material": "pmma",
      "faces": { "-z": { "type": "dots", "reflectance": 0.9, "coverage": 0.25 } } } ],
  "sources": [ { "type": "led", "name": "led", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [2, 1],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "far_field", "name": "ff" } ] }"#,
    )
    .unwrap();
    let out = t.path().join("out");
    let run = |face: &str, grid: &str| {
        lg(&[
            "dots",
            dev.to_str().unwrap(),
            "--face",
            face,
            "--pitch-mm",
            "0.5",
            "--grid",
            grid,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let o = run("guide.+z", "square");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("guide.+z") && e.contains("guide.-z"), "{e}");
    assert!(!out.exists(), "nothing written on a refusal");
    for grid in ["square", "hex"] {
        let o = run("guide.-z", grid);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows = read_csv(&out.join("dots.csv"));
        let svg = std::fs::read_to_string(out.join("dots.svg")).unwrap();
        assert_eq!(svg.matches("<circle").count(), rows.len(), "{grid}");
        assert!(svg.contains(r#"width="40mm" height="20mm""#), "true scale");
        let area: f64 = rows
            .iter()
            .map(|r| {
                let d: f64 = r["diameter_mm"].parse().unwrap();
                std::f64::consts::PI * d * d / 4.0
            })
            .sum();
        let printed = area / 800.0;
        if grid == "square" {
            assert_eq!(rows.len(), 80 * 40);
            assert!((printed - 0.25).abs() < 1e-5, "{printed}");
        } else {
            // The hexagonal rows fill floor(20 / h)·h of the height.
            let h = 0.5 * 3f64.sqrt() / 2.0;
            let filled = (20.0 / h).floor() * h / 20.0;
            assert!(
                (printed - 0.25 * filled).abs() < 0.25 * 0.5 / 40.0,
                "{printed}"
            );
        }
        for r in &rows {
            assert!(r["z_mm"].parse::<f64>().unwrap() == -1.0, "on the -z face");
        }
    }
}
