//! A face's luminance against viewing angle (results/viewing.rs) against a
//! closed form: a Lambertian reflector of reflectance ρ and area A that
//! takes a flux Φ has the face-averaged luminance L = ρΦ/(πA) in every
//! direction, so both planes read it at every angle out to 80° (within each
//! bin's error), and the luminance never falls to half (no half-luminance
//! angle). A far field of one face sees only that face's light.

mod common;

use common::*;
use lightguide::results::viewing::viewing_angle;

const PLATE: &str = r#"{ "name": "plate", "ambient": "vacuum",
  "bodies": [ { "name": "plate", "shape": { "type": "box", "center": [0, 0, 0], "size": [40, 20, 2] },
                "finish": { "type": "absorber" }, "faces": { "+z": { "type": "lambertian", "reflectance": 0.8 } } },
              { "name": "other", "shape": { "type": "box", "center": [40, 0, -5], "size": [10, 10, 2] },
                "finish": { "type": "lambertian", "reflectance": 0.9 } } ],
  "sources": [ { "type": "beam", "name": "b", "position": [0, 0, 10], "direction": [0, 0, -1],
                 "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "w": 1 } },
               { "type": "beam", "name": "c", "position": [40, 0, 10], "direction": [0, 0, -1],
                 "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "far_field", "name": "va", "face": "plate.+z", "theta_step_deg": 5, "phi_step_deg": 15 } ],
  "simulation": { "rays": 400000, "batches": 20, "seed": 1 } }"#;

#[test]
fn a_lambertian_face_is_equally_bright_at_every_viewing_angle() {
    let run = run_json(PLATE, 2);
    let r = &run.result;
    let v = viewing_angle(&run.device, r, 0).expect("a face's far field");
    assert_eq!(v.face, "plate.+z");
    // Φ: the first beam's luminous flux, half of all, all of it on the
    // plate's +z face. The second beam lights another body beside the plate
    // and below its top, which no light from the plate reaches and whose
    // light reaches the plate's top nowhere: its light must not count.
    let lm = r
        .stats
        .get(r.layout.emitted(lightguide::tally::Unit::Lm))
        .mean;
    let closed = 0.8 * 0.5 * lm / (std::f64::consts::PI * 800e-6);
    let mut chi2 = 0.0;
    let mut n = 0;
    for c in [&v.horizontal, &v.vertical] {
        assert_eq!(c.theta_deg.first(), Some(&-80.0));
        for (t, l) in c.theta_deg.iter().zip(&c.luminance_cd_m2) {
            let z = (l.mean - closed) / l.std_err;
            assert!(z.abs() < 4.5, "θ {t}°: {l:?} against {closed}");
            chi2 += z * z;
            n += 1;
        }
        assert_eq!(c.half_luminance_deg, [None, None]);
    }
    chi2 /= n as f64;
    assert!((0.5..1.6).contains(&chi2), "χ² per angle {chi2} over {n}");
}

/// A spot (a far field of a disc of one face, a luminance meter's field):
/// the pencil beam's light leaves the plate from one point, so a spot of
/// radius r around it reads L = ρΦ/(π·πr²) at every viewing angle, and a
/// spot beside it reads nothing; a spot that would spill off the face is
/// refused by path.
#[test]
fn a_spot_reads_the_luminance_of_its_own_disc() {
    let spots = PLATE.replace(
        r#""observers": [ { "type": "far_field", "name": "va", "face": "plate.+z", "theta_step_deg": 5, "phi_step_deg": 15 } ],"#,
        r#""observers": [ { "type": "far_field", "name": "centre", "face": "plate.+z", "spot": { "uv": [0.5, 0.5], "radius_mm": 5 }, "theta_step_deg": 5, "phi_step_deg": 15 },
                        { "type": "far_field", "name": "aside", "face": "plate.+z", "spot": { "uv": [0.2, 0.5], "radius_mm": 5 }, "theta_step_deg": 5, "phi_step_deg": 15 } ],"#,
    );
    assert_ne!(spots, PLATE);
    let run = run_json(&spots, 2);
    let r = &run.result;
    let lm = r
        .stats
        .get(r.layout.emitted(lightguide::tally::Unit::Lm))
        .mean;
    let area_m2 = std::f64::consts::PI * 25e-6;
    let closed = 0.8 * 0.5 * lm / (std::f64::consts::PI * area_m2);
    let centre = viewing_angle(&run.device, r, 0).expect("a spot's far field");
    assert!(centre.face.contains("spot of 5 mm"), "{}", centre.face);
    let aside = viewing_angle(&run.device, r, 1).expect("a spot's far field");
    for c in [&centre.horizontal, &centre.vertical] {
        for (t, l) in c.theta_deg.iter().zip(&c.luminance_cd_m2) {
            assert!(
                (l.mean - closed).abs() < 4.5 * l.std_err,
                "θ {t}°: {l:?} against {closed}"
            );
        }
    }
    for c in [&aside.horizontal, &aside.vertical] {
        assert!(c.luminance_cd_m2.iter().all(|l| l.mean == 0.0));
    }
    let spill = spots.replace(r#""uv": [0.2, 0.5]"#, r#""uv": [0.05, 0.5]"#);
    let e = lightguide::device::Device::from_json(&spill, "t.json", std::path::Path::new("."))
        .expect_err("off the face")
        .to_string();
    assert!(
        e.contains("observers[1].spot") && e.contains("must lie on it"),
        "{e}"
    );
}

/// The conoscope (`conoscope: true`) of the same Lambertian face: every bin
/// out to 80°, not only the two planes, reads ρΦ/(πA) (χ² per bin near 1),
/// its colour is the source's everywhere, and its files are written.
#[test]
fn a_lambertian_face_fills_the_conoscope_evenly() {
    let json = PLATE.replace(
        r#""theta_step_deg": 5, "phi_step_deg": 15 }"#,
        r#""theta_step_deg": 10, "phi_step_deg": 30, "conoscope": true }"#,
    );
    let run = run_json(&json, 2);
    let r = &run.result;
    let v = viewing_angle(&run.device, r, 0).expect("a face's far field");
    let c = v.conoscope.as_ref().expect("asked for");
    assert_eq!(
        c.theta_deg,
        vec![0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0]
    );
    assert_eq!(c.phi_deg.len(), 12);
    let lm = r
        .stats
        .get(r.layout.emitted(lightguide::tally::Unit::Lm))
        .mean;
    let closed = 0.8 * 0.5 * lm / (std::f64::consts::PI * 800e-6);
    let (normal_u, normal_v) = (c.u_prime[0][0].mean, c.v_prime[0][0].mean);
    let (mut chi2, mut n) = (0.0, 0);
    for j in 0..c.theta_deg.len() {
        for k in 0..c.phi_deg.len() {
            let l = c.luminance_cd_m2[j][k];
            let z = (l.mean - closed) / l.std_err;
            assert!(
                z.abs() < 5.0,
                "θ {}°, φ {}°: {l:?} against {closed}",
                c.theta_deg[j],
                c.phi_deg[k]
            );
            if j > 0 || k == 0 {
                chi2 += z * z;
                n += 1;
            }
            // One white beam, a grey reflector: one colour everywhere.
            let du = (c.u_prime[j][k].mean - normal_u).abs();
            let dv = (c.v_prime[j][k].mean - normal_v).abs();
            assert!(
                du < 5.0 * c.u_prime[j][k].std_err + 1e-9
                    && dv < 5.0 * c.v_prime[j][k].std_err + 1e-9
            );
        }
    }
    let per = chi2 / n as f64;
    assert!(
        (per - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(),
        "χ² per bin {per} over {n}"
    );
    // The CLI writes the CSV (a row per bin) and the picture.
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(&dev, &json).unwrap();
    let out = t.path().join("out");
    ok(&[
        "simulate",
        dev.to_str().unwrap(),
        "-q",
        "--out",
        out.to_str().unwrap(),
    ]);
    let rows = read_csv(&out.join("conoscope-va.csv"));
    assert_eq!(rows.len(), 9 * 12);
    assert!(out.join("conoscope-va.png").exists());
    // A conoscope without a face is refused by path.
    let bad = PLATE.replace(r#""face": "plate.+z", "#, "").replace(
        r#""phi_step_deg": 15 }"#,
        r#""phi_step_deg": 15, "conoscope": true }"#,
    );
    std::fs::write(&dev, bad).unwrap();
    let o = lg(&["check", dev.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("observers[0].conoscope"),
        "{err}"
    );
}
