//! Errors of teaching sessions.

use coherence_learn::LearnError;

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum TeachError {
    /// The learner rejected an example or its configuration.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// A setting out of its range.
    #[error("{field} = {value}: expected {expected}")]
    Config {
        /// The setting, as named in [`crate::SessionConfig`].
        field: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        expected: String,
    },
    /// The start pose index is not in the arena.
    #[error("start pose {index} does not exist: the arena has {count}")]
    NoStart {
        /// Index asked for.
        index: usize,
        /// Start poses available.
        count: usize,
    },
    /// Writing or reading the session record failed.
    #[error(transparent)]
    Record(#[from] coherence_record::RecordError),
    /// Writing a file failed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}
