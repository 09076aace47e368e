//! Atomic output: each file goes to `.<name>.tmp` in the target folder, is
//! flushed, then renamed over the old one. If any write fails, the temporary
//! files are removed and the previous report stays as it was.

use std::io::Write;
use std::path::Path;

use crate::Error;

pub fn write_files_atomically(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::file(dir, "exists and is not a folder"));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut temps = Vec::new();
    let cleanup = |temps: &[std::path::PathBuf]| {
        for t in temps {
            let _ = std::fs::remove_file(t);
        }
    };
    for (name, bytes) in files {
        let tmp = dir.join(format!(".{name}.tmp"));
        let res = (|| -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        temps.push(tmp.clone());
        if let Err(e) = res {
            cleanup(&temps);
            return Err(Error::io(&tmp, e));
        }
    }
    for ((name, _), tmp) in files.iter().zip(&temps) {
        let target = dir.join(name);
        if target.is_dir() {
            cleanup(&temps);
            return Err(Error::file(&target, "a folder is in the way"));
        }
        if let Err(e) = std::fs::rename(tmp, &target) {
            cleanup(&temps);
            return Err(Error::io(&target, e));
        }
    }
    Ok(())
}

/// The folder's list of the files the last run wrote there, one name a line.
const RUN_LIST: &str = ".lightguide-outputs";

/// Names in a folder's run list that are plain file names (an edited list
/// cannot point outside the folder).
fn read_run_list(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join(RUN_LIST))
        .unwrap_or_default()
        .lines()
        .map(str::trim)
        .filter(|n| {
            !n.is_empty()
                && !n.starts_with('.')
                && Path::new(n).file_name().is_some_and(|f| f == *n)
        })
        .map(str::to_string)
        .collect()
}

fn write_run_list(dir: &Path, names: &[String]) -> Result<(), Error> {
    let mut text = names.join("\n");
    text.push('\n');
    write_files_atomically(dir, &[(RUN_LIST.to_string(), text.into_bytes())])
}

/// Write a run's files, then remove what an earlier run wrote into the same
/// folder that this one does not (a polarization study's DoLP plot under a
/// later scalar run's summary). Only files named in the folder's run list
/// are removed, never a user's own.
pub fn replace_run_outputs(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let old = read_run_list(dir);
    write_files_atomically(dir, files)?;
    let new: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    for stale in old.iter().filter(|n| !new.contains(n)) {
        let p = dir.join(stale);
        if p.is_file() {
            std::fs::remove_file(&p).map_err(|e| Error::io(&p, e))?;
        }
    }
    write_run_list(dir, &new)
}

/// Add files written from a run's outputs (report.html, report.pdf) to the
/// folder's run list, so the next run into the folder replaces them too.
pub fn add_run_outputs(dir: &Path, names: &[&str]) -> Result<(), Error> {
    let mut list = read_run_list(dir);
    for n in names {
        if !list.iter().any(|m| m == n) {
            list.push(n.to_string());
        }
    }
    write_run_list(dir, &list)
}
