//! Bad input through the real binary: each class gets one clear message
//! naming the file and the JSON path (or line/column), a non-zero exit, and
//! no output written; a previous report is left as it was.

use std::path::Path;
use std::process::Command;

mod common;
use common::GOOD;

fn run(dir: &Path, json: &str, out: &Path) -> (bool, String) {
    let dev = dir.join("device.json");
    std::fs::write(&dev, json).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .args([
            "simulate",
            dev.to_str().unwrap(),
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

/// Replace the first occurrence of `from` in the good device.
fn bad(from: &str, to: &str) -> String {
    assert!(
        GOOD.contains(from),
        "test pattern {from:?} not in the good device"
    );
    GOOD.replacen(from, to, 1)
}

fn expect_error(json: &str, expected: &[&str], setup: impl Fn(&Path)) {
    let dir = tempfile::tempdir().unwrap();
    setup(dir.path());
    let out = dir.path().join("report");
    let (ok, stderr) = run(dir.path(), json, &out);
    assert!(!ok, "expected failure, got success; stderr: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "stderr {stderr:?} lacks {e:?}");
    }
    assert_eq!(stderr.trim().lines().count(), 1, "one message: {stderr:?}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.exists(), "nothing may be written on failure");
}

#[test]
fn the_good_device_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let (ok, stderr) = run(dir.path(), GOOD, &out);
    assert!(ok, "{stderr}");
    for f in ["summary.json", "goniometric-ff.csv", "goniometric-ff.png"] {
        assert!(out.join(f).exists(), "{f}");
    }
    // No temporary files are left behind.
    assert!(
        std::fs::read_dir(&out).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp"))
    );
}

#[test]
fn malformed_json_names_line_and_column() {
    expect_error(
        &GOOD.replacen("\"ok\",", "\"ok\",,", 1),
        &["device.json", "line 2 column"],
        |_| {},
    );
    expect_error(&GOOD[..GOOD.len() / 2], &["device.json", "EOF"], |_| {});
    expect_error(
        &bad("\"sigma_s\": 0.05", "\"sigma_s\": NaN"),
        &["line 3"],
        |_| {},
    );
}

#[test]
fn unknown_fields_and_wrong_types_name_the_path_and_the_valid_fields() {
    expect_error(
        &bad(
            "\"material\": \"pmma\"",
            "\"colour\": \"red\", \"material\": \"pmma\"",
        ),
        &["bodies[0]", "unknown field `colour`", "material"],
        |_| {},
    );
    expect_error(
        &bad("\"rays\": 2000", "\"rays\": \"many\""),
        &["simulation.rays", "invalid type"],
        |_| {},
    );
    expect_error(
        &bad("\"rays\": 2000", "\"rays\": 1e300"),
        &["simulation.rays"],
        |_| {},
    );
}

#[test]
fn unknown_names_list_the_known_ones() {
    expect_error(
        &bad("\"medium\": \"diffuser\"", "\"medium\": \"difuser\""),
        &[
            "bodies[0].medium",
            "no medium named \"difuser\"; known: diffuser",
        ],
        |_| {},
    );
    expect_error(
        &bad("\"material\": \"pmma\"", "\"material\": \"pmmma\""),
        &["bodies[0].material", "no material named \"pmmma\"", "pmma"],
        |_| {},
    );
    expect_error(
        &bad("\"guide.+z\"", "\"guide.+w\""),
        &["emitting_face", "unknown face"],
        |_| {},
    );
    expect_error(
        &bad("\"variant\": \"warm\"", "\"variant\": \"tepid\""),
        &["sources[0].spectrum.variant", "`warm`, `neutral`, `cool`"],
        |_| {},
    );
}

#[test]
fn non_physical_values_are_refused() {
    expect_error(
        &bad("\"g\": 0.7", "\"g\": 1.2"),
        &["media.diffuser.phase.g", "(−1, 1)"],
        |_| {},
    );
    expect_error(
        &bad("\"g\": 0.7", "\"g\": -1"),
        &["media.diffuser.phase.g"],
        |_| {},
    );
    expect_error(
        &bad("\"sigma_a\": 0.001", "\"sigma_a\": -0.001"),
        &["media.diffuser.sigma_a", "≥ 0"],
        |_| {},
    );
    expect_error(
        &bad("\"size\": [20, 10, 2]", "\"size\": [20, 10, 0]"),
        &["bodies[0].shape.size[2]", "positive"],
        |_| {},
    );
    expect_error(
        &bad("\"lm\": 10", "\"lm\": -10"),
        &["sources[0].flux.lm"],
        |_| {},
    );
    expect_error(
        &bad("\"batches\": 4", "\"batches\": 1"),
        &["simulation.batches"],
        |_| {},
    );
    expect_error(
        &bad("\"direction\": [1, 0, 0]", "\"direction\": [0, 0, 0]"),
        &["sources[0].direction", "non-zero"],
        |_| {},
    );
}

#[test]
fn geometry_conflicts_are_refused() {
    // A second box that cuts through the guide.
    let json = bad(
        "\"medium\": \"diffuser\" } ]",
        "\"medium\": \"diffuser\" }, { \"name\": \"cutter\", \"shape\": { \"type\": \"box\", \"center\": [10, 0, 0], \"size\": [4, 4, 4] }, \"finish\": { \"type\": \"absorber\" } } ]",
    );
    expect_error(&json, &["bodies[", "overlaps"], |_| {});
    // An LED whose emitting area straddles the guide's face.
    // (A rectangle lying in the face plane counts as in optical contact; one
    // that sticks through the face does not make sense.)
    let straddle = bad(
        "\"position\": [-10.2, 0, 0], \"direction\": [1, 0, 0]",
        "\"position\": [-10.0, 0, 0], \"direction\": [0, 0, 1]",
    );
    expect_error(&straddle, &["sources[0]", "crosses a body surface"], |_| {});
}

#[test]
fn missing_and_malformed_referenced_files() {
    let mesh = bad(
        "\"shape\": { \"type\": \"box\", \"center\": [0, 0, 0], \"size\": [20, 10, 2] }",
        "\"shape\": { \"type\": \"mesh\", \"file\": \"guide.obj\" }",
    )
    .replace("\"guide.+z\"", "\"guide\"");
    expect_error(
        &mesh,
        &["bodies[0].shape.file", "guide.obj", "cannot read"],
        |_| {},
    );
    expect_error(&mesh, &["bodies[0].shape.file", "guide.obj"], |d| {
        std::fs::write(d.join("guide.obj"), [0u8, 159, 146, 150, 255, 0, 1, 2]).unwrap()
    });
    expect_error(&mesh, &["bodies[0].shape.file", "no faces"], |d| {
        std::fs::write(d.join("guide.obj"), "# nothing here\n").unwrap()
    });
    expect_error(&mesh, &["bodies[0].shape.file", "zero area"], |d| {
        std::fs::write(d.join("guide.obj"), "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").unwrap()
    });

    let csv = bad(
        "{ \"type\": \"white_led\", \"variant\": \"warm\" }",
        "{ \"type\": \"csv\", \"file\": \"led.csv\" }",
    );
    expect_error(
        &csv,
        &["sources[0].spectrum.file", "led.csv", "cannot read"],
        |_| {},
    );
    expect_error(&csv, &["led.csv line 3", "not a finite number"], |d| {
        std::fs::write(d.join("led.csv"), "nm,value\n400,1\n500,abc\n").unwrap()
    });
    expect_error(&csv, &["led.csv", "strictly increasing"], |d| {
        std::fs::write(d.join("led.csv"), "nm,value\n500,1\n400,1\n").unwrap()
    });
    expect_error(&csv, &["led.csv", "strictly increasing"], |d| {
        std::fs::write(d.join("led.csv"), "nm,value\n400,1\n400,2\n").unwrap()
    });
    expect_error(&csv, &["led.csv", "negative"], |d| {
        std::fs::write(d.join("led.csv"), "nm,value\n400,1\n500,-2\n").unwrap()
    });
}

#[test]
fn a_failed_run_leaves_the_previous_report_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("report");
    let (ok, e) = run(dir.path(), GOOD, &out);
    assert!(ok, "{e}");
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let (ok, _) = run(dir.path(), &bad("\"g\": 0.7", "\"g\": 7"), &out);
    assert!(!ok);
    assert_eq!(std::fs::read(out.join("summary.json")).unwrap(), before);
    // A file where the output folder should be: clear error, nothing destroyed.
    let blocker = dir.path().join("blocker");
    std::fs::write(&blocker, "keep me").unwrap();
    let (ok, e) = run(dir.path(), GOOD, &blocker);
    assert!(!ok && e.contains("not a folder"), "{e}");
    assert_eq!(std::fs::read_to_string(&blocker).unwrap(), "keep me");
}

#[test]
fn check_validates_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let dev = dir.path().join("device.json");
    std::fs::write(&dev, GOOD).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .current_dir(dir.path())
        .args(["check", "device.json"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("run plan") && s.contains("volume transport  guide (diffuser)"),
        "{s}"
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn non_physical_particles_are_refused() {
    let particles = |fields: &str| {
        bad(
            "\"diffuser\": { \"sigma_s\": 0.05, \"sigma_a\": 0.001, \"phase\": { \"type\": \"hg\", \"g\": 0.7 } }",
            &format!("\"diffuser\": {{ \"particles\": {{ {fields}, \"host\": \"pmma\" }} }}"),
        )
    };
    let ok = "\"index\": 1.59, \"radius_um\": 1.0, \"volume_fraction\": 1e-3";
    // The good particle medium runs.
    let dir = tempfile::tempdir().unwrap();
    let (good, e) = run(dir.path(), &particles(ok), &dir.path().join("r"));
    assert!(good, "{e}");
    expect_error(
        &particles("\"index\": 1.59, \"radius_um\": -1.0, \"volume_fraction\": 1e-3"),
        &["media.diffuser.particles.radius_um", "positive"],
        |_| {},
    );
    expect_error(
        &particles("\"index\": 1.59, \"radius_um\": 1.0, \"volume_fraction\": 0.74"),
        &["media.diffuser.particles.volume_fraction", "0.74"],
        |_| {},
    );
    expect_error(
        &particles("\"index\": 1.59, \"radius_um\": 1.0, \"volume_fraction\": 0"),
        &["media.diffuser.particles.volume_fraction"],
        |_| {},
    );
    expect_error(
        &particles(
            "\"index\": { \"n\": 1.59, \"k\": -0.01 }, \"radius_um\": 1.0, \"volume_fraction\": 1e-3",
        ),
        &["media.diffuser.particles.index.k", "≥ 0"],
        |_| {},
    );
    expect_error(
        &particles("\"index\": \"unobtainium\", \"radius_um\": 1.0, \"volume_fraction\": 1e-3"),
        &["media.diffuser.particles.index", "no material named"],
        |_| {},
    );
    expect_error(
        &particles("\"index\": 1.59, \"volume_fraction\": 1e-3"),
        &["media.diffuser.particles", "radius_um or lognormal"],
        |_| {},
    );
    // Host and body material must agree.
    expect_error(
        &particles(ok).replace("\"host\": \"pmma\"", "\"host\": \"pc\""),
        &["bodies[0].material", "particles in \"pc\""],
        |_| {},
    );
}
