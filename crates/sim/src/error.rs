//! Errors of the simulator crate: everything that can be wrong with an arena description.

use std::path::PathBuf;

/// What is wrong with an arena file or description.
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// The file could not be read.
    #[error("{path}: cannot read arena file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The text is not valid TOML or does not have the arena's fields.
    #[error("{origin}: {message}")]
    Syntax {
        /// File name or built-in arena name.
        origin: String,
        /// The parser's message, with line and column.
        message: String,
    },
    /// A polygon has fewer than three distinct corners.
    #[error("{origin}:{line}: {polygon} has {corners} corners; a wall ring needs at least 3")]
    TooFewCorners {
        /// File or built-in name.
        origin: String,
        /// Line of the polygon.
        line: usize,
        /// Which polygon (`outer` or `obstacle N`).
        polygon: String,
        /// How many corners it has.
        corners: usize,
    },
    /// The last corner does not repeat the first.
    #[error("{origin}:{line}: {polygon} is open: its last corner ({lx}, {ly}) must repeat its first ({fx}, {fy})")]
    OpenPolygon {
        /// File or built-in name.
        origin: String,
        /// Line of the polygon.
        line: usize,
        /// Which polygon.
        polygon: String,
        /// First corner x.
        fx: f64,
        /// First corner y.
        fy: f64,
        /// Last corner x.
        lx: f64,
        /// Last corner y.
        ly: f64,
    },
    /// Two consecutive corners coincide.
    #[error(
        "{origin}:{line}: wall {wall} of {polygon} has zero length (corner ({x}, {y}) is repeated)"
    )]
    ZeroLengthWall {
        /// File or built-in name.
        origin: String,
        /// Line of the polygon.
        line: usize,
        /// Which polygon.
        polygon: String,
        /// Wall index within the polygon, from 1.
        wall: usize,
        /// Repeated corner x.
        x: f64,
        /// Repeated corner y.
        y: f64,
    },
    /// A coordinate is NaN or infinite.
    #[error("{origin}:{line}: {polygon} has a coordinate that is not a finite number")]
    NotFinite {
        /// File or built-in name.
        origin: String,
        /// Line of the value.
        line: usize,
        /// Which polygon or start.
        polygon: String,
    },
    /// Two walls cross or touch where they are not neighbours in one ring.
    #[error("{origin}: walls intersect: wall {wall_a} of {polygon_a} (line {line_a}) and wall {wall_b} of {polygon_b} (line {line_b})")]
    SelfIntersection {
        /// File or built-in name.
        origin: String,
        /// First polygon.
        polygon_a: String,
        /// Its wall index, from 1.
        wall_a: usize,
        /// Its line.
        line_a: usize,
        /// Second polygon.
        polygon_b: String,
        /// Its wall index, from 1.
        wall_b: usize,
        /// Its line.
        line_b: usize,
    },
    /// An obstacle is not inside the outer boundary.
    #[error("{origin}:{line}: {polygon} lies outside the outer boundary")]
    ObstacleOutside {
        /// File or built-in name.
        origin: String,
        /// Line of the obstacle.
        line: usize,
        /// Which obstacle.
        polygon: String,
    },
    /// A start pose puts the robot's body into or across a wall, or outside the free space.
    #[error("{origin}:{line}: start {index} at ({x}, {y}) puts the robot {what}")]
    BadStart {
        /// File or built-in name.
        origin: String,
        /// Line of the start.
        line: usize,
        /// Start index, from 1.
        index: usize,
        /// x in mm.
        x: f64,
        /// y in mm.
        y: f64,
        /// What is wrong.
        what: String,
    },
    /// The lap centre is not a finite point inside the outer boundary.
    #[error("{origin}:{line}: center = [{x}, {y}]: expected a finite point inside the outer boundary (laps wind around it)")]
    BadCenter {
        /// File or built-in name.
        origin: String,
        /// Line of the `center` key.
        line: usize,
        /// x in mm.
        x: f64,
        /// y in mm.
        y: f64,
    },
    /// No start pose given.
    #[error("{origin}: the arena needs at least one [[start]] pose")]
    NoStart {
        /// File or built-in name.
        origin: String,
    },
    /// A name that is neither a built-in arena nor a readable file.
    #[error("unknown arena '{0}': not a built-in ({1}) and no such file")]
    Unknown(String, String),
}
