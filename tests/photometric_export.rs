//! IES LM-63-2002 and EULUMDAT export: write, read back with our readers and
//! with an independent implementation (the `eulumdat` crate), compare; an
//! LED takes its pattern from an IES file.

mod common;

use std::path::Path;

use common::*;
use lightguide::photometry::{parse_ies, parse_ldt};
use lightguide::results::far_field::FarFieldTable;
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
    lightguide::report::write_all(
        dir.path(),
        device,
        &lightguide::results::Results::new(device, scene, r),
    )
    .unwrap();
    let expect = FarFieldTable::of(&device.far_fields[0], &r.far_fields[0], r, 0).photometry();
    let emitted_lm = r
        .stats
        .get(r.layout.emitted(lightguide::tally::Unit::Lm))
        .mean;

    // Our own readers.
    let ies_text = std::fs::read_to_string(dir.path().join("goniometric-far_field.ies")).unwrap();
    let ies = parse_ies(&ies_text).unwrap();
    assert_eq!(ies.gamma_deg, expect.gamma_deg);
    assert_eq!(ies.c_deg, expect.c_deg);
    for (a, b) in ies.cd.iter().flatten().zip(expect.cd.iter().flatten()) {
        assert!(close(*a, *b), "IES {a} vs {b}");
    }
    let ldt_text = std::fs::read_to_string(dir.path().join("goniometric-far_field.ldt")).unwrap();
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
    assert_eq!(
        lines[10], "goniometric-far_field.ldt",
        "line 11 names the file"
    );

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

/// ⟨cos C⟩ of g(C) = 1 + 0.8 cos C interpolated linearly between 10° nodes.
fn interpolated_mean_cos_c() -> f64 {
    let node = |k: usize| 1.0 + 0.8 * (10.0 * k as f64).to_radians().cos();
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..360_000 {
        let x = (i as f64 + 0.5) / 1000.0;
        let k = ((x / 10.0).floor() as usize).min(35);
        let g = node(k) + (node(k + 1) - node(k)) * (x - 10.0 * k as f64) / 10.0;
        num += g * x.to_radians().cos();
        den += g;
    }
    num / den
}

#[test]
fn an_led_takes_a_c_resolved_pattern_from_ies_and_ldt() {
    // I(C, γ) = cos γ (1 + 0.8 cos C): brighter toward C0. Written as a full
    // 0–360 IES and as a bilateral (Isym 2, C 0–180) EULUMDAT; either as an
    // LED pattern must put ⟨cos C⟩ of the emitted flux at the table's value
    // (an average over C would give 0).
    let dir = tempfile::tempdir().unwrap();
    let gammas: Vec<f64> = (0..=18).map(|j| 5.0 * j as f64).collect();
    let cs: Vec<f64> = (0..=36).map(|k| 10.0 * k as f64).collect();
    let value = |c: f64, g: f64| 100.0 * g.to_radians().cos() * (1.0 + 0.8 * c.to_radians().cos());
    let join = |v: Vec<String>| v.join(" ");
    let mut ies = String::from("IESNA:LM-63-2002\n[TEST] c-resolved\nTILT=NONE\n");
    ies += &format!("1 -1 1 {} {} 1 2 0 0 0\n1 1 0\n", gammas.len(), cs.len());
    ies += &(join(gammas.iter().map(|g| format!("{g}")).collect()) + "\n");
    ies += &(join(cs.iter().map(|c| format!("{c}")).collect()) + "\n");
    for &c in &cs {
        ies += &(join(gammas.iter().map(|&g| format!("{}", value(c, g))).collect()) + "\n");
    }
    std::fs::write(dir.path().join("led.ies"), ies).unwrap();
    // EULUMDAT, Isym 2: Mc = 36 planes listed, C 0–180 (19 planes) stored.
    let mut ldt: Vec<String> = vec![
        "test".into(),
        "3".into(),
        "2".into(),
        "36".into(),
        "10".into(),
    ];
    ldt.push(format!("{}", gammas.len()));
    ldt.push("5".into());
    ldt.extend(std::iter::repeat_n("0".to_string(), 18)); // report, names, dimensions, DFF…
    // One lamp set: count, lamps, type, flux (lm), colour, CRI, watts.
    ldt.extend(["1", "1", "led", "1000", "3000", "80", "1"].map(String::from));
    ldt.extend(std::iter::repeat_n("0".to_string(), 10)); // direct ratios
    ldt.extend(cs[..36].iter().map(|c| format!("{c}")));
    ldt.extend(gammas.iter().map(|g| format!("{g}")));
    for &c in &cs[..19] {
        ldt.extend(gammas.iter().map(|&g| format!("{}", value(c, g))));
    }
    std::fs::write(dir.path().join("led.ldt"), ldt.join("\r\n") + "\r\n").unwrap();
    let want = interpolated_mean_cos_c();
    assert!((want - 0.4).abs() < 0.01, "{want}");
    for (kind, file) in [("ies", "led.ies"), ("ldt", "led.ldt")] {
        let json = format!(
            r#"{{
          "name": "c-led", "ambient": "vacuum",
          "bodies": [ {{ "name": "dot", "shape": {{ "type": "box", "center": [0, 0, -1000], "size": [0.001, 0.001, 0.001] }}, "finish": {{ "type": "absorber" }} }} ],
          "sources": [ {{ "type": "led", "name": "led", "position": [0, 0, 0], "direction": [0, 0, 1], "size": [1, 1],
                         "pattern": {{ "type": "{kind}", "file": "{file}" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
          "observers": [ {{ "type": "far_field", "name": "ff", "axis": [0, 0, 1], "theta_step_deg": 5, "phi_step_deg": 5 }} ],
          "simulation": {{ "rays": 400000, "batches": 20, "seed": 8 }}
        }}"#
        );
        let run = run_json_in(
            &json,
            dir.path(),
            RunOptions {
                records_only: true,
                ..Default::default()
            },
        );
        let r = &run.result;
        let bins = &r.far_fields[0];
        // Per batch ⟨cos φ⟩ over the rings off the poles (C = 360° − φ, so
        // cos C = cos φ), each bin's cos φ corrected for its 5° width.
        let half = 2.5f64.to_radians();
        let width = half.sin() / half;
        let n = bins.n_phi;
        let per_batch: Vec<f64> = r
            .records
            .iter()
            .map(|rec| {
                let v = &rec.tally;
                let (mut num, mut den) = (0.0, 0.0);
                for b in n..(bins.n_theta - 1) * n {
                    let w = v[r.layout.far_field(0, lightguide::tally::Unit::W, b)];
                    let phi = bins.centre_deg(b).1.to_radians();
                    num += w * phi.cos() / width;
                    den += w;
                }
                num / den
            })
            .collect();
        let m = per_batch.iter().sum::<f64>() / per_batch.len() as f64;
        let var =
            per_batch.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (per_batch.len() - 1) as f64;
        let se = (var / per_batch.len() as f64).sqrt();
        eprintln!("{kind}: ⟨cos C⟩ = {m:.4} ± {se:.4}, table {want:.4}");
        assert!(
            (m - want).abs() <= 4.0 * se + 1e-3,
            "{kind}: {m} ± {se} vs {want}"
        );
    }
}
