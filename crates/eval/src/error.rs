//! Errors of eq. 4's settings and of reference files.

/// What is wrong with evaluation settings or a reference controller.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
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
    /// A reference file that cannot be read or is not a reference controller.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong, with the cause.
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
}

impl EvalError {
    /// A [`EvalError::Config`] for `field`.
    pub(crate) fn config(field: &'static str, value: impl ToString, expected: &str) -> Self {
        EvalError::Config {
            field,
            value: value.to_string(),
            expected: expected.to_string(),
        }
    }
}
