//! The one error type of `declutter-sim`.

/// Why a simulation could not be set up, or a driven episode cannot go on.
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
    /// A driven episode ([`crate::Retrieval`]) was asked for a cycle after it ended.
    #[error("the episode is over: the target was retrieved or a cycle failed")]
    EpisodeOver,
    /// A driven episode was measured ([`crate::Retrieval::finish`]) a second time.
    #[error("the episode was finished (measured) already")]
    Finished,
    /// A driven episode was asked for a relocation cycle after commands drove its gripper.
    #[error("the gripper was driven by commands: relocation cycles start from home")]
    Driven,
    /// A driven episode was asked to retrieve an object no longer on the table.
    #[error("object {index} is not on the table (relocated, pushed off or no such object)")]
    NotOnTable {
        /// The object's index in the scene.
        index: usize,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
