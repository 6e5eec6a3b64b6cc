//! The rows a session records: one per tick, one per period; and the control tick.

use serde::{Deserialize, Serialize};

use crate::error::RecordError;

/// One control tick as recorded: a row of `examples.csv`, and the `/pose`, `/ir`, `/stick`
/// and `/control` messages of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickRow {
    /// Tick from 0.
    pub tick: u64,
    /// Period: 0 teleoperation, 1.. interactive.
    pub lap: u32,
    /// Position before the tick's command, mm.
    pub x_mm: f64,
    /// Position before the tick's command, mm.
    pub y_mm: f64,
    /// Heading before the tick's command, radians.
    pub heading_rad: f64,
    /// The 8 readings as the learner saw them (after sensor noise).
    pub sensors: [f64; 8],
    /// The executed command's left wheel, Khepera units.
    pub left: f64,
    /// The executed command's right wheel, Khepera units.
    pub right: f64,
    /// Whether the teacher held the stick: the tick is an example.
    pub under_control: bool,
    /// Whether the held stick was a correction (what interventions count).
    pub correcting: bool,
    /// Whether the robot touched a wall during the tick.
    pub collided: bool,
    /// Body-to-nearest-wall distance, mm.
    pub clearance_mm: f64,
}

/// Summary of one period: a row of `laps.csv` and a `/laps` message.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct LapRecord {
    /// Period.
    pub lap: u32,
    /// Separate stretches of teacher correction (in the teleoperation lap, where the teacher
    /// drives throughout, their corrective strokes).
    pub interventions: u32,
    /// Ticks under teacher control.
    pub examples: u32,
    /// eq. 3 for the sensor map.
    pub prediction_sensor: f64,
    /// eq. 3 for the action map.
    pub prediction_action: f64,
    /// Duration, s.
    pub lap_time_s: f64,
    /// Mean body-to-wall distance, mm.
    pub mean_wall_distance_mm: f64,
    /// Separate wall contacts.
    pub collisions: u32,
    /// Whether the lap was completed (always true for wandering periods).
    pub finished: bool,
}

/// The control tick of sessions whose settings predate `tick_s`: every one of them was taught
/// at the simulator's 0.1 s tick, so that is what their rows mean.
pub const LEGACY_TICK_S: f64 = 0.1;

/// The one check of a control tick, in seconds, wherever one is read or configured: a
/// positive, finite number.
pub fn check_tick_s(tick_s: f64) -> Result<f64, RecordError> {
    if tick_s.is_finite() && tick_s > 0.0 {
        Ok(tick_s)
    } else {
        Err(RecordError::Field {
            field: "tick_s",
            expected: format!("a positive number of seconds, not {tick_s}"),
        })
    }
}
