//! Hostile and careless input through the real binary (issue "a fresh clone,
//! a careless user, a hostile world"): each case asserts the exit code, the
//! words of the one message, and that the output folder is left untouched.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::GOOD;

fn lg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

struct Case {
    _dir: tempfile::TempDir,
    root: PathBuf,
    device: String,
    out: PathBuf,
}

impl Case {
    fn new(json: &[u8]) -> Case {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().to_path_buf();
        let device = root.join("device.json");
        std::fs::write(&device, json).unwrap();
        Case {
            device: device.to_string_lossy().into_owned(),
            out: root.join("out"),
            root,
            _dir: dir,
        }
    }

    fn simulate(&self, extra: &[&str]) -> Output {
        let mut args = vec![
            "simulate",
            &self.device,
            "--quiet",
            "--out",
            self.out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        lg(&args)
    }

    /// A refusal: non-zero exit, one line naming every `words`, no panic,
    /// and no output folder.
    fn refused(&self, extra: &[&str], words: &[&str]) {
        let o = self.simulate(extra);
        let e = stderr(&o);
        assert!(!o.status.success(), "accepted {extra:?}: {e}");
        for w in words {
            assert!(e.contains(w), "message {e:?} lacks {w:?}");
        }
        assert!(!e.contains("panicked"), "{e}");
        assert!(!self.out.exists(), "{extra:?} wrote {}", self.out.display());
    }
}

#[test]
fn documents_that_are_not_one_json_object() {
    Case::new(format!("{GOOD} }}}}").as_bytes())
        .refused(&[], &["device.json", "line 10", "after the end"]);
    Case::new(b"[1, 2]").refused(&[], &["device.json", "line 1 column 1", "one JSON object"]);
    Case::new(b"  \n").refused(&[], &["device.json", "empty"]);
    // A UTF-8 byte-order mark (Windows editors) is accepted.
    let mut bom = vec![0xef, 0xbb, 0xbf];
    bom.extend_from_slice(GOOD.as_bytes());
    let c = Case::new(&bom);
    let o = c.simulate(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn referenced_files_are_read_with_a_cap() {
    // A spectrum at /dev/zero used to abort the process allocating memory.
    let json = GOOD.replace(
        r#"{ "type": "white_led", "variant": "warm" }"#,
        r#"{ "type": "csv", "file": "/dev/zero" }"#,
    );
    Case::new(json.as_bytes()).refused(
        &[],
        &[
            "sources[0].spectrum.file",
            "/dev/zero",
            "not a regular file",
        ],
    );
    // A spectrum where no material is defined (below PMMA's Sellmeier pole).
    let json = GOOD.replace(
        r#"{ "type": "white_led", "variant": "warm" }"#,
        r#"{ "type": "csv", "file": "uv.csv" }"#,
    );
    let c = Case::new(json.as_bytes());
    std::fs::write(c.root.join("uv.csv"), "nm,value\n-100,1\n-50,1\n").unwrap();
    c.refused(
        &[],
        &["sources[0].spectrum.file", "uv.csv line 2", "200..3000 nm"],
    );
}

#[test]
fn cli_numbers_follow_the_device_rules() {
    let c = Case::new(GOOD.as_bytes());
    c.refused(&["--rays", "3"], &["--rays 3", "4 batches"]);
    c.refused(&["--rays", "2e13"], &["--rays", "1e12"]);
    c.refused(&["--rays", "1.5"], &["--rays", "whole number"]);
    c.refused(&["--threads", "5000"], &["--threads", "1024"]);
    // Exponent notation, as in the JSON.
    let o = c.simulate(&["--rays", "4e3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(c.out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["rays"], 4000, "{s}");
}

#[test]
fn the_output_folder_is_checked_before_tracing_and_held_while_running() {
    let c = Case::new(GOOD.as_bytes());
    // A file where the folder should be: refused, the file untouched.
    std::fs::write(&c.out, b"mine").unwrap();
    let o = c.simulate(&[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("not a folder"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&c.out).unwrap(), b"mine");
    std::fs::remove_file(&c.out).unwrap();
    // A folder that cannot be created.
    let o = lg(&[
        "simulate",
        &c.device,
        "-q",
        "--out",
        "/proc/lightguide-test/x",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("cannot create"), "{}", stderr(&o));
    // A folder held by a running process (this test's own, alive) is refused.
    std::fs::create_dir(&c.out).unwrap();
    let lock = c.out.join(".lightguide.lock");
    std::fs::write(&lock, format!("{}\n", std::process::id())).unwrap();
    let o = c.simulate(&[]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("another lightguide run"),
        "{}",
        stderr(&o)
    );
    assert!(!c.out.join("summary.json").exists());
    // A lock left by a process that is gone is taken over, and released.
    std::fs::write(&lock, "4000000000\n").unwrap();
    let o = c.simulate(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!lock.exists(), "the lock is released at the end");
}

#[test]
fn a_finished_folder_holds_only_the_last_runs_files() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices");
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let pol = root.join("polarization-study.json");
    let slab = root.join("bare-slab.json");
    let a = lg(&[
        "simulate",
        pol.to_str().unwrap(),
        "-q",
        "--rays",
        "2e4",
        "--out",
        o,
        "--report",
    ]);
    assert!(a.status.success(), "{}", stderr(&a));
    assert!(out.join("goniometric-far_field.ies").exists() && out.join("report.html").exists());
    std::fs::write(out.join("notes.txt"), b"a user's file").unwrap();
    let b = lg(&[
        "simulate",
        slab.to_str().unwrap(),
        "-q",
        "--rays",
        "2e4",
        "--out",
        o,
    ]);
    assert!(b.status.success(), "{}", stderr(&b));
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    // The slab has no far field: no IES, no polar plot, no stale report.html.
    assert_eq!(names, ["notes.txt", "summary.json"], "{names:?}");
}

#[test]
fn damaged_checkpoint_records_are_refused_naming_the_file() {
    let c = Case::new(GOOD.as_bytes());
    let r = lg(&[
        "simulate",
        &c.device,
        "-q",
        "--batches",
        "0..2",
        "--out",
        c.out.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let rec = c.out.join("checkpoint/batch-000001.bin");
    let good = std::fs::read(&rec).unwrap();
    let merged = c.root.join("merged");
    let merge = || {
        lg(&[
            "merge",
            c.out.to_str().unwrap(),
            "--out",
            merged.to_str().unwrap(),
        ])
    };
    // One flipped byte inside the tally.
    let mut flipped = good.clone();
    let k = flipped.len() - 20;
    flipped[k] ^= 0x40;
    std::fs::write(&rec, &flipped).unwrap();
    let o = merge();
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("batch-000001.bin") && stderr(&o).contains("checksum"),
        "{}",
        stderr(&o)
    );
    assert!(!merged.exists());
    // Cut short: said so, not "another run".
    std::fs::write(&rec, &good[..good.len() / 2]).unwrap();
    let o = merge();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("truncated"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("another run"), "{}", stderr(&o));
    assert!(!merged.exists());
}

#[test]
fn progress_in_a_log_is_a_few_lines() {
    let json = GOOD.replace(
        r#""rays": 2000, "batches": 4"#,
        r#""rays": 60000, "batches": 3000"#,
    );
    let c = Case::new(json.as_bytes());
    // --rays 30000: rays/s must count 10 rays per batch, not the device's 20.
    let o = lg(&[
        "simulate",
        &c.device,
        "--rays",
        "3e4",
        "--out",
        c.out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let lines: Vec<&str> = e.lines().filter(|l| l.contains("batch")).collect();
    assert!(
        (1..=25).contains(&lines.len()),
        "{} progress lines: {e}",
        lines.len()
    );
    assert!(!e.contains('\r'), "no carriage returns in a log");
    assert!(lines.last().unwrap().contains("3000/3000"), "{e}");
}

#[test]
fn ctrl_c_stops_at_a_batch_boundary_and_says_how_to_resume() {
    let json = GOOD.replace(
        r#""rays": 2000, "batches": 4"#,
        r#""rays": 4000000, "batches": 40, "threads": 1"#,
    );
    let c = Case::new(json.as_bytes());
    let child = Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .args(["simulate", &c.device, "-q", "--checkpoint", "--out"])
        .arg(&c.out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let ck = c.out.join("checkpoint");
    let on_disk = || {
        std::fs::read_dir(&ck).map_or(0, |r| {
            r.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("batch-"))
                .count()
        })
    };
    let t0 = std::time::Instant::now();
    while on_disk() < 2 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    // The shell's own `kill` builtin: no procps needed.
    let sent = Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .unwrap();
    assert!(sent.success());
    let o = child.wait_with_output().unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(130), "{e}");
    assert!(
        e.contains("interrupted") && e.contains("batches are on disk"),
        "{e}"
    );
    assert!(
        e.contains(&format!("lightguide simulate --resume {}", c.out.display())),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        !c.out.join("summary.json").exists(),
        "no report from a stopped run"
    );
    assert!(on_disk() >= 2 && on_disk() < 40);
    let held = on_disk() as u64;
    let r = lg(&["simulate", "--resume", c.out.to_str().unwrap(), "-q"]);
    assert!(r.status.success(), "{}", stderr(&r));
    // Its rates are over the rays it traced: the batches that were missing.
    let s = summary(&c.out);
    assert_eq!(s["rays"], 4_000_000);
    assert_eq!(
        s["rays_traced"],
        (40 - held) * 100_000,
        "{held} batches were on disk"
    );
    let rate = s["rays_per_s"].as_f64().unwrap();
    let wall = s["wall_s"].as_f64().unwrap();
    assert!(
        (rate * wall - (40 - held) as f64 * 1e5).abs() < 1.0,
        "{rate} × {wall}"
    );
}

#[test]
fn a_target_error_on_a_zero_quantity_stops_with_a_reason() {
    // The LED faces away from the guide: nothing reaches the emitting face.
    let json = GOOD.replace(r#""direction": [1, 0, 0]"#, r#""direction": [-1, 0, 0]"#);
    let c = Case::new(json.as_bytes());
    let o = c.simulate(&["--target-error", "1%"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(c.out.join("summary.json")).unwrap()).unwrap();
    let why = s["stop_reason"].as_str().unwrap();
    assert!(
        why.contains("undefined") && why.contains("efficiency"),
        "{why}"
    );
    assert!(s["batches"].as_u64().unwrap() <= 20, "{s}");
}

#[test]
fn sweep_and_report_refuse_what_they_cannot_mean() {
    let c = Case::new(GOOD.as_bytes());
    let o = lg(&[
        "sweep",
        &c.device,
        "--set",
        "media.diffuser.sigma_s=0.01,0.02",
        "--set",
        "media.diffuser.sigma_s=0.03",
        "--out",
        c.out.to_str().unwrap(),
        "-q",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("set twice"), "{}", stderr(&o));
    assert!(!c.out.exists());
    // A summary.json that is not one of ours.
    std::fs::create_dir(&c.out).unwrap();
    std::fs::write(c.out.join("summary.json"), br#"{"hello": 1}"#).unwrap();
    let o = lg(&["report", c.out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("not a lightguide run"),
        "{}",
        stderr(&o)
    );
    assert!(!c.out.join("report.html").exists());
}

/// Every tallied number (`{"mean", "std_err"}`) in a summary is a finite number.
fn assert_estimates_finite(v: &serde_json::Value, at: &str) {
    match v {
        serde_json::Value::Object(m) => {
            if m.contains_key("mean") && m.contains_key("std_err") {
                for k in ["mean", "std_err"] {
                    assert!(
                        m[k].as_f64().is_some_and(f64::is_finite),
                        "{at}.{k} = {}",
                        m[k]
                    );
                }
            }
            for (k, x) in m {
                assert_estimates_finite(x, &format!("{at}.{k}"));
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                assert_estimates_finite(x, &format!("{at}[{i}]"));
            }
        }
        _ => {}
    }
}

#[test]
fn huge_numbers_are_refused_and_large_ones_stay_finite_in_every_output() {
    let c = Case::new(GOOD.replace(r#""lm": 10"#, r#""w": 1e308"#).as_bytes());
    c.refused(&[], &["sources[0].flux.w", "1e9 W"]);
    let c = Case::new(
        GOOD.replace(r#""sigma_s": 0.05"#, r#""sigma_s": 1e7"#)
            .as_bytes(),
    );
    c.refused(&[], &["media.diffuser.sigma_s", "1e6"]);
    // The largest accepted flux through every writer: no NaN, inf or null numbers.
    let json = GOOD.replace(r#""lm": 10"#, r#""w": 1e9"#).replace(
        r#"[ { "type": "far_field", "name": "ff" } ]"#,
        r#"[ { "type": "far_field", "name": "ff" }, { "type": "luminance_map", "name": "top", "face": "guide.+z", "cells": [20, 10] } ]"#,
    );
    let c = Case::new(json.as_bytes());
    let o = c.simulate(&["--report"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut seen = 0;
    for e in std::fs::read_dir(&c.out).unwrap().flatten() {
        let p = e.path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let ext = p
            .extension()
            .map_or(String::new(), |x| x.to_string_lossy().into_owned());
        if !["csv", "json", "ies", "ldt"].contains(&ext.as_str()) {
            continue;
        }
        seen += 1;
        let text = std::fs::read_to_string(&p).unwrap();
        if ext == "json" {
            let v: serde_json::Value = serde_json::from_str(&text).unwrap();
            assert_estimates_finite(&v, &name);
        }
        for tok in text.split(|c: char| c.is_whitespace() || c == ',' || c == ':') {
            let t = tok
                .trim_matches(|c: char| c == '"' || c == '[' || c == ']' || c == '{' || c == '}');
            let lower = t.to_ascii_lowercase();
            assert!(
                !["nan", "inf", "-inf", "+inf", "infinity", "-infinity"].contains(&lower.as_str()),
                "{name}: {t:?}"
            );
        }
    }
    assert!(seen >= 6, "{seen} text outputs");
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// A run that succeeds (exit 0) with a warning naming `words`, in summary.json and on stderr.
fn warned(json: &str, words: &[&str]) {
    let c = Case::new(json.as_bytes());
    let o = c.simulate(&[]);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    let s = summary(&c.out);
    let w: Vec<String> = s["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap().to_string())
        .collect();
    for word in words {
        assert!(
            w.iter().any(|x| x.contains(word)),
            "warnings {w:?} lack {word:?}"
        );
        assert!(e.contains(word), "stderr {e:?} lacks {word:?}");
    }
}

#[test]
fn mistakes_that_run_get_a_warning() {
    // The good device itself is silent.
    let c = Case::new(GOOD.as_bytes());
    assert!(c.simulate(&[]).status.success());
    assert_eq!(summary(&c.out)["warnings"], serde_json::json!([]));
    // Light trapped until max_events: the truncated share and the cause.
    warned(
        &GOOD.replace(r#""batches": 4"#, r#""batches": 4, "max_events": 3"#),
        &[
            "of the emitted flux was truncated",
            "simulation.max_events = 3",
        ],
    );
    // An LED facing away from the guide.
    warned(
        &GOOD.replace(r#""direction": [1, 0, 0]"#, r#""direction": [-1, 0, 0]"#),
        &["source \"led\"", "misses the device"],
    );
    // A guide written in metres (0.02 × 0.01 × 0.002): most light misses it.
    warned(
        &GOOD
            .replace(r#""size": [20, 10, 2]"#, r#""size": [0.02, 0.01, 0.002]"#)
            .replace(
                r#""position": [-10.2, 0, 0]"#,
                r#""position": [-0.3, 0, 0]"#,
            )
            .replace(r#""size": [2, 1]"#, r#""size": [0.2, 0.1]"#),
        &["more than half its flux is lost"],
    );
    // An LED placed inside the guide.
    warned(
        &GOOD.replace(r#""position": [-10.2, 0, 0]"#, r#""position": [-5, 0, 0]"#),
        &["sits inside body \"guide\""],
    );
    // `check` prints each source's region and pilot fraction, and the warnings.
    let c = Case::new(
        GOOD.replace(r#""direction": [1, 0, 0]"#, r#""direction": [-1, 0, 0]"#)
            .as_bytes(),
    );
    let o = lg(&["check", &c.device]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(
        out.contains("source \"led\": in ambient; 0.0 % of 4096 pilot rays"),
        "{out}"
    );
    assert!(out.contains("warning: source \"led\""), "{out}");
}

#[test]
fn a_device_far_from_the_origin_is_refused_naming_the_dimension() {
    let json = GOOD
        .replace(r#""center": [0, 0, 0]"#, r#""center": [1e15, 0, 0]"#)
        .replace(
            r#""position": [-10.2, 0, 0]"#,
            r#""position": [999999999999989.8, 0, 0]"#,
        );
    // The LED's 1 mm height is the smallest dimension; one f64 step there is 0.22 mm.
    Case::new(json.as_bytes()).refused(
        &[],
        &[
            "sources[0].size",
            "smallest dimension, 1e0 mm",
            "from the origin",
        ],
    );
}

const CUBE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 2 3 4\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

fn mesh_device(bodies: &str) -> String {
    GOOD.replace(
        r#"[ { "name": "guide", "shape": { "type": "box", "center": [0, 0, 0], "size": [20, 10, 2] }, "material": "pmma", "medium": "diffuser" } ]"#,
        bodies,
    )
}

#[test]
fn meshes_must_be_closed_solids_apart_from_or_inside_others() {
    let body = |name: &str, shape: &str| {
        format!(
            r#"{{ "name": "{name}", "shape": {shape}, "material": "pmma", "medium": "diffuser" }}"#
        )
    };
    let guide = body(
        "guide",
        r#"{ "type": "box", "center": [0, 0, 0], "size": [20, 10, 2] }"#,
    );
    let mesh = |file: &str, scale: f64, t: [f64; 3]| {
        body(
            "part",
            &format!(
                r#"{{ "type": "mesh", "file": "{file}", "scale": {scale}, "translate": [{}, {}, {}] }}"#,
                t[0], t[1], t[2]
            ),
        )
    };
    let case = |bodies: String, obj: &str| {
        let c = Case::new(mesh_device(&format!("[ {bodies} ]")).as_bytes());
        std::fs::write(c.root.join("part.obj"), obj).unwrap();
        c
    };
    // A cube with one face missing; a single triangle.
    let open = CUBE.replace("f 4 1 5 8\n", "");
    case(
        format!("{guide}, {}", mesh("part.obj", 1.0, [0.0, 0.0, 5.0])),
        &open,
    )
    .refused(
        &[],
        &[
            "bodies[1].shape.file",
            "part.obj",
            "not a closed surface",
            "4 edges belong to one triangle",
        ],
    );
    case(
        format!("{guide}, {}", mesh("part.obj", 1.0, [0.0, 0.0, 5.0])),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    )
    .refused(&[], &["not a closed surface"]);
    // A cube mesh half inside the guide box.
    case(
        format!("{guide}, {}", mesh("part.obj", 2.0, [9.0, 0.0, -1.0])),
        CUBE,
    )
    .refused(
        &[],
        &["bodies[1]", "surface crosses bodies[0]", "\"guide\""],
    );
    // A cube mesh standing on the guide's top face (touching).
    case(
        format!("{guide}, {}", mesh("part.obj", 1.0, [0.0, 0.0, 1.0])),
        CUBE,
    )
    .refused(&[], &["bodies[1]", "touches or coincides"]);
    // The same mesh twice.
    case(
        format!(
            "{guide}, {}, {}",
            mesh("part.obj", 1.0, [0.0, 0.0, 5.0]),
            mesh("part.obj", 1.0, [0.0, 0.0, 5.0]).replace("\"part\"", "\"twin\"")
        ),
        CUBE,
    )
    .refused(&[], &["bodies[2]", "bodies[1]", "\"part\""]);
    // Inside the guide with a gap, or apart: accepted.
    let inside = case(
        format!("{guide}, {}", mesh("part.obj", 0.5, [0.0, 0.0, -0.25])),
        CUBE,
    );
    let o = inside.simulate(&[]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn budgets_and_counts_that_cannot_be_met_are_refused() {
    let c = Case::new(GOOD.as_bytes());
    // The device's batches hold 500 rays: an open-ended run needs two of them.
    c.refused(
        &["--time", "10s", "--rays", "600"],
        &["--rays 600", "at least 1000"],
    );
    let o = c.simulate(&["--time", "10s", "--rays", "1500"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(summary(&c.out)["rays"].as_u64().unwrap() <= 1500);
    std::fs::remove_dir_all(&c.out).unwrap();
    for (flag, v) in [("--iterations", "0"), ("--final-rays", "0")] {
        let o = lg(&[
            "optimize",
            &c.device,
            "--face",
            "guide.-z",
            flag,
            v,
            "--out",
            c.out.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{flag} {v} accepted");
        assert!(stderr(&o).contains(flag), "{}", stderr(&o));
        assert!(!c.out.exists());
    }
    // A coefficient tabulated where no material is defined.
    let json = GOOD.replace(
        r#""sigma_s": 0.05"#,
        r#""sigma_s": { "lambda_nm": [10, 20], "per_mm": [0.05, 0.05] }"#,
    );
    Case::new(json.as_bytes()).refused(&[], &["media.diffuser.sigma_s.lambda_nm[0]", "200..3000"]);
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    // stdout is a pipe whose reader is gone before the program starts (as
    // `| head` that has had its fill): every write meets a closed pipe.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .arg("schema")
        .stdout(writer)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(e.is_empty(), "no panic, no message: {e}");
    assert_eq!(o.status.code(), Some(141), "128 + SIGPIPE");
}

#[test]
fn closed_choices_are_named_by_path_with_their_values() {
    // Each is a serde enum (the schema lists the values); a wrong value is
    // refused naming its full path, even inside tagged sources and observers.
    let cases: [(&str, &str, &[&str]); 3] = [
        (
            r#""variant": "warm""#,
            r#""variant": "tepid""#,
            &["sources[0].spectrum.variant", "`warm`, `neutral`, `cool`"],
        ),
        (
            r#""batches": 4"#,
            r#""batches": 4, "absorption": "wieght""#,
            &["simulation.absorption", "`survival` or `weight`"],
        ),
        (
            r#""name": "ff""#,
            r#""name": "ff", "axis": [0, 0, 1] }, { "type": "luminance_map", "name": "m", "face": "guide.+z", "cells": [2, 2], "estimator": "beem""#,
            &["observers[1].estimator", "`beam`"],
        ),
    ];
    for (from, to, words) in cases {
        assert!(GOOD.contains(from), "{from}");
        Case::new(GOOD.replacen(from, to, 1).as_bytes()).refused(&[], words);
    }
    let schema = lg(&["schema"]);
    let text = String::from_utf8_lossy(&schema.stdout);
    for values in [
        r#""survival""#,
        r#""right_circular""#,
        r#""forward""#,
        r#""neutral""#,
    ] {
        assert!(text.contains(values), "the schema lists {values}");
    }
}
