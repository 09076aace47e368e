//! Finishes with a reflectance tabulated over wavelength: a white plate that
//! is not white at 400 nm, lit by a white LED beam, has L = ρ(λ) E(λ)/π at
//! every wavelength — in W, lm and X, Z (so its colour) — from the backward
//! pass (surface queries that count bounces off the table and weigh them at
//! each photon's λ), from the forward pass (reflected flux), and through a
//! mirror's bounces; a refused table names its field.

mod common;

use common::{lg, run_json};
use lightguide::spectral::spectrum::Tabulated;
use lightguide::spectral::{KM_LM_PER_W, Spectrum, WhiteLed, photopic_v, xyz_bar};
use lightguide::tally::{Estimate, Estimator, Unit};

const TABLE: &str =
    r#"{ "lambda_nm": [380, 420, 480, 560, 780], "values": [0.15, 0.35, 0.8, 0.92, 0.95] }"#;

fn rho(l: f64) -> f64 {
    let t = [
        (380.0, 0.15),
        (420.0, 0.35),
        (480.0, 0.8),
        (560.0, 0.92),
        (780.0, 0.95),
    ];
    lightguide::spectral::table::interpolate(&t, l)
}

fn white() -> Tabulated {
    match Spectrum::white_led(WhiteLed::Cool) {
        Spectrum::Tabulated(t) => t,
        _ => unreachable!(),
    }
}

/// The map's mean over its centre cells in one unit.
fn centre(run: &common::Run, u: Unit) -> Estimate {
    let k = 4.0;
    let (mut v, mut e) = (0.0, 0.0);
    for c in [44, 45, 54, 55] {
        let x = run
            .result
            .stats
            .get(run.result.layout.map(0, Estimator::Point, u, c));
        v += x.mean / k;
        e += x.std_err.powi(2) / (k * k);
    }
    Estimate {
        mean: v,
        std_err: e.sqrt(),
    }
}

#[test]
fn a_tabulated_white_plate_has_luminance_rho_of_lambda_e_over_pi() {
    let radius = 40.0f64;
    let json = format!(
        r#"{{
      "name": "plate", "ambient": "vacuum",
      "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 2] }}, "finish": {{ "type": "lambertian", "reflectance": {TABLE} }} }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "radius": {radius},
                     "spectrum": {{ "type": "white_led", "variant": "cool" }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "plate.+z", "cells": [10, 10], "radius_mm": 3, "forward_cone_deg": 0, "queries_per_cell": 8 }} ],
      "simulation": {{ "rays": 400000, "batches": 20, "seed": 9 }}
    }}"#
    );
    let run = run_json(&json, 0);
    let s = white();
    let e_w = 1.0 / (std::f64::consts::PI * radius * radius);
    let pi = std::f64::consts::PI;
    // Each unit's L = E/π · ⟨g ρ⟩ over the source spectrum, g = 1, Km V, Km x̄, Km z̄.
    for (u, g) in [
        (Unit::W, Box::new(|_: f64| 1.0) as Box<dyn Fn(f64) -> f64>),
        (Unit::Lm, Box::new(|l| KM_LM_PER_W * photopic_v(l))),
        (Unit::X, Box::new(|l| KM_LM_PER_W * xyz_bar(l)[0])),
        (Unit::Z, Box::new(|l| KM_LM_PER_W * xyz_bar(l)[2])),
    ] {
        let exact = e_w / pi * s.mean_of(|l| g(l) * rho(l));
        let got = centre(&run, u);
        eprintln!(
            "{u:?}: {:.5e} ± {:.1e} vs {exact:.5e}",
            got.mean, got.std_err
        );
        assert!(
            (got.mean - exact).abs() <= 4.0 * got.std_err + 1e-3 * exact,
            "{u:?}: {} ± {} vs ρ(λ)E/π {exact}",
            got.mean,
            got.std_err
        );
        assert!(got.std_err < 0.02 * exact);
    }
    // A table is not its value at 555 nm: a constant ρ(555) would read 3 %
    // (W) and more in Z (blue) away from the table.
    let w = centre(&run, Unit::W).mean;
    let flat = e_w / pi * rho(555.0);
    assert!(
        (w - flat).abs() > 10.0 * centre(&run, Unit::W).std_err,
        "{w} vs flat {flat}"
    );
    // The forward pass: the flux the plate sends back up, ∫ρS/∫S of the beam.
    let l = &run.result.layout;
    let absorbed = run.result.stats.get(l.absorbed_surface(Unit::W, 0));
    let absorbed_exact = 1.0 - s.mean_of(rho);
    assert!(
        (absorbed.mean - absorbed_exact).abs() <= 4.0 * absorbed.std_err + 1e-9,
        "absorbed {absorbed:?} vs 1 − ⟨ρ⟩ = {absorbed_exact}"
    );
}

#[test]
fn a_tabulated_mirror_under_a_lambertian_floor_weighs_each_bounce() {
    // A diffuse floor (ρ_d = 0.5) lit by a white beam, seen in a tabulated
    // mirror 400 mm above it: the map on the mirror reads ρ_m(λ) times the
    // floor's luminance at every wavelength — the backward path counts the
    // mirror bounce and each photon weighs it at its own λ. (The mirror sends
    // 0.7 % of the floor's light back to it, ρ_m-coloured: a 0.05 % shift.)
    let json = format!(
        r#"{{
      "name": "mirror", "ambient": "vacuum",
      "bodies": [
        {{ "name": "floor", "shape": {{ "type": "box", "center": [0, 0, -1], "size": [1000, 1000, 2] }}, "finish": {{ "type": "lambertian", "reflectance": 0.5 }} }},
        {{ "name": "mirror", "shape": {{ "type": "box", "center": [0, 0, 400], "size": [60, 60, 2] }}, "faces": {{ "-z": {{ "type": "mirror", "reflectance": {TABLE} }} }}, "finish": {{ "type": "absorber" }} }}
      ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [-300, 0, 100], "direction": [0.9486833, 0, -0.3162278], "radius": 60,
                     "spectrum": {{ "type": "white_led", "variant": "cool" }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "m", "face": "mirror.-z", "cells": [6, 6], "radius_mm": 4, "forward_cone_deg": 0, "queries_per_cell": 8, "view": [0, 0, -1] }} ],
      "simulation": {{ "rays": 400000, "batches": 20, "seed": 3 }}
    }}"#
    );
    let run = run_json(&json, 0);
    let s = white();
    let (mut w, mut lm, mut var) = (0.0, 0.0, 0.0f64);
    for c in 0..36 {
        let l = &run.result.layout;
        let a = run.result.stats.get(l.map(0, Estimator::Point, Unit::W, c));
        let b = run
            .result
            .stats
            .get(l.map(0, Estimator::Point, Unit::Lm, c));
        w += a.mean;
        lm += b.mean;
        var += a.std_err.powi(2);
    }
    let rel = var.sqrt() / w;
    assert!(
        w > 0.0 && rel < 0.01,
        "the mirror shows the floor: W {w}, relative SE {rel}"
    );
    // The floor is lit by the white beam (ρ_d flat): the mirror's light has
    // the spectrum S ρ_m, so lm/W = Km ⟨V ρ_m⟩ / ⟨ρ_m⟩.
    let k_exact = KM_LM_PER_W * s.mean_of(|l| photopic_v(l) * rho(l)) / s.mean_of(rho);
    let k_flat = s.mean_of(|l| KM_LM_PER_W * photopic_v(l));
    let k = lm / w;
    eprintln!("lm/W {k:.2} vs {k_exact:.2} (a flat mirror: {k_flat:.2})");
    // lm and W come from the same photons: their ratio is far less noisy
    // than either (its noise is the wavelengths'), well inside 1 %.
    assert!(
        (k - k_exact).abs() < 0.01 * k_exact,
        "lm/W {k} vs {k_exact}"
    );
    assert!((k_exact - k_flat).abs() > 0.03 * k_flat);
}

#[test]
fn a_bad_reflectance_table_is_refused_naming_the_field() {
    let d = tempfile::tempdir().unwrap();
    for (table, want) in [
        (
            r#"{ "lambda_nm": [400, 380], "values": [0.5, 0.6] }"#,
            "reflectance.lambda_nm[1]",
        ),
        (
            r#"{ "lambda_nm": [400, 500], "values": [0.5, 1.2] }"#,
            "reflectance.values[1]",
        ),
        (
            r#"{ "lambda_nm": [400], "values": [0.5] }"#,
            "bodies[0].finish.reflectance",
        ),
    ] {
        let json = format!(
            r#"{{ "name": "p", "ambient": "vacuum",
          "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 2] }}, "finish": {{ "type": "lambertian", "reflectance": {table} }} }} ],
          "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ] }}"#
        );
        let p = d.path().join("p.json");
        std::fs::write(&p, json).unwrap();
        let o = lg(&["check", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && err.contains(want),
            "{err:?} should name {want}"
        );
    }
}
