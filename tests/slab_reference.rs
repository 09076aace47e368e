//! The slab reference (tests/data/slab_rt.csv, adding–doubling):
//! a plane-parallel slab in vacuum lit by a normal, collimated, unpolarized
//! beam. Every row: total R and T within 4·SE + 1e-3 (README of the table).
//! The unscattered parts (R_spec, T_unscat) depend only on (n, τ): a run with
//! the same σ_t but albedo 0 scores exactly the never-scattered light.
//! The slab is 1 mm thick and 10 m wide; what leaves through its sides is
//! tallied and must be negligible.

mod common;

use common::*;

const FLOOR: f64 = 1e-3;

fn slab_json_pol(
    n: f64,
    sigma_s: f64,
    sigma_a: f64,
    g: f64,
    rays: u64,
    seed: u64,
    pol: &str,
) -> String {
    format!(
        r#"{{
  "name": "slab", "ambient": "vacuum",
  "materials": {{ "slab_n": {{ "type": "constant", "n": {n} }} }},
  "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": {sigma_a}, "phase": {{ "type": "hg", "g": {g} }} }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10000, 10000, 1] }},
                "material": "slab_n", "medium": "m" }} ],
  "sources": [ {{ "type": "beam", "name": "beam", "position": [0, 0, 1], "direction": [0, 0, -1],
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "simulation": {{ "rays": {rays}, "batches": 20, "seed": {seed}, "polarization": "{pol}" }}
}}"#
    )
}

struct Rt {
    r: lightguide::tally::Estimate,
    t: lightguide::tally::Estimate,
    lateral: f64,
}

fn run_slab(n: f64, albedo: f64, tau: f64, g: f64, rays: u64, seed: u64) -> Rt {
    run_slab_pol(n, albedo, tau, g, rays, seed, "auto")
}

fn run_slab_pol(n: f64, albedo: f64, tau: f64, g: f64, rays: u64, seed: u64, pol: &str) -> Rt {
    let json = slab_json_pol(n, albedo * tau, (1.0 - albedo) * tau, g, rays, seed, pol);
    let run = run_json(&json, 0);
    assert_eq!(run.result.plan.polarized(), pol == "on");
    let (bw, blm) = run.balance();
    assert!(
        bw.abs() < 1e-9 && blm.abs() < 1e-9,
        "flux balance {bw:e} {blm:e}"
    );
    let lateral: f64 = ["slab.+x", "slab.-x", "slab.+y", "slab.-y"]
        .iter()
        .map(|f| run.escaped(f).mean)
        .sum();
    Rt {
        r: run.escaped("slab.+z"),
        t: run.escaped("slab.-z"),
        lateral,
    }
}

fn check(what: &str, sim: lightguide::tally::Estimate, reference: f64, failures: &mut Vec<String>) {
    let tol = 4.0 * sim.std_err + FLOOR;
    let ok = (sim.mean - reference).abs() <= tol;
    eprintln!(
        "  {what:>40}: sim {:.5} ± {:.5}  ref {reference:.5}  {}",
        sim.mean,
        sim.std_err,
        if ok { "ok" } else { "FAIL" }
    );
    if !ok {
        failures.push(format!(
            "{what}: sim {:.6} ± {:.6} vs ref {reference:.6} (tol {tol:.6})",
            sim.mean, sim.std_err
        ));
    }
}

#[test]
fn slab_total_reflectance_and_transmittance_match_adding_doubling() {
    let rays = env_u64("LIGHTGUIDE_SLAB_RAYS", 1_000_000);
    let rows = read_csv(&reference("slab_rt.csv"));
    assert_eq!(rows.len(), 96);
    let mut failures = Vec::new();
    let mut max_lateral: f64 = 0.0;
    for (i, row) in rows.iter().enumerate() {
        let f = |k: &str| row[k].parse::<f64>().unwrap();
        let (n, a, tau, g) = (f("n_slab"), f("albedo"), f("tau"), f("g"));
        let rt = run_slab(n, a, tau, g, rays, 1000 + i as u64);
        let tag = format!("n={n} a={a} tau={tau} g={g}");
        check(&format!("{tag} R_total"), rt.r, f("R_total"), &mut failures);
        check(&format!("{tag} T_total"), rt.t, f("T_total"), &mut failures);
        max_lateral = max_lateral.max(rt.lateral);
    }
    eprintln!("largest lateral leakage through the slab's sides: {max_lateral:.2e} of the beam");
    assert!(
        max_lateral < 1e-4,
        "lateral leakage {max_lateral} is not negligible"
    );
    assert!(
        failures.is_empty(),
        "{} of 192 comparisons failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn slab_unscattered_light_matches_the_closed_forms() {
    let rays = env_u64("LIGHTGUIDE_SLAB_RAYS", 1_000_000);
    let rows = read_csv(&reference("slab_rt.csv"));
    let mut seen = std::collections::HashSet::new();
    let mut failures = Vec::new();
    for row in &rows {
        let f = |k: &str| row[k].parse::<f64>().unwrap();
        let (n, tau) = (f("n_slab"), f("tau"));
        if !seen.insert((row["n_slab"].clone(), row["tau"].clone())) {
            continue;
        }
        // Albedo 0 with the same σ_t: only never-scattered light escapes.
        let rt = run_slab(n, 0.0, tau, 0.0, rays, 7);
        check(
            &format!("n={n} tau={tau} R_spec"),
            rt.r,
            f("R_spec"),
            &mut failures,
        );
        check(
            &format!("n={n} tau={tau} T_unscat"),
            rt.t,
            f("T_unscat"),
            &mut failures,
        );
        // The closed form itself, as the reference README writes it.
        let r = ((n - 1.0) / (n + 1.0)).powi(2);
        let e = (-tau).exp();
        let r_spec = r + (1.0 - r).powi(2) * r * e * e / (1.0 - r * r * e * e);
        assert!((r_spec - f("R_spec")).abs() < 1e-6);
    }
    assert_eq!(seen.len(), 8);
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn slab_with_polarized_fresnel_tracing_matches_the_table() {
    // Stokes vectors through every Fresnel event (HG depolarizes), unpolarized
    // input: the reference README bounds the effect below 4e-4, inside the floor.
    let rays = env_u64("LIGHTGUIDE_SLAB_POL_RAYS", 200_000);
    let mut failures = Vec::new();
    for (i, row) in read_csv(&reference("slab_rt.csv")).iter().enumerate() {
        let f = |k: &str| row[k].parse::<f64>().unwrap();
        let (n, a, tau, g) = (f("n_slab"), f("albedo"), f("tau"), f("g"));
        if n == 1.0 {
            continue;
        }
        let rt = run_slab_pol(n, a, tau, g, rays, 5000 + i as u64, "on");
        let tag = format!("polarized n={n} a={a} tau={tau} g={g}");
        check(&format!("{tag} R_total"), rt.r, f("R_total"), &mut failures);
        check(&format!("{tag} T_total"), rt.t, f("T_total"), &mut failures);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
