//! The one-way house (docs/architecture.md): a module may name only modules
//! that come before it in the flow. A scan of every `crate::…` path in src/
//! against the declared order; an upstream import fails the test, naming the
//! file and line.

use std::path::Path;

/// Upstream first. Leaves, then the device and what is built from it, the
/// passes and their tallies, the results, and the drivers on top.
const ORDER: &[&str] = &[
    "geometry",
    "spectral",
    "sampling",
    "polarization",
    "optics",
    "media",
    "sources",
    "hash",
    "progress",
    "device",
    "error",
    "scene",
    "tally",
    "plan",
    "transport",
    "checkpoint",
    "run",
    "warnings",
    "results",
    "report",
    "sweep",
    "optimize",
    "distributed",
    "bench",
    "cli",
];

fn rank(module: &str) -> Option<usize> {
    let m = if module == "Error" { "error" } else { module };
    ORDER.iter().position(|o| *o == m)
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn imports_follow_the_flow() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut wrong = Vec::new();
    let mut checked = 0;
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if top == "lib" || top == "main" {
            continue;
        }
        let Some(me) = rank(&top) else {
            wrong.push(format!(
                "src/{}: module {top:?} is not in the declared order (tests/architecture.rs)",
                rel.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for (at, _) in code.match_indices("crate::") {
                let name: String = code[at + 7..]
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if name.is_empty() || name == top {
                    continue;
                }
                checked += 1;
                match rank(&name) {
                    Some(them) if them < me => {}
                    _ => wrong.push(format!(
                        "src/{}:{}: {top} names crate::{name}, which is not upstream of it",
                        rel.display(),
                        i + 1
                    )),
                }
            }
        }
    }
    assert!(checked > 100, "only {checked} crate paths seen");
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
