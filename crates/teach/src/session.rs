//! The teaching session: at 10 Hz the robot acts from what it has learned, the teacher may
//! take over, and every tick under the teacher's control is an example learned at once.
//!
//! Protocol (paper §IV-C): period 0 is one lap of pure teleoperation — the robot has no
//! behaviour of its own (it stands still whenever the stick is released), so the teacher
//! drives the whole lap ([`crate::View::teleop`]) and its interventions are the teacher's
//! corrective strokes (Fig. 4). It is not given to the learner unless
//! [`SessionConfig::feed_teleop`] says so: interactive learning starts from zero knowledge at
//! period 1 (Fig. 7's steep first phase). Then come [`SessionConfig::laps`] interactive
//! periods. Wall following counts laps by winding angle; a lap not finished within
//! [`SessionConfig::lap_time_limit_s`] ends there, unfinished. Wandering counts fixed periods
//! ([`crate::WANDER_PERIOD_TICKS`]).
//!
//! This module holds the records of a session; [`crate::SessionRun`] runs one,
//! [`crate::replay`] relearns a recorded one and [`crate::Solo`] lets a learned
//! behaviour drive alone.

use coherence_learn::{Action, Learner, Monitor};
use coherence_record::TickRow;
use coherence_sim::Pose;
use serde::Serialize;

use crate::config::SessionConfig;
pub use coherence_record::LapRecord;

/// One control tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TickRecord {
    /// Tick from 0.
    pub tick: u64,
    /// Period: 0 teleoperation, 1.. interactive.
    pub lap: u32,
    /// Pose before the tick's command.
    pub pose: Pose,
    /// The 8 readings as the learner saw them (after sensor noise).
    pub sensors: [f64; 8],
    /// The command executed, Khepera units (after actuator noise if the teacher drove).
    pub action: Action,
    /// Whether the teacher held the stick: the tick is an example.
    pub under_control: bool,
    /// Whether the stick was a correction ([`crate::Teacher::correcting`]): interventions
    /// count these strokes. Outside teleoperation it equals `under_control`.
    pub correcting: bool,
    /// Whether the robot touched a wall during the tick.
    pub collided: bool,
    /// Body-to-nearest-wall distance, mm.
    pub clearance_mm: f64,
}

impl TickRecord {
    /// The tick as the session record has it (`examples.csv`, a recording's messages).
    pub fn row(&self) -> TickRow {
        TickRow {
            tick: self.tick,
            lap: self.lap,
            x_mm: self.pose.x,
            y_mm: self.pose.y,
            heading_rad: self.pose.heading,
            sensors: self.sensors,
            left: self.action.left,
            right: self.action.right,
            under_control: self.under_control,
            correcting: self.correcting,
            collided: self.collided,
            clearance_mm: self.clearance_mm,
        }
    }

    /// A tick read back from the session record.
    pub fn from_row(r: &TickRow) -> Self {
        Self {
            tick: r.tick,
            lap: r.lap,
            pose: Pose {
                x: r.x_mm,
                y: r.y_mm,
                heading: r.heading_rad,
            },
            sensors: r.sensors,
            action: Action {
                left: r.left,
                right: r.right,
            },
            under_control: r.under_control,
            correcting: r.correcting,
            collided: r.collided,
            clearance_mm: r.clearance_mm,
        }
    }
}

/// A finished session.
#[derive(Debug, Clone)]
pub struct Session {
    /// Its configuration.
    pub config: SessionConfig,
    /// Every tick.
    pub ticks: Vec<TickRecord>,
    /// MQE after every tick taught (after all its examples: one with `--takeover backfill`
    /// may teach several).
    pub monitor: Monitor,
    /// Per-period summaries, period 0 first.
    pub laps: Vec<LapRecord>,
    /// The learner as it ended.
    pub learner: Learner,
}
