//! Whole-device physics checks of the forward tracer: energy balance on
//! every bundled device, lossless conservation, the far field of a
//! Lambertian emitter, weight vs survival absorption, meshes vs boxes,
//! scale invariance (1 µm … 10 m, far from the origin), determinism.

mod common;

use std::path::Path;

use common::*;
use lightguide::device::Device;
use lightguide::run::{RunOptions, simulate};
use lightguide::scene::Scene;
use lightguide::tally::{Estimate, Unit};

fn close(a: Estimate, b: Estimate, floor: f64) -> bool {
    (a.mean - b.mean).abs() <= 4.0 * (a.std_err.powi(2) + b.std_err.powi(2)).sqrt() + floor
}

#[test]
fn every_bundled_device_closes_its_flux_balance() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let run = run_file(
            &path,
            RunOptions {
                rays: Some(40_000),
                ..Default::default()
            },
        );
        let (device, r) = (&run.device, &run.result);
        let m = r.stats.means();
        for u in [Unit::W, Unit::Lm] {
            let rel = r.layout.balance_residual(m, u) / m[r.layout.emitted(u)];
            assert!(rel.abs() < 1e-9, "{}: balance {rel:e}", path.display());
        }
        // Emitted flux equals the sources' nominal flux: exactly in W, and in lm
        // within the stratified wavelength sampling's error.
        let nominal_w: f64 = device.sources.iter().map(|s| s.total_power_w()).sum();
        let nominal_lm: f64 = device
            .sources
            .iter()
            .map(|s| s.total_power_w() * s.spectrum.luminous_efficacy())
            .sum();
        let e = r.stats.get(r.layout.emitted(Unit::W));
        assert!((e.mean - nominal_w).abs() < 1e-9 * nominal_w);
        let e = r.stats.get(r.layout.emitted(Unit::Lm));
        assert!(
            (e.mean - nominal_lm).abs() <= 4.0 * e.std_err + 1e-6 * nominal_lm,
            "{}: {} vs {nominal_lm}",
            path.display(),
            e.mean
        );
        n += 1;
    }
    assert!(n >= 2, "expected the bundled devices");
}

const LOSSLESS: &str = r#"{
  "name": "lossless", "ambient": "vacuum",
  "media": { "m": { "sigma_s": 0.5, "phase": { "type": "hg", "g": 0.3 } } },
  "bodies": [
    { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [20, 10, 2] }, "material": "pmma", "medium": "m" },
    { "name": "mirror", "shape": { "type": "box", "center": [0, 0, -1.5], "size": [24, 14, 0.5] }, "finish": { "type": "mirror", "reflectance": 1 } }
  ],
  "sources": [ { "type": "led", "name": "led", "position": [-10.2, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1],
                 "size": [2, 1], "pattern": { "type": "lambertian" }, "spectrum": { "type": "white_led", "variant": "cool" },
                 "flux": { "lm": 10 } } ],
  "emitting_face": "guide.+z",
  "simulation": { "rays": 100000, "batches": 10, "seed": 3 }
}"#;

#[test]
fn a_lossless_device_conserves_flux_ray_by_ray() {
    let run = run_json(LOSSLESS, 0);
    let l = &run.result.layout;
    let m = run.result.stats.means();
    let emitted = m[l.emitted(Unit::W)];
    let escaped: f64 = (0..l.n_faces)
        .map(|f| m[l.escaped(Unit::W, f)])
        .sum::<f64>()
        + m[l.lost(Unit::W)];
    assert!(
        ((escaped - emitted) / emitted).abs() < 1e-12,
        "{escaped} vs {emitted}"
    );
    for b in 0..l.n_bodies {
        assert_eq!(m[l.absorbed_volume(Unit::W, b)], 0.0);
        assert_eq!(m[l.absorbed_surface(Unit::W, b)], 0.0);
    }
    assert_eq!(m[l.truncated(Unit::W)], 0.0);
}

#[test]
fn lambertian_emitter_far_field_is_cosine() {
    // A bare Lambertian LED facing +z: I(θ) = Φ cosθ / π for θ < 90°, 0 beyond.
    // (A tiny absorber far away satisfies "at least one body".)
    let json = r#"{
      "name": "lamb", "ambient": "vacuum",
      "bodies": [ { "name": "dot", "shape": { "type": "box", "center": [0, 0, -1000], "size": [0.001, 0.001, 0.001] }, "finish": { "type": "absorber" } } ],
      "sources": [ { "type": "led", "name": "led", "position": [0, 0, 0], "direction": [0, 0, 1], "size": [1, 1],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "far_field", "name": "ff", "axis": [0, 0, 1], "theta_step_deg": 10, "phi_step_deg": 30 } ],
      "simulation": { "rays": 400000, "batches": 20, "seed": 5 }
    }"#;
    let run = run_json(json, 0);
    let bins = &run.result.far_fields[0];
    for b in 0..bins.len() {
        let (th, _) = bins.centre_deg(b);
        let omega = bins.solid_angle(b);
        let sim = run
            .result
            .stats
            .get(run.result.layout.far_field(0, Unit::W, b))
            .scaled(1.0 / omega);
        // Exact bin average of Φ cosθ/π over the bin's θ range.
        let exact = cosine_share(bins, b, 10.0) / omega;
        assert!(
            (sim.mean - exact).abs() <= 4.0 * sim.std_err + 1e-9,
            "θ={th}: {} ± {} vs {exact}",
            sim.mean,
            sim.std_err
        );
    }
}

#[test]
fn weight_and_survival_absorption_agree() {
    let base = r#"{
      "name": "absorb", "ambient": "air",
      "media": { "m": { "sigma_s": 0.2, "sigma_a": 0.05, "phase": { "type": "hg", "g": 0.6 } } },
      "bodies": [
        { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [40, 20, 3] }, "material": "pc", "medium": "m" },
        { "name": "sheet", "shape": { "type": "box", "center": [0, 0, -1.8], "size": [44, 24, 0.4] }, "finish": { "type": "lambertian", "reflectance": 0.9 } }
      ],
      "sources": [ { "type": "led", "name": "led", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1],
                     "size": [3, 2], "pattern": { "type": "cos_n", "n": 2 }, "spectrum": { "type": "blackbody", "temperature_k": 4000 },
                     "flux": { "lm": 5 } } ],
      "emitting_face": "guide.+z",
      "simulation": { "rays": 200000, "batches": 20, "seed": 11, "absorption": "MODE" }
    }"#;
    let s = run_json(&base.replace("MODE", "survival"), 0);
    let w = run_json(&base.replace("MODE", "weight"), 0);
    let (bw, _) = w.balance();
    assert!(
        bw.abs() < 1e-9,
        "weight-mode balance (with its roulette term) {bw:e}"
    );
    let roulette = w.result.stats.get(w.result.layout.roulette(Unit::W));
    assert!(
        roulette.mean.abs() <= 4.0 * roulette.std_err + 1e-12,
        "roulette has zero mean: {roulette:?}"
    );
    for face in ["guide.+z", "guide.-z", "guide.+y", "guide.+x"] {
        assert!(
            close(s.escaped(face), w.escaped(face), 1e-9),
            "{face}: {:?} vs {:?}",
            s.escaped(face),
            w.escaped(face)
        );
    }
    let abs = |r: &Run| {
        r.result
            .stats
            .get(r.result.layout.absorbed_volume(Unit::W, 0))
    };
    assert!(close(abs(&s), abs(&w), 1e-9));
    // Implicit capture scores absorption on every collision: lower variance.
    assert!(abs(&w).std_err < abs(&s).std_err);
}

fn cube_obj(dir: &Path, min: [f64; 3], max: [f64; 3]) -> std::path::PathBuf {
    let p = dir.join("cube.obj");
    let v = |i: usize| {
        [
            if i & 1 == 0 { min[0] } else { max[0] },
            if i & 2 == 0 { min[1] } else { max[1] },
            if i & 4 == 0 { min[2] } else { max[2] },
        ]
    };
    let mut s = String::from("# cube\n");
    for i in 0..8 {
        let x = v(i);
        s += &format!("v {} {} {}\n", x[0], x[1], x[2]);
    }
    // Quads as vertex indices (1-based), outward winding not required.
    for q in [
        [1, 3, 4, 2],
        [5, 6, 8, 7],
        [1, 2, 6, 5],
        [3, 7, 8, 4],
        [1, 5, 7, 3],
        [2, 4, 8, 6],
    ] {
        s += &format!("f {} {} {} {}\n", q[0], q[1], q[2], q[3]);
    }
    std::fs::write(&p, s).unwrap();
    p
}

fn slab_device(shape: &str, scale: f64, offset: f64, rays: u64) -> String {
    // τ = 2 through the thickness whatever the scale: σ in 1/mm scales as 1/scale.
    let t = 1.0 * scale;
    let (ss, sa) = (1.8 / t, 0.2 / t);
    format!(
        r#"{{
      "name": "scaled", "ambient": "vacuum",
      "media": {{ "m": {{ "sigma_s": {ss:e}, "sigma_a": {sa:e}, "phase": {{ "type": "hg", "g": 0.5 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {shape}, "material": "n-bk7", "medium": "m" }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [{offset}, {offset}, {z}], "direction": [0, 0, -1],
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 21 }}
    }}"#,
        z = offset + t
    )
}

fn box_shape(scale: f64, offset: f64) -> String {
    format!(
        r#"{{ "type": "box", "center": [{offset}, {offset}, {offset}], "size": [{w:e}, {w:e}, {t:e}] }}"#,
        w = 200.0 * scale,
        t = scale
    )
}

#[test]
fn slab_results_are_scale_and_position_invariant_and_meshes_match_boxes() {
    let rays = 100_000;
    let reference = run_json(&slab_device(&box_shape(1.0, 0.0), 1.0, 0.0, rays), 0);
    let (r0, t0) = (reference.escaped("slab.+z"), reference.escaped("slab.-z"));
    // 1 µm thick, 10 m thick, and 1e4 mm from the origin.
    for (scale, offset) in [(1e-3, 0.0), (1e4 / 200.0, 0.0), (1.0, 1e4), (1e-3, 1e4)] {
        let run = run_json(
            &slab_device(&box_shape(scale, offset), scale, offset, rays),
            0,
        );
        let (r, t) = (run.escaped("slab.+z"), run.escaped("slab.-z"));
        assert!(
            close(r, r0, 0.0) && close(t, t0, 0.0),
            "scale {scale} offset {offset}: R {r:?} vs {r0:?}, T {t:?} vs {t0:?}"
        );
        assert_eq!(run.result.counters.leaks, 0);
    }
    // The same slab as an OBJ mesh: top + bottom are one "slab" face, so compare R + T.
    let dir = tempfile::tempdir().unwrap();
    cube_obj(dir.path(), [-100.0, -100.0, -0.5], [100.0, 100.0, 0.5]);
    let json = slab_device(r#"{ "type": "mesh", "file": "cube.obj" }"#, 1.0, 0.0, rays);
    let mesh = run_json_in(&json, dir.path(), RunOptions::default());
    let r = &mesh.result;
    let escaped_mesh = r.stats.get(r.layout.escaped(Unit::W, 0));
    let absorbed_mesh = r.stats.get(r.layout.absorbed_volume(Unit::W, 0));
    let absorbed_box = reference
        .result
        .stats
        .get(reference.result.layout.absorbed_volume(Unit::W, 0));
    assert!(
        close(absorbed_mesh, absorbed_box, 0.0),
        "mesh {absorbed_mesh:?} vs box {absorbed_box:?}"
    );
    assert!((escaped_mesh.mean + absorbed_mesh.mean - 1.0).abs() < 1e-9);
    assert_eq!(r.counters.leaks, 0);
}

#[test]
fn same_seed_gives_identical_results_for_one_and_two_threads() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices/edge-lit-panel.json");
    let device = Device::load(&path).unwrap();
    let scene = Scene::build(&device, "x").unwrap();
    let mut outputs = Vec::new();
    for threads in [1, 2] {
        let r = simulate(
            &device,
            &scene,
            &RunOptions {
                rays: Some(60_000),
                threads: Some(threads),
                ..Default::default()
            },
        )
        .unwrap();
        let dir = tempfile::tempdir().unwrap();
        lightguide::report::write_all(
            dir.path(),
            &device,
            &lightguide::results::Results::new(&device, &scene, &r),
        )
        .unwrap();
        let mut summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join("summary.json")).unwrap(),
        )
        .unwrap();
        for k in TIMING_KEYS {
            summary.as_object_mut().unwrap().remove(k);
        }
        let csv = std::fs::read(dir.path().join("goniometric-far_field.csv")).unwrap();
        outputs.push((serde_json::to_string(&summary).unwrap(), csv));
    }
    assert_eq!(
        outputs[0].0, outputs[1].0,
        "summary.json differs between 1 and 2 threads"
    );
    assert_eq!(
        outputs[0].1, outputs[1].1,
        "goniometric-far_field.csv differs between 1 and 2 threads"
    );
}

fn two_body_slab(bodies: &str, n: f64) -> String {
    format!(
        r#"{{
      "name": "nest", "ambient": "vacuum",
      "materials": {{ "glass": {{ "type": "constant", "n": {n} }} }},
      "media": {{ "m": {{ "sigma_s": 1.5, "sigma_a": 0.3, "phase": {{ "type": "hg", "g": 0.4 }} }} }},
      "bodies": [ {bodies} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [0.3, 0.2, 2], "direction": [0, 0, -1],
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "simulation": {{ "rays": 100000, "batches": 20, "seed": 31 }}
    }}"#
    )
}

const WHOLE: &str = r#"{ "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [400, 400, 2] }, "material": "glass", "medium": "m" }"#;

#[test]
fn an_index_matched_nested_body_is_invisible() {
    let whole = run_json(&two_body_slab(WHOLE, 1.49), 0);
    // The same slab holding an inner box of the same glass and medium.
    let inner = r#", { "name": "core", "shape": { "type": "box", "center": [0, 0, 0.2], "size": [3, 3, 1] }, "material": "glass", "medium": "m" }"#;
    let nested = run_json(&two_body_slab(&format!("{WHOLE}{inner}"), 1.49), 0);
    assert_eq!(
        nested.scene.bodies[1].parent, 1,
        "the core's parent region is the slab"
    );
    for f in ["slab.+z", "slab.-z"] {
        assert!(
            close(whole.escaped(f), nested.escaped(f), 0.0),
            "{f}: {:?} vs {:?}",
            whole.escaped(f),
            nested.escaped(f)
        );
    }
    // Light did cross the inner body (it absorbed some).
    let core_abs = nested
        .result
        .stats
        .get(nested.result.layout.absorbed_volume(Unit::W, 1));
    assert!(core_abs.mean > 10.0 * core_abs.std_err);
}

#[test]
fn touching_bodies_matched_to_the_ambient_act_as_one() {
    // With n = 1 everywhere the ambient gap between two touching halves is
    // invisible: the pair must transmit and reflect like the whole slab.
    let whole = run_json(&two_body_slab(WHOLE, 1.0), 0);
    let halves = r#"{ "name": "top", "shape": { "type": "box", "center": [0, 0, 0.5], "size": [400, 400, 1] }, "material": "glass", "medium": "m" },
                    { "name": "bottom", "shape": { "type": "box", "center": [0, 0, -0.5], "size": [400, 400, 1] }, "material": "glass", "medium": "m" }"#;
    let split = run_json(&two_body_slab(halves, 1.0), 0);
    assert!(close(
        whole.escaped("slab.+z"),
        split.escaped("top.+z"),
        0.0
    ));
    assert!(close(
        whole.escaped("slab.-z"),
        split.escaped("bottom.-z"),
        0.0
    ));
    assert_eq!(split.result.counters.leaks, 0);
}

/// The image's total (sum over pixels) per batch → mean ± SE over batches.
fn image_total(r: &lightguide::run::RunResult, m: usize) -> Estimate {
    let per_batch: Vec<f64> = r.map_batches[m].iter().map(|v| v.iter().sum()).collect();
    let b = per_batch.len() as f64;
    let mean = per_batch.iter().sum::<f64>() / b;
    let var = per_batch.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (b - 1.0);
    Estimate {
        mean,
        std_err: (var / b).sqrt(),
    }
}

/// A cube of scattering medium seen by a camera with large query spheres
/// (R = 3 mm in a 20 mm cube: two thirds of the volume lies within R of a
/// wall). As a box, the estimator divides by the exact sphere ∩ box volume;
/// as an OBJ mesh, by the ball's part inside the mesh (transport/kernel.rs).
/// The two images must agree within 4 SE + 0.3 % (dividing by the whole sphere
/// made the mesh's read 17 % low; now they agree to 0.02 %). So must a cube
/// holding a 14 mm cube of the same medium: query spheres of the outer
/// region near the inner cube lose the part inside it (the box formula alone
/// ignored child bodies and read 7.7 % low). The nested case keeps a small
/// excess (+0.9 ± 0.2 % at R = 3 mm, +0.03 ± 0.3 % at R = 1 mm, long runs),
/// most likely the kernel estimator's boundary bias: next to an interface a
/// query's support is one-sided, so it averages the collision density over
/// a shifted region (a half ball's centroid lies 3R/8 off the query); the
/// shifts on the two sides need not cancel (the density curves, the camera
/// weights differ), and the effect grows fast with R. The single box has no
/// interface there. The kernel volumes themselves agree with Monte Carlo
/// volumes to 0.5 %, and a progressive radius sends the bias to zero.
#[test]
fn query_spheres_cut_by_mesh_walls_match_the_box() {
    let dir = tempfile::tempdir().unwrap();
    cube_obj(dir.path(), [-10.0; 3], [10.0; 3]);
    let device = |shape: &str| {
        format!(
            r#"{{
      "name": "fog-cube", "ambient": "vacuum",
      "media": {{ "m": {{ "sigma_s": 0.05, "sigma_a": 0.01, "phase": {{ "type": "isotropic" }} }} }},
      "bodies": [ {{ "name": "cube", "shape": {shape}, "material": "vacuum", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "e", "position": [-10.5, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1],
                     "size": [20, 20], "pattern": {{ "type": "lambertian" }},
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "camera", "name": "cam", "position": [0, 0, 80], "look_at": [0, 0, 0], "up": [0, 1, 0],
                       "fov_deg": 20, "resolution": [16, 16], "queries_per_pixel": 4, "radius_mm": 3, "progressive_alpha": 1, "estimator": "point" }} ],
      "simulation": {{ "rays": 200000, "batches": 20, "seed": 3 }}
    }}"#
        )
    };
    let boxed = run_json_in(
        &device(r#"{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 20] }"#),
        dir.path(),
        RunOptions::default(),
    );
    let mesh = run_json_in(
        &device(r#"{ "type": "mesh", "file": "cube.obj" }"#),
        dir.path(),
        RunOptions::default(),
    );
    let nested = run_json_in(
        &device(r#"{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 20] }"#).replace(
            r#""material": "vacuum", "medium": "m" }"#,
            r#""material": "vacuum", "medium": "m" },
               { "name": "core", "shape": { "type": "box", "center": [1, 0, 1], "size": [14, 14, 14] }, "material": "vacuum", "medium": "m" }"#,
        ),
        dir.path(),
        RunOptions::default(),
    );
    let (a, b) = (image_total(&boxed.result, 0), image_total(&mesh.result, 0));
    let c = image_total(&nested.result, 0);
    eprintln!("image total: box {a:?}, mesh {b:?}, nested {c:?}");
    assert!(a.mean > 0.0 && a.std_err < 0.05 * a.mean, "{a:?}");
    // Mesh: walls exact, edges and corners within the rule's 0.4 %.
    assert!(close(a, b, 0.003 * a.mean), "box {a:?} vs mesh {b:?}");
    // Nested: the floor holds the boundary bias measured above (0.9 %).
    assert!(
        close(a, c, 0.01 * a.mean),
        "box {a:?} vs nested boxes {c:?}"
    );
}

/// The far field's total flux is summed per batch, so its standard error is
/// that of the total, not of the bins: a lossless slab in vacuum sends every
/// batch's whole emitted watt to the far field (SE 0 up to rounding) while
/// every lit bin fluctuates; with absorption the total's SE is positive and
/// at most the bins' SEs summed.
#[test]
fn far_field_total_has_the_batch_error_of_the_sum() {
    for (sa, lossless) in [(0.0, true), (0.2, false)] {
        let json = slab_device(&box_shape(1.0, 0.0), 1.0, 0.0, 20_000).replace(
            r#""simulation":"#,
            r#""observers": [ { "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 } ], "simulation":"#,
        );
        let json = json.replace("\"sigma_a\": 2e-1", &format!("\"sigma_a\": {sa:e}"));
        assert!(json.contains(&format!("\"sigma_a\": {sa:e}")), "{json}");
        let run = run_json(&json, 2);
        let r = &run.result;
        let total = r.stats.get(r.layout.far_field_total(0, Unit::W));
        let bins: Vec<Estimate> = (0..r.far_fields[0].len())
            .map(|b| r.stats.get(r.layout.far_field(0, Unit::W, b)))
            .collect();
        let sum: f64 = bins.iter().map(|b| b.mean).sum();
        let se_sum: f64 = bins.iter().map(|b| b.std_err).sum();
        assert!(
            (total.mean - sum).abs() <= 1e-12 * sum,
            "{total:?} vs {sum}"
        );
        if lossless {
            assert!((total.mean - 1.0).abs() < 1e-9, "{total:?}");
            assert!(
                total.std_err < 1e-9 && se_sum > 1e-3,
                "{total:?}, bins {se_sum}"
            );
        } else {
            assert!(
                total.std_err > 0.0 && total.std_err <= se_sum,
                "{total:?}, bins {se_sum}"
            );
        }
    }
}
