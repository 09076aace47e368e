//! Batch records on disk: checkpoints, resume and merge of batch ranges.
//!
//! Every batch is an independent estimate from its own random stream
//! (seed, batch), so a run is fully described by its per-batch tallies. A
//! checkpointed run writes each finished batch as one file,
//! `DIR/checkpoint/batch-NNNNNN.bin`, atomically (temporary name, then
//! rename), so a kill leaves only whole records. Resuming computes just the
//! missing batches; merging reads the records of several batch-range runs.
//! In both cases the batch statistics are rebuilt by pushing every batch in
//! batch order — the same arithmetic as an uninterrupted run, so the result
//! is identical bit for bit.
//!
//! Record layout (little endian): "LGCK", u32 format version, u64 run
//! fingerprint, u32 batch, seven u64 counters (rays, segments, truncated,
//! leaks, backward ns, deposits, backward paths), u64 n, n × f64 tally values, and last a u64 FNV-1a
//! checksum of every byte before it (a flipped bit is refused, not merged).

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::Error;
pub use crate::hash::{FNV_OFFSET, fnv1a};
use crate::transport::Counters;

const MAGIC: &[u8; 4] = b"LGCK";
const VERSION: u32 = 3;

/// Where a run keeps its records, and which run they belong to.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub dir: PathBuf,
    pub fingerprint: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct BatchRecord {
    pub batch: u32,
    pub counters: Counters,
    pub tally: Vec<f64>,
}

/// What `simulate --resume` and `merge` need to rebuild a run: written
/// beside the records as `run.json`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The device file (absolute path) and the FNV-1a hash of its bytes.
    pub device: PathBuf,
    pub device_hash: String,
    pub seed: u64,
    pub rays: u64,
    /// Batches of the whole run (a range run holds some of them).
    pub batches: u32,
    /// This folder's batch range [first, last).
    pub range: [u32; 2],
    pub fingerprint: String,
}

/// The fingerprint of a run: device bytes, seed, rays, batches and the
/// program version (a different build may tally differently).
pub fn run_fingerprint(device_bytes: &[u8], seed: u64, rays: u64, batches: u32) -> u64 {
    let mut h = fnv1a(device_bytes, FNV_OFFSET);
    h = fnv1a(&seed.to_le_bytes(), h);
    h = fnv1a(&rays.to_le_bytes(), h);
    h = fnv1a(&batches.to_le_bytes(), h);
    fnv1a(env!("CARGO_PKG_VERSION").as_bytes(), h)
}

pub fn checkpoint_dir(out: &Path) -> PathBuf {
    out.join("checkpoint")
}

fn record_path(dir: &Path, batch: u32) -> PathBuf {
    dir.join(format!("batch-{batch:06}.bin"))
}

/// Write `bytes` to `path` through a temporary name in the same folder.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let name = path
        .file_name()
        .map_or("record".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp"));
    let res = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

impl BatchRecord {
    /// The record's bytes (layout in the module docs), stamped with the run's fingerprint.
    pub fn to_bytes(&self, fingerprint: u64) -> Vec<u8> {
        let c = &self.counters;
        let mut b = Vec::with_capacity(92 + 8 * self.tally.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&VERSION.to_le_bytes());
        b.extend_from_slice(&fingerprint.to_le_bytes());
        b.extend_from_slice(&self.batch.to_le_bytes());
        for x in [
            c.rays,
            c.segments,
            c.truncated_rays,
            c.leaks,
            c.backward_ns,
            c.deposits,
            c.backward_paths,
        ] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.extend_from_slice(&(self.tally.len() as u64).to_le_bytes());
        for x in &self.tally {
            b.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a(&b, FNV_OFFSET);
        b.extend_from_slice(&sum.to_le_bytes());
        b
    }

    /// A record from its bytes, checked against the run's fingerprint and
    /// tally length; the error says what is wrong with the bytes.
    pub fn from_bytes(
        bytes: &[u8],
        fingerprint: u64,
        tally_len: usize,
    ) -> Result<BatchRecord, String> {
        let u32_at = |o: usize| {
            bytes
                .get(o..o + 4)
                .map(|s| u32::from_le_bytes(s.try_into().unwrap_or([0; 4])))
        };
        let u64_at = |o: usize| {
            bytes
                .get(o..o + 8)
                .map(|s| u64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
        };
        if bytes.get(0..4) != Some(MAGIC.as_slice()) {
            return Err("not a lightguide batch record".into());
        }
        match u32_at(4) {
            None => return Err(format!("truncated ({} bytes)", bytes.len())),
            Some(VERSION) => {}
            Some(v) => {
                return Err(format!(
                    "written by another format version ({v}; this build reads {VERSION})"
                ));
            }
        }
        let Some(n) = u64_at(76) else {
            return Err(format!("truncated ({} bytes)", bytes.len()));
        };
        let want = usize::try_from(n)
            .ok()
            .and_then(|n| n.checked_mul(8))
            .and_then(|b| b.checked_add(92));
        match want {
            Some(w) if bytes.len() < w => {
                return Err(format!("truncated ({} of {w} bytes)", bytes.len()));
            }
            Some(w) if bytes.len() > w => {
                return Err(format!("{} bytes after the record's end", bytes.len() - w));
            }
            Some(_) => {}
            None => return Err("damaged (impossible tally length)".into()),
        }
        let body = bytes.len() - 8;
        if u64_at(body) != Some(fnv1a(&bytes[..body], FNV_OFFSET)) {
            return Err(
                "damaged (checksum mismatch): delete it and resume to recompute the batch".into(),
            );
        }
        if u64_at(8) != Some(fingerprint) {
            return Err(
                "belongs to another run (different device file, seed, rays, batches or program version)".into(),
            );
        }
        let batch = u32_at(16).ok_or("truncated")?;
        let mut c = [0u64; 7];
        for (k, x) in c.iter_mut().enumerate() {
            *x = u64_at(20 + 8 * k).ok_or("truncated")?;
        }
        if n as usize != tally_len {
            return Err("tally length does not match this device's outputs".into());
        }
        let tally = bytes[84..body]
            .chunks_exact(8)
            .map(|s| f64::from_le_bytes(s.try_into().unwrap_or([0; 8])))
            .collect();
        Ok(BatchRecord {
            batch,
            counters: Counters {
                rays: c[0],
                segments: c[1],
                truncated_rays: c[2],
                leaks: c[3],
                backward_ns: c[4],
                deposits: c[5],
                backward_paths: c[6],
            },
            tally,
        })
    }
}

impl Checkpoint {
    /// Whether this folder holds a record file for `batch` (not yet checked).
    pub fn holds(&self, batch: u32) -> bool {
        record_path(&self.dir, batch).is_file()
    }

    pub fn write(&self, rec: &BatchRecord) -> Result<(), Error> {
        write_atomically(
            &record_path(&self.dir, rec.batch),
            &rec.to_bytes(self.fingerprint),
        )
    }

    /// The record of `batch` if this folder holds it; an error if the file
    /// is there but belongs to another run or is damaged.
    pub fn read(&self, batch: u32, tally_len: usize) -> Result<Option<BatchRecord>, Error> {
        let path = record_path(&self.dir, batch);
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&path, e)),
        };
        let bad = |why: &str| Error::file(&path, why);
        let rec = BatchRecord::from_bytes(&bytes, self.fingerprint, tally_len)
            .map_err(|why| bad(&why))?;
        if rec.batch != batch {
            return Err(bad("holds another batch than its name says"));
        }
        Ok(Some(rec))
    }
}

impl Manifest {
    pub fn write(&self, dir: &Path) -> Result<(), Error> {
        let text = serde_json::to_string_pretty(self).map_err(|e| Error::json("run.json", e))?;
        write_atomically(&dir.join("run.json"), text.as_bytes())
    }

    pub fn read(dir: &Path) -> Result<Manifest, Error> {
        let path = dir.join("run.json");
        let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
        serde_json::from_str(&text).map_err(|e| {
            Error::json(
                format!("{}: not a lightguide run manifest", path.display()),
                e,
            )
        })
    }

    pub fn fingerprint(&self) -> Result<u64, Error> {
        u64::from_str_radix(&self.fingerprint, 16).map_err(|_| {
            Error::file(
                "run.json",
                format!("bad fingerprint {:?}", self.fingerprint),
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_round_trip_and_refuse_other_runs() {
        let dir = std::env::temp_dir().join(format!("lg-ck-{}", std::process::id()));
        let ck = Checkpoint {
            dir: dir.clone(),
            fingerprint: 42,
        };
        let rec = BatchRecord {
            batch: 3,
            counters: Counters {
                rays: 10,
                segments: 20,
                truncated_rays: 1,
                leaks: 0,
                backward_ns: 5,
                ..Counters::default()
            },
            tally: vec![1.5, -0.0, f64::MIN_POSITIVE, 1e300],
        };
        ck.write(&rec).unwrap();
        assert_eq!(ck.read(3, 4).unwrap(), Some(rec.clone()));
        assert_eq!(ck.read(4, 4).unwrap(), None);
        assert!(ck.read(3, 5).is_err());
        let other = Checkpoint {
            dir: dir.clone(),
            fingerprint: 43,
        };
        assert!(
            other
                .read(3, 4)
                .unwrap_err()
                .to_string()
                .contains("another run")
        );
        std::fs::write(dir.join("batch-000007.bin"), b"LGCK").unwrap();
        assert!(ck.read(7, 4).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
