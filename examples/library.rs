//! lightguide as a library: build a device in Rust, run it, read results.
//!
//!     cargo run --release --example library
//!
//! The device is assembled as a JSON value (the same format as the files in
//! devices/, so every check of the parser applies), here a small edge-lit
//! guide whose particle concentration is swept; each run's efficiency and
//! the luminance of its top face's centre cell are printed with their
//! standard errors.

use lightguide::device::Device;
use lightguide::run::{RunOptions, simulate};
use lightguide::scene::Scene;
use lightguide::tally::Unit;
use serde_json::json;

fn guide(sigma_s: f64) -> serde_json::Value {
    json!({
        "name": format!("guide-{sigma_s}"),
        "ambient": "air",
        "media": { "diffuser": { "sigma_s": sigma_s, "sigma_a": 0.0005, "phase": { "type": "hg", "g": 0.7 } } },
        "bodies": [{
            "name": "guide",
            "shape": { "type": "box", "center": [0, 0, 0], "size": [80, 50, 3] },
            "material": "pmma",
            "medium": "diffuser"
        }],
        "sources": [{
            "type": "led", "name": "leds", "position": [-40.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1],
            "size": [2.0, 1.0], "pattern": { "type": "lambertian" },
            "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "lm": 10 },
            "array": { "count": 5, "pitch_mm": 10 }
        }],
        "observers": [{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [8, 5], "queries_per_cell": 4 }],
        "emitting_face": "guide.+z",
        "simulation": { "rays": 200000, "batches": 20, "seed": 1 }
    })
}

fn main() -> Result<(), lightguide::Error> {
    println!("σ_s (1/mm)   efficiency            centre luminance (cd/m²)");
    for sigma_s in [0.005, 0.02, 0.08] {
        let text = guide(sigma_s).to_string();
        // Validation errors carry the JSON path, as with files.
        let device = Device::from_json(&text, "example", std::path::Path::new("."))?;
        let scene = Scene::build(&device, "example")?;
        let r = simulate(&device, &scene, &RunOptions::default())?;
        let eff = r.stats.get(r.layout.efficiency(Unit::W));
        // Map cells run along the face's first axis fastest; Lm per mm² sr → cd/m².
        let centre = 2 * 8 + 4;
        let est = r.maps[0].estimators.primary();
        let l = r
            .stats
            .get(r.layout.map(0, est, Unit::Lm, centre))
            .scaled(1e6);
        println!(
            "{sigma_s:<12} {:.4} ± {:.4}      {:.0} ± {:.0}",
            eff.mean, eff.std_err, l.mean, l.std_err
        );
    }
    Ok(())
}
