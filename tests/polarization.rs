//! End-to-end polarization checks through the whole tracer: Fresnel with
//! polarized beams at Brewster's angle, the degree of polarization of single
//! Rayleigh scattering at 90°, and the analyser (Malus) tallies.

mod common;

use common::*;
use lightguide::results::far_field::FarFieldTable;
use lightguide::tally::Estimator;
use lightguide::tally::Unit;

fn brewster_device(pol: &str) -> String {
    // A beam in the x–z plane hits a glass block's top face at Brewster's angle.
    let n: f64 = 1.5;
    let th = n.atan();
    let (dx, dz) = (th.sin(), -th.cos());
    format!(
        r#"{{
      "name": "brewster", "ambient": "vacuum",
      "materials": {{ "glass": {{ "type": "constant", "n": {n} }} }},
      "bodies": [ {{ "name": "block", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 10] }}, "material": "glass",
                    "faces": {{ "-z": {{ "type": "absorber" }}, "+x": {{ "type": "absorber" }}, "-x": {{ "type": "absorber" }} }} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [{px}, 0, {pz}], "direction": [{dx}, 0, {dz}], "up": [0, 1, 0],
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }}, "polarization": {pol} }} ],
      "observers": [ {{ "type": "far_field", "name": "ff", "axis": [0, 0, 1], "phi_zero": [1, 0, 0], "analysers_deg": [0, 90] }} ],
      "simulation": {{ "rays": 20000, "batches": 10, "seed": 4, "polarization": "on" }}
    }}"#,
        px = -dx * 10.0,
        pz = 5.0 - dz * 10.0
    )
}

#[test]
fn p_polarized_light_is_not_reflected_at_brewsters_angle() {
    // Width axis s = up × direction lies in the plane of incidence: linear at
    // 0° is p, at 90° (along up = y) is s.
    let p = run_json(&brewster_device(r#"{ "linear_deg": 0 }"#), 0);
    let r_p = p.escaped("block.+z");
    assert_eq!(r_p.mean, 0.0, "p at Brewster: nothing reflected");
    let s = run_json(&brewster_device(r#"{ "linear_deg": 90 }"#), 0);
    let r_s = s.escaped("block.+z");
    let (n, th) = (1.5f64, 1.5f64.atan());
    let f = lightguide::optics::fresnel(th.cos(), 1.0, n);
    assert!(
        (r_s.mean - f.r_s()).abs() <= 4.0 * r_s.std_err + 1e-9,
        "{r_s:?} vs Rs = {}",
        f.r_s()
    );
    // The reflected s light (E along y) passes an analyser with its
    // transmission axis along y and none passes the one along x.
    let l = &s.result.layout;
    let total: f64 = (0..s.result.far_fields[0].len())
        .map(|b| s.result.stats.get(l.far_field(0, Unit::W, b)).mean)
        .sum();
    let up = s.result.stats.get(l.analyser_fraction(0, 1)).mean;
    let across = s.result.stats.get(l.analyser_fraction(0, 0)).mean;
    assert!(
        total > 0.0 && (up - 1.0).abs() < 1e-12 && across.abs() < 1e-12,
        "{up} {across}"
    );
    let u = run_json(&brewster_device(r#""unpolarized""#), 0);
    let r_u = u.escaped("block.+z");
    assert!((r_u.mean - 0.5 * f.r_s()).abs() <= 4.0 * r_u.std_err + 1e-9);
}

#[test]
fn single_rayleigh_scattering_polarizes_fully_at_90_degrees_and_analysers_obey_malus() {
    // A thin Rayleigh cloud (τ = 0.01) in index-matched "vacuum glass" lit along +z;
    // light scattered once to θ = 90° is polarized perpendicular to the
    // scattering plane, i.e. along e⊥ = −e_φ: q = Q/I = −1 in the e_θ frame.
    let json = r#"{
      "name": "rayleigh", "ambient": "vacuum",
      "media": { "r": { "sigma_s": 0.001, "phase": { "type": "rayleigh" } } },
      "bodies": [ { "name": "cloud", "shape": { "type": "box", "center": [0, 0, 0], "size": [10, 10, 10] }, "material": "vacuum", "medium": "r" } ],
      "sources": [ { "type": "beam", "name": "b", "position": [0, 0, -6], "direction": [0, 0, 1],
                     "spectrum": { "type": "monochromatic", "wavelength_nm": 450 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "far_field", "name": "ff", "axis": [0, 0, 1], "theta_step_deg": 10, "phi_step_deg": 30, "analysers_deg": [0, 90] } ],
      "simulation": { "rays": 2000000, "batches": 20, "seed": 8 }
    }"#;
    let run = run_json(json, 0);
    assert!(
        run.result.plan.polarized(),
        "auto switches Stokes on for a Rayleigh medium"
    );
    let l = &run.result.layout;
    let bins = &run.result.far_fields[0];
    let table = FarFieldTable::of(&run.device.far_fields[0], bins, &run.result, 0);
    let j = 9; // θ = 90°
    for k in 0..bins.n_phi {
        let (q, dolp) = (table.bin(j, k).q, table.bin(j, k).dolp);
        // The ±5° bin width mixes in θ ≠ 90°: DoLP = sin²θ/(1+cos²θ) averaged ≥ 0.99.
        assert!(
            q.mean < -0.985 && dolp.mean > 0.985,
            "φ bin {k}: q {q:?}, DoLP {dolp:?}"
        );
    }
    // Analysers along x and y: the unscattered beam (θ = 0) is unpolarized and
    // passes half through each.
    for a in 0..2 {
        let passed: f64 = (0..bins.n_phi)
            .map(|k| run.result.stats.get(l.far_field_analyser(0, a, k)).mean)
            .sum();
        let all: f64 = (0..bins.n_phi)
            .map(|k| run.result.stats.get(l.far_field(0, Unit::W, k)).mean)
            .sum();
        // (a few rays scattered by < 5° share the bin and are slightly polarized)
        assert!(
            (passed / all - 0.5).abs() < 1e-6,
            "analyser {a}: {passed} of {all}"
        );
    }
    let total = (0..bins.len())
        .map(|b| run.result.stats.get(l.far_field(0, Unit::W, b)).mean)
        .sum::<f64>();
    assert!((total - 1.0).abs() < 1e-9);
}

/// Far-field Stokes vectors are summed in one frame per bin (e_θ of the bin's
/// centre, phi_zero at the caps), so a bin's degree of polarization does not
/// depend on its width. Rayleigh-doped edge-lit slab, unpolarized LED: the
/// light leaving near the normal is partly polarized (an independent polarized
/// Monte Carlo gives DoLP 0.331 at the normal). Summed in each photon's own
/// e_θ(φ), a 90°-wide bin beside the pole read well below a 15°-wide one and
/// the pole cap read 0.19 at 10° bins.
#[test]
fn far_field_polarization_does_not_depend_on_the_bin_width() {
    let json = r#"{
      "name": "rayleigh-slab", "ambient": "vacuum",
      "materials": { "n149": { "type": "constant", "n": 1.49 } },
      "media": { "m": { "sigma_s": 0.03, "sigma_a": 0.001, "phase": { "type": "rayleigh" } } },
      "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }, "material": "n149", "medium": "m" } ],
      "sources": [ { "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
      "observers": [
        { "type": "far_field", "name": "wide", "axis": [0, 0, 1], "phi_zero": [1, 0, 0], "theta_step_deg": 10, "phi_step_deg": 90 },
        { "type": "far_field", "name": "narrow", "axis": [0, 0, 1], "phi_zero": [1, 0, 0], "theta_step_deg": 10, "phi_step_deg": 15 }
      ],
      "emitting_face": "slab.+z",
      "simulation": { "rays": 600000, "batches": 20, "seed": 4, "polarization": "on" }
    }"#;
    let run = run_json(json, 2);
    let tables: Vec<FarFieldTable> = (0..2)
        .map(|o| {
            FarFieldTable::of(
                &run.device.far_fields[o],
                &run.result.far_fields[o],
                &run.result,
                o,
            )
        })
        .collect();
    let dolp = |o: usize, bin: usize| tables[o].bins[bin].dolp;
    // The ring θ = 10° (5°…15°): the 90° bin centred on φ = 0 against the 15°
    // bin centred there (the wide observer has 4 φ bins, the narrow 24).
    let (wide, narrow) = (dolp(0, 4), dolp(1, 24));
    eprintln!(
        "DoLP θ = 10°: 90° bin {wide:?}, 15° bin {narrow:?}; cap {:?}",
        dolp(1, 0)
    );
    let tol = 4.0 * (wide.std_err.powi(2) + narrow.std_err.powi(2)).sqrt();
    assert!(
        narrow.mean > 0.2 && narrow.mean > 5.0 * narrow.std_err,
        "{narrow:?}"
    );
    assert!(
        (wide.mean - narrow.mean).abs() <= tol,
        "θ = 10°: 90° bin {wide:?}, 15° bin {narrow:?}"
    );
    // The pole cap (θ < 5°), one direction with one frame, is as polarized
    // as the ring beside it; the floor 0.03 allows for the two being
    // different directions (0–5° against 5–15°), not for the frame: summed in
    // each photon's own frame the cap read 0.10 against the ring's 0.32.
    let cap = dolp(1, 0);
    let tol = 4.0 * (cap.std_err.powi(2) + narrow.std_err.powi(2)).sqrt() + 0.03;
    assert!(
        (cap.mean - narrow.mean).abs() <= tol,
        "cap {cap:?}, ring {narrow:?}"
    );
}

#[test]
fn the_observers_fresnel_chain_polarizes_the_map_as_single_scattering_says() {
    // A wide collimated unpolarized beam along +x (radius 5 mm, over the
    // whole 8 × 4 mm entrance face) through a faint Rayleigh slab (n 1.49,
    // σ_s 0.0002: multiple scattering ≲ 0.3 %; absorbing walls but the −x
    // entrance and the +z top), its +z face seen 60° off the normal in the
    // x–z plane. Inside, that view runs 35.5° off the normal: a scattering
    // angle of 54.5°, whose light is polarized ⊥ to the scattering plane
    // (Q/I = −sin²θ/(1 + cos²θ) = −0.495), the s polarization of the top
    // face, which transmits less than p. Single scattering gives
    //   L = T_eff/n² ∫_0^{H/cos θ_i} σ_s p(θ) E(x_e − s sin θ_i) e^(−σ_s s) ds,
    //   T_eff = (T_p + T_s)/2 + (T_p − T_s)/2 · Q/I,
    // E(x) = T_in e^(−σ_s (x + L/2))/(π r²) the beam's irradiance inside,
    // averaged over each cell's exit points x_e. Dropping the chain
    // (Fresnel as (T_s + T_p)/2 backward, the phase matrix's first row
    // alone) read 1/0.954 of it.
    // Both ways of carrying the chain: the backward path's row (point–beam,
    // queries) and the column estimator's chain built from the exit (many
    // more forward rays: it scores collisions, rare in so faint a medium).
    for (estimator, rays) in [(Estimator::Beam, 60_000), (Estimator::Column, 12_000_000)] {
        chain_case(estimator, rays);
    }
}

fn chain_case(estimator: Estimator, rays: u64) {
    let n: f64 = 1.49;
    let ss = 0.0002;
    let (len, width, h, r) = (60.0f64, 8.0f64, 4.0f64, 5.0f64);
    let est = estimator.name();
    let json = format!(
        r#"{{
      "name": "chain", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": {n} }} }},
      "media": {{ "r": {{ "sigma_s": {ss}, "phase": {{ "type": "rayleigh" }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [{len}, {width}, {h}] }}, "material": "n149", "medium": "r",
                    "faces": {{ "-z": {{ "type": "absorber" }}, "+x": {{ "type": "absorber" }}, "-y": {{ "type": "absorber" }}, "+y": {{ "type": "absorber" }} }} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [-35, 0, 0], "direction": [1, 0, 0], "radius": {r},
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "view": [{vx}, 0, {vz}], "cells": [6, 1],
                       "radius_mm": 1.5, "progressive_alpha": 1, "estimator": "{est}", "forward_cone_deg": 0, "queries_per_cell": 600 }} ],
      "simulation": {{ "rays": {rays}, "batches": 20, "seed": 21, "polarization": "on" }}
    }}"#,
        vx = 60f64.to_radians().sin(),
        vz = 60f64.to_radians().cos(),
    );
    let run = run_json(&json, 0);
    let sin_i = 60f64.to_radians().sin() / n;
    let cos_i = (1.0 - sin_i * sin_i).sqrt();
    let theta = sin_i.acos(); // the beam (+x) against the inner view direction
    let p = 3.0 / (16.0 * std::f64::consts::PI) * (1.0 + theta.cos().powi(2));
    let q = -theta.sin().powi(2) / (1.0 + theta.cos().powi(2));
    let f = lightguide::optics::fresnel(cos_i, n, 1.0);
    let (ts, tp) = (1.0 - f.r_s(), 1.0 - f.r_p());
    let t_eff = 0.5 * (tp + ts) + 0.5 * (tp - ts) * q;
    let t_in = 1.0 - ((n - 1.0) / (n + 1.0)).powi(2);
    let e0 = t_in / (std::f64::consts::PI * r * r);
    // ∫_0^{s_max} e^(−σ s (1 − sin θ_i)) ds along the inner view ray.
    let k = ss * (1.0 - sin_i);
    let along = (1.0 - (-k * h / cos_i).exp()) / k;
    let dx = len / 6.0;
    let (mut sum, mut exact_sum, mut var) = (0.0, 0.0, 0.0);
    for i in 1..6 {
        // e^(−σ_s (x_e + L/2)) averaged over the cell's x_e.
        let x0 = i as f64 * dx;
        let decay = ((-ss * x0).exp() - (-ss * (x0 + dx)).exp()) / (ss * dx);
        let exact = t_eff / (n * n) * ss * p * e0 * decay * along;
        let m = run
            .result
            .stats
            .get(run.result.layout.map(0, estimator, Unit::W, i));
        eprintln!(
            "{est} cell {i}: {:.5e} ± {:.1e} vs single scattering {exact:.5e} ({:+.2} %)",
            m.mean,
            m.std_err,
            100.0 * (m.mean / exact - 1.0)
        );
        sum += m.mean;
        exact_sum += exact;
        var += m.std_err.powi(2);
    }
    let se = var.sqrt();
    eprintln!(
        "{est}, cells 1–5: {:+.2} % ± {:.2} % against single scattering; chainless value {:+.2} %",
        100.0 * (sum / exact_sum - 1.0),
        100.0 * se / exact_sum,
        100.0 * (0.5 * (tp + ts) / t_eff - 1.0)
    );
    assert!(se < 0.006 * exact_sum, "the test must be sharp: SE {se}");
    assert!(
        (sum - exact_sum).abs() <= 4.0 * se + 0.005 * exact_sum,
        "{sum} ± {se} vs {exact_sum}"
    );
}
