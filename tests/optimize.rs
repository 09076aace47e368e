//! The optimizer flattens the map of a slab lit from one edge: the map
//! averaged over the design cells gets flatter than at the start, and the
//! design extracts more far from the LED than near it — printed dots (more
//! coverage) and a concentration profile (higher multipliers) alike.

mod common;

use common::ok;
use lightguide::optimize::{Design, OptimizeOptions, optimize};

/// An 80 × 20 × 3 mm slab lit from its −x edge, mirror at +x: dark far from the LED.
fn slab(path: &std::path::Path) {
    std::fs::write(
        path,
        r#"{ "name": "opt", "ambient": "air",
  "media": { "m": { "sigma_s": 0.01, "sigma_a": 0.0005, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [80, 20, 3] }, "material": "pmma", "medium": "m",
                "faces": { "+x": { "type": "mirror", "reflectance": 0.95 } } } ],
  "sources": [ { "type": "led", "name": "e", "position": [-40.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [20, 3],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 555 }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [8, 2], "queries_per_cell": 8 } ],
  "emitting_face": "guide.+z",
  "simulation": { "rays": 60000, "batches": 10, "seed": 4 } }"#,
    )
    .unwrap();
}

fn options(design: Design) -> OptimizeOptions {
    OptimizeOptions {
        sets: Vec::new(),
        design,
        map: None,
        gain: 0.8,
        iterations: 8,
        time_limit_s: None,
        rays: 200_000,
        final_rays: 60_000,
        seed: None,
        threads: Some(2),
        queries_per_cell: 8,
        progress: false,
    }
}

/// The best design's map over the design cells is far flatter than the
/// first iteration's, and the design extracts more far from the LED (cells
/// 2 and 3 of 4 along the guide) than next to it (cell 0).
fn assert_flattened_and_graded(r: &lightguide::optimize::Outcome, what: &str) {
    let cv0 = r.history[0].design_cv;
    let best = &r.history[r.best];
    eprintln!(
        "design-cell CV per iteration: {:?}; best {what} {:?}",
        r.history
            .iter()
            .map(|h| (h.design_cv * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>(),
        best.values
    );
    assert!(
        best.design_cv < 0.6 * cv0,
        "design-cell CV {cv0:.3} → {:.3}",
        best.design_cv
    );
    let c = &best.values;
    assert!(c[3] > c[0] && c[2] > c[0], "{what} along the guide: {c:?}");
}

#[test]
fn optimizer_flattens_a_single_edge_lit_slab() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("slab.json");
    slab(&dev);
    let o = options(Design::Dots {
        face: "guide.-z".into(),
        reflectance: 0.9,
        start: 0.05,
        cells: Some([4, 1]),
    });
    let r = optimize(&dev, &o).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(r.history.len(), 8);
    assert_flattened_and_graded(&r, "coverage");
    // The map's averages across either axis are relative to its mean:
    // they average to one exactly; and the pictures are PNGs.
    for along_u in [true, false] {
        let ev = r.start.as_ref().expect("dots evaluate their uniform start");
        let p = lightguide::results::axis_profile(&ev.result.maps[0], &ev.result, 0, along_u);
        assert_eq!(p.len(), if along_u { 8 } else { 2 });
        let avg = p.iter().map(|x| x.1).sum::<f64>() / p.len() as f64;
        assert!((avg - 1.0).abs() < 1e-9, "{p:?}");
        assert!(p.iter().all(|x| x.2 > 0.0 && x.2 < 0.2), "{p:?}");
        assert!(r.profiles_png(along_u).unwrap().starts_with(b"\x89PNG"));
    }
    assert!(r.design_png().unwrap().starts_with(b"\x89PNG"));
    // The optimized device file is a valid device with the dots in it.
    let text = r.optimized_json.to_string();
    assert!(text.contains("\"dots\""));
    lightguide::device::Device::from_json(&text, "optimized.json", t.path()).unwrap();
    assert_eq!(
        r.pattern_csv().iter().filter(|&&b| b == b'\n').count(),
        2 + 4
    );
}

#[test]
fn optimizer_grades_the_concentration_along_a_single_edge_lit_slab() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("slab.json");
    slab(&dev);
    // A denser medium extracts most light near the LED: a steep map to flatten.
    let mut o = options(Design::Concentration {
        medium: "m".into(),
        axis: 0,
        cells: Some(4),
    });
    o.sets = vec![lightguide::sweep::parse_set("media.m.sigma_s=0.05").unwrap()];
    let r = optimize(&dev, &o).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        r.start.is_none(),
        "a profile starts from the device as given"
    );
    assert_flattened_and_graded(&r, "multipliers");
    let text = r.optimized_json.to_string();
    assert!(text.contains("\"profile\""));
    lightguide::device::Device::from_json(&text, "optimized.json", t.path()).unwrap();
    // Header lines and one row per cell; centres at −30, −10, 10, 30 mm.
    let csv = String::from_utf8(r.pattern_csv()).unwrap();
    assert_eq!(csv.lines().count(), 2 + 4, "{csv}");
    assert!(
        csv.contains("0,-30.000,") && csv.contains("3,30.000,"),
        "{csv}"
    );
}

/// Designs that cannot work are refused with a message naming the option.
#[test]
fn optimizer_refuses_designs_that_do_not_fit_the_map() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("slab.json");
    slab(&dev);
    let err = |d: Design| match optimize(&dev, &options(d)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    };
    let e = err(Design::Concentration {
        medium: "m".into(),
        axis: 2,
        cells: None,
    });
    assert!(e.contains("--axis z") && e.contains("plane"), "{e}");
    let e = err(Design::Concentration {
        medium: "nope".into(),
        axis: 0,
        cells: None,
    });
    assert!(e.contains("--medium") && e.contains("nope"), "{e}");
    let e = err(Design::Concentration {
        medium: "m".into(),
        axis: 0,
        cells: Some(3),
    });
    assert!(e.contains("divide"), "{e}");
    let e = err(Design::Dots {
        face: "guide.+x".into(),
        reflectance: 0.9,
        start: 0.1,
        cells: None,
    });
    assert!(e.contains("parallel"), "{e}");
}

/// Through the binary: the optimizer's folder gets a self-contained design
/// page beside the three full reports, and `lightguide report` rebuilds it.
#[test]
fn optimize_writes_a_design_page_with_the_three_runs() {
    let t = tempfile::tempdir().unwrap();
    // The device in its own folder, with a CSV spectrum beside it: the
    // device-optimized.json written elsewhere must still find it.
    std::fs::create_dir(t.path().join("src")).unwrap();
    let dev = t.path().join("src/slab.json");
    slab(&dev);
    let text = std::fs::read_to_string(&dev).unwrap().replace(
        r#"{ "type": "monochromatic", "wavelength_nm": 555 }"#,
        r#"{ "type": "csv", "file": "spec.csv" }"#,
    );
    std::fs::write(&dev, text).unwrap();
    std::fs::write(t.path().join("src/spec.csv"), "nm,w\n540,1\n570,1\n").unwrap();
    let out = t.path().join("opt");
    let (d, o) = (dev.to_string_lossy(), out.to_string_lossy());
    ok(&[
        "optimize",
        &d,
        "--face",
        "guide.-z",
        "--iterations",
        "2",
        "--rays",
        "20000",
        "--final-rays",
        "20000",
        "--seed",
        "9",
        "-q",
        "--out",
        &o,
    ]);
    let optimized = out.join("device-optimized.json");
    let doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&optimized).unwrap()).unwrap();
    assert_eq!(doc["sources"][0]["spectrum"]["file"], "../src/spec.csv");
    ok(&["check", &optimized.to_string_lossy()]);
    for f in [
        "before/report.html",
        "start/report.html",
        "after/report.html",
        "pattern.csv",
        "pattern.png",
        "optimize.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let page = std::fs::read_to_string(out.join("optimize.html")).unwrap();
    for s in [
        "VESA 9-point",
        "as given",
        "start",
        "optimized",
        "efficiency",
        "data:image/png;base64,",
        "start/report.html",
    ] {
        assert!(page.contains(s), "optimize.html lacks {s:?}");
    }
    assert!(!page.contains("http"), "the page fetches nothing");
    std::fs::remove_file(out.join("optimize.html")).unwrap();
    ok(&["report", &o]);
    assert_eq!(
        std::fs::read_to_string(out.join("optimize.html")).unwrap(),
        page
    );
}
