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
    /// Evaluation settings out of range, or a reference that does not hold together.
    #[error(transparent)]
    Eval(#[from] coherence_eval::EvalError),
    /// An output file could not be written.
    #[error(transparent)]
    File(#[from] coherence_files::FileError),
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] coherence_plot::PlotError),
    /// Shards that do not belong together.
    #[error("cannot merge: {0}")]
    Merge(String),
}
