//! Errors of the SOM crate: invalid parameters and invalid data.

/// What went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SomError {
    /// The grid has no nodes.
    #[error("the map grid is {width}×{height}: it needs at least one node")]
    EmptyMap {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// The grid has more nodes than [`crate::MAX_NODES`] (or more than a `usize` can count).
    #[error("the map grid is {width}×{height}: at most {max} nodes are allowed")]
    TooManyNodes {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// The limit.
        max: usize,
    },
    /// The data dimension is zero.
    #[error("the data dimension must be at least 1")]
    ZeroDimension,
    /// A parameter is out of its range.
    #[error("{name} = {value} is out of range: {expected}")]
    Parameter {
        /// Which parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// An example has the wrong number of values.
    #[error("example has {got} values; the map expects {expected}")]
    Dimension {
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// An example holds NaN or an infinity.
    #[error("example value {index} is {value}: values must be finite")]
    NotFinite {
        /// Position of the bad value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// Weights JSON that does not describe a valid map.
    #[error("map weights: {0}")]
    Weights(String),
}
