//! The two behaviours taught, and how their periods are counted.

use serde::{Deserialize, Serialize};

/// What the teacher teaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Behavior {
    /// Keep the wall on the right at a steady distance; periods are laps (winding angle).
    WallFollowing,
    /// Roam and keep clear of walls (the paper's Fig. 10 "wall avoidance"); periods are fixed
    /// stretches of [`WANDER_PERIOD_TICKS`] ticks.
    Wandering,
}

/// Length of a wandering period: 600 ticks = 60 s, about the time an expert takes for a lap
/// of the `paper` arena, so both behaviours give periods of similar size.
pub const WANDER_PERIOD_TICKS: u32 = 600;

impl Behavior {
    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Behavior::WallFollowing => "wall-following",
            Behavior::Wandering => "wandering",
        }
    }
}
