//! IES LM-63-2002 and EULUMDAT export: write, read back with our readers and
//! with an independent implementation (the `eulumdat` crate), compare; an
//! LED takes its pattern from an IES file.

mod common;

use std::path::Path;

use common::*;
use lightguide::report::photometric::{from_far_field, parse_ies, parse_ldt};
use lightguide::run::RunOptions;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 2e-6 * a.abs().max(b.abs()) + 1e-12
}

#[test]
fn ies_and_ldt_round_trip_and_parse_independently() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices/edge-lit-panel.json");
    let run = run_file(
        &path,
        RunOptions {
            rays: Some(100_000),
            ..Default::default()
        },
    );
    let (device, scene, r) = (&run.device, &run.scene, &run.result);
    let dir = tempfile::tempdir().unwrap();
    lightguide::report::write_all(dir.path(), device, scene, r).unwrap();
    let expect = from_far_field(&device.far_fields[0], &r.far_fields[0], r, 0);
    let emitted_lm = r
        .stats
        .get(r.layout.emitted(lightguide::tally::Unit::Lm))
        .mean;

    // Our own readers.
    let ies_text = std::fs::read_to_string(dir.path().join("goniometric.ies")).unwrap();
    let ies = parse_ies(&ies_text).unwrap();
    assert_eq!(ies.gamma_deg, expect.gamma_deg);
    assert_eq!(ies.c_deg, expect.c_deg);
    for (a, b) in ies.cd.iter().flatten().zip(expect.cd.iter().flatten()) {
        assert!(close(*a, *b), "IES {a} vs {b}");
    }
    let ldt_text = std::fs::read_to_string(dir.path().join("goniometric.ldt")).unwrap();
    let ldt = parse_ldt(&ldt_text).unwrap();
    assert_eq!(ldt.gamma_deg, expect.gamma_deg);
    for (a, b) in ldt.cd.iter().flatten().zip(expect.cd.iter().flatten()) {
        assert!(close(*a, *b), "LDT {a} vs {b}");
    }

    // The poles are one direction each: one value shared by every C-plane
    // (bit for bit), and not a tally artefact (the cap holds flux).
    let last = expect.gamma_deg.len() - 1;
    for pole in [0, last] {
        let v0 = ies.cd[0][pole];
        assert!(
            ies.cd.iter().all(|row| row[pole] == v0),
            "γ index {pole}: {:?}",
            ies.cd.iter().map(|r| r[pole]).collect::<Vec<_>>()
        );
    }
    assert!(ies.cd[0][0] > 0.0);
    // LM-63-2002 header keywords, and an EULUMDAT that names itself.
    assert!(
        ies_text.lines().any(|l| {
            let date = l.strip_prefix("[ISSUEDATE] ").unwrap_or("");
            date.len() == 11 && date.as_bytes()[2] == b'-' && date.as_bytes()[6] == b'-'
        }),
        "no [ISSUEDATE] DD-MMM-YYYY line"
    );
    let lines: Vec<&str> = ldt_text.lines().collect();
    assert_eq!(
        lines[1], "3",
        "Ityp 3 (no rotational symmetry) goes with Isym 0"
    );
    assert_eq!(lines[2], "0");
    assert_eq!(lines[10], "goniometric.ldt", "line 11 names the file");

    // The independent implementation.
    let data = eulumdat::IesParser::parse_to_ies_data(&ies_text)
        .unwrap_or_else(|e| panic!("eulumdat rejects our IES: {e}"));
    assert_eq!(data.n_vertical, expect.gamma_deg.len());
    assert_eq!(data.n_horizontal, expect.c_deg.len());
    assert_eq!(data.lumens_per_lamp, -1.0, "absolute photometry");
    let ldt2 = eulumdat::Eulumdat::parse(&ldt_text)
        .unwrap_or_else(|e| panic!("eulumdat rejects our LDT: {e}"));
    assert_eq!(ldt2.g_angles, expect.gamma_deg);
    assert_eq!(ldt2.c_angles.len(), expect.c_deg.len() - 1);
    assert!((ldt2.lamp_sets[0].total_luminous_flux - emitted_lm).abs() < 1e-3);
    for (c, row) in ldt2.intensities.iter().enumerate() {
        for (g, v) in row.iter().enumerate() {
            // cd/klm back to cd.
            let cd = v * emitted_lm / 1000.0;
            assert!(
                close(cd, expect.cd[c][g]),
                "LDT (eulumdat) C{c} γ{g}: {cd} vs {}",
                expect.cd[c][g]
            );
        }
    }
}

#[test]
fn an_led_can_take_its_pattern_from_an_ies_file() {
    // A cos^2 distribution written as IES, read back as the LED pattern: the
    // far field must be I ∝ cos²γ, i.e. E[cos θ] = 3/4 of the emitted flux's directions.
    let dir = tempfile::tempdir().unwrap();
    let gammas: Vec<f64> = (0..=18).map(|j| 5.0 * j as f64).collect();
    let mut ies = String::from("IESNA:LM-63-2002\n[TEST] cos2\nTILT=NONE\n");
    ies += &format!("1 -1 1 {} 1 1 2 0 0 0\n1 1 0\n", gammas.len());
    ies += &gammas
        .iter()
        .map(|g| format!("{g}"))
        .collect::<Vec<_>>()
        .join(" ");
    ies += "\n0\n";
    ies += &gammas
        .iter()
        .map(|g| format!("{}", 100.0 * g.to_radians().cos().powi(2)))
        .collect::<Vec<_>>()
        .join(" ");
    ies += "\n";
    std::fs::write(dir.path().join("led.ies"), ies).unwrap();
    let json = r#"{
      "name": "ies-led", "ambient": "vacuum",
      "bodies": [ { "name": "dot", "shape": { "type": "box", "center": [0, 0, -1000], "size": [0.001, 0.001, 0.001] }, "finish": { "type": "absorber" } } ],
      "sources": [ { "type": "led", "name": "led", "position": [0, 0, 0], "direction": [0, 0, 1], "size": [1, 1],
                     "pattern": { "type": "ies", "file": "led.ies" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 } } ],
      "observers": [ { "type": "far_field", "name": "ff", "axis": [0, 0, 1], "theta_step_deg": 10, "phi_step_deg": 90 } ],
      "simulation": { "rays": 200000, "batches": 20, "seed": 5 }
    }"#;
    let run = run_json_in(json, dir.path(), RunOptions::default());
    let r = &run.result;
    let bins = &r.far_fields[0];
    for j in 1..9 {
        let lo = ((j as f64 - 0.5) * 10f64).to_radians();
        let hi = ((j as f64 + 0.5) * 10f64).to_radians();
        // Flux fraction in the ring: ∫cos²θ dω over it / (2π/3) = cos³lo − cos³hi.
        let exact = lo.cos().powi(3) - hi.cos().powi(3);
        let sim: f64 = (0..bins.n_phi)
            .map(|k| {
                r.stats
                    .get(
                        r.layout
                            .far_field(0, lightguide::tally::Unit::W, j * bins.n_phi + k),
                    )
                    .mean
            })
            .sum();
        let se: f64 = (0..bins.n_phi)
            .map(|k| {
                r.stats
                    .get(
                        r.layout
                            .far_field(0, lightguide::tally::Unit::W, j * bins.n_phi + k),
                    )
                    .std_err
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt();
        assert!(
            (sim - exact).abs() <= 4.0 * se + 1e-3 * exact,
            "ring {j}: {sim} ± {se} vs {exact}"
        );
    }
}
