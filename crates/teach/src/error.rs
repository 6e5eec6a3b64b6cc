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
    /// Writing a record failed.
    #[error("writing {what}: {source}")]
    Write {
        /// Which record.
        what: &'static str,
        /// Why.
        source: csv::Error,
    },
    /// Writing or reading an MCAP recording failed.
    #[error("{what}: {source}")]
    Mcap {
        /// What was being done.
        what: &'static str,
        /// Why.
        source: mcap::McapError,
    },
    /// A recording's content is not what a session records.
    #[error("recording: {message}")]
    Recording {
        /// What is wrong, and where.
        message: String,
    },
    /// Writing a file failed.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}
