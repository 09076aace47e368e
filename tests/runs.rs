//! Long runs and more machines: a run split into batch ranges and merged
//! equals the single run bit for bit; a checkpointed run killed part-way and
//! resumed equals the uninterrupted run; mismatched or incomplete parts are
//! refused with a clear message.

mod common;

use common::{assert_same_outputs as assert_same, lg, ok, small_run_device as device};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn merged_batch_ranges_equal_the_single_run_bit_for_bit() {
    let t = tempfile::tempdir().unwrap();
    let dev = device(t.path());
    let d = |n: &str| t.path().join(n).to_string_lossy().into_owned();
    ok(&["simulate", &dev, "-q", "--out", &d("single")]);
    ok(&[
        "simulate",
        &dev,
        "-q",
        "--batches",
        "0..5",
        "--out",
        &d("a"),
    ]);
    ok(&[
        "simulate",
        &dev,
        "-q",
        "--batches",
        "5..12",
        "--threads",
        "1",
        "--out",
        &d("b"),
    ]);
    // Either order of the parts.
    ok(&["merge", &d("b"), &d("a"), "--out", &d("merged")]);
    assert_same(&t.path().join("single"), &t.path().join("merged"));
    // The parts on their own are honest partial runs.
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("a/summary.json")).unwrap())
            .unwrap();
    assert_eq!(a["batches"], 5);
    assert_eq!(a["rays"], 25_000);
    // Each part reports the kernel radii of the batches it ran: part b starts
    // at batch 5 (smaller than batch 0's radius, default α 0.7) and ends at
    // batch 11, the single run's last. (It used to report batches 0 and 6.)
    let b: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(t.path().join("b/summary.json")).unwrap())
            .unwrap();
    let single: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(t.path().join("single/summary.json")).unwrap(),
    )
    .unwrap();
    let radii = |v: &serde_json::Value| {
        let r = &v["luminance_maps"][0]["radius_schedule"]["volume_kernel"];
        (
            r["first_batch_mm"].as_f64().unwrap(),
            r["last_batch_mm"].as_f64().unwrap(),
        )
    };
    let ((a0, a1), (b0, b1), (s0, s1)) = (radii(&a), radii(&b), radii(&single));
    assert_eq!(a0, s0);
    assert!(a1 < a0 && b0 < a1 && b1 < b0, "{a0} {a1} {b0} {b1}");
    assert_eq!(b1, s1);
    // A missing part is refused, and nothing is written.
    let o = lg(&["merge", &d("a"), "--out", &d("half")]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("missing"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!t.path().join("half").exists());
    // Overlapping parts are refused.
    ok(&[
        "simulate",
        &dev,
        "-q",
        "--batches",
        "4..12",
        "--out",
        &d("c"),
    ]);
    let o = lg(&["merge", &d("a"), &d("c"), "--out", &d("overlap")]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("twice"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A part of another run (other seed) is refused.
    ok(&[
        "simulate",
        &dev,
        "-q",
        "--seed",
        "6",
        "--batches",
        "5..12",
        "--out",
        &d("other"),
    ]);
    let o = lg(&["merge", &d("a"), &d("other"), "--out", &d("mixed")]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("another run"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A changed device file stops a merge.
    std::fs::write(
        &dev,
        std::fs::read_to_string(&dev)
            .unwrap()
            .replace("0.05", "0.06"),
    )
    .unwrap();
    let o = lg(&["merge", &d("a"), &d("b"), "--out", &d("changed")]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("changed"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_killed_run_resumes_to_the_uninterrupted_result() {
    let t = tempfile::tempdir().unwrap();
    let dev = device(t.path());
    // Long enough to kill part-way: 1 thread, many batches.
    std::fs::write(
        &dev,
        std::fs::read_to_string(&dev).unwrap().replace(
            r#""rays": 60000, "batches": 12, "seed": 5, "threads": 2"#,
            r#""rays": 1200000, "batches": 40, "seed": 5, "threads": 1"#,
        ),
    )
    .unwrap();
    let d = |n: &str| t.path().join(n).to_string_lossy().into_owned();
    ok(&["simulate", &dev, "-q", "--out", &d("whole")]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_lightguide"))
        .args([
            "simulate",
            &dev,
            "-q",
            "--checkpoint",
            "--out",
            &d("killed"),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ck = t.path().join("killed/checkpoint");
    let count = || {
        std::fs::read_dir(&ck).map_or(0, |r| {
            r.filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().starts_with("batch-"))
                .count()
        })
    };
    let t0 = Instant::now();
    while count() < 4 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    let status = child.wait().unwrap();
    let done = count();
    assert!(
        !status.success(),
        "the run finished before it could be killed"
    );
    assert!(
        (4..40).contains(&done),
        "{done} batches on disk at the kill"
    );
    assert!(
        !t.path().join("killed/summary.json").exists(),
        "no report from a killed run"
    );
    ok(&["simulate", "--resume", &d("killed"), "-q"]);
    assert_same(&t.path().join("whole"), &t.path().join("killed"));
    assert!(!ck.exists(), "a finished run's checkpoint is removed");
}

/// Without the `mpi` feature, `--mpi` says how to get it, and writes nothing.
#[cfg(not(feature = "mpi"))]
#[test]
fn mpi_without_the_feature_says_how_to_build_it() {
    let t = tempfile::tempdir().unwrap();
    let dev = device(t.path());
    let out = t.path().join("out");
    let o = lg(&[
        "simulate",
        &dev,
        "--mpi",
        "-q",
        "--out",
        &out.to_string_lossy(),
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--features mpi"), "{err}");
    assert!(!out.exists());
}
