//! ABg scatter finishes: a beam on an ABg plate sends into each far-field
//! bin the flux ∫ BSDF cos θ dω of that bin (χ² over the bins, the BSDF
//! integrated independently on a fine grid); with g = 0 the model is the
//! Lambertian of ρ = πA/(B + 1), so a guide over such a sheet gives the same
//! map cell by cell — the backward pass scatters through the sheet where
//! the Lambertian's ends in a surface query — and the same efficiency; a
//! model reflecting more than it receives is refused naming its field.

mod common;

use common::{
    assert_far_field_follows, assert_same_guide, beam_on_plate, guide_over_sheet, lg, run_json,
};

#[test]
fn a_beam_on_an_abg_plate_fills_the_far_field_as_the_bsdf_says() {
    let (a, b, g, spec) = (0.02, 0.04, 1.8, 0.1);
    let finish =
        format!(r#"{{ "type": "abg", "a": {a}, "b": {b}, "g": {g}, "specular": {spec} }}"#);
    let run = run_json(&beam_on_plate(&finish, 30.0), 0);
    // β₀ = (sin 30°, 0): the beam travels toward +x.
    let beta0 = [30f64.to_radians().sin(), 0.0];
    let bsdf = |th: f64, ph: f64| {
        let beta = [th.sin() * ph.cos(), th.sin() * ph.sin()];
        let d = ((beta[0] - beta0[0]).powi(2) + (beta[1] - beta0[1]).powi(2)).sqrt();
        a / (b + d.powf(g))
    };
    // The specular 10 % goes to (30°, φ 0).
    let per = assert_far_field_follows(
        &run,
        bsdf,
        |j, k| if j == 3 && k == 0 { spec } else { 0.0 },
        60,
    );
    eprintln!("χ²/bin {per:.3}");
}

#[test]
fn abg_with_g_zero_is_the_lambertian_of_rho_pi_a_over_b_plus_one() {
    // The same physics two ways. The Lambertian sheet's backward paths bounce
    // off it 4 times before a surface query (`surface_depth`), as the ABg
    // sheet's always do (it has no surface query), so the two maps share
    // their kernels' bias (paths bouncing 5 times and more aside) and must
    // agree cell by cell; the forward-only estimate (a cone of 10°, kernel-
    // free) must agree too, and the efficiency. (With surface queries at the
    // first bounce the maps differ by χ²/cell 1.4–2.5: the surface kernel's
    // bias near the LED, which is not the ABg model's.)
    let (a, b) = (0.25, 0.05);
    let rho = std::f64::consts::PI * a / (b + 1.0);
    let lamb = run_json(
        &guide_over_sheet(
            &format!(r#"{{ "type": "lambertian", "reflectance": {rho} }}"#),
            4,
        ),
        0,
    );
    let abg = run_json(
        &guide_over_sheet(
            &format!(r#"{{ "type": "abg", "a": {a}, "b": {b}, "g": 0 }}"#),
            4,
        ),
        0,
    );
    assert_same_guide(&lamb, &abg);
}

#[test]
fn an_abg_model_reflecting_more_than_it_receives_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("p.json");
    std::fs::write(
        &p,
        r#"{ "name": "p", "ambient": "vacuum",
  "bodies": [ { "name": "plate", "shape": { "type": "box", "center": [0, 0, 0], "size": [10, 10, 2] }, "faces": { "+z": { "type": "abg", "a": 0.5, "b": 0.1, "g": 0 } }, "finish": { "type": "absorber" } } ],
  "sources": [ { "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1], "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ] }"#,
    )
    .unwrap();
    let o = lg(&["check", p.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("bodies[0].faces.+z")
            && err.contains("more than arrives"),
        "{err}"
    );
}
