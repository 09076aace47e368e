//! Numerical stress tests (issue 5): each asserts a physical invariant — no
//! NaN or infinity in any output, the flux balance closes, and results match
//! closed forms or the unstressed case where physics says they must.

mod common;

use common::*;
use lightguide::tally::Unit;

fn slab(
    n: f64,
    sigma_s: f64,
    sigma_a: f64,
    g: f64,
    beam_dir: [f64; 3],
    rays: u64,
    max_events: u32,
) -> String {
    let [dx, dy, dz] = beam_dir;
    let l = (dx * dx + dy * dy + dz * dz).sqrt();
    let (px, py, pz) = (-dx / l * 2.0, -dy / l * 2.0, 0.5 - dz / l * 2.0);
    format!(
        r#"{{
      "name": "stress", "ambient": "vacuum",
      "materials": {{ "glass": {{ "type": "constant", "n": {n} }} }},
      "media": {{ "m": {{ "sigma_s": {sigma_s:e}, "sigma_a": {sigma_a:e}, "phase": {{ "type": "hg", "g": {g} }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [1000, 1000, 1] }}, "material": "glass", "medium": "m" }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [{px}, {py}, {pz}], "direction": [{dx:e}, {dy:e}, {dz:e}],
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "far_field", "name": "ff", "axis": [0, 0, 1] }} ],
      "simulation": {{ "rays": {rays}, "batches": 10, "seed": 17, "max_events": {max_events} }}
    }}"#
    )
}

/// Every tallied mean and SE is finite, and the balance closes.
fn sane(run: &Run) {
    let s = &run.result.stats;
    for i in 0..run.result.layout.len() {
        let e = s.get(i);
        assert!(
            e.mean.is_finite() && e.std_err.is_finite(),
            "tally {i} not finite: {e:?}"
        );
    }
    let (bw, blm) = run.balance();
    assert!(
        bw.abs() < 1e-9 && (blm.abs() < 1e-9 || blm.is_nan()),
        "balance {bw:e} {blm:e}"
    );
}

#[test]
fn optical_thickness_from_1e_minus_9_to_1e6() {
    for tau in [1e-9, 1e-6, 1e-3, 1.0, 1e3, 1e6] {
        let rays = if tau >= 1e3 { 200 } else { 20_000 };
        let run = run_json(&slab(1.0, tau, 0.0, 0.0, [0.0, 0.0, -1.0], rays, 2000), 0);
        sane(&run);
        let (r, t) = (run.escaped("slab.+z").mean, run.escaped("slab.-z").mean);
        let truncated = run
            .result
            .stats
            .get(run.result.layout.truncated(Unit::W))
            .mean;
        assert!(
            (r + t + truncated - 1.0).abs() < 1e-9,
            "τ = {tau}: R + T + truncated = {}",
            r + t + truncated
        );
        if tau <= 1e-6 {
            // Thin: everything goes straight through.
            assert!(t > 1.0 - 1e-3, "τ = {tau}: T = {t}");
        }
        if tau >= 1e6 {
            // Photons random-walk far longer than max_events: the run finishes and says so.
            assert!(
                truncated > 0.0 && run.result.counters.truncated_rays > 0,
                "τ = 1e6 must truncate"
            );
        }
    }
}

#[test]
fn extreme_anisotropy_g_plus_minus_0_999() {
    // g = 0.999: transport optical thickness τ(1−g) = 0.001, so an n = 1 slab of
    // τ = 1 with albedo 1 transmits almost everything. g = −0.999 is nearly
    // pure retro-scattering: at normal incidence a photon walks back and forth
    // along z, the two-stream rod, whose reflectance is τ/(1 + τ) = 1/2.
    let fwd = run_json(
        &slab(1.0, 1.0, 0.0, 0.999, [0.0, 0.0, -1.0], 20_000, 100_000),
        0,
    );
    sane(&fwd);
    assert!(
        fwd.escaped("slab.-z").mean > 0.99,
        "T = {:?}",
        fwd.escaped("slab.-z")
    );
    let back = run_json(
        &slab(1.0, 1.0, 0.0, -0.999, [0.0, 0.0, -1.0], 20_000, 100_000),
        0,
    );
    sane(&back);
    let r = back.escaped("slab.+z");
    assert!(
        (r.mean - 0.5).abs() <= 4.0 * r.std_err + 0.01,
        "R = {r:?} vs τ/(1+τ) = 0.5"
    );
}

#[test]
fn grazing_incidence_reflects_nearly_everything() {
    // cos θ = 1e-7 onto glass: Fresnel R → 1 at grazing incidence.
    let c = 1e-7f64;
    let s = (1.0 - c * c).sqrt();
    let run = run_json(&slab(1.5, 0.1, 0.0, 0.0, [s, 0.0, -c], 20_000, 100_000), 0);
    sane(&run);
    let r = run.escaped("slab.+z").mean;
    let f = lightguide::optics::fresnel(c, 1.0, 1.5).r_unpolarized();
    assert!(f > 0.9999 && r > 0.999, "R = {r}, Fresnel {f}");
}

#[test]
fn refractive_index_from_1_0001_to_4_gives_the_closed_form_specular_reflection() {
    // Albedo 0, τ = 0.1: only never-scattered light escapes (README §1 closed forms).
    for n in [1.0001, 1.2, 1.49, 2.5, 4.0] {
        let tau: f64 = 0.1;
        let run = run_json(
            &slab(n, 0.0, tau, 0.0, [0.0, 0.0, -1.0], 200_000, 100_000),
            0,
        );
        sane(&run);
        let r0 = ((n - 1.0) / (n + 1.0)).powi(2);
        let e = (-tau).exp();
        let r_spec = r0 + (1.0 - r0).powi(2) * r0 * e * e / (1.0 - r0 * r0 * e * e);
        let t_unscat = (1.0 - r0).powi(2) * e / (1.0 - r0 * r0 * e * e);
        let (r, t) = (run.escaped("slab.+z"), run.escaped("slab.-z"));
        assert!(
            (r.mean - r_spec).abs() <= 4.0 * r.std_err + 1e-6,
            "n = {n}: R {r:?} vs {r_spec}"
        );
        assert!(
            (t.mean - t_unscat).abs() <= 4.0 * t.std_err + 1e-6,
            "n = {n}: T {t:?} vs {t_unscat}"
        );
    }
}

#[test]
fn rays_starting_on_faces_edges_and_corners_do_not_leak() {
    // An LED lying in the slab's top face plane (optical contact), and one
    // centred on an edge line of the box, emitting into it.
    for (pos, dir) in [
        ([0.0, 0.0, 0.5], [0.0, 0.0, -1.0]),
        ([500.0, 0.0, 0.5], [-1.0, 0.0, 0.0]),
    ] {
        let json = format!(
            r#"{{
          "name": "edges", "ambient": "vacuum",
          "media": {{ "m": {{ "sigma_s": 0.5, "phase": {{ "type": "hg", "g": 0.5 }} }} }},
          "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [1000, 1000, 1] }}, "material": "pmma", "medium": "m" }} ],
          "sources": [ {{ "type": "led", "name": "l", "position": [{}, {}, {}], "direction": [{}, {}, {}], "size": [0, 0],
                         "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
          "simulation": {{ "rays": 20000, "batches": 10, "seed": 4 }}
        }}"#,
            pos[0], pos[1], pos[2], dir[0], dir[1], dir[2]
        );
        let run = run_json(&json, 0);
        sane(&run);
        assert_eq!(run.result.counters.leaks, 0);
        let lost = run.result.stats.get(run.result.layout.lost(Unit::W)).mean;
        assert_eq!(lost, 0.0, "a source inside the body cannot miss it");
    }
}

#[test]
fn inverted_and_degenerate_mesh_triangles_change_nothing() {
    // A slab as an OBJ whose faces have mixed winding plus zero-area triangles:
    // absorbed flux equals that of the same box (winding is never trusted).
    let dir = tempfile::tempdir().unwrap();
    let obj = "v -50 -50 -0.5\nv 50 -50 -0.5\nv 50 50 -0.5\nv -50 50 -0.5\nv -50 -50 0.5\nv 50 -50 0.5\nv 50 50 0.5\nv -50 50 0.5\n\
               f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 3 2 6 7\nf 3 4 8 7\nf 1 4 8 5\nf 1 1 2\nf 2 3 2\n";
    std::fs::write(dir.path().join("slab.obj"), obj).unwrap();
    let body = |shape: &str| {
        format!(
            r#"{{
          "name": "mesh", "ambient": "vacuum",
          "media": {{ "m": {{ "sigma_s": 0.8, "sigma_a": 0.4, "phase": {{ "type": "hg", "g": 0.3 }} }} }},
          "bodies": [ {{ "name": "slab", "shape": {shape}, "material": "pmma", "medium": "m" }} ],
          "sources": [ {{ "type": "beam", "name": "b", "position": [0.3, 0.2, 3], "direction": [0.1, 0, -1],
                         "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
          "simulation": {{ "rays": 100000, "batches": 20, "seed": 6 }}
        }}"#
        )
    };
    let mesh_run = run_json_in(
        &body(r#"{ "type": "mesh", "file": "slab.obj" }"#),
        dir.path(),
        Default::default(),
    );
    let lightguide::scene::BodyShape::Mesh(mesh) = &mesh_run.scene.bodies[0].shape else {
        panic!("a mesh body")
    };
    assert_eq!(mesh.degenerate, 2);
    let r = &mesh_run.result;
    let boxed = run_json(
        &body(r#"{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 1] }"#),
        0,
    );
    let a_mesh = r.stats.get(r.layout.absorbed_volume(Unit::W, 0));
    let a_box = boxed
        .result
        .stats
        .get(boxed.result.layout.absorbed_volume(Unit::W, 0));
    assert!(
        (a_mesh.mean - a_box.mean).abs() <= 4.0 * a_mesh.std_err.hypot(a_box.std_err),
        "{a_mesh:?} vs {a_box:?}"
    );
    assert_eq!(r.counters.leaks, 0);
}

#[test]
fn narrow_spectra_are_exact() {
    // A CSV spectrum that is one sample wide (a 1 nm band at 550 nm) behaves
    // like the monochromatic source: all sampled wavelengths lie in the band.
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("line.csv"),
        "nm,value\n549,0\n550,1\n551,0\n",
    )
    .unwrap();
    let json = r#"{
      "name": "line", "ambient": "vacuum",
      "bodies": [ { "name": "b", "shape": { "type": "box", "center": [0, 0, 0], "size": [10, 10, 1] }, "material": "pmma" } ],
      "sources": [ { "type": "beam", "name": "s", "position": [0, 0, 2], "direction": [0, 0, -1],
                     "spectrum": { "type": "csv", "file": "line.csv" }, "flux": { "w": 1 } } ],
      "simulation": { "rays": 20000, "batches": 10 }
    }"#;
    let run = run_json_in(json, dir.path(), Default::default());
    let device = &run.device;
    let (lo, hi) = device.sources[0].spectrum.range();
    assert!(lo >= 548.5 && hi <= 551.5);
    let k = device.sources[0].spectrum.luminous_efficacy();
    let k550 = lightguide::spectral::Spectrum::Monochromatic(550.0).luminous_efficacy();
    assert!((k / k550 - 1.0).abs() < 1e-3, "{k} vs {k550}");
    let r = &run.result;
    let m = r.stats.means();
    assert!((r.layout.balance_residual(m, Unit::Lm) / m[r.layout.emitted(Unit::Lm)]).abs() < 1e-9);
}

/// Film stacks at their extremes (prisms of 20° and 160° apex, 1 µm and
/// 10 mm pitch, a thick diffuser film of g ±0.99, a nearly index-matched
/// and a dense material) lit by a grazing Lambertian emitter inside a
/// mirror-walled cavity: no ray is truncated, nothing is NaN (a luminance
/// map of the face walks the stacks backward too), and the flux balance
/// closes.
#[test]
fn film_stacks_at_their_extremes_close_the_balance() {
    let stacks = [
        r#"{ "type": "prism", "apex_deg": 20, "pitch_um": 1, "groove_deg": 17, "substrate_mm": 0 }"#,
        r#"{ "type": "prism", "apex_deg": 160, "pitch_um": 10000, "groove_deg": -33, "material": "n-bk7" }"#,
        r#"{ "type": "diffuser", "thickness_mm": 5, "sigma_s": 50, "g": 0.99 }, { "type": "diffuser", "thickness_mm": 0.01, "sigma_s": 1000, "g": -0.99, "material": "pmma" }"#,
        r#"{ "type": "prism", "apex_deg": 90, "pitch_um": 24, "groove_deg": 45 }, { "type": "reflective_polarizer", "axis_deg": 45, "t_pass": 1, "r_block": 1 }, { "type": "prism", "apex_deg": 100, "pitch_um": 31, "groove_deg": 0 }"#,
        // Rounded apexes just inside their limit (ρ < (p/2)/cos α: the arc
        // meets the faces a hair above the valleys), and a small one.
        r#"{ "type": "prism", "apex_deg": 20, "pitch_um": 1, "groove_deg": 17, "substrate_mm": 0, "apex_radius_um": 0.507 }"#,
        r#"{ "type": "prism", "apex_deg": 160, "pitch_um": 10000, "groove_deg": -33, "apex_radius_um": 28790 }, { "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 0, "apex_radius_um": 0.01 }"#,
    ];
    for films in stacks {
        let json = format!(
            r#"{{ "name": "films-stress", "ambient": "air",
  "materials": {{ "dense": {{ "type": "constant", "n": 2.4 }} }},
  "bodies": [ {{ "name": "box", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 1] }}, "material": "dense",
      "faces": {{ "-z": {{ "type": "lambertian", "reflectance": 0.9 }},
                 "+x": {{ "type": "mirror", "reflectance": 0.99 }}, "-x": {{ "type": "mirror", "reflectance": 0.99 }},
                 "+y": {{ "type": "mirror", "reflectance": 0.99 }}, "-y": {{ "type": "mirror", "reflectance": 0.99 }} }},
      "films": {{ "+z": [ {films} ] }} }} ],
  "sources": [ {{ "type": "led", "name": "led", "position": [0, 0, 0], "direction": [1, 0, 0.05], "up": [0, 0, 1], "size": [1, 0.5],
       "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "white_led", "variant": "cool" }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "far_field", "name": "ff", "face": "box.+z" }},
                  {{ "type": "luminance_map", "name": "m", "face": "box.+z", "cells": [2, 2], "queries_per_cell": 64 }} ],
  "simulation": {{ "rays": 20000, "batches": 10, "seed": 2 }} }}"#
        );
        let run = run_json(&json, 0);
        sane(&run);
        assert_eq!(run.result.counters.truncated_rays, 0, "{films}");
        let (w, lm) = run.balance();
        assert!(w.abs() < 1e-9 && lm.abs() < 1e-9, "{films}: {w} {lm}");
    }
}
