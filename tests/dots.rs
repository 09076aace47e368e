//! Printed dots (a face finish whose coverage varies over the face): full
//! coverage is a Lambertian face, a pencil beam meets a dot with the local
//! (bilinear) coverage, and the bidirectional surface estimator sees the
//! dots' radiance c·ρE/π.

mod common;

use common::*;
use lightguide::tally::Estimator;
use lightguide::tally::Unit;

fn plate(finish: &str, beam_x: f64, radius: f64, observers: &str) -> String {
    // 10 × 10 × 2 mm slab of n = 1 (no Fresnel reflection): a beam from
    // below meets the dotted −z face once; what a dot reflects leaves downward.
    format!(
        r#"{{ "name": "dots", "ambient": "vacuum",
  "materials": {{ "n1": {{ "type": "constant", "n": 1.0 }} }},
  "bodies": [ {{ "name": "slab", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [10, 10, 2] }}, "material": "n1",
               "faces": {{ "-z": {finish} }} }} ],
  "sources": [ {{ "type": "beam", "name": "b", "position": [{beam_x}, 0, -5], "direction": [0, 0, 1], "radius": {radius},
                 "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {observers} ],
  "simulation": {{ "rays": 200000, "batches": 20, "seed": 9 }} }}"#
    )
}

#[test]
fn a_pencil_beam_meets_dots_with_the_local_coverage() {
    // Coverage along u (x from −5): cells centred at −2.5 and 2.5 mm.
    let finish = r#"{ "type": "dots", "reflectance": 0.8, "coverage": { "axis": "u", "values": [0.2, 0.8] } }"#;
    for (x, c) in [(0.0, 0.5), (-2.5, 0.2), (-4.5, 0.2), (1.25, 0.65)] {
        let run = run_json(&plate(finish, x, 0.0, ""), 0);
        let absorbed = run
            .result
            .stats
            .get(run.result.layout.absorbed_surface(Unit::W, 0));
        let down = run.escaped("slab.-z");
        let up = run.escaped("slab.+z");
        for (name, got, want) in [
            ("absorbed", absorbed, c * 0.2),
            ("diffuse down", down, c * 0.8),
            ("through", up, 1.0 - c),
        ] {
            // Binomial: SE = √(p(1−p)/N) ≈ 1e-3; the estimate's own SE is the measure.
            assert!(
                (got.mean - want).abs() <= 4.0 * got.std_err + 1e-9,
                "x {x}: {name} {got:?} vs {want}"
            );
        }
        let (b, _) = run.balance();
        assert!(b.abs() < 1e-9);
    }
}

#[test]
fn full_coverage_is_a_lambertian_face() {
    let obs = r#"{ "type": "luminance_map", "name": "bottom", "face": "slab.-z", "cells": [2, 2], "queries_per_cell": 8, "forward_cone_deg": 20 }"#;
    let a = run_json(
        &plate(
            r#"{ "type": "dots", "reflectance": 0.7, "coverage": 1 }"#,
            0.0,
            20.0,
            obs,
        ),
        0,
    );
    let b = run_json(
        &plate(
            r#"{ "type": "lambertian", "reflectance": 0.7 }"#,
            0.0,
            20.0,
            obs,
        ),
        0,
    );
    for face in ["slab.-z", "slab.+z"] {
        let (x, y) = (a.escaped(face), b.escaped(face));
        assert!(
            (x.mean - y.mean).abs() <= 4.0 * (x.std_err.powi(2) + y.std_err.powi(2)).sqrt() + 1e-12,
            "{face}: {x:?} vs {y:?}"
        );
    }
}

#[test]
fn the_surface_estimator_sees_the_dots_radiance() {
    // A wide beam (r = 20 mm ≫ the face) lights the face uniformly,
    // E = Φ/(π r²); half-covered with ρ = 0.8 dots, the face seen from below
    // has L = c ρ E / π (the bare part transmits, n = 1).
    let (c, rho, r) = (0.5, 0.8, 20.0);
    let obs = r#"{ "type": "luminance_map", "name": "bottom", "face": "slab.-z", "cells": [2, 2], "queries_per_cell": 16, "forward_cone_deg": 20 }"#;
    let finish = format!(r#"{{ "type": "dots", "reflectance": {rho}, "coverage": {c} }}"#);
    let run = run_json(&plate(&finish, 0.0, r, obs), 0);
    let pi = std::f64::consts::PI;
    let want = c * rho / (pi * r * r) / pi; // W/(mm² sr)
    let l = &run.result.layout;
    for cell in 0..4 {
        for (name, e) in [
            ("surface estimator", Estimator::Point),
            ("forward-only", Estimator::Forward),
        ] {
            let x = run.result.stats.get(l.map(0, e, Unit::W, cell));
            assert!(
                (x.mean - want).abs() <= 4.0 * x.std_err + 0.01 * want,
                "cell {cell} {name}: {x:?} vs {want}"
            );
        }
    }
}

#[test]
fn dots_are_refused_where_they_cannot_go() {
    for (finish_at, why) in [
        (
            r#""finish": { "type": "dots", "reflectance": 0.8, "coverage": 0.5 }"#,
            "faces",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": 1.5 } }"#,
            "coverage must lie in 0..1",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": { "cells": [2, 2], "values": [0.1] } } }"#,
            "1 values for 2×2 cells",
        ),
        (
            r#""faces": { "-z": { "type": "dots", "reflectance": 0.8, "coverage": { "axis": "w", "values": [0.1] } } }"#,
            "axis",
        ),
    ] {
        let json = format!(
            r#"{{ "name": "d", "bodies": [ {{ "name": "s", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [1, 1, 1] }}, "material": "pmma", {finish_at} }} ],
               "sources": [ {{ "type": "beam", "name": "b", "position": [0, 0, -5], "direction": [0, 0, 1], "spectrum": {{ "type": "monochromatic", "wavelength_nm": 555 }}, "flux": {{ "w": 1 }} }} ] }}"#
        );
        let e = lightguide::device::Device::from_json(&json, "d.json", std::path::Path::new("."))
            .unwrap_err()
            .to_string();
        assert!(e.contains(why), "{e}");
    }
}

/// `lightguide dots`: the printable layout of a face's coverage table — as
/// many circles in the SVG as rows in the CSV, their area over the face the
/// coverage the table asks for (a whole square grid samples a uniform
/// table exactly), and a wrong face refused with nothing written.
#[test]
fn dot_layout_prints_the_coverage_the_table_asks_for() {
    let t = tempfile::tempdir().unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(
        &dev,
        r#"{ "name": "dotted", "ambient": "air",
  "bodies": [ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [40, 20, 2] }, "material": "pmma",
      "faces": { "-z": { "type": "dots", "reflectance": 0.9, "coverage": 0.25 } } } ],
  "sources": [ { "type": "led", "name": "led", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [2, 1],
                 "pattern": { "type": "lambertian" }, "spectrum": { "type": "monochromatic", "wavelength_nm": 550 }, "flux": { "w": 1 } } ],
  "observers": [ { "type": "far_field", "name": "ff" } ] }"#,
    )
    .unwrap();
    let out = t.path().join("out");
    let run = |face: &str, grid: &str| {
        lg(&[
            "dots",
            dev.to_str().unwrap(),
            "--face",
            face,
            "--pitch-mm",
            "0.5",
            "--grid",
            grid,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let o = run("guide.+z", "square");
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("guide.+z") && e.contains("guide.-z"), "{e}");
    assert!(!out.exists(), "nothing written on a refusal");
    for grid in ["square", "hex"] {
        let o = run("guide.-z", grid);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows = read_csv(&out.join("dots.csv"));
        let svg = std::fs::read_to_string(out.join("dots.svg")).unwrap();
        assert_eq!(svg.matches("<circle").count(), rows.len(), "{grid}");
        assert!(svg.contains(r#"width="40mm" height="20mm""#), "true scale");
        // The DXF, read by an independent reader: millimetres, the outline,
        // and one circle per row of dots.csv at its centre and radius.
        let drawing = dxf::Drawing::load_file(out.join("dots.dxf")).expect("dxf reads dots.dxf");
        assert_eq!(
            drawing.header.default_drawing_units,
            dxf::enums::Units::Millimeters
        );
        let (mut circles, mut lines) = (Vec::new(), 0);
        for e in drawing.entities() {
            match &e.specific {
                dxf::entities::EntityType::Circle(c) => {
                    circles.push((c.center.x, c.center.y, c.radius))
                }
                dxf::entities::EntityType::Line(l) => {
                    lines += 1;
                    assert!(l.p1.x.max(l.p2.x) <= 40.0 + 1e-9 && l.p1.y.max(l.p2.y) <= 20.0 + 1e-9);
                }
                _ => {}
            }
        }
        assert_eq!(lines, 4, "the face's outline");
        assert_eq!(circles.len(), rows.len(), "{grid}: a circle per dot");
        for (c, r) in circles.iter().zip(&rows) {
            let (u, v, d): (f64, f64, f64) = (
                r["u_mm"].parse().unwrap(),
                r["v_mm"].parse().unwrap(),
                r["diameter_mm"].parse().unwrap(),
            );
            assert!(
                (c.0 - u).abs() < 1e-5 && (c.1 - v).abs() < 1e-5 && (c.2 - 0.5 * d).abs() < 1e-5
            );
        }
        let area: f64 = rows
            .iter()
            .map(|r| {
                let d: f64 = r["diameter_mm"].parse().unwrap();
                std::f64::consts::PI * d * d / 4.0
            })
            .sum();
        let printed = area / 800.0;
        if grid == "square" {
            assert_eq!(rows.len(), 80 * 40);
            assert!((printed - 0.25).abs() < 1e-5, "{printed}");
        } else {
            // The hexagonal rows fill floor(20 / h)·h of the height.
            let h = 0.5 * 3f64.sqrt() / 2.0;
            let filled = (20.0 / h).floor() * h / 20.0;
            assert!(
                (printed - 0.25 * filled).abs() < 0.25 * 0.5 / 40.0,
                "{printed}"
            );
        }
        for r in &rows {
            assert!(r["z_mm"].parse::<f64>().unwrap() == -1.0, "on the -z face");
        }
    }
    // One diameter, the spacing following the coverage (error diffusion):
    // every dot 0.2 mm, their area the table's 0.25 to within a row of
    // dots (the last row's carried error is dropped).
    let dots = |extra: &[&str]| {
        let d = dev.to_str().unwrap();
        let o = out.to_str().unwrap();
        let mut args = vec!["dots", d, "--face", "guide.-z", "--out", o];
        args.extend_from_slice(extra);
        lg(&args)
    };
    let o = dots(&["--diameter-um", "200"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = read_csv(&out.join("dots.csv"));
    assert!(rows.iter().all(|r| r["diameter_mm"] == "0.200000"));
    let dot = std::f64::consts::PI * 0.01;
    let printed = rows.len() as f64 * dot / 800.0;
    assert!((printed - 0.25).abs() < 200.0 * dot / 800.0, "{printed}");
    // A grid and a fixed diameter do not go together.
    let o = dots(&["--diameter-um", "200", "--grid", "hex"]);
    assert!(!o.status.success());
}

/// A guide whose −z face carries `coverage` (JSON): 40 × 20 × 2 mm PMMA,
/// scattering (a mean free path of 5 mm), lit from its −x edge; a map of the
/// +z face.
fn printed_guide(coverage: &str, rays: u64) -> String {
    format!(
        r#"{{ "name": "printed", "ambient": "air",
  "media": {{ "m": {{ "sigma_s": 0.2, "sigma_a": 0.001, "phase": {{ "type": "hg", "g": 0.5 }} }} }},
  "bodies": [ {{ "name": "guide", "shape": {{ "type": "box", "center": [0, 0, 0], "size": [40, 20, 2] }}, "material": "pmma", "medium": "m",
      "faces": {{ "-z": {{ "type": "dots", "reflectance": 0.9, "coverage": {coverage} }},
                 "+x": {{ "type": "mirror", "reflectance": 0.9 }} }} }} ],
  "sources": [ {{ "type": "led", "name": "led", "position": [-20.1, 0, 0], "direction": [1, 0, 0], "up": [0, 0, 1], "size": [20, 2],
                 "pattern": {{ "type": "lambertian" }}, "spectrum": {{ "type": "monochromatic", "wavelength_nm": 550 }}, "flux": {{ "w": 1 }} }} ],
  "observers": [ {{ "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [4, 2], "estimator": "point", "forward_cone_deg": 20, "queries_per_cell": 16 }} ],
  "simulation": {{ "rays": {rays}, "batches": 20, "seed": 4 }} }}"#
    )
}

/// Dots given one by one and traced as geometry reproduce the coverage
/// model they were printed from, once they are far smaller than the map's
/// cells: `lightguide dots` prints a graded table (0.08 → 0.6 along u) as
/// 0.25 mm square-grid dots, a second device reads that dots.csv, and the
/// two agree on the flux out of every face and the top map cell by cell.
/// The same dots turned a quarter (u and v swapped) do not. The guide
/// scatters: the coverage model meets a dot independently at every hit,
/// which a periodic grid in a clear guide does not (a ray whose bounce
/// spacing is near a multiple of the pitch keeps missing, or hitting, the
/// dots: measured at σ_s 0.01 /mm, 2.6 % more light back out of the lit
/// edge with the grid than with the table, 0.7 % with dots placed at random;
/// devices/README.md).
#[test]
fn explicit_dots_reproduce_the_coverage_they_were_printed_from() {
    let t = tempfile::tempdir().unwrap();
    let table = r#"{ "axis": "u", "values": [0.08, 0.25, 0.6] }"#;
    let rays = env_u64("DOT_RAYS", 400_000);
    let dev = t.path().join("table.json");
    std::fs::write(&dev, printed_guide(table, rays)).unwrap();
    let out = t.path().join("layout");
    ok(&[
        "dots",
        dev.to_str().unwrap(),
        "--face",
        "guide.-z",
        "--pitch-mm",
        "0.25",
        "--out",
        out.to_str().unwrap(),
    ]);
    // The device reads the layout relative to itself.
    let dotted = t.path().join("dotted.json");
    std::fs::write(
        &dotted,
        printed_guide(r#"{ "file": "layout/dots.csv" }"#, rays),
    )
    .unwrap();
    let a = run_file(&dev, Default::default());
    let b = run_file(&dotted, Default::default());
    let joint = |x: lightguide::tally::Estimate, y: lightguide::tally::Estimate| {
        (x.mean - y.mean).abs() / (x.std_err.powi(2) + y.std_err.powi(2)).sqrt()
    };
    for face in ["guide.+z", "guide.-z", "guide.-x", "guide.+y"] {
        let (x, y) = (a.escaped(face), b.escaped(face));
        assert!(joint(x, y) <= 4.0, "{face}: table {x:?}, dots {y:?}");
    }
    let mut chi2 = 0.0;
    for c in 0..8 {
        let (x, y) = (
            cells_mean(&a, 0, Estimator::Point, &[c]),
            cells_mean(&b, 0, Estimator::Point, &[c]),
        );
        assert!(joint(x, y) <= 4.0, "cell {c}: table {x:?}, dots {y:?}");
        chi2 += joint(x, y).powi(2);
    }
    eprintln!("top map, table against dots: χ²/cell {:.2}", chi2 / 8.0);
    assert!(chi2 / 8.0 < 2.5);
    // Turned a quarter: the gradient runs along v and the map tells.
    let rows = read_csv(&out.join("dots.csv"));
    let mut turned = String::from("u_mm,v_mm,diameter_mm\n");
    for r in &rows {
        let (u, v): (f64, f64) = (r["u_mm"].parse().unwrap(), r["v_mm"].parse().unwrap());
        // v (0..20) → u scaled into 0..40, u → v scaled into 0..20: a
        // gradient along v, the same dots.
        turned += &format!("{},{},{}\n", 2.0 * v, 0.5 * u, r["diameter_mm"]);
    }
    std::fs::write(t.path().join("turned.csv"), turned).unwrap();
    let turned_dev = t.path().join("turned.json");
    std::fs::write(
        &turned_dev,
        printed_guide(r#"{ "file": "turned.csv" }"#, rays),
    )
    .unwrap();
    let c = run_file(&turned_dev, Default::default());
    let worst = (0..8)
        .map(|k| {
            joint(
                cells_mean(&a, 0, Estimator::Point, &[k]),
                cells_mean(&c, 0, Estimator::Point, &[k]),
            )
        })
        .fold(0.0, f64::max);
    eprintln!("turned layout: worst cell {worst:.1} joint SE off the table's");
    assert!(worst > 6.0, "the turned layout differs somewhere: {worst}");
}

/// A dot file's mistakes name the file and its line; nothing runs.
#[test]
fn dot_file_mistakes_name_the_file_and_line() {
    let t = tempfile::tempdir().unwrap();
    for (csv, why) in [
        (
            "u_mm,v_mm,diameter_mm\n1,1,0.1\n2,2,-0.1\n",
            "line 3: diameter_mm must be positive",
        ),
        (
            "u_mm,v_mm,diameter_mm\n# a comment\n1,1,0.1\n45,2,0.1\n",
            "line 4: the centre (45, 2) mm lies off the face",
        ),
        (
            "u_mm,v_mm,diameter_mm\n1,x,0.1\n",
            "line 2: v_mm is not a finite number",
        ),
        ("u,v,d\n1,1,0.1\n", "no column \"u_mm\""),
        ("u_mm,v_mm,diameter_mm\n", "no dots"),
    ] {
        std::fs::write(t.path().join("bad.csv"), csv).unwrap();
        let json = printed_guide(r#"{ "file": "bad.csv" }"#, 1000);
        let e = lightguide::device::Device::from_json(&json, "d.json", t.path())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bodies[0].faces.-z.coverage.file")
                && e.contains("bad.csv")
                && e.contains(why),
            "{why}: {e}"
        );
    }
    // A layout cannot be made from explicit dots.
    std::fs::write(t.path().join("ok.csv"), "u_mm,v_mm,diameter_mm\n1,1,0.1\n").unwrap();
    let dev = t.path().join("d.json");
    std::fs::write(&dev, printed_guide(r#"{ "file": "ok.csv" }"#, 1000)).unwrap();
    let o = lg(&[
        "dots",
        dev.to_str().unwrap(),
        "--face",
        "guide.-z",
        "--pitch-mm",
        "1",
        "--out",
        t.path().join("o").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("ok.csv"));
}
