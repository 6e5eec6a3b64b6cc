//! The raw results: one row per lap, per example of the figure subject, per path point.

use coherence_teach::Behavior;
use serde::{Deserialize, Serialize};

use crate::stats;

/// One lap of one session: a row of `sessions.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LapRow {
    /// Behaviour name.
    pub behavior: String,
    /// Subject index.
    pub subject: usize,
    /// Subject's expertise.
    pub expertise: f64,
    /// Case 1–4.
    pub case: u8,
    /// Lap (0 = teleoperation).
    pub lap: u32,
    /// Interventions in the lap.
    pub interventions: u32,
    /// Examples given in the lap.
    pub examples: u32,
    /// eq. 3, sensor map.
    pub prediction_sensor: f64,
    /// eq. 3, action map.
    pub prediction_action: f64,
    /// Lap duration while teaching, s.
    pub lap_time_s: f64,
    /// Mean body-to-wall distance while teaching, mm.
    pub mean_wall_distance_mm: f64,
    /// Wall contacts while teaching.
    pub collisions: u32,
    /// Whether the teaching lap was completed in time.
    pub finished: bool,
    /// eq. 4 after this lap, mean over evaluation starts (wall following, laps ≥ 1).
    pub performance: Option<f64>,
    /// Standard deviation of eq. 4 over the evaluation starts.
    pub performance_sd: Option<f64>,
    /// Evaluation laps finished.
    pub solo_finished: Option<u32>,
    /// The learner after this lap against the teacher's examples of the next lap: mean
    /// absolute difference per wheel, Khepera units (held-out prediction of the teacher).
    pub next_lap_action_error: Option<f64>,
}

impl LapRow {
    /// Both maps' prediction.
    pub fn prediction(&self) -> f64 {
        self.prediction_sensor + self.prediction_action
    }
}

/// The MQE after one example of the figure subject: a row of `mqe.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MqeRow {
    /// Behaviour name.
    pub behavior: String,
    /// Subject.
    pub subject: usize,
    /// Case.
    pub case: u8,
    /// Example index from 1.
    pub p: usize,
    /// Lap.
    pub lap: u32,
    /// Sensor-map MQE.
    pub mqe_sensor: f64,
    /// Action-map MQE.
    pub mqe_action: f64,
}

/// A point of a path drawn in the figures: a row of `paths.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathRow {
    /// Behaviour name.
    pub behavior: String,
    /// Case.
    pub case: u8,
    /// `teacher` (the teleoperation lap) or `learned` (the learned behaviour alone after the
    /// last lap, from the first start).
    pub kind: String,
    /// x, mm.
    pub x: f64,
    /// y, mm.
    pub y: f64,
}

/// The raw results of a study or shard.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyResults {
    /// Every lap of every session.
    pub laps: Vec<LapRow>,
    /// MQE series of the figure subject.
    pub mqe: Vec<MqeRow>,
    /// Paths of the figure subject.
    pub paths: Vec<PathRow>,
}

impl StudyResults {
    /// Puts the rows in their canonical order (behaviour, subject, case, lap / example), so a
    /// study and the merge of its shards write the same tables. Paths keep their order.
    pub fn sort(&mut self) {
        self.laps.sort_by(|a, b| {
            (&a.behavior, a.subject, a.case, a.lap).cmp(&(&b.behavior, b.subject, b.case, b.lap))
        });
        self.mqe
            .sort_by(|a, b| (&a.behavior, a.case, a.p).cmp(&(&b.behavior, b.case, b.p)));
    }
}

/// Median over subjects of `value(row)` for each lap, per case: `[(case, [(lap, summary)])]`.
pub fn per_lap<F: Fn(&LapRow) -> Option<f64>>(
    results: &StudyResults,
    behavior: Behavior,
    value: F,
) -> Vec<(u8, Vec<(u32, stats::Summary)>)> {
    let name = behavior.name();
    let max_lap = results
        .laps
        .iter()
        .filter(|r| r.behavior == name)
        .map(|r| r.lap)
        .max()
        .unwrap_or(0);
    (1..=4u8)
        .map(|case| {
            let laps = (0..=max_lap)
                .filter_map(|lap| {
                    let v: Vec<f64> = results
                        .laps
                        .iter()
                        .filter(|r| r.behavior == name && r.case == case && r.lap == lap)
                        .filter_map(&value)
                        .collect();
                    stats::summary(&v).map(|s| (lap, s))
                })
                .collect();
            (case, laps)
        })
        .collect()
}
