//! The one error type of `declutter-sim`.

/// Why a simulation could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The configuration text is malformed or has an unknown field.
    #[error("invalid simulation config: {0}")]
    Config(String),
    /// A configuration value is out of range.
    #[error("simulation config field {field} {problem} (got {value})")]
    ConfigValue {
        /// The field.
        field: &'static str,
        /// What is wrong.
        problem: &'static str,
        /// The value found.
        value: f64,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
