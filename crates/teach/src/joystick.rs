//! The two-axis joystick and its mapping to wheel speeds.

use coherence_learn::Action;
use serde::{Deserialize, Serialize};

/// Deflection below which an axis counts as centred.
pub const DEAD_ZONE: f64 = 0.05;
/// Wheel speed at full deflection, Khepera units.
pub const FULL_SPEED: f64 = coherence_sim::khepera::MAX_SPEED_UNITS;

/// Stick position: `forward` and `turn` (positive = left) in [−1, 1].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Joystick {
    /// Forward (+) / backward (−).
    pub forward: f64,
    /// Left (+) / right (−).
    pub turn: f64,
}

impl Joystick {
    /// A stick position, clamped to [−1, 1] per axis.
    pub fn new(forward: f64, turn: f64) -> Self {
        Self {
            forward: forward.clamp(-1.0, 1.0),
            turn: turn.clamp(-1.0, 1.0),
        }
    }
    /// Whether the stick is out of its dead zone: the teacher is in control.
    pub fn engaged(&self) -> bool {
        self.forward.abs() >= DEAD_ZONE || self.turn.abs() >= DEAD_ZONE
    }
    /// Wheel speeds: `left = 20·(forward − turn)`, `right = 20·(forward + turn)`, each
    /// clamped to ±20 units.
    pub fn to_action(self) -> Action {
        Action {
            left: FULL_SPEED * (self.forward - self.turn).clamp(-1.0, 1.0),
            right: FULL_SPEED * (self.forward + self.turn).clamp(-1.0, 1.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mapping_and_dead_zone() {
        assert_eq!(
            Joystick::new(0.5, 0.0).to_action(),
            Action {
                left: 10.0,
                right: 10.0
            }
        );
        let a = Joystick::new(0.5, 0.25).to_action();
        assert!(a.right > a.left, "positive turn goes left");
        assert!(!Joystick::new(0.01, -0.02).engaged());
        assert!(Joystick::new(0.0, 0.3).engaged());
        assert_eq!(Joystick::new(3.0, 0.0).forward, 1.0);
    }
}
