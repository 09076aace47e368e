//! Results cross modules as types: every committed summary.json and
//! optimize.json reads into `Summary` / `OptimizeSummary` and writes back to
//! the same text, so the HTML reports and the optimizer read exactly what the
//! run wrote, and a field renamed on one side fails here.

use std::path::Path;

use lightguide::results::Summary;
use lightguide::results::design::OptimizeSummary;

fn committed(name: &str) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![Path::new(env!("CARGO_MANIFEST_DIR")).join("reports")];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n == name) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Each file reads into its type and writes back to the same text.
fn assert_round_trips(
    files: &[std::path::PathBuf],
    write_back: impl Fn(&str) -> Result<String, String>,
) {
    for p in files {
        let text = std::fs::read_to_string(p).unwrap();
        let again = write_back(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert_eq!(again, text, "{} changes on a round trip", p.display());
    }
}

#[test]
fn every_committed_run_summary_round_trips_through_its_type() {
    let bench = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/bench");
    let files: Vec<_> = committed("summary.json")
        .into_iter()
        .filter(|p| !p.starts_with(&bench))
        .collect();
    assert!(files.len() >= 8, "{files:?}");
    assert_round_trips(&files, |text| {
        let s = Summary::from_json(text.as_bytes()).map_err(|e| e.to_string())?;
        s.to_json().map_err(|e| e.to_string())
    });
}

#[test]
fn every_committed_optimize_summary_round_trips_through_its_type() {
    let files = committed("optimize.json");
    assert_eq!(files.len(), 2, "{files:?}");
    assert_round_trips(&files, |text| {
        let s: OptimizeSummary = serde_json::from_str(text).map_err(|e| e.to_string())?;
        s.to_json().map_err(|e| e.to_string())
    });
}

#[test]
fn a_summary_with_a_missing_field_is_refused_by_name() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("reports/edge-lit-panel/summary.json");
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("flux");
    let e = Summary::from_json(v.to_string().as_bytes()).unwrap_err();
    assert!(e.to_string().contains("missing field `flux`"), "{e}");
}
