//! A bounded mutation fuzzer for the device parser and validator (issue 5):
//! thousands of byte-level and token-level mutations of the bundled devices
//! must each give a device or one error — never a panic — and a device that
//! validates must also build into a scene without panicking. Deterministic
//! (fixed seeds); crashers found are kept below as regression cases.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use lightguide::device::Device;
use lightguide::sampling::Rng;
use lightguide::scene::Scene;

const TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "Infinity",
    "null",
    "true",
    "\"\"",
    "\"box\"",
    "\"mesh\"",
    "\"hg\"",
    "\"led\"",
    "\"beam\"",
    "\"+z\"",
    "\"x\"",
    "[]",
    "{}",
    "4294967296",
    "18446744073709551616",
    "\"type\"",
    "\"name\"",
    "0.74",
    "-0",
    "1e6",
    "\"pmma\"",
    "\"nonexistent.obj\"",
];

fn check(text: &str, dir: &Path) {
    let result = catch_unwind(AssertUnwindSafe(|| {
        if let Ok(d) = Device::from_json(text, "fuzz.json", dir) {
            let _ = Scene::build(&d, "fuzz.json");
        }
    }));
    assert!(result.is_ok(), "panic on input:\n{text}");
}

fn mutate(src: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut v = src.to_vec();
    let n = 1 + (rng.uniform() * 4.0) as usize;
    for _ in 0..n {
        if v.is_empty() {
            break;
        }
        let at = (rng.uniform() * v.len() as f64) as usize;
        match (rng.uniform() * 5.0) as usize {
            0 => {
                let len = ((rng.uniform() * 16.0) as usize).min(v.len() - at);
                v.drain(at..at + len);
            }
            1 => {
                let t = TOKENS[(rng.uniform() * TOKENS.len() as f64) as usize];
                v.splice(at..at, t.bytes());
            }
            2 => v[at] = (rng.uniform() * 256.0) as u8,
            3 => {
                let len = ((rng.uniform() * 32.0) as usize).min(v.len() - at);
                let chunk: Vec<u8> = v[at..at + len].to_vec();
                v.splice(at..at, chunk);
            }
            _ => {
                // Replace a number with an extreme one.
                if let Some(p) = v[at..].iter().position(|c| c.is_ascii_digit()) {
                    let s = at + p;
                    let e = s + v[s..]
                        .iter()
                        .position(|c| {
                            !(c.is_ascii_digit() || *c == b'.' || *c == b'e' || *c == b'-')
                        })
                        .unwrap_or(0);
                    let t = ["1e308", "-5", "0", "1e-300", "99999999999"]
                        [(rng.uniform() * 5.0) as usize];
                    v.splice(s..e.max(s), t.bytes());
                }
            }
        }
    }
    v
}

#[test]
fn mutated_devices_never_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices");
    let mut n = 0;
    // The particle device recomputes its Mie tables on every parse: fewer of it.
    for (name, count) in [
        ("edge-lit-panel.json", 1500),
        ("bare-slab.json", 1500),
        ("polarization-study.json", 200),
        ("fog-room.json", 1500),
    ] {
        let src = std::fs::read(root.join(name)).unwrap();
        let mut rng = Rng::stream(2026, 7, n as u64);
        for _ in 0..count {
            let m = mutate(&src, &mut rng);
            let text = String::from_utf8_lossy(&m);
            check(&text, &root);
            n += 1;
        }
    }
    assert_eq!(n, 4700);
}

#[test]
fn regression_inputs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("devices");
    for text in [
        "",
        "{",
        "[]",
        "null",
        r#"{"name": "x", "bodies": [], "sources": []}"#,
        r#"{"name": "x", "bodies": [{"name": "b", "shape": {"type": "box", "center": [0,0,0], "size": [1e308, 1e308, 1e308]}, "material": "pmma"}], "sources": [{"type": "beam", "name": "s", "position": [0,0,0], "direction": [0,0,1], "spectrum": {"type": "monochromatic", "wavelength_nm": 550}, "flux": {"w": 1}}]}"#,
        r#"{"name": "x", "bodies": [{"name": "b", "shape": {"type": "box", "center": [1e308,0,0], "size": [1e308, 1, 1]}, "material": "pmma"}], "sources": [{"type": "beam", "name": "s", "position": [0,0,5], "direction": [0,0,1], "spectrum": {"type": "monochromatic", "wavelength_nm": 550}, "flux": {"w": 1e-320}}]}"#,
    ] {
        check(text, &root);
    }
}
