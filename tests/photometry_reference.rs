//! Photometry and colour of the reference spectra (tests/data/
//! photometry.csv, colour-science 0.4.7, CIE 015 summation): luminous efficacy
//! within 0.1 %, chromaticity within 1e-4, CCT within 0.5 % (measured far
//! tighter; the figures are printed).

mod common;

use common::*;
use lightguide::spectral::Spectrum;
use lightguide::spectral::colour::{cct, chromaticity};
use lightguide::spectral::spectrum::Tabulated;

#[test]
fn reference_spectra_efficacy_chromaticity_and_cct() {
    for row in read_csv(&reference("photometry.csv")) {
        let file = &row["spectrum_file"];
        let pts: Vec<(f64, f64)> = read_csv(&reference(file))
            .iter()
            .map(|r| (r["lambda_nm"].parse().unwrap(), r["value"].parse().unwrap()))
            .collect();
        let (l, v): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        let s = Spectrum::Tabulated(Tabulated::new(l, v).unwrap());
        let k = s.luminous_efficacy();
        let k_ref: f64 = row["luminous_efficacy_lm_per_W"].parse().unwrap();
        let xyz = s.xyz_per_w();
        let c = chromaticity(xyz).unwrap();
        let (x_ref, y_ref): (f64, f64) =
            (row["cie_x"].parse().unwrap(), row["cie_y"].parse().unwrap());
        eprintln!(
            "{file}: K {k:.4} vs {k_ref:.4} ({:+.1e} rel), x {:.6} vs {x_ref:.6}, y {:.6} vs {y_ref:.6}",
            k / k_ref - 1.0,
            c.x,
            c.y
        );
        assert!(
            (k / k_ref - 1.0).abs() < 1e-3,
            "{file}: efficacy {k} vs {k_ref}"
        );
        assert!(
            (c.x - x_ref).abs() < 1e-4 && (c.y - y_ref).abs() < 1e-4,
            "{file}: ({}, {}) vs ({x_ref}, {y_ref})",
            c.x,
            c.y
        );
        match row["cct_K"].trim() {
            "" => assert!(cct(xyz).is_none(), "{file}: no CCT expected (|Duv| > 0.05)"),
            t => {
                let t_ref: f64 = t.parse().unwrap();
                let got = cct(xyz).unwrap();
                eprintln!("  CCT {:.2} K vs {t_ref} K, Duv {:+.4}", got.cct_k, got.duv);
                assert!(
                    (got.cct_k / t_ref - 1.0).abs() < 5e-3,
                    "{file}: CCT {} vs {t_ref}",
                    got.cct_k
                );
            }
        }
    }
}

#[test]
fn named_white_leds_sit_near_the_planckian_locus() {
    use lightguide::spectral::WhiteLed;
    for (kind, nominal) in [
        (WhiteLed::Warm, 3000.0),
        (WhiteLed::Neutral, 4000.0),
        (WhiteLed::Cool, 6500.0),
    ] {
        let c = cct(Spectrum::white_led(kind).xyz_per_w()).unwrap();
        assert!((c.cct_k / nominal - 1.0).abs() < 0.03, "{kind:?}: {c:?}");
        assert!(c.duv.abs() < 0.002, "{kind:?}: {c:?}");
    }
}

#[test]
fn tallied_colour_of_the_emitted_light_is_the_source_colour() {
    let json = r#"{
      "name": "colour", "ambient": "vacuum",
      "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [20, 10, 2] }, "material": "pmma" } ],
      "sources": [ { "type": "led", "name": "led", "position": [-10.2, 0, 0], "direction": [1, 0, 0], "size": [2, 1],
                     "pattern": { "type": "lambertian" }, "spectrum": { "type": "blackbody", "temperature_k": 2700 }, "flux": { "lm": 10 } } ],
      "emitting_face": "guide.+z",
      "simulation": { "rays": 100000, "batches": 20, "seed": 2 }
    }"#;
    let run = run_json(json, 0);
    let spec = &run.device.sources[0].spectrum;
    let c = chromaticity(spec.xyz_per_w()).unwrap();
    let l = &run.result.layout;
    let (x, y) = (
        run.result.stats.get(l.emitted_xy()),
        run.result.stats.get(l.emitted_xy() + 1),
    );
    assert!(
        (x.mean - c.x).abs() <= 4.0 * x.std_err + 1e-6,
        "{x:?} vs {}",
        c.x
    );
    assert!(
        (y.mean - c.y).abs() <= 4.0 * y.std_err + 1e-6,
        "{y:?} vs {}",
        c.y
    );
    // Stratified wavelength sampling makes the emitted colour nearly exact.
    assert!(x.std_err < 1e-5);
}
