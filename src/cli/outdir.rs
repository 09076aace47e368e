//! The output folder, claimed before anything is traced: it must be (or
//! become) a writable folder, and one run at a time holds it through a lock
//! file naming its process; the lock goes when the run ends, and a folder
//! the claim created is removed again if the run wrote nothing into it.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::Error;

const LOCK: &str = ".lightguide.lock";

/// Held while a run writes into its folder; removes the lock when dropped.
#[derive(Debug)]
pub struct OutLock {
    path: PathBuf,
    /// The folder did not exist before the claim.
    created: bool,
}

impl Drop for OutLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
        if self.created {
            if let Some(dir) = self.path.parent() {
                let _ = std::fs::remove_dir(dir); // only if empty: a failed run leaves no folder
            }
        }
    }
}

/// Whether the process that wrote a lock is still running (Linux: /proc).
/// Where that cannot be told, the lock is taken as held.
fn holder_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Create `dir` if needed, check that it is a writable folder, and take its
/// lock. Refused: a path that is a file, one that cannot be created or
/// written, and a folder another running lightguide holds.
pub fn claim(dir: &Path) -> Result<OutLock, Error> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(Error::out_dir(shown, "exists and is not a folder"));
    }
    let created = !dir.exists();
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::out_dir(&shown, format!("cannot create the folder: {e}")))?;
    let path = dir.join(LOCK);
    for _ in 0..2 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(mut f) => {
                writeln!(f, "{}", std::process::id()).map_err(|e| {
                    Error::out_dir(&shown, format!("the folder is not writable: {e}"))
                })?;
                return Ok(OutLock { path, created });
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                let held_by = std::fs::read_to_string(&path)
                    .ok()
                    .and_then(|t| t.trim().parse::<u32>().ok());
                match held_by {
                    Some(pid) if holder_alive(pid) => {
                        return Err(Error::out_dir(
                            shown,
                            format!(
                                "another lightguide run (process {pid}) is writing into this folder; wait for it or choose another --out"
                            ),
                        ));
                    }
                    // A run that died left its lock: take the folder over.
                    _ => {
                        let _ = std::fs::remove_file(&path);
                    }
                }
            }
            Err(e) => {
                return Err(Error::out_dir(
                    shown,
                    format!("the folder is not writable: {e}"),
                ));
            }
        }
    }
    Err(Error::out_dir(
        shown,
        format!("cannot take the folder's lock {}", path.display()),
    ))
}
