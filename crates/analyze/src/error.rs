//! Errors of the analyzer: every one names the file and, where it can, the place in it.

use std::fmt;

/// Where in a file a row came from: its data row (from 1, header not counted) and, for text
/// files, its line (from 1). Cell errors and ragged-line errors both print it the same way,
/// `data row R (line L)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Data row, from 1.
    pub row: usize,
    /// Line in a text file, from 1 (none for Parquet).
    pub line: Option<u64>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "data row {}", self.row)?;
        if let Some(line) = self.line {
            write!(f, " (line {line})")?;
        }
        Ok(())
    }
}

/// An output file that could not be written is an [`AnalyzeError::Io`] naming it.
impl From<coherence_files::FileError> for AnalyzeError {
    fn from(e: coherence_files::FileError) -> Self {
        AnalyzeError::Io {
            file: e.path,
            message: e.message,
        }
    }
}

/// What went wrong.
#[derive(Debug, thiserror::Error)]
pub enum AnalyzeError {
    /// The file could not be opened, read or written.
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
    #[error("{file}: {at}, column '{column}': {message}")]
    BadCell {
        /// The file.
        file: String,
        /// The row.
        at: Location,
        /// The column.
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A row has a different number of fields than the header.
    #[error("{file}: {at} has {got} fields, the header has {expected}")]
    Ragged {
        /// The file.
        file: String,
        /// The row.
        at: Location,
        /// Fields found.
        got: usize,
        /// Fields expected.
        expected: usize,
    },
    /// A list column whose rows differ in length.
    #[error("{file}: {at}, column '{column}': list of {got} values, earlier rows have {expected}")]
    ListLength {
        /// The file.
        file: String,
        /// The row.
        at: Location,
        /// The column.
        column: String,
        /// Length found.
        got: usize,
        /// Length of earlier rows.
        expected: usize,
    },
    /// A data set's metadata is missing, malformed or disagrees with its data.
    #[error("{file}: {message}")]
    Layout {
        /// The metadata or data file.
        file: String,
        /// What is wrong and what was expected.
        message: String,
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
    /// A setting of [`crate::AnalyzeConfig`] out of its range.
    #[error("{field}: {message}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A map parameter is invalid.
    #[error("{0}")]
    Map(#[from] coherence_som::SomError),
    /// A figure could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] coherence_plot::PlotError),
    /// A bug: a worker thread panicked.
    #[error("internal error (a bug, please report it): {0}")]
    Internal(String),
}
