//! Errors of the learner.

use coherence_som::SomError;

use crate::learner::Action;
use crate::percept::Percept;

/// What went wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LearnError {
    /// A sensor value is NaN or infinite.
    #[error("sensor {sensor} reads {value}: readings must be finite numbers")]
    Sensor {
        /// Sensor number, 1–8.
        sensor: usize,
        /// The value.
        value: f64,
    },
    /// An odometry number is NaN or infinite.
    #[error("odometry number {index} is {value}: the odometry must be finite numbers")]
    Odometry {
        /// Which of the odometry's numbers, 1–3 (distance, turn, side).
        index: usize,
        /// The value.
        value: f64,
    },
    /// An action value is NaN or infinite.
    #[error("action {field} is {value}: wheel speeds must be finite numbers")]
    Action {
        /// `left` or `right`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The two maps together are too large for the association table.
    #[error("a {sensor_nodes}-node sensor map and a {action_nodes}-node action map need more than {max} association cells")]
    TooLarge {
        /// Sensor map nodes.
        sensor_nodes: usize,
        /// Action map nodes.
        action_nodes: usize,
        /// The limit.
        max: usize,
    },
    /// A noise parameter that describes no noise.
    #[error("noise {field} = {value}: expected {expected}")]
    Noise {
        /// Which parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// A constant of the learner's memory out of its range.
    #[error("learner memory {field} = {value}: expected {expected}")]
    Memory {
        /// Which constant.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        expected: &'static str,
    },
    /// A map's parameters are invalid.
    #[error("{map} map: {source}")]
    Map {
        /// `sensor` or `action`.
        map: &'static str,
        /// Why.
        source: SomError,
    },
}

/// Refuses a percept or action that is not finite, naming the first bad number.
pub(crate) fn check(percept: &Percept, action: Action) -> Result<(), LearnError> {
    let bad = |v: &[f64]| v.iter().position(|v| !v.is_finite());
    if let Some(i) = bad(&percept.readings) {
        let value = percept.readings[i];
        return Err(LearnError::Sensor {
            sensor: i + 1,
            value,
        });
    }
    if let Some(i) = bad(&percept.odometry) {
        let value = percept.odometry[i];
        return Err(LearnError::Odometry {
            index: i + 1,
            value,
        });
    }
    for (field, value) in [("left", action.left), ("right", action.right)] {
        if !value.is_finite() {
            return Err(LearnError::Action { field, value });
        }
    }
    Ok(())
}
