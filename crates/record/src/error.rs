//! The one error type of `declutter-record`.

/// Why a recording could not be written or read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The output or input file could not be created, written, renamed or read.
    #[error("cannot {action} {path}: {source}")]
    Io {
        /// What was being done ("create", "write", "read").
        action: &'static str,
        /// The path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The output file could not be created or moved into place.
    #[error(transparent)]
    File(#[from] declutter_files::Error),
    /// The MCAP library refused a record, or the file is not valid MCAP.
    #[error("MCAP error: {0}")]
    Mcap(String),
    /// A message could not be encoded.
    #[error("cannot encode {topic} message: {reason}")]
    Encode {
        /// The topic.
        topic: &'static str,
        /// Why.
        reason: String,
    },
    /// The recorder already failed once; it refuses further writes.
    #[error("the recorder failed earlier and accepts no more writes: {0}")]
    Poisoned(String),
}

impl From<mcap::McapError> for Error {
    /// The mcap error with its cause (an I/O error's own text: "File too large", "No
    /// space left on device").
    fn from(e: mcap::McapError) -> Self {
        match std::error::Error::source(&e) {
            Some(cause) => Error::Mcap(format!("{e}: {cause}")),
            None => Error::Mcap(e.to_string()),
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
