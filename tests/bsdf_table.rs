//! Measured BRDF tables (`bsdf` finishes): a constant table f = ρ/π is the
//! Lambertian of ρ — a guide over such a sheet gives the same map cell by
//! cell and the same efficiency; a beam on a lobed table sends into each
//! far-field bin what the table's model holds there (integrated over the
//! bin on a fine grid, independently of the sampler's cell masses); tables
//! that create light, break reciprocity or miss a column are refused naming
//! the field and the file.

mod common;

use std::path::Path;

use common::{
    assert_far_field_follows, assert_same_guide, beam_on_plate, guide_over_sheet, lg, run_json_in,
};

const TI: [f64; 7] = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 85.0];
const TO: [f64; 10] = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];
const DP: [f64; 7] = [0.0, 30.0, 60.0, 90.0, 120.0, 150.0, 180.0];

fn write_table(dir: &Path, name: &str, f: impl Fn(f64, f64, f64) -> f64) {
    let mut s = String::from("theta_in_deg,theta_out_deg,dphi_deg,brdf_per_sr\n");
    for a in TI {
        for b in TO {
            for p in DP {
                s.push_str(&format!("{a},{b},{p},{}\n", f(a, b, p)));
            }
        }
    }
    std::fs::write(dir.join(name), s).unwrap();
}

#[test]
fn a_constant_table_is_the_lambertian_of_pi_f() {
    let dir = tempfile::tempdir().unwrap();
    let rho = 0.75;
    write_table(dir.path(), "flat.csv", |_, _, _| rho / std::f64::consts::PI);
    // As tests/abg.rs: the Lambertian's backward paths bounce 4 times before
    // a surface query, as the table's always go on.
    let sheet = format!(r#"{{ "type": "lambertian", "reflectance": {rho} }}"#);
    let lamb = run_json_in(&guide_over_sheet(&sheet, 4), dir.path(), Default::default());
    let table = run_json_in(
        &guide_over_sheet(r#"{ "type": "bsdf", "file": "flat.csv" }"#, 4),
        dir.path(),
        Default::default(),
    );
    assert_same_guide(&lamb, &table);
}

/// The model's value at (θ_out, Δφ) for an incidence on a table node: the
/// mean of the four corners of the cell it lies in.
fn model(f: &impl Fn(f64, f64, f64) -> f64, ti: f64, to: f64, dp: f64) -> f64 {
    let j = TO.partition_point(|&x| x <= to).clamp(1, TO.len() - 1);
    let k = DP.partition_point(|&x| x <= dp).clamp(1, DP.len() - 1);
    0.25 * (f(ti, TO[j - 1], DP[k - 1])
        + f(ti, TO[j], DP[k - 1])
        + f(ti, TO[j - 1], DP[k])
        + f(ti, TO[j], DP[k]))
}

#[test]
fn a_beam_on_a_lobed_table_fills_the_far_field_as_the_table_says() {
    let dir = tempfile::tempdir().unwrap();
    // A forward lobe: stronger toward the specular side (Δφ 0) and toward
    // grazing; reciprocal (symmetric in θ_in, θ_out), TIS < 1.
    let f = |a: f64, b: f64, p: f64| {
        let (a, b, p) = (a.to_radians(), b.to_radians(), p.to_radians());
        0.06 + 0.05 * (1.0 + p.cos()) * (a.sin() * b.sin())
    };
    write_table(dir.path(), "lobe.csv", f);
    let run = run_json_in(
        &beam_on_plate(r#"{ "type": "bsdf", "file": "lobe.csv" }"#, 30.0),
        dir.path(),
        Default::default(),
    );
    // φ from +x, the specular side (the beam travels toward +x): Δφ = |φ|
    // folded into 0…180°.
    let per = assert_far_field_follows(
        &run,
        |th, ph| {
            let d = ph.to_degrees().rem_euclid(360.0);
            let d = if d > 180.0 { 360.0 - d } else { d };
            model(&f, 30.0, th.to_degrees(), d)
        },
        |_, _| 0.0,
        90,
    );
    eprintln!("χ²/bin {per:.3}");
}

#[test]
fn bad_tables_are_refused_naming_the_field_and_the_file() {
    let dir = tempfile::tempdir().unwrap();
    write_table(dir.path(), "bright.csv", |_, _, _| 0.5);
    write_table(dir.path(), "skew.csv", |a, b, _| {
        0.1 + 0.1 * (a - b).max(0.0) / 85.0
    });
    std::fs::write(
        dir.path().join("cols.csv"),
        "theta_in_deg,theta_out_deg,brdf_per_sr\n0,0,0.1\n",
    )
    .unwrap();
    for (file, want) in [
        ("bright.csv", "more than arrives"),
        ("skew.csv", "not reciprocal"),
        ("cols.csv", "no column \"dphi_deg\""),
        ("missing.csv", "missing.csv"),
    ] {
        let json = format!(
            r#"{{ "name": "p", "ambient": "vacuum",
          "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 2] }}, "finish": {{ "type": "bsdf", "file": "{file}" }} }} ],
          "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ] }}"#
        );
        let p = dir.path().join("p.json");
        std::fs::write(&p, json).unwrap();
        let o = lg(&["check", p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success()
                && err.contains("bodies[0].finish.file")
                && err.contains(file)
                && err.contains(want),
            "{file}: {err:?} should say {want:?}"
        );
    }
}
