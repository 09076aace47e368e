//! The repository stands alone: a user's clone has nothing beside it, so no
//! source, test, example, bench, doc or the README may point outside it at the
//! team's reading folder (the reference tables live in tests/data/).

use std::path::{Path, PathBuf};

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

#[test]
fn nothing_refers_outside_the_repository() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // Spelled in two halves so that this file does not match itself.
    let needle = format!("{}/{}", "..", "shared");
    let mut files = vec![root.join("README.md"), root.join("Cargo.toml")];
    for d in [
        "src", "tests", "examples", "benches", "docs", "devices", ".ci",
    ] {
        files_under(&root.join(d), &mut files);
    }
    let mut offenders = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue; // binary files (fonts, images) hold no paths
        };
        for (i, line) in text.lines().enumerate() {
            if line.contains(&needle) {
                offenders.push(format!("{}:{}: {}", f.display(), i + 1, line.trim()));
            }
        }
    }
    assert!(files.len() > 50, "scanned only {} files", files.len());
    assert!(
        offenders.is_empty(),
        "files refer to {needle}, which a clone does not have:\n{}",
        offenders.join("\n")
    );
}

#[test]
fn every_reference_table_a_test_reads_is_in_the_repository_and_documented() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let data = root.join("tests/data");
    let readme = std::fs::read_to_string(data.join("README.md")).expect("tests/data/README.md");
    let mut files = Vec::new();
    files_under(&data, &mut files);
    let tables: Vec<_> = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    assert!(!tables.is_empty());
    for t in tables {
        let name = t.file_name().unwrap().to_string_lossy().to_string();
        let documented = readme.contains(&name)
            || (name.starts_with("spectrum_") && readme.contains("spectrum_*.csv"));
        assert!(
            documented,
            "tests/data/{name} has no entry in tests/data/README.md"
        );
    }
}
