//! The MPI route (built with `--features mpi`, run by `.ci/run`):
//! `mpirun -n N lightguide simulate DEVICE --mpi` equals the single-process
//! run with the same seed bit for bit, for an even and an uneven split of the
//! batches over the ranks, and for more ranks than one batch each.
#![cfg(feature = "mpi")]

mod common;

use std::process::Command;

use common::{assert_same_outputs, ok, small_run_device};

fn mpirun(ranks: u32, args: &[&str]) {
    let o = Command::new("mpirun")
        // Open MPI refuses root without these (CI runs as root), and more
        // ranks than cores without --oversubscribe.
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
        .env("SOURCE_DATE_EPOCH", "1765800000")
        .args(["--oversubscribe", "-n", &ranks.to_string()])
        .arg(env!("CARGO_BIN_EXE_lightguide"))
        .args(args)
        .output()
        .expect("mpirun (Open MPI) on PATH");
    assert!(
        o.status.success(),
        "mpirun -n {ranks} lightguide {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn mpi_ranks_equal_the_single_process_run_bit_for_bit() {
    let t = tempfile::tempdir().unwrap();
    let dev = small_run_device(t.path());
    let d = |n: &str| t.path().join(n).to_string_lossy().into_owned();
    ok(&["simulate", &dev, "-q", "--out", &d("single")]);
    // 12 batches: 6 + 6 on two ranks, 2/2/3/2/3 on five (1 thread each).
    for ranks in [2, 5] {
        let out = d(&format!("mpi{ranks}"));
        mpirun(
            ranks,
            &[
                "simulate",
                &dev,
                "--mpi",
                "-q",
                "--threads",
                "1",
                "--out",
                &out,
            ],
        );
        assert_same_outputs(
            &t.path().join("single"),
            &t.path().join(format!("mpi{ranks}")),
        );
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(t.path().join(format!("mpi{ranks}/summary.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(s["batches"], 12);
        assert_eq!(s["rays"], 60_000);
    }
}
