//! The column names of a session's CSV tables, defined once: the writers in
//! [`crate::tables`] write these headers, and readers (`coherence analyze`) look columns up
//! by these names. A test checks that the row types serialize to the same names.

/// The eight sensors, as the learner saw them.
pub const SENSORS: [&str; 8] = ["s1", "s2", "s3", "s4", "s5", "s6", "s7", "s8"];

/// The executed command, Khepera units.
pub const ACTIONS: [&str; 2] = ["left", "right"];

/// The period of a row: 0 teleoperation, 1.. interactive.
pub const LAP: &str = "lap";

/// 1 when the tick is an example (the teacher held the stick).
pub const UNDER_CONTROL: &str = "under_control";

/// The header of `examples.csv`: one row per tick.
pub const EXAMPLES: [&str; 16] = [
    "tick",
    LAP,
    "x_mm",
    "y_mm",
    "heading_rad",
    SENSORS[0],
    SENSORS[1],
    SENSORS[2],
    SENSORS[3],
    SENSORS[4],
    SENSORS[5],
    SENSORS[6],
    SENSORS[7],
    ACTIONS[0],
    ACTIONS[1],
    UNDER_CONTROL,
];

/// The header of `mqe.csv`: both maps' MQE after every example ([`crate::MqePoint`]).
pub const MQE: [&str; 4] = ["p", LAP, "mqe_sensor", "mqe_action"];

/// The header of `laps.csv`: one row per period ([`crate::LapRecord`]).
pub const LAPS: [&str; 9] = [
    LAP,
    "interventions",
    "examples",
    "prediction_sensor",
    "prediction_action",
    "lap_time_s",
    "mean_wall_distance_mm",
    "collisions",
    "finished",
];
