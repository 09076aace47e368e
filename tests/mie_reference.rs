//! Mie against tests/data (miepython 3.3.0 cross-checked with BHMIE):
//! efficiencies to 1e-6 relative, phase function and Mueller ratios to 1e-5.

mod common;

use common::*;
use lightguide::media::mie::Mie;
use num_complex::Complex64 as C;

fn f(row: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    row[k].trim().parse().unwrap()
}

#[test]
fn efficiencies_match_the_table() {
    let rows = read_csv(&reference("mie_efficiencies.csv"));
    assert_eq!(rows.len(), 16);
    for r in &rows {
        let m = C::new(f(r, "m_re"), f(r, "m_im"));
        let mie = Mie::new(m, f(r, "x"));
        for (name, sim) in [
            ("Qext", mie.qext),
            ("Qsca", mie.qsca),
            ("Qback", mie.qback),
            ("g", mie.g),
        ] {
            let reference = f(r, name);
            let rel = (sim - reference).abs() / reference.abs().max(1e-300);
            assert!(
                rel < 1e-6,
                "m={m} x={}: {name} {sim:.10e} vs {reference:.10e} (rel {rel:.1e})",
                f(r, "x")
            );
        }
    }
}

#[test]
fn angular_tables_match() {
    for (file, m, x) in [
        ("mie_angular_m1.5_x5.csv", 1.5, 5.0),
        ("mie_angular_m1.33_x1.csv", 1.33, 1.0),
    ] {
        let mie = Mie::new(C::new(m, 0.0), x);
        for r in &read_csv(&reference(file)) {
            let th = f(r, "theta_deg").to_radians();
            let mu = th.cos();
            let p = mie.phase(mu);
            let pr = f(r, "p");
            assert!(
                ((p - pr) / pr).abs() < 1e-5,
                "{file} θ={}: p {p} vs {pr}",
                f(r, "theta_deg")
            );
            let [s11, s12, s33, s34] = mie.amplitudes(mu).mueller();
            for (name, sim) in [
                ("m12_over_m11", s12 / s11),
                ("m33_over_m11", s33 / s11),
                ("m34_over_m11", s34 / s11),
            ] {
                let reference = f(r, name);
                assert!(
                    (sim - reference).abs() < 1e-5,
                    "{file} θ={}: {name} {sim} vs {reference}",
                    f(r, "theta_deg")
                );
            }
        }
    }
}

/// The device's media as the scene builds them (Mie tables computed).
fn media_of(json: &str) -> Vec<lightguide::media::Medium> {
    let d = lightguide::device::Device::from_json(json, "t.json", std::path::Path::new("."))
        .unwrap_or_else(|e| panic!("{e}"));
    lightguide::scene::build_media(&d, "t.json").unwrap_or_else(|e| panic!("{e}"))
}

fn particle_device(particle_n: f64, host_n: f64, radius_um: f64, fv: f64, lambda: f64) -> String {
    format!(
        r#"{{
      "name": "beads",
      "materials": {{ "host": {{ "type": "constant", "n": {host_n} }} }},
      "media": {{ "beads": {{ "particles": {{ "index": {particle_n}, "radius_um": {radius_um}, "volume_fraction": {fv}, "host": "host" }} }} }},
      "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 100, 2] }}, "material": "host", "medium": "beads" }} ],
      "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 2], "direction": [0, 0, -1],
                     "spectrum": {{ "type": "monochromatic", "wavelength_nm": {lambda} }}, "flux": {{ "w": 1 }} }} ],
      "simulation": {{ "rays": 20000, "batches": 10 }}
    }}"#
    )
}

#[test]
fn particle_media_match_the_medium_table() {
    let rows = read_csv(&reference("mie_medium.csv"));
    assert_eq!(rows.len(), 18);
    for r in &rows {
        let json = particle_device(
            f(r, "particle_n"),
            f(r, "host_n"),
            f(r, "radius_um"),
            f(r, "volume_fraction"),
            f(r, "lambda_nm"),
        );
        let d = media_of(&json);
        let pm = d[0].particles.as_ref().unwrap();
        assert_eq!(pm.nodes.len(), 1);
        let node = &pm.nodes[0];
        let (mus, g) = (f(r, "mus_per_mm"), f(r, "g"));
        assert!(
            ((node.sigma_s - mus) / mus).abs() < 1e-4,
            "{r:?}: mus {}",
            node.sigma_s
        );
        assert!(((node.g - g) / g).abs() < 1e-4, "{r:?}: g {}", node.g);
        assert_eq!(node.sigma_a, 0.0);
        // The medium the tracer uses carries the same numbers.
        let l = f(r, "lambda_nm");
        assert!(((d[0].sigma_s.at(l) - mus) / mus).abs() < 1e-4);
        assert!(((d[0].phase.mean_cosine(l) - g) / g).abs() < 1e-4);
    }
}

#[test]
fn tabulated_mie_phase_function_is_interpolated_and_sampled_faithfully() {
    use lightguide::sampling::Rng;
    // 2 µm polystyrene beads in PMMA at 550 nm: x ≈ 34, a sharp forward peak.
    let json = particle_device(1.59, 1.49, 2.0, 1e-3, 550.0);
    let d = media_of(&json);
    let phase = &d[0].phase;
    let x = 2.0 * std::f64::consts::PI * 1.49 * 2.0e-3 / 550e-6;
    let mie = Mie::new(C::new(1.59 / 1.49, 0.0), x);
    // Between grid nodes the table stays within 1e-3 of the exact p(θ) relative to its peak.
    let peak = mie.phase(1.0);
    for k in 0..2000 {
        let th = std::f64::consts::PI * (k as f64 + 0.37) / 2000.0;
        let err = (phase.eval(550.0, th.cos()) - mie.phase(th.cos())).abs() / peak;
        assert!(
            err < 1e-3,
            "θ = {th}: interpolation error {err:e} of the peak"
        );
    }
    // Sampled ⟨cosθ⟩ against the Mie series g.
    let mut rng = Rng::stream(1, 0, 0);
    let n = 200_000;
    let cs: Vec<f64> = (0..n).map(|_| phase.sample_cos(550.0, &mut rng)).collect();
    let mean = cs.iter().sum::<f64>() / n as f64;
    let var = cs.iter().map(|c| (c - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!(
        (mean - mie.g).abs() < 4.0 * (var / n as f64).sqrt() + 2e-4,
        "{mean} vs g = {}",
        mie.g
    );
}

#[test]
fn wavelength_nodes_are_fine_enough() {
    // σ_s and g of 2 µm polystyrene beads in PMMA interpolated between the
    // default 10 nm nodes, against Mie at the midpoints: the interpolation
    // error stays below 1e-3 relative (under the noise of any practical run).
    let json = r#"{
      "name": "beads",
      "media": { "beads": { "particles": { "index": "polystyrene", "radius_um": 2.0, "volume_fraction": 1e-4, "host": "pmma" } } },
      "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [100, 100, 2] }, "material": "pmma", "medium": "beads" } ],
      "sources": [ { "type": "beam", "name": "b", "position": [0, 0, 2], "direction": [0, 0, -1],
                     "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "w": 1 } } ]
    }"#;
    let d = media_of(json);
    let m = &d[0];
    let pm = m.particles.as_ref().unwrap();
    let theta = lightguide::media::particles::theta_grid(60.0);
    for l in [405.0, 455.0, 555.0, 655.0, 755.0] {
        let (direct, _) = pm.particles.at(l, &theta);
        let s = m.sigma_s.at(l);
        assert!(
            (s / direct.sigma_s - 1.0).abs() < 1e-3,
            "λ {l}: σ_s {s} vs {}",
            direct.sigma_s
        );
        assert!(
            (m.phase.mean_cosine(l) / direct.g - 1.0).abs() < 1e-3,
            "λ {l}: g"
        );
    }
}
