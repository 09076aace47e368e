//! Atomic output: each file goes to `.<name>.tmp` in the target folder, is
//! flushed, then renamed over the old one. If any write fails, the temporary
//! files are removed and the previous report stays as it was.

use std::io::Write;
use std::path::Path;

use crate::Error;

pub fn write_files_atomically(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<(), Error> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::Output(format!(
            "{}: exists and is not a folder",
            dir.display()
        )));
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
            return Err(Error::Output(format!(
                "{}: a folder is in the way",
                target.display()
            )));
        }
        if let Err(e) = std::fs::rename(tmp, &target) {
            cleanup(&temps);
            return Err(Error::io(&target, e));
        }
    }
    Ok(())
}
