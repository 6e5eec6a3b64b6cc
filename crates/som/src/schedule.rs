//! Learning-rate and neighbourhood-radius schedules for learning with no known horizon.
//!
//! Batch SOM schedules decay towards a planned last step; an interactive teacher has no last
//! step. [`Schedule::Harmonic`] decays like `1/t` from `start` towards a floor `end` that it
//! never crosses, so the map settles but never freezes: examples given late in a session still
//! move it, as in the dynamic SOM (Rougier & Boniface) whose rates do not decay at all —
//! [`Schedule::Constant`] gives that.

use serde::{Deserialize, Serialize};

/// A value as a function of the number of examples seen, `t = 0, 1, 2, …`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Schedule {
    /// The same value forever.
    Constant {
        /// The value.
        value: f64,
    },
    /// `end + (start − end) / (1 + t / half_life)`: half-way from `start` to `end` after
    /// `half_life` examples, tending to `end`.
    Harmonic {
        /// Value at t = 0.
        start: f64,
        /// Floor approached as t grows.
        end: f64,
        /// Examples until the value is half-way to `end`.
        half_life: f64,
    },
}

impl Schedule {
    /// The value after `t` examples.
    pub fn at(&self, t: u64) -> f64 {
        match *self {
            Schedule::Constant { value } => value,
            Schedule::Harmonic {
                start,
                end,
                half_life,
            } => end + (start - end) / (1.0 + t as f64 / half_life),
        }
    }

    /// Smallest and largest values the schedule takes.
    pub fn range(&self) -> (f64, f64) {
        match *self {
            Schedule::Constant { value } => (value, value),
            Schedule::Harmonic { start, end, .. } => (start.min(end), start.max(end)),
        }
    }

    /// `half_life` if any.
    pub(crate) fn half_life(&self) -> Option<f64> {
        match *self {
            Schedule::Constant { .. } => None,
            Schedule::Harmonic { half_life, .. } => Some(half_life),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn harmonic_halves_at_half_life_and_keeps_its_floor() {
        let s = Schedule::Harmonic {
            start: 1.0,
            end: 0.2,
            half_life: 10.0,
        };
        assert_eq!(s.at(0), 1.0);
        assert!((s.at(10) - 0.6).abs() < 1e-12);
        assert!(s.at(1_000_000_000) > 0.2);
    }
}
