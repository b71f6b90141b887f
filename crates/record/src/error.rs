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
    /// The MCAP library refused a record or could not write it (the message includes its
    /// cause, an I/O error's own text: "File too large", "No space left on device").
    #[error("MCAP error: {}", with_cause(.0))]
    Mcap(#[source] mcap::McapError),
    /// The recording was made by another declutter version or digest format, or without
    /// state digests: it cannot be verified by this one.
    #[error("the recording cannot be verified here: it {0}")]
    Incompatible(String),
    /// The bytes are not a recording this reader accepts.
    #[error("MCAP error: {0}")]
    Malformed(String),
    /// A message could not be encoded before the recording started.
    #[error("MCAP error: {0}")]
    Unencodable(String),
    /// The recording's own life cycle broke: closed twice, abandoned, its writer thread
    /// stopped or panicked.
    #[error("MCAP error: the recording {0}")]
    Stopped(&'static str),
    /// The metadata could not be serialized.
    #[error("cannot serialize the recording's {what}: {source}")]
    Json {
        /// What (`config`, `metrics`).
        what: &'static str,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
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
    fn from(e: mcap::McapError) -> Self {
        Error::Mcap(e)
    }
}

/// An error's text followed by its cause's, once.
fn with_cause(e: &dyn std::error::Error) -> String {
    match e.source() {
        Some(cause) => format!("{e}: {cause}"),
        None => e.to_string(),
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
