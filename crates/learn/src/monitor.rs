//! The coherence monitor: MQE after every example taught (after every tick taught when a
//! takeover teaches several examples at once, [`crate::Takeover`]), the per-lap prediction of
//! eq. 3, and the stopping rule.
//!
//! `prediction_j = Σ_{p = Beg_j}^{End_j − 1} max(MQE_{p+1} − MQE_p, 0)`: the positive MQE
//! increments between consecutive examples of period j (its first to its penultimate
//! example, so the step into the period from the one before is not counted). Computed for
//! each map and for their sum. Stopping rule (paper, §V): stop at lap `j > 1` if
//! `prediction_j − prediction_{j+1} < 0`, applied here to the sum of both maps' predictions;
//! the first such `j` is the stop lap, and when no lap qualifies, teaching runs to the end.

use serde::{Deserialize, Serialize};

/// MQE of both maps after example `p`, with the period the example belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MqePoint {
    /// Example index, from 1.
    pub p: usize,
    /// Period (lap) of the example.
    pub lap: u32,
    /// Sensor-map MQE after the example.
    pub mqe_sensor: f64,
    /// Action-map MQE after the example.
    pub mqe_action: f64,
}

/// eq. 3 for one period and both maps.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Prediction {
    /// Period (lap).
    pub lap: u32,
    /// Examples in the period.
    pub examples: usize,
    /// Sensor map's sum of positive increments.
    pub sensor: f64,
    /// Action map's.
    pub action: f64,
}

impl Prediction {
    /// Both maps together.
    pub fn total(&self) -> f64 {
        self.sensor + self.action
    }
}

/// The MQE series of a teaching run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Monitor {
    points: Vec<MqePoint>,
}

impl Monitor {
    /// An empty series.
    pub fn new() -> Self {
        Self::default()
    }
    /// Records the MQEs after the next example, given in `lap`.
    pub fn record(&mut self, lap: u32, mqe_sensor: f64, mqe_action: f64) {
        let p = self.points.len() + 1;
        self.points.push(MqePoint {
            p,
            lap,
            mqe_sensor,
            mqe_action,
        });
    }
    /// Every point so far.
    pub fn points(&self) -> &[MqePoint] {
        &self.points
    }

    /// eq. 3 for every period from `first` to `last` inclusive (periods without examples
    /// predict 0).
    pub fn predictions(&self, first: u32, last: u32) -> Vec<Prediction> {
        self.predictions_of(&(first..=last).collect::<Vec<_>>())
    }

    /// eq. 3 for each period of `laps` (ascending, without repeats; they need not be
    /// consecutive), in one pass over the examples: a recording read back may number its
    /// periods sparsely.
    pub fn predictions_of(&self, laps: &[u32]) -> Vec<Prediction> {
        let mut out: Vec<Prediction> = laps
            .iter()
            .map(|&lap| Prediction {
                lap,
                ..Prediction::default()
            })
            .collect();
        for (i, pt) in self.points.iter().enumerate() {
            let Ok(k) = laps.binary_search(&pt.lap) else {
                continue;
            };
            let slot = &mut out[k];
            slot.examples += 1;
            if let Some(next) = self.points.get(i + 1).filter(|n| n.lap == pt.lap) {
                slot.sensor += (next.mqe_sensor - pt.mqe_sensor).max(0.0);
                slot.action += (next.mqe_action - pt.mqe_action).max(0.0);
            }
        }
        out
    }
}

/// The stopping rule over consecutive periods' predictions (ordered by lap): the first lap
/// `j > 1` with `total_j − total_{j+1} < 0`, or the last lap if none.
pub fn stop_lap(predictions: &[Prediction]) -> Option<u32> {
    let found = predictions
        .windows(2)
        .find(|w| w[0].lap > 1 && w[0].total() - w[1].total() < 0.0)
        .map(|w| w[0].lap);
    found.or_else(|| predictions.last().map(|p| p.lap))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prediction_sums_positive_increments_within_a_lap() {
        let mut m = Monitor::new();
        // lap 1: 0 → 1 → 0.5 → 2 : positive increments 1 + 1.5 = 2.5
        for v in [0.0, 1.0, 0.5, 2.0] {
            m.record(1, v, 0.0);
        }
        // lap 2 starts at 10: the jump from 2 to 10 belongs to no lap.
        for v in [10.0, 10.5] {
            m.record(2, v, v / 10.0);
        }
        let p = m.predictions(1, 3);
        assert_eq!(p.len(), 3);
        assert!((p[0].sensor - 2.5).abs() < 1e-12);
        assert!((p[1].sensor - 0.5).abs() < 1e-12);
        assert!((p[1].action - 0.05).abs() < 1e-12);
        assert_eq!((p[2].examples, p[2].total()), (0, 0.0));
    }

    #[test]
    fn stop_rule_picks_the_first_lap_after_1_before_a_rise() {
        let mk = |v: &[f64]| -> Vec<Prediction> {
            v.iter()
                .enumerate()
                .map(|(i, &s)| Prediction {
                    lap: i as u32 + 1,
                    examples: 1,
                    sensor: s,
                    action: 0.0,
                })
                .collect()
        };
        // Lap 1 → 2 rises but j must exceed 1; laps 2 → 3 fall, 3 → 4 rise: stop at 3.
        assert_eq!(stop_lap(&mk(&[1.0, 2.0, 0.5, 0.7, 0.1])), Some(3));
        assert_eq!(stop_lap(&mk(&[5.0, 4.0, 3.0, 2.0])), Some(4));
        assert_eq!(stop_lap(&[]), None);
    }
}
