//! Reading the device file and the files it references (CSV tables, IES and
//! LDT files, OBJ meshes) with a size cap: a path to /dev/zero, a FIFO or a
//! runaway file is refused with its name instead of exhausting memory.

use std::io::Read;
use std::path::Path;

/// Largest device file read (a device is a few kB; a generous cap).
pub const MAX_DEVICE_BYTES: u64 = 64 << 20;
/// Largest CSV table, IES or LDT file read.
pub const MAX_TABLE_BYTES: u64 = 256 << 20;
/// Largest OBJ mesh read.
pub const MAX_MESH_BYTES: u64 = 2_000_000_000;

/// The file's bytes, or a message (without the file's name) saying why not:
/// not a regular file, unreadable, or larger than `max` bytes. The cap is
/// enforced while reading, so a file whose metadata claims no size (a
/// device such as /dev/zero, a pipe) cannot run past it.
pub fn read_capped(path: &Path, max: u64) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read: {e}"))?;
    if meta.is_dir() {
        return Err("is a folder, not a file".into());
    }
    if !meta.is_file() {
        return Err("is not a regular file (a device, pipe or socket)".into());
    }
    if meta.len() > max {
        return Err(format!(
            "file too large ({} bytes; at most {max} are read)",
            meta.len()
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    if bytes.len() as u64 > max {
        return Err(format!("file too large (more than {max} bytes)"));
    }
    Ok(bytes)
}

/// As `read_capped`, as UTF-8 text.
pub fn read_text_capped(path: &Path, max: u64) -> Result<String, String> {
    let bytes = read_capped(path, max)?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_and_oversized_files_are_refused() {
        let e = read_capped(Path::new("/dev/zero"), 1 << 20).unwrap_err();
        assert!(e.contains("not a regular file"), "{e}");
        let dir = std::env::temp_dir().join(format!("lg-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("big.csv");
        std::fs::write(&f, vec![b'1'; 1000]).unwrap();
        assert_eq!(read_capped(&f, 1000).unwrap().len(), 1000);
        let e = read_capped(&f, 999).unwrap_err();
        assert!(e.contains("too large"), "{e}");
        assert!(read_capped(&dir, 10).unwrap_err().contains("folder"));
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(read_text_capped(&f, 10).unwrap_err().contains("UTF-8"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// `p` with `.` and `..` resolved by name (for a path that does not exist).
fn lexical(p: &Path) -> std::path::PathBuf {
    use std::path::Component;
    let mut out = std::path::PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// `target` relative to folder `base` (both absolute): "../../meshes/a.obj".
fn relative_to(target: &Path, base: &Path) -> std::path::PathBuf {
    let t: Vec<_> = target.components().collect();
    let b: Vec<_> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = std::path::PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out
}

/// A device document written into another folder than its source (the
/// optimizer's device-optimized.json): every relative file reference (`file`
/// fields: meshes, CSV spectra and tables, IES patterns) and a relative
/// `$schema` are rewritten so that they resolve from `to` as they did from
/// `from`. Absolute paths and URLs are left as they are.
pub fn relocate_references(doc: &mut serde_json::Value, from: &Path, to: &Path) {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (from, to) = (abs(from), abs(to));
    let fix = |v: &mut serde_json::Value| {
        if let Some(s) = v.as_str() {
            let p = Path::new(s);
            if p.is_relative() && !s.contains("://") {
                let target = from.join(p);
                let target = std::fs::canonicalize(&target).unwrap_or_else(|_| lexical(&target));
                *v = serde_json::Value::String(relative_to(&target, &to).display().to_string());
            }
        }
    };
    fn walk(v: &mut serde_json::Value, fix: &dyn Fn(&mut serde_json::Value)) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m.iter_mut() {
                    if k == "file" || k == "$schema" {
                        fix(x);
                    } else {
                        walk(x, fix);
                    }
                }
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, fix)),
            _ => {}
        }
    }
    walk(doc, &fix);
}

#[cfg(test)]
mod relocate_tests {
    use super::*;

    #[test]
    fn references_resolve_from_the_new_folder() {
        let root = std::env::temp_dir().join(format!("lg-reloc-{}", std::process::id()));
        let (src, out) = (root.join("devices"), root.join("reports/run"));
        std::fs::create_dir_all(src.join("meshes")).unwrap();
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(src.join("meshes/a.obj"), "").unwrap();
        let mut doc = serde_json::json!({
            "$schema": "../schema/device.schema.json",
            "bodies": [ { "shape": { "type": "mesh", "file": "meshes/a.obj" } } ],
            "sources": [ { "spectrum": { "type": "csv", "file": "/abs/s.csv" } } ]
        });
        relocate_references(&mut doc, &src, &out);
        assert_eq!(
            doc["bodies"][0]["shape"]["file"],
            "../../devices/meshes/a.obj"
        );
        assert_eq!(doc["$schema"], "../../schema/device.schema.json");
        assert_eq!(doc["sources"][0]["spectrum"]["file"], "/abs/s.csv");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
