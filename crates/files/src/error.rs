//! The crate's error: which file, what was being done to it, and why it failed.

/// What can go wrong writing a file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be created, written or moved into place.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// What was being done (`create`, `write`).
        action: &'static str,
        /// The target path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// This crate's result type.
pub type Result<T> = std::result::Result<T, Error>;
