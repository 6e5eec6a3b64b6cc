//! What a controller drives from: the [`Percept`] of one tick (the readings through the
//! learner's memory, and its odometry), and the [`Policy`] that acts on it.

use crate::learner::Action;
use crate::memory::Memory;
use crate::odometry;

/// What the learner perceives at one tick: its readings through its memory, and its
/// odometry (zeros unless the memory is [`Memory::Odometry`] and the robot is blind).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Percept {
    /// The readings as the memory passes them, 0..1023.
    pub readings: [f64; 8],
    /// The odometry percept ([`crate::odometry`]).
    pub odometry: [f64; odometry::DIMS],
}

impl Percept {
    /// Whether every number is finite: a controller given anything else stands still, and
    /// a learner refuses to learn from it.
    pub fn is_finite(&self) -> bool {
        self.readings
            .iter()
            .chain(&self.odometry)
            .all(|v| v.is_finite())
    }
}

/// Readings alone: the percept of a learner without odometry.
impl From<[f64; 8]> for Percept {
    fn from(readings: [f64; 8]) -> Self {
        Self {
            readings,
            odometry: [0.0; odometry::DIMS],
        }
    }
}

/// A controller that drives from what it perceives: a closure of the readings (no memory),
/// or a [`crate::Learner`], which drives through the memory it was configured with. Pass
/// the learner itself: a closure such as `|r| learner.act(r)` is a policy too, but one that
/// drives on the raw readings and so silently drops the memory.
pub trait Policy {
    /// The command for this tick's percept.
    fn act(&self, percept: &Percept) -> Action;
    /// The memory its percepts come through (none unless it says).
    fn memory(&self) -> Memory {
        Memory::Off
    }
}

impl<F: Fn(&[f64; 8]) -> Action> Policy for F {
    fn act(&self, percept: &Percept) -> Action {
        self(&percept.readings)
    }
}
