//! Illuminance maps (tally/illuminance.rs): the light arriving at a free
//! rectangle and at a box face, against the closed form of a small
//! Lambertian emitter, E = Φ h² / (π r⁴) on a plane h below it (averaged
//! over each cell); a white Lambertian plate's luminance against ρE/π from
//! the same run; and the device file's mistakes named by their path.

mod common;

use common::*;
use lightguide::tally::{Estimator, Unit};

const H: f64 = 50.0;

/// A 0.5 mm Lambertian emitter of 1 W at height H looking down on a 100 ×
/// 100 mm plate (top at z = 0); an illuminance map on the plate's face and
/// one on a free rectangle 1 mm above it; the plate's luminance map.
fn device(rays: u64) -> String {
    let batches = env_u64("ILLUM_BATCHES", 40);
    format!(
        r#"{{ "name": "plate", "ambient": "vacuum",
  "bodies": [ {{ "name": "plate", "shape": {{ "type": "box", "center": [0, 0, -0.5], "size": [100, 100, 1] }},
                "finish": {{ "type": "lambertian", "reflectance": 0.8 }} }} ],
  "sources": [ {{ "type": "led", "name": "led", "position": [0, 0, {H}], "direction": [0, 0, -1], "up": [0, 1, 0], "size": [0.5, 0.5],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [
    {{ "type": "illuminance_map", "name": "on_face", "face": "plate.+z", "cells": [8, 8] }},
    {{ "type": "illuminance_map", "name": "above", "rectangle": {{ "center": [0, 0, 1], "size": [100, 100], "normal": [0, 0, 1] }}, "cells": [8, 8] }},
    {{ "type": "luminance_map", "name": "lum", "face": "plate.+z", "cells": [8, 8], "radius_mm": 0.5, "queries_per_cell": 32, "forward_cone_deg": 0 }}
  ],
  "simulation": {{ "rays": {rays}, "batches": {batches}, "seed": 5 }} }}"#
    )
}

/// E averaged over cell (i, j) of an 8 × 8 grid of the 100 mm square, at
/// height h below the emitter (W/mm²), by a 24 × 24 midpoint rule.
fn cell_mean(i: usize, j: usize, h: f64) -> f64 {
    let (pitch, n) = (100.0 / 8.0, 24);
    let mut sum = 0.0;
    for a in 0..n {
        for b in 0..n {
            let x = -50.0 + pitch * (i as f64 + (a as f64 + 0.5) / n as f64);
            let y = -50.0 + pitch * (j as f64 + (b as f64 + 0.5) / n as f64);
            let r2 = x * x + y * y + h * h;
            sum += h * h / (std::f64::consts::PI * r2 * r2);
        }
    }
    sum / (n * n) as f64
}

#[test]
fn illuminance_follows_the_lambertian_emitter_on_a_face_and_a_free_rectangle() {
    let run = run_json(&device(env_u64("ILLUM_RAYS", 2_000_000)), 0);
    let r = &run.result;
    let area = (100.0 / 8.0f64).powi(2);
    for (k, h, what) in [(0, H, "face"), (1, H - 1.0, "rectangle")] {
        let (mut chi2, mut sum, mut want_sum, mut var) = (0.0, 0.0, 0.0, 0.0);
        for j in 0..8 {
            for i in 0..8 {
                let e = r.stats.get(r.layout.illuminance(k, Unit::W, j * 8 + i));
                let (got, se) = (e.mean / area, e.std_err / area);
                let want = cell_mean(i, j, h);
                chi2 += (got - want).powi(2) / (se * se) / 64.0;

                sum += got;
                want_sum += want;
                var += se * se;
            }
        }
        eprintln!(
            "{what}: χ² per cell {chi2:.2}; flux on it {:.5} W against {:.5} W (± {:.5})",
            sum * area,
            want_sum * area,
            var.sqrt() * area
        );
        assert!(chi2 < 1.6, "{what}: χ² per cell {chi2}");
        assert!(
            (sum - want_sum).abs() <= 4.0 * var.sqrt() + 1e-4 * want_sum,
            "{what}: {sum} vs {want_sum}"
        );
    }
    // The summary's mean illuminance is the flux over the area, in lx
    // (683 lm/W at 555 nm).
    let s = lightguide::results::illuminance::illuminance_summaries(r);
    let want_lx = (0..64).map(|c| cell_mean(c % 8, c / 8, H)).sum::<f64>() / 64.0
        * 1e6
        * lightguide::spectral::KM_LM_PER_W
        * lightguide::spectral::photopic_v(555.0);
    let got = s[0].mean_illuminance_lx;
    assert!(
        (got.mean - want_lx).abs() <= 4.0 * got.std_err + 1e-4 * want_lx,
        "{got:?} vs {want_lx}"
    );
}

#[test]
fn a_white_lambertian_plate_reads_rho_e_over_pi() {
    let run = run_json(&device(1_000_000), 0);
    let r = &run.result;
    let area = (100.0 / 8.0f64).powi(2);
    let rho = 0.8;
    let mut chi2 = 0.0;
    for c in 0..64 {
        let e = r.stats.get(r.layout.illuminance(0, Unit::W, c));
        let l = r.stats.get(r.layout.map(0, Estimator::Point, Unit::W, c));
        let (want, want_se) = (
            rho * e.mean / area / std::f64::consts::PI,
            rho * e.std_err / area / std::f64::consts::PI,
        );
        chi2 += (l.mean - want).powi(2) / (l.std_err.powi(2) + want_se.powi(2)) / 64.0;
    }
    eprintln!("plate: luminance against ρE/π, χ² per cell {chi2:.2}");
    assert!(chi2 < 1.6, "χ² per cell {chi2}");
}

#[test]
fn illuminance_map_mistakes_are_named() {
    let d = device(1000);
    for (from, to, path) in [
        (
            r#""face": "plate.+z", "cells": [8, 8] }"#,
            r#""face": "plate.+z", "rectangle": { "center": [0, 0, 1], "size": [1, 1], "normal": [0, 0, 1] }, "cells": [8, 8] }"#,
            "observers[0]",
        ),
        (
            r#""normal": [0, 0, 1] }"#,
            r#""normal": [0, 0, 0] }"#,
            "observers[1].rectangle.normal",
        ),
        (
            r#""normal": [0, 0, 1] }"#,
            r#""normal": [0, 0, 1], "u_axis": [0, 0, 2] }"#,
            "observers[1].rectangle.u_axis",
        ),
        (
            r#""size": [100, 100]"#,
            r#""size": [100, -1]"#,
            "observers[1].rectangle.size[1]",
        ),
        (r#""name": "above""#, r#""name": "on_face""#, "observers[1]"),
    ] {
        assert!(d.contains(from), "{from}");
        let bad = d.replacen(from, to, 1);
        let e = lightguide::device::Device::from_json(&bad, "d.json", std::path::Path::new("."))
            .err()
            .unwrap_or_else(|| panic!("accepted: {to}"))
            .to_string();
        assert!(e.contains(path), "{path}: {e}");
    }
}
