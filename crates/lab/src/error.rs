//! The lab's one error type: bad sweep arguments, unusable output directories, and I/O.

/// What can go wrong setting up or running a sweep.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A sweep argument is out of range (named in the message).
    #[error("{0}")]
    Spec(String),
    /// The output directory holds a run made with other arguments.
    #[error("{dir} holds a run with other arguments ({what}); use another --out or remove it")]
    OtherRun {
        /// The directory.
        dir: String,
        /// The first argument that differs.
        what: String,
    },
    /// Reading or writing a file failed.
    #[error("cannot {what} {path}: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Writing a file atomically failed (the message names the file).
    #[error(transparent)]
    File(#[from] declutter_files::Error),
    /// Recording an episode failed (the message names the file).
    #[error(transparent)]
    Record(#[from] declutter_record::Error),
    /// A row file is malformed.
    #[error("{path} line {line}: {why}")]
    BadRow {
        /// The file.
        path: String,
        /// The 1-based line.
        line: usize,
        /// What is wrong.
        why: String,
    },
    /// Writing the SQLite database failed.
    #[error("cannot write the database {path}: {why}")]
    Sqlite {
        /// The database file.
        path: String,
        /// SQLite's message.
        why: String,
    },
    /// Generating a scene or planning failed.
    #[error("seed {seed}: {why}")]
    Episode {
        /// The seed.
        seed: u64,
        /// What failed.
        why: String,
    },
}

/// Results of the lab.
pub type Result<T> = std::result::Result<T, Error>;

/// An `Error::Io` maker for `what` on `path`.
pub(crate) fn io(
    what: &'static str,
    path: &std::path::Path,
) -> impl FnOnce(std::io::Error) -> Error {
    let path = path.display().to_string();
    move |source| Error::Io { what, path, source }
}
