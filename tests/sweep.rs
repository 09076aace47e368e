//! `lightguide sweep`: a grid over JSON paths gives one row per point whose
//! outputs follow the physics (more scattering, more light out of the top
//! face of an edge-lit slab), and a bad path names what exists.

mod common;

use common::lg;

#[test]
fn sweep_grid_rows_follow_the_physics() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(
        &dev,
        r#"{ "name": "sw", "ambient": "air",
  "media": { "m": { "sigma_s": 0.01, "sigma_a": 0.0005, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [60, 40, 3] }, "material": "pmma", "medium": "m" } ],
  "sources": [ { "type": "led", "name": "e", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [40, 3],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [6, 4], "queries_per_cell": 2 } ],
  "emitting_face": "slab.+z",
  "simulation": { "rays": 40000, "batches": 10, "seed": 3 } }"#,
    )
    .unwrap();
    let out = t.path().join("out");
    let o = lg(&[
        "sweep",
        dev.to_str().unwrap(),
        "--set",
        "media.m.sigma_s=0.005..0.08:log:3",
        "--set",
        "bodies[0].shape.size.2=2,4",
        "--out",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "{csv}");
    let head: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(
        &head[..4],
        [
            "media.m.sigma_s",
            "bodies.0.shape.size.2",
            "efficiency",
            "efficiency_std_err"
        ]
    );
    assert!(head.contains(&"top_vesa_13_point"));
    let row = |k: usize| -> Vec<f64> {
        lines[1 + k]
            .split(',')
            .map(|x| x.parse().unwrap_or(f64::NAN))
            .collect()
    };
    // Rows: σ_s fastest. For each thickness, efficiency rises with σ_s, each step by > 4 SE.
    for t in 0..2 {
        for k in 0..2 {
            let (a, b) = (row(3 * t + k), row(3 * t + k + 1));
            assert!(b[0] > a[0] && a[1] == b[1]);
            assert!(
                b[2] - a[2] > 4.0 * (a[3].powi(2) + b[3].powi(2)).sqrt(),
                "{a:?} → {b:?}"
            );
        }
    }
    assert!(
        out.join("sweep-efficiency.png").exists() && out.join("sweep-uniformity-top.png").exists()
    );
    // A bad --set is refused with a message, and writes nothing.
    let refused = |set: &str, dir: &str| -> String {
        let out = t.path().join(dir);
        let o = lg(&[
            "sweep",
            dev.to_str().unwrap(),
            "--set",
            set,
            "--out",
            out.to_str().unwrap(),
            "-q",
        ]);
        assert!(!o.status.success(), "--set {set} accepted");
        assert!(!out.exists(), "--set {set} wrote {}", out.display());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    // A path that is not in the device names what is.
    let err = refused("media.diffuser.sigma_s=0.01,0.02", "bad");
    assert!(
        err.contains("no key \"diffuser\"") && err.contains("known: m"),
        "{err}"
    );
    // A value the validator refuses names the point and the field.
    let err = refused("media.m.sigma_s=0.01,-1", "bad2");
    assert!(
        err.contains("sigma_s=-1") && err.contains("media.m.sigma_s"),
        "{err}"
    );
}

/// Sweep points (and optimizer iterations) rebuild the device each time; an
/// OBJ mesh with the same bytes, scale and translation is read and its BVH
/// built once per process, and a changed file is read again.
#[test]
fn meshes_are_built_once_per_file_content() {
    use lightguide::device::Device;
    use lightguide::scene::{BodyShape, Scene};
    let t = tempfile::tempdir().unwrap();
    let obj = t.path().join("tet.obj");
    let tet = |z: f64| {
        format!("v 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 {z}\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n")
    };
    std::fs::write(&obj, tet(10.0)).unwrap();
    let json = |scale: f64| {
        format!(
            r#"{{ "name": "tet", "ambient": "air",
  "bodies": [ {{ "name": "t", "shape": {{ "type": "mesh", "file": "tet.obj", "scale": {scale} }}, "material": "pmma" }} ],
  "sources": [ {{ "type": "beam", "name": "b", "position": [1, 1, 30], "direction": [0, 0, -1],
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "simulation": {{ "rays": 100, "batches": 2 }} }}"#
        )
    };
    let mesh = |scale: f64| {
        let d =
            Device::from_json(&json(scale), "tet.json", t.path()).unwrap_or_else(|e| panic!("{e}"));
        let s = Scene::build(&d, "tet.json").unwrap_or_else(|e| panic!("{e}"));
        match &s.bodies[0].shape {
            BodyShape::Mesh(mesh) => mesh.clone(),
            other => panic!("{other:?}"),
        }
    };
    let a = mesh(1.0);
    assert!(
        std::sync::Arc::ptr_eq(&a, &mesh(1.0)),
        "same file: one mesh"
    );
    assert!(
        !std::sync::Arc::ptr_eq(&a, &mesh(2.0)),
        "another scale: another mesh"
    );
    assert!((mesh(2.0).max.x - 20.0).abs() < 1e-12);
    // Same size, other bytes: read again.
    std::fs::write(&obj, tet(20.0)).unwrap();
    let b = mesh(1.0);
    assert!(!std::sync::Arc::ptr_eq(&a, &b));
    assert!((b.max.z - 20.0).abs() < 1e-12 && (a.max.z - 10.0).abs() < 1e-12);
}
