//! The HTML uniformity report: self-contained (nothing fetched), holds the
//! figures, and renders in a real headless browser — Chromium loads it,
//! every inlined image decodes and every chart lays out (read back from the
//! page's own check), and the screenshot shows the coloured map and plots.
//! .ci/run installs Debian's chromium; elsewhere the browser part is skipped
//! with a message unless CI is set.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::lg;

fn chromium() -> Option<PathBuf> {
    for name in ["chromium", "chromium-browser", "google-chrome"] {
        for dir in std::env::var("PATH").unwrap_or_default().split(':') {
            let p = Path::new(dir).join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

const DEVICE: &str = r#"{
  "name": "report-test", "description": "edge-lit slab with a map, a far field and a camera",
  "ambient": "air",
  "media": { "m": { "sigma_s": 0.05, "sigma_a": 0.001, "phase": { "type": "hg", "g": 0.7 } } },
  "bodies": [ { "name": "slab", "shape": { "type": "box", "center": [0, 0, 0], "size": [60, 40, 4] }, "material": "pmma", "medium": "m" } ],
  "sources": [ { "type": "led", "name": "edge", "position": [-30.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [40, 4],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "lm": 10 } } ],
  "observers": [
    { "type": "luminance_map", "name": "top", "face": "slab.+z", "cells": [12, 8], "queries_per_cell": 2 },
    { "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 },
    { "type": "far_field", "name": "top_view", "face": "slab.+z", "theta_step_deg": 10, "phi_step_deg": 30 },
    { "type": "illuminance_map", "name": "above", "rectangle": { "center": [0, 0, 3], "size": [60, 40], "normal": [0, 0, -1] }, "cells": [6, 4] },
    { "type": "camera", "name": "cam", "position": [0, -80, 80], "look_at": [0, 0, 0], "fov_deg": 40, "resolution": [48, 32] } ],
  "emitting_face": "slab.+z",
  "simulation": { "rays": 100000, "batches": 10, "seed": 5 }
}"#;

/// `simulate --report` of device JSON in a temporary folder: the folder,
/// the output folder and the page.
fn simulate_with_report(json: &str) -> (tempfile::TempDir, PathBuf, String) {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(&dev, json).unwrap();
    let out = t.path().join("out");
    let o = lg(&[
        "simulate",
        dev.to_str().unwrap(),
        "-q",
        "--report",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    (t, out, html)
}

#[test]
fn report_is_self_contained_and_renders_in_chromium() {
    let (t, out, html) = simulate_with_report(DEVICE);
    for bad in ["src=\"http", "href=\"http", "<link", "url(http", "@import"] {
        assert!(!html.contains(bad), "report fetches something: {bad}");
    }
    for want in [
        "13-point uniformity",
        "9-point uniformity",
        "L_min / L_avg",
        "coefficient of variation",
        "profile along u",
        "colour over angle",
        "largest Δu′v′ from the mean colour",
        "luminance against viewing angle",
        "Half-luminance angles",
        "Illuminance map “above”",
        "mean illuminance (lx)",
        "balance residual",
        "Run plan",
        "data:image/png;base64,",
    ] {
        assert!(html.contains(want), "report lacks {want:?}");
    }
    // `lightguide report` rebuilds the same page from the folder.
    std::fs::remove_file(out.join("report.html")).unwrap();
    let o = lg(&["report", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(out.join("report.html")).unwrap(),
        html
    );
    // A folder without a run is refused, and nothing is written.
    let empty = t.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let o = lg(&["report", empty.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("summary.json"));
    assert!(!empty.join("report.html").exists());

    let Some(browser) = chromium() else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI must have chromium (.ci/run installs it)"
        );
        eprintln!("skipping the browser check: no chromium on PATH");
        return;
    };
    let url = format!("file://{}", out.join("report.html").display());
    let common = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        "--no-first-run",
        "--disable-extensions",
    ];
    let dom = Command::new(&browser)
        .args(common)
        .arg("--dump-dom")
        .arg(&url)
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    let check = dom
        .split("render check: ")
        .nth(1)
        .and_then(|s| s.split('<').next())
        .unwrap_or("");
    // "I/N images, C/M charts": all of them, and some of each.
    let nums: Vec<u32> = check
        .split(|c: char| !c.is_ascii_digit())
        .filter_map(|x| x.parse().ok())
        .collect();
    assert!(
        nums.len() == 4 && nums[0] == nums[1] && nums[2] == nums[3] && nums[1] >= 2 && nums[3] >= 5,
        "render check: {check:?}"
    );
    let shot = t.path().join("shot.png");
    let o = Command::new(&browser)
        .args(common)
        .arg("--window-size=1200,3600")
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .unwrap();
    assert!(
        shot.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut rd = dec.read_info().unwrap();
    let mut buf = vec![0; rd.output_buffer_size()];
    let info = rd.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = (info.width * info.height) as usize;
    let coloured = buf[..px * ch]
        .chunks(ch)
        .filter(|p| {
            let (mx, mn) = (p[..3].iter().max().unwrap(), p[..3].iter().min().unwrap());
            mx - mn > 60
        })
        .count();
    // The false-colour map alone covers ~720 × 480 px of the 1200 × 3600 page.
    assert!(
        coloured as f64 > 0.05 * px as f64,
        "only {coloured} of {px} pixels are coloured: plots did not render"
    );
    // And printed to PDF by the browser.
    let o = lg(&["report", out.to_str().unwrap(), "--pdf"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let pdf = std::fs::read(out.join("report.pdf")).unwrap();
    assert!(
        pdf.starts_with(b"%PDF") && pdf.len() > 20_000,
        "{} bytes",
        pdf.len()
    );
    assert!(!out.join(".report.pdf.tmp").exists());
}

/// A device with a film stack: its section (flows, recycling, the rear
/// polarizer's light) is in the report.
#[test]
fn report_shows_film_stacks() {
    let (_t, _out, html) = simulate_with_report(
        r#"{ "name": "stack", "ambient": "air",
  "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [20, 20, 2] }, "material": "pmma",
      "faces": { "-z": { "type": "lambertian", "reflectance": 0.9 } },
      "films": { "+z": [ { "type": "prism", "apex_deg": 90, "pitch_um": 50, "groove_deg": 0 },
                         { "type": "reflective_polarizer", "axis_deg": 0, "t_pass": 0.9, "r_block": 0.95 },
                         { "type": "absorbing_polarizer", "axis_deg": 0, "t_pass": 0.9 } ] } } ],
  "sources": [ { "type": "led", "name": "led", "position": [-10.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [2, 1],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "white_led", "variant": "neutral" }, "flux": { "lm": 10 } } ],
  "observers": [ { "type": "far_field", "name": "top", "face": "guide.+z", "theta_step_deg": 10, "phi_step_deg": 30 } ],
  "emitting_face": "guide.+z",
  "simulation": { "rays": 20000, "batches": 10, "seed": 5 } }"#,
    );
    for want in [
        "Film stack over guide.+z",
        "prism film (pc, apex 90°, pitch 50 µm",
        "recycling gain",
        "of the flux sent back, returned usable",
        "entering the rear polarizer (film 3)",
        "degree of linear polarization",
        "luminance against viewing angle",
    ] {
        assert!(html.contains(want), "report lacks {want:?}");
    }
}

/// A measured source: its ray file in the sources table and the plan; a
/// face's conoscope picture.
#[test]
fn report_shows_a_ray_file_source() {
    let rays = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("devices/rays/white-side-led.tm25ray");
    let (_t, _out, html) = simulate_with_report(&format!(
        r#"{{ "name": "measured", "ambient": "air",
  "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [20, 20, 2] }}, "material": "pmma" }} ],
  "sources": [ {{ "type": "ray_file", "name": "led", "file": {:?}, "position": [-10.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1] }} ],
  "observers": [ {{ "type": "far_field", "name": "ff", "theta_step_deg": 10, "phi_step_deg": 30 }},
                 {{ "type": "far_field", "name": "top", "face": "guide.+z", "theta_step_deg": 10, "phi_step_deg": 30, "conoscope": true }} ],
  "simulation": {{ "rays": 20000, "batches": 10, "seed": 5 }} }}"#,
        rays.to_str().unwrap()
    ));
    for want in [
        "conoscope: luminance in every bin out to 80° (guide.+z; data: conoscope-top.csv)",
        "white-side-led.tm25ray (TM-25, 20000 rays)",
        "drawn with replacement ∝ flux",
        "a wavelength per ray",
    ] {
        assert!(html.contains(want), "report lacks {want:?}");
    }
}
