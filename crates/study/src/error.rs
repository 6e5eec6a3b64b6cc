//! Errors of the study.

impl StudyError {
    /// A [`StudyError::Config`] for `field`.
    pub(crate) fn config(field: &'static str, value: impl ToString, expected: &str) -> Self {
        StudyError::Config {
            field,
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A session failed.
    #[error(transparent)]
    Teach(#[from] coherence_teach::TeachError),
    /// A setting out of its range.
    #[error("{field} = {value}: expected {expected}")]
    Config {
        /// The setting, as named in the configuration.
        field: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        expected: String,
    },
    /// A results table could not be read or written.
    #[error("{file}: {message}")]
    Table {
        /// Which file.
        file: String,
        /// What is wrong (with the row where known).
        message: String,
    },
    /// A reference controller file that does not hold together.
    #[error("reference {field}: expected {expected}")]
    Reference {
        /// The field (or `file` when it does not parse).
        field: String,
        /// What it must be.
        expected: String,
    },
    /// Shards that do not belong together.
    #[error("cannot merge: {0}")]
    Merge(String),
}
