//! Errors of the analyzer: every one names the file and, where it can, the row and column.

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// The file could not be opened or read.
    #[error("{file}: {message}")]
    Io {
        /// The file.
        file: String,
        /// Why.
        message: String,
    },
    /// A requested column is not in the file.
    #[error("{file}: no column '{column}' (columns: {available})")]
    MissingColumn {
        /// The file.
        file: String,
        /// The column asked for.
        column: String,
        /// The columns the file has.
        available: String,
    },
    /// A cell is not a number, or not a finite one.
    #[error("{file}: row {row}, column '{column}': {message}")]
    BadCell {
        /// The file.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// The column.
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A row has a different number of fields than the header.
    #[error("{file}: line {line} has {got} fields, the header has {expected}")]
    Ragged {
        /// The file.
        file: String,
        /// Line in the file, from 1.
        line: u64,
        /// Fields found.
        got: usize,
        /// Fields expected.
        expected: usize,
    },
    /// A list column whose rows differ in length.
    #[error(
        "{file}: row {row}, column '{column}': list of {got} values, earlier rows have {expected}"
    )]
    ListLength {
        /// The file.
        file: String,
        /// Data row, from 1.
        row: usize,
        /// The column.
        column: String,
        /// Length found.
        got: usize,
        /// Length of earlier rows.
        expected: usize,
    },
    /// No data rows.
    #[error("{file}: no data rows to analyse")]
    Empty {
        /// The file.
        file: String,
    },
    /// The request itself is wrong (e.g. no sensor columns).
    #[error("{0}")]
    Usage(String),
    /// A map parameter is invalid.
    #[error("{0}")]
    Map(#[from] coherence_som::SomError),
}
