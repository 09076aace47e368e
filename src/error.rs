//! The library's top-level error: one chain, printed once by `main`. Each
//! variant carries what failed (a file, a folder, an option, an output) and
//! why, so a caller can tell them apart and the message names the thing.

use crate::device::DeviceError;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error(transparent)]
    Device(#[from] DeviceError),
    #[error("{path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// A CSV output could not be written (its name, the writer's error).
    #[error("{file}: {source}")]
    Csv {
        file: String,
        #[source]
        source: csv::Error,
    },
    /// JSON that could not be read or written (which, the parser's error).
    #[error("{what}: {source}")]
    Json {
        what: String,
        #[source]
        source: serde_json::Error,
    },
    /// A plot or image that could not be drawn or encoded (which, why: the
    /// drawing backends report their errors as text).
    #[error("{what}: {why}")]
    Image { what: String, why: String },
    /// A command-line option that cannot work as given.
    #[error("{option}: {why}")]
    Option { option: String, why: String },
    /// The output folder (`--out`) cannot be used.
    #[error("--out {dir}: {why}")]
    OutDir { dir: String, why: String },
    /// A file or folder is not what the command needs: a run folder of
    /// another run, a checkpoint that does not match, a report's input that
    /// lacks a column, a folder in the way.
    #[error("{path}: {why}")]
    File { path: String, why: String },
    /// The batch records of a run do not make a whole run.
    #[error(transparent)]
    Batches(#[from] BatchesError),
    /// The thread pool could not be started.
    #[error("cannot start {threads} threads: {source}")]
    Threads {
        threads: usize,
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
    /// An outside program or library this command needs failed (Chromium
    /// for --pdf, MPI).
    #[error("{program}: {why}")]
    Program { program: String, why: String },
    /// The run was stopped (Ctrl-C) at a batch boundary: what is kept, and how to go on.
    #[error("{0}")]
    Interrupted(String),
}

/// Why a set of batch records is not a whole run (run::assemble).
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum BatchesError {
    #[error("batch {batch} appears twice")]
    Twice { batch: u32 },
    #[error("batch {batch} is missing (have {have} of {want})")]
    Missing { batch: u32, have: usize, want: u32 },
    #[error("batches {have}..{want} are missing (have {have} of {want})")]
    MissingFrom { have: usize, want: u32 },
    #[error("batch {batch}: tally length does not match the device")]
    Length { batch: u32 },
}

impl Error {
    pub fn io(path: impl AsRef<std::path::Path>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.as_ref().display().to_string(),
            source,
        }
    }

    /// The CSV output `file` failed (a record, or the final flush).
    pub fn csv(file: &str, source: impl Into<csv::Error>) -> Self {
        Error::Csv {
            file: file.to_string(),
            source: source.into(),
        }
    }

    pub fn json(what: impl std::fmt::Display, source: serde_json::Error) -> Self {
        Error::Json {
            what: what.to_string(),
            source,
        }
    }

    pub fn image(what: impl std::fmt::Display, why: impl std::fmt::Display) -> Self {
        Error::Image {
            what: what.to_string(),
            why: why.to_string(),
        }
    }

    pub fn option(option: impl std::fmt::Display, why: impl std::fmt::Display) -> Self {
        Error::Option {
            option: option.to_string(),
            why: why.to_string(),
        }
    }

    pub fn out_dir(dir: impl std::fmt::Display, why: impl std::fmt::Display) -> Self {
        Error::OutDir {
            dir: dir.to_string(),
            why: why.to_string(),
        }
    }

    pub fn file(path: impl AsRef<std::path::Path>, why: impl std::fmt::Display) -> Self {
        Error::File {
            path: path.as_ref().display().to_string(),
            why: why.to_string(),
        }
    }

    pub fn program(program: impl std::fmt::Display, why: impl std::fmt::Display) -> Self {
        Error::Program {
            program: program.to_string(),
            why: why.to_string(),
        }
    }
}
