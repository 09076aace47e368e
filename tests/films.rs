//! Film stacks (optics/film.rs, transport/films.rs) against closed forms:
//! a reflective polarizer over a depolarizing Lambertian recycler of
//! reflectance ρ passes (T_p + T_b)/2 / (1 − ρ (R_p + R_b)/2) of unpolarized
//! light (each pass transmits (T_p + T_b)/2 and sends (R_p + R_b)/2 back,
//! which the recycler returns depolarized with probability ρ: a geometric
//! series); over a polarization-preserving mirror an ideal one gives no
//! gain (the returned light comes back blocked: only half passes); Malus's
//! law through an absorbing polarizer; a clear diffuser sheet passes
//! (1 − R)/(1 + R) at normal incidence (incoherent multiple reflection
//! between its faces); a scattering diffuser sheet agrees with the same
//! layer traced as a body by the volume tracer; the flux balance closes
//! with every film present; and the device file's mistakes are named.

mod common;

use common::*;
use lightguide::results::films::{StackSummary, stack_summaries};
use lightguide::tally::Estimate;

/// A 20 × 20 × 2 mm vacuum cavity: floor `floor` (JSON finish), mirror
/// walls, films `films` (JSON list) over its top, an upward LED of 1 W at
/// 550 nm on the floor (or `source`, JSON).
fn cavity(floor: &str, films: &str, source: Option<&str>, rays: u64, extra: &str) -> String {
    let led = r#"{ "type": "led", "name": "led", "position": [0, 0, -0.99], "direction": [0, 0, 1], "up": [0, 1, 0], "size": [2, 2],
       "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } }"#;
    format!(
        r#"{{ "name": "cavity", "ambient": "vacuum",
  "bodies": [ {{ "name": "cavity", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 2] }}, "material": "vacuum",
      "faces": {{ "-z": {floor},
                 "+x": {{ "type": "mirror", "reflectance": 1 }}, "-x": {{ "type": "mirror", "reflectance": 1 }},
                 "+y": {{ "type": "mirror", "reflectance": 1 }}, "-y": {{ "type": "mirror", "reflectance": 1 }} }},
      "films": {{ "+z": {films} }} }} ],
  "sources": [ {src} ],
  "observers": [ {{ "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 }} ],
  "emitting_face": "cavity.+z",
  "simulation": {{ "rays": {rays}, "batches": 40, "seed": 3 {extra} }} }}"#,
        src = source.unwrap_or(led)
    )
}

fn run_cavity(floor: &str, films: &str, source: Option<&str>, rays: u64, extra: &str) -> Run {
    run_json(&cavity(floor, films, source, rays, extra), 0)
}

fn stack(run: &Run) -> StackSummary {
    stack_summaries(&run.scene.stacks, &run.result).remove(0)
}

fn within(e: Estimate, want: f64, floor: f64, what: &str) {
    assert!(
        (e.mean - want).abs() <= 4.0 * e.std_err + floor,
        "{what}: {} ± {} against {want}",
        e.mean,
        e.std_err
    );
}

#[test]
fn a_reflective_polarizer_over_a_lambertian_recycler_follows_the_geometric_series() {
    let rho = 0.9;
    for (tp, rp, tb, rb) in [(1.0, 0.0, 0.0, 1.0), (0.8, 0.1, 0.05, 0.9)] {
        let films = format!(
            r#"[ {{ "type": "reflective_polarizer", "axis_deg": 30, "t_pass": {tp}, "r_pass": {rp}, "t_block": {tb}, "r_block": {rb} }} ]"#
        );
        let floor = format!(r#"{{ "type": "lambertian", "reflectance": {rho} }}"#);
        let run = run_cavity(&floor, &films, None, 400_000, "");
        let (t, r) = (0.5 * (tp + tb), 0.5 * (rp + rb));
        let usable = t / (1.0 - rho * r);
        let s = stack(&run);
        within(s.usable_w, usable, 1e-9, "usable");
        within(s.first_pass_w, t, 1e-9, "first pass");
        within(s.returned_first_w, r, 1e-9, "sent back");
        within(s.recycled_fraction, rho * usable, 1e-9, "recycled fraction");
        let sheet_loss = (1.0 - t - r) * usable / t;
        within(s.absorbed_w[0], sheet_loss, 1e-9, "absorbed in the sheet");
        let (bw, _) = run.balance();
        assert!(bw.abs() < 1e-9, "balance {bw}");
    }
}

#[test]
fn an_ideal_reflective_polarizer_over_a_polarization_preserving_mirror_gives_no_gain() {
    let films =
        r#"[ { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 1, "r_block": 1 } ]"#;
    let mirror = run_cavity(
        r#"{ "type": "mirror", "reflectance": 0.9 }"#,
        films,
        None,
        400_000,
        "",
    );
    let s = stack(&mirror);
    within(s.usable_w, 0.5, 1e-9, "over a mirror");
    within(s.recycled_usable_w, 0.0, 1e-9, "nothing recycled");
    // The same sheet over the depolarizing floor: 1/2 / (1 − 0.45).
    let lambertian = run_cavity(
        r#"{ "type": "lambertian", "reflectance": 0.9 }"#,
        films,
        None,
        400_000,
        "",
    );
    within(
        stack(&lambertian).usable_w,
        0.5 / 0.55,
        1e-9,
        "over a Lambertian floor",
    );
}

#[test]
fn malus_law_through_an_absorbing_polarizer() {
    for (chi, psi) in [(0.0f64, 0.0f64), (0.0, 30.0), (20.0, 80.0), (45.0, 135.0)] {
        let beam = format!(
            r#"{{ "type": "beam", "name": "beam", "position": [0, 0, -0.5], "direction": [0, 0, 1], "up": [0, 1, 0], "radius": 1,
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }}, "polarization": {{ "linear_deg": {chi} }} }}"#
        );
        let films = format!(
            r#"[ {{ "type": "absorbing_polarizer", "axis_deg": {psi}, "t_pass": 0.9, "t_block": 0.001 }} ]"#
        );
        let run = run_cavity(
            r#"{ "type": "absorber" }"#,
            &films,
            Some(&beam),
            100_000,
            "",
        );
        let c2 = (psi - chi).to_radians().cos().powi(2);
        let want = 0.9 * c2 + 0.001 * (1.0 - c2);
        let s = stack(&run);
        within(s.usable_w, want, 1e-9, &format!("χ {chi}°, ψ {psi}°"));
        let rear = s
            .rear_polarizer
            .expect("the absorbing polarizer is analysed");
        within(
            rear.dolp.expect("polarized run"),
            1.0,
            1e-9,
            "a linear beam",
        );
        // The beam's E angle is measured from the width axis (x here) toward up (y).
        let mut d = rear.angle_deg.unwrap().mean - chi;
        d -= 180.0 * (d / 180.0).round();
        assert!(d.abs() < 1e-6, "angle {d}");
    }
}

#[test]
fn an_ideal_dbef_feeds_the_rear_polarizer_fully_polarized_along_its_axis() {
    let films = r#"[ { "type": "reflective_polarizer", "axis_deg": 90, "t_pass": 1, "r_block": 1 },
                     { "type": "absorbing_polarizer", "axis_deg": 90 } ]"#;
    let run = run_cavity(
        r#"{ "type": "lambertian", "reflectance": 0.9 }"#,
        films,
        None,
        200_000,
        "",
    );
    let s = stack(&run);
    within(s.usable_w, 0.5 / 0.55, 1e-9, "aligned");
    let rear = s.rear_polarizer.unwrap();
    within(rear.passed_fraction, 1.0, 1e-9, "passed");
    within(rear.dolp.unwrap(), 1.0, 1e-9, "DoLP");
    let a = rear.angle_deg.unwrap().mean;
    assert!((a - 90.0).abs() < 1e-6, "angle {a}");
}

#[test]
fn a_clear_diffuser_sheet_passes_the_incoherent_slab_transmittance() {
    let beam = r#"{ "type": "beam", "name": "beam", "position": [0, 0, -0.5], "direction": [0, 0, 1], "radius": 1,
                    "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } }"#;
    let films = r#"[ { "type": "diffuser", "thickness_mm": 0.2, "sigma_s": 0, "g": 0, "material": "pc" } ]"#;
    let run = run_cavity(r#"{ "type": "absorber" }"#, films, Some(beam), 200_000, "");
    let n = lightguide::device::materials::builtin("pc")
        .unwrap()
        .n(550.0);
    let r = ((n - 1.0) / (n + 1.0)).powi(2);
    within(stack(&run).usable_w, (1.0 - r) / (1.0 + r), 1e-9, "T");
}

/// The same scattering layer as a film and as a wide thin box body with
/// its medium (traced by the volume tracer): the transmitted flux agrees.
#[test]
fn a_scattering_diffuser_sheet_agrees_with_the_volume_tracer() {
    let beam = |z: f64| {
        format!(
            r#"{{ "type": "beam", "name": "beam", "position": [0, 0, {z}], "direction": [0, 0, 1], "radius": 0.5,
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }}"#
        )
    };
    let film = r#"[ { "type": "diffuser", "thickness_mm": 0.3, "sigma_s": 8, "sigma_a": 0.2, "g": 0.6, "material": "pc" } ]"#;
    let as_film = run_cavity(
        r#"{ "type": "absorber" }"#,
        film,
        Some(&beam(-0.5)),
        200_000,
        "",
    );
    let s = stack(&as_film);
    // The volume version: a 400 × 400 × 0.3 mm PC sheet in vacuum above a
    // beam, its top face's escape the transmitted flux (lateral spread ≪ 200 mm).
    let body = format!(
        r#"{{ "name": "sheet", "ambient": "vacuum",
  "media": {{ "d": {{ "sigma_s": 8, "sigma_a": 0.2, "phase": {{ "type": "hg", "g": 0.6 }} }} }},
  "bodies": [ {{ "name": "sheet", "shape": {{ "type": "box", "center": [0, 0, 0.15], "size": [400, 400, 0.3] }}, "material": "pc", "medium": "d" }} ],
  "sources": [ {} ],
  "observers": [ {{ "type": "far_field", "name": "ff" }} ],
  "simulation": {{ "rays": 200000, "batches": 40, "seed": 4 }} }}"#,
        beam(-0.5)
    );
    let volume = run_json(&body, 0);
    let t_vol = volume.escaped("sheet.+z");
    let t_film = s.usable_w;
    let se = (t_vol.std_err.powi(2) + t_film.std_err.powi(2)).sqrt();
    assert!(
        (t_vol.mean - t_film.mean).abs() <= 4.0 * se + 1e-3,
        "film {} ± {} vs volume {} ± {}",
        t_film.mean,
        t_film.std_err,
        t_vol.mean,
        t_vol.std_err
    );
    let a_vol = volume.result.stats.get(
        volume
            .result
            .layout
            .absorbed_volume(lightguide::tally::Unit::W, 0),
    );
    let a_film = s.absorbed_w[0];
    let se = (a_vol.std_err.powi(2) + a_film.std_err.powi(2)).sqrt();
    assert!(
        (a_vol.mean - a_film.mean).abs() <= 4.0 * se + 1e-3,
        "absorbed: film {} ± {} vs volume {} ± {}",
        a_film.mean,
        a_film.std_err,
        a_vol.mean,
        a_vol.std_err
    );
}

#[test]
fn the_balance_closes_with_every_film_present_in_both_absorption_modes() {
    let films = r#"[ { "type": "diffuser", "thickness_mm": 0.1, "sigma_s": 20, "sigma_a": 0.5, "g": 0.8 },
                     { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.9, "r_pass": 0.05, "r_block": 0.95, "t_block": 0.02 },
                     { "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": 0.95, "t_block": 0.0005 } ]"#;
    for mode in ["survival", "weight"] {
        let run = run_cavity(
            r#"{ "type": "lambertian", "reflectance": 0.95 }"#,
            films,
            None,
            50_000,
            &format!(r#", "absorption": "{mode}""#),
        );
        let (w, lm) = run.balance();
        assert!(w.abs() < 1e-9 && lm.abs() < 1e-9, "{mode}: {w} {lm}");
        let s = stack(&run);
        assert!(
            s.absorbed_w.iter().all(|a| a.mean > 0.0),
            "{mode}: every film absorbs"
        );
    }
}

#[test]
fn film_mistakes_are_named_by_their_path() {
    let good =
        r#"[ { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.9, "r_block": 0.9 } ]"#;
    let cases = [
        (
            r#"[ { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.9, "r_block": 0.9, "r_pass": 0.2 } ]"#,
            "bodies[0].films.+z[0].r_pass",
        ),
        (
            r#"[ { "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": 1.5 } ]"#,
            "bodies[0].films.+z[0].t_pass",
        ),
        (
            r#"[ { "type": "diffuser", "thickness_mm": 0.1, "sigma_s": 1, "g": 1 } ]"#,
            "bodies[0].films.+z[0].g",
        ),
        (
            r#"[ { "type": "diffuser", "thickness_mm": -1, "sigma_s": 1, "g": 0 } ]"#,
            "bodies[0].films.+z[0].thickness_mm",
        ),
        (
            r#"[ { "type": "diffuser", "thickness_mm": 0.1, "sigma_s": 1, "g": 0, "material": "unobtainium" } ]"#,
            "bodies[0].films.+z[0].material",
        ),
        (r#"[]"#, "bodies[0].films.+z"),
    ];
    for (films, path) in cases {
        let json = cavity(r#"{ "type": "absorber" }"#, films, None, 1000, "");
        let e =
            lightguide::device::Device::from_json(&json, "test.json", std::path::Path::new("."))
                .expect_err(path)
                .to_string();
        assert!(e.contains(path), "{path}: {e}");
    }
    // Films over an opaque face.
    let json = cavity(r#"{ "type": "absorber" }"#, good, None, 1000, "")
        .replace(r#""films": { "+z""#, r#""films": { "-z""#);
    let e = lightguide::device::Device::from_json(&json, "test.json", std::path::Path::new("."))
        .expect_err("opaque")
        .to_string();
    assert!(
        e.contains("bodies[0].films.-z") && e.contains("fresnel"),
        "{e}"
    );
}

#[test]
fn spectral_coefficients_are_read_at_each_rays_wavelength() {
    let films = r#"[ { "type": "absorbing_polarizer", "axis_deg": 0,
                       "t_pass": { "lambda_nm": [450, 650], "values": [0.2, 0.8] } } ]"#;
    for (nm, want) in [(550.0, 0.5), (400.0, 0.2), (600.0, 0.65)] {
        let beam = format!(
            r#"{{ "type": "beam", "name": "beam", "position": [0, 0, -0.5], "direction": [0, 0, 1], "up": [0, 1, 0], "radius": 1,
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": {nm} }}, "flux": {{ "w": 1 }}, "polarization": {{ "linear_deg": 0 }} }}"#
        );
        let run = run_cavity(r#"{ "type": "absorber" }"#, films, Some(&beam), 20_000, "");
        within(stack(&run).usable_w, want, 1e-9, &format!("{nm} nm"));
    }
    // T + R > 1 at one tabulated wavelength only: refused, naming it.
    let bad = r#"[ { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.9, "r_block": 0.9,
                     "t_block": { "lambda_nm": [450, 650], "values": [0.1, 0.3] } } ]"#;
    let json = cavity(r#"{ "type": "absorber" }"#, bad, None, 1000, "");
    let e = lightguide::device::Device::from_json(&json, "test.json", std::path::Path::new("."))
        .expect_err("creates light at 650 nm")
        .to_string();
    assert!(
        e.contains("bodies[0].films.+z[0].r_block") && e.contains("650 nm"),
        "{e}"
    );
}

/// A measured film (BTDF and BRDF tables) that transmits τ and reflects ρ,
/// both Lambertian (f = τ/π, ρ/π), over a black-floored cavity: the upward
/// LED's light meets it once, so τ of the watt leaves the top, with the
/// cosine law in the far field; over a white floor, the luminance map of the
/// top read backward through the film (its BTDF sampled by the path) agrees
/// with the forward-only estimate, which a Lambertian exit makes unbiased.
#[test]
fn a_measured_lambertian_film_transmits_tau_with_the_cosine_law() {
    let dir = tempfile::tempdir().unwrap();
    let (tau, rho) = (0.55, 0.3);
    let table = |f: f64| {
        let mut s = String::from("theta_in_deg,theta_out_deg,dphi_deg,brdf_per_sr\n");
        for a in [0.0, 30.0, 60.0, 89.0] {
            for b in [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0] {
                for p in [0.0, 90.0, 180.0] {
                    s.push_str(&format!("{a},{b},{p},{}\n", f / std::f64::consts::PI));
                }
            }
        }
        s
    };
    std::fs::write(dir.path().join("t.csv"), table(tau)).unwrap();
    std::fs::write(dir.path().join("r.csv"), table(rho)).unwrap();
    let film = r#"[ { "type": "measured", "btdf": "t.csv", "brdf": "r.csv" } ]"#;
    let json = cavity(r#"{ "type": "absorber" }"#, film, None, 200_000, "");
    let run = run_json_in(&json, dir.path(), Default::default());
    let top = run.escaped("cavity.+z");
    assert!(
        (top.mean - tau).abs() <= 4.0 * top.std_err + 1e-9,
        "{top:?} vs τ = {tau}"
    );
    let bins = &run.result.far_fields[0];
    for b in (0..bins.len()).step_by(bins.n_phi) {
        let j = b / bins.n_phi;
        let exact = tau * cosine_share(bins, b, 10.0);
        let sim = run.result.stats.get(run.result.layout.far_field(
            0,
            lightguide::tally::Unit::W,
            b,
        ));
        assert!(
            (sim.mean - exact).abs() <= 4.0 * sim.std_err + 1e-9,
            "ring {j}: {sim:?} vs {exact}"
        );
    }
    // A white floor lit by a downward LED under the film (so that all the
    // light the film sees has left the floor: backward paths cannot see a
    // source directly), a map of the top: backward (the floor's surface
    // queries, reached through the film's BTDF) against forward-only, over
    // the whole face.
    let map = r#""observers": [ { "type": "luminance_map", "name": "top", "face": "cavity.+z", "cells": [4, 4], "queries_per_cell": 16, "forward_cone_deg": 10 } ]"#;
    let down = r#"{ "type": "led", "name": "led", "position": [0, 0, 0.9], "direction": [0, 0, -1], "up": [0, 1, 0], "size": [2, 2],
       "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } }"#;
    let json = cavity(r#"{ "type": "lambertian", "reflectance": 0.8 }"#, film, Some(down), 400_000, "")
        .replace(r#""observers": [ { "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 } ]"#, map);
    let run = run_json_in(&json, dir.path(), Default::default());
    let mean = |e: lightguide::tally::Estimator| {
        let (mut m, mut v) = (0.0, 0.0);
        for c in 0..16 {
            let x =
                run.result
                    .stats
                    .get(run.result.layout.map(0, e, lightguide::tally::Unit::W, c));
            m += x.mean / 16.0;
            v += x.std_err.powi(2) / 256.0;
        }
        (m, v.sqrt())
    };
    let est = run.result.plan.luminance_maps[0].clone();
    let (b, f) = (
        mean(lightguide::tally::Estimator::Point),
        mean(lightguide::tally::Estimator::Forward),
    );
    let (b, f) = if est.contains("surface") || est.contains("point") {
        (b, f)
    } else {
        (b, f)
    };
    assert!(
        (b.0 - f.0).abs() <= 4.0 * (b.1 * b.1 + f.1 * f.1).sqrt(),
        "face mean backward {b:?} vs forward-only {f:?} ({est})"
    );
    assert!(b.1 < 0.03 * b.0 && f.1 < 0.03 * f.0, "{b:?} {f:?}");
    // A film that would send out more than it receives is refused by path.
    std::fs::write(dir.path().join("big.csv"), table(0.8)).unwrap();
    let bad = cavity(
        r#"{ "type": "absorber" }"#,
        r#"[ { "type": "measured", "btdf": "big.csv", "brdf": "r.csv" } ]"#,
        None,
        1000,
        "",
    );
    let p = dir.path().join("bad.json");
    std::fs::write(&p, bad).unwrap();
    let o = lg(&["check", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("bodies[0].films.+z[0]")
            && err.contains("more than arrives"),
        "{err}"
    );
}

/// Light a backward path cannot meet (straight from the LED through the
/// film, no medium, no diffuse bounce) is measured and warned of: with the
/// LED facing the diffuser film, the backward map of the top reads low by
/// just that share against the forward-only estimate.
#[test]
fn light_no_backward_path_can_see_is_measured_and_warned_of() {
    let film = r#"[ { "type": "diffuser", "thickness_mm": 0.1, "sigma_s": 20, "g": 0.0 } ]"#;
    let map = r#""observers": [ { "type": "luminance_map", "name": "top", "face": "cavity.+z", "cells": [4, 4], "queries_per_cell": 16, "forward_cone_deg": 10 } ]"#;
    let json = cavity(r#"{ "type": "lambertian", "reflectance": 0.8 }"#, film, None, 400_000, "").replace(
        r#""observers": [ { "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 } ]"#,
        map,
    );
    let run = run_json(&json, 0);
    let w = lightguide::warnings::direct_light_warnings(&run.device, &run.scene, &run.result);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("map \"top\"") && w[0].contains("forward-only"),
        "{}",
        w[0]
    );
    let l = &run.result.layout;
    let f = run.face("cavity.+z");
    let escaped = run
        .result
        .stats
        .get(l.escaped(lightguide::tally::Unit::W, f))
        .mean;
    let direct = run
        .result
        .stats
        .get(l.escaped_direct(lightguide::tally::Unit::W, f));
    let share = direct.mean / escaped;
    let mean = |e: lightguide::tally::Estimator| {
        let (mut m, mut v) = (0.0, 0.0);
        for c in 0..16 {
            let x = run
                .result
                .stats
                .get(l.map(0, e, lightguide::tally::Unit::W, c));
            m += x.mean / 16.0;
            v += x.std_err.powi(2) / 256.0;
        }
        (m, v.sqrt())
    };
    let (b, fw) = (
        mean(lightguide::tally::Estimator::Point),
        mean(lightguide::tally::Estimator::Forward),
    );
    let deficit = 1.0 - b.0 / fw.0;
    let se = (b.0 / fw.0) * ((b.1 / b.0).powi(2) + (fw.1 / fw.0).powi(2)).sqrt();
    assert!(share > 0.3, "the LED faces the film: {share}");
    assert!(
        (deficit - share).abs() <= 4.0 * se + 4.0 * direct.std_err / escaped,
        "backward reads {deficit:.4} low, the unseen share is {share:.4} (± {se:.4})"
    );
}
