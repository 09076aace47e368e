//! Error- and time-controlled runs (issue 5): a run stops at the first rule
//! met and says which; the error it reports meets the target; an open-ended
//! run of N batches equals the fixed run of the same N batches bit for bit.

use std::path::Path;

use lightguide::device::Device;
use lightguide::run::{MapError, RunOptions, RunResult, Target, TargetOutput, simulate};
use lightguide::scene::Scene;
use lightguide::tally::Unit;

fn load() -> (Device, Scene) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices/bare-slab.json");
    let d = Device::load(&path).unwrap();
    let s = Scene::build(&d, "x").unwrap();
    (d, s)
}

#[test]
fn target_error_stops_when_reached_and_equals_the_fixed_run() {
    let (mut device, scene) = load();
    device.simulation.rays = 100_000;
    device.simulation.batches = 20; // batch size 5000
    let opts = RunOptions {
        target: Some(Target {
            output: TargetOutput::Efficiency,
            rel_error: 0.01,
        }),
        ..Default::default()
    };
    let r = simulate(&device, &scene, &opts).unwrap();
    let e = r.stats.get(r.layout.efficiency(Unit::W));
    assert!(
        r.stop_reason.starts_with("target error"),
        "{}",
        r.stop_reason
    );
    assert!(e.std_err / e.mean <= 0.01, "{e:?}");
    assert!(r.batches >= 20 && r.rays == r.batches as u64 * 5000);
    // The same batches as a fixed run.
    device.simulation.batches = r.batches;
    device.simulation.rays = r.rays;
    let fixed = simulate(&device, &scene, &RunOptions::default()).unwrap();
    assert_eq!(fixed.stats.means(), r.stats.means());
    assert_eq!(fixed.stop_reason, "rays");
}

#[test]
fn time_limit_and_ray_budget_stop_the_run() {
    let (device, scene) = load();
    let r = simulate(
        &device,
        &scene,
        &RunOptions {
            time_limit_s: Some(0.3),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.stop_reason.starts_with("time"), "{}", r.stop_reason);
    assert!(r.wall_s < 30.0);
    // A ray budget smaller than the time allows wins.
    let r = simulate(
        &device,
        &scene,
        &RunOptions {
            time_limit_s: Some(600.0),
            rays: Some(200_000),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.stop_reason, "rays");
    assert_eq!(r.rays, 200_000);
}

/// The edge-lit slab 100 × 60 × 4 mm with a map of its top face.
fn slab(sigma_s: f64, cells: [usize; 2], seed: u64) -> (Device, Scene) {
    let json = format!(
        r#"{{ "name": "slab", "ambient": "vacuum",
      "materials": {{ "n149": {{ "type": "constant", "n": 1.49 }} }},
      "media": {{ "m": {{ "sigma_s": {sigma_s}, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.7 }} }} }},
      "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [100, 60, 4] }}, "material": "n149", "medium": "m" }} ],
      "sources": [ {{ "type": "led", "name": "edge", "position": [-50.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [60, 4],
                     "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
      "observers": [ {{ "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [{}, {}] }} ],
      "simulation": {{ "rays": 100000, "batches": 20, "seed": {seed} }} }}"#,
        cells[0], cells[1]
    );
    let device = Device::from_json(&json, "t.json", Path::new(".")).unwrap();
    let scene = Scene::build(&device, "t.json").unwrap();
    (device, scene)
}

/// Run to a target on map "top".
fn run_to(device: &Device, scene: &Scene, rule: MapError, rel_error: f64) -> RunResult {
    simulate(
        device,
        scene,
        &RunOptions {
            target: Some(Target {
                output: TargetOutput::Map {
                    name: "top".into(),
                    rule,
                },
                rel_error,
            }),
            ..Default::default()
        },
    )
    .unwrap()
}

#[test]
fn map_and_cells_targets_mean_what_they_say() {
    // An edge-lit slab, σ_s 0.3 /mm: its map spans cells thousands of times
    // dimmer than the lit edge, so the two measures of a map's error differ.
    let (device, scene) = slab(0.3, [5, 3], 2);
    let run = |rule: MapError| run_to(&device, &scene, rule, 0.05);
    let cells_of = |r: &RunResult| -> Vec<lightguide::tally::Estimate> {
        let e = r.maps[0].estimators.primary();
        (0..15)
            .map(|c| r.stats.get(r.layout.map(0, e, Unit::Lm, c)))
            .collect()
    };
    let map = run(MapError::Map);
    let x = cells_of(&map);
    let rms = (x.iter().map(|e| e.std_err.powi(2)).sum::<f64>() / 15.0).sqrt()
        / (x.iter().map(|e| e.mean).sum::<f64>() / 15.0);
    assert!(
        map.stop_reason.starts_with("target error"),
        "{}",
        map.stop_reason
    );
    assert!(rms <= 0.05, "map: RMS SE / mean {rms}");
    let cells = run(MapError::Cells);
    let worst = cells_of(&cells)
        .iter()
        .map(|e| e.std_err / e.mean)
        .fold(0.0, f64::max);
    assert!(
        cells.stop_reason.starts_with("target error"),
        "{}",
        cells.stop_reason
    );
    assert!(worst <= 0.05, "cells: worst {worst}");
    // Here the dim far cells are what the map target leaves behind: the
    // run that met the map's RMS has cells worse than 5 %; the per-cell run
    // met it in every cell, with the weight window its pilot set feeding them.
    let map_worst = x.iter().map(|e| e.std_err / e.mean).fold(0.0, f64::max);
    assert!(map_worst > 0.05, "map target's worst cell {map_worst}");
    assert!(cells.plan.weight_window.is_some() && map.plan.weight_window.is_none());
    eprintln!(
        "map: {} batches (worst cell {map_worst:.3}), cells: {} batches (worst {worst:.3})",
        map.batches, cells.batches
    );
}

/// `9-point:NAME` stops where the map's 9-point uniformity (as summary.json
/// reports it, jackknife over batches) has reached the relative error asked,
/// and a tighter target takes more batches.
#[test]
fn a_nine_point_target_stops_at_its_error() {
    let (device, scene) = slab(0.02, [10, 6], 4);
    let run = |rel_error: f64| run_to(&device, &scene, MapError::NinePoint, rel_error);
    let (loose, tight) = (run(0.04), run(0.02));
    for (r, target) in [(&loose, 0.04), (&tight, 0.02)] {
        assert!(
            r.stop_reason.starts_with("target error"),
            "{}",
            r.stop_reason
        );
        let u = lightguide::results::uniformity(&r.maps[0], r, 0).vesa_9_point;
        assert!(u.std_err / u.mean <= target, "{u:?} against {target}");
    }
    assert!(
        tight.batches > loose.batches,
        "{} vs {}",
        tight.batches,
        loose.batches
    );
}
