//! A short memory of what the sensors last saw, as an option of the learner ([`Memory`]).
//!
//! Why (issue 19, item 2): a by-sight teacher turns the arena's corners while the robot is
//! blind (every reading under 50): past the end of a wall on the right, all eight readings
//! fall to the floor, and the teacher turns a median 6.7 units (left minus right wheel) in
//! the blind ticks that follow. A reactive map from the current readings cannot tell "just
//! lost the wall on my right" from "in the open", so one sensor node gets both the corner's
//! turn and the open's straight line, and acts on their mean. With the memory the sensor map
//! sees, for each sensor, its reading while it sees and, while it is blind, the larger of
//! its reading and the decaying memory of what it last saw:
//!
//! `m_i(t) = r_i(t)` if `r_i(t) ≥ θ`, else `max(r_i(t), γ·m_i(t−1))`, `γ = 2^(−1/h)`,
//!
//! with `h` the half-life in ticks and `θ` the reading from which a sensor counts as seeing.
//! What a reading that sees resets ([`Reset`]):
//! - `sensor` ([`Memory::sensor`]): its own memory, so every blind sensor keeps what it last
//!   saw, also while others see;
//! - `robot` ([`Memory::robot`]): every sensor's, so while any sensor sees the percept is
//!   the readings (the sighted states are the paper's to the bit) and only a blind robot
//!   remembers what it last saw, fading;
//! - `peak` ([`Memory::peak`]): θ above every reading: the plain decaying peak
//!   `max(r_i, γ·m_i)` of every sensor.
//!
//! The constants come from the sensor and the corner, not from the study's results:
//! - θ = 50 ([`SEES_FROM`]): the threshold of the diagnosis (a robot with every reading
//!   under it is "blind"); the sensor reads 52 at 43 mm, 7 mm inside its 50 mm range;
//! - h = 16 ticks ([`HALF_LIFE_TICKS`]): the time the by-sight teachers' median blind turn,
//!   6.7 units of wheel difference, takes to turn the robot through a right angle:
//!   `(π/2) / (6.7 · 8 mm/s / 53 mm) = 1.55 s`, 16 ticks of 0.1 s. So half of what the robot
//!   last saw is still there when the corner has been turned, and a sixteenth after four
//!   corners' time, when it is back in the open.
//!
//! What the maps see is then the memory, not the reading: the sensor map (and so eq. 2, its
//! MQE, and eq. 3, the MQE of each period's examples) lives in the space of `m`, which is
//! what the robot acts from. With [`Memory::Off`] `m = r` to the bit: the paper's learner.
//!
//! Measured (protocol in the commit that adds this module, fixed before measuring; table
//! in [`crate::Learner`]'s module docs): no memory serves either kind of teacher, and none
//! is a default. By-sight teachers, eq. 4 after lap 10 (median over 30 subjects, case 1):
//! `sensor` 8.08, `peak` 9.75, `robot` 7.85 against 9.01 without (seed 1; `robot` on seed 2:
//! 8.25 against 6.65), none a significant paired change; band teachers lose with each
//! (`sensor` 2.16 → 7.13, `robot` 2.16 → 3.34, p = 0.005, seed 1). Why, from the examples of
//! one intermediate session of each kind (`coherence teach --expertise intermediate
//! [--teacher by-sight]`, the turn left minus right wheel, leave-one-out 10-nearest-neighbour
//! R² of the turn):
//! - The by-sight teacher's blind commands (32 % of its examples, against 4 % for the band
//!   teacher) are not a function of anything the robot sensed lately: the readings explain
//!   none of their turn (R² −0.04), the `robot` memory 0.21 and the `sensor` memory 0.18,
//!   while the pose on the map — what the teacher steers by — explains 0.49. Binned by how
//!   much the `sensor` memory holds (its largest value: under 50, 50–100, 100–200, over
//!   200), the mean blind turn moves (−4.8 to +9.3 units) but its standard deviation stays
//!   8.6–10.8 in every bin. A memory tells blind states apart only by what the sensors saw before them, and
//!   less than half of what the teacher steers by there is in it.
//! - Its sighted commands are as reactive as the band teacher's (readings R² 0.75, against
//!   0.55), so the sighted states need no memory, and `sensor` and `peak` spoil them: a
//!   sensor that saw a corner keeps it for seconds while others see the wall, and the
//!   sighted percepts lie a mean 0.24 (by-sight) and 0.18 (band) from the readings
//!   (Euclidean, in the maps' [0, 1] units), which is why band teachers lose 5 points of
//!   eq. 4 with `sensor`.
//! - `robot` keeps the sighted states but splits the one blind node into fading ones, each
//!   with a fraction of the examples; band teachers' blind turns do not depend on the memory
//!   (R² −0.13: they turn towards the wall they lost, whatever they saw), so the split only
//!   thins them, and in the solo laps a fading percept lands in a node taught elsewhere.
//!
//! [`Memory::Odometry`] is another kind of memory: not of the readings, which pass unchanged,
//! but of the wheels since a sensor last saw ([`crate::odometry`]), appended to them in the
//! [`crate::Percept`].
//!
//! The memory belongs to a drive, not to the learner: a session keeps one across all its
//! ticks (whoever drives), and every solo run starts with an empty one. So the learner only
//! says which memory it wants ([`crate::Policy::memory`]); the loops that feed it keep the
//! [`Trace`], and tell it every command they apply ([`Trace::moved`]).

use serde::{Deserialize, Serialize};

use crate::error::LearnError;
use crate::learner::Action;
use crate::odometry::{self, DeadReckoning};
use crate::percept::Percept;

/// The half-life of the memory, ticks: a right-angle corner turned at the by-sight teachers'
/// median blind turn (see the module docs).
pub const HALF_LIFE_TICKS: f64 = 16.0;

/// The reading from which a sensor counts as seeing a wall: the diagnosis's blind
/// threshold.
pub const SEES_FROM: f64 = 50.0;

/// Above every reading (0..=1023): a threshold nothing reaches, so every sensor keeps a
/// decaying peak.
const NOTHING_SEES: f64 = 1024.0;

/// What the learner remembers of its readings.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Memory {
    /// None: the learner acts from the current readings (the paper's learner, default).
    #[default]
    Off,
    /// Each sensor's reading while it reads at least `sees_from`, otherwise the larger of
    /// its reading and its memory decayed with half-life `half_life_ticks`.
    Trace {
        /// Ticks for the memory to fall to half.
        half_life_ticks: f64,
        /// The reading from which a sensor sees, 0..=1024.
        sees_from: f64,
        /// Whether one sensor that sees resets its own memory only, or every sensor's.
        reset: Reset,
    },
    /// The readings as they are, and the odometry since a sensor last saw
    /// ([`crate::odometry`]).
    Odometry,
}

/// What a reading that sees resets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reset {
    /// Its own sensor's memory: each blind sensor remembers what it last saw.
    Sensor,
    /// Every sensor's: while any sensor sees, the percept is the readings, and while the
    /// robot is blind it is the last sighted readings, fading.
    Robot,
}

impl Memory {
    /// Every name the command line takes, in the order it lists them.
    pub const NAMES: [&'static str; 5] = ["off", "sensor", "robot", "peak", "odometry"];

    /// Each blind sensor's memory of what it last saw (θ = [`SEES_FROM`]).
    pub fn sensor() -> Self {
        Memory::Trace {
            half_life_ticks: HALF_LIFE_TICKS,
            sees_from: SEES_FROM,
            reset: Reset::Sensor,
        }
    }

    /// The blind robot's memory of what it last saw (θ = [`SEES_FROM`]): the readings
    /// themselves whenever any sensor sees.
    pub fn robot() -> Self {
        Memory::Trace {
            half_life_ticks: HALF_LIFE_TICKS,
            sees_from: SEES_FROM,
            reset: Reset::Robot,
        }
    }

    /// The decaying peak of every sensor (θ above every reading).
    pub fn peak() -> Self {
        Memory::Trace {
            half_life_ticks: HALF_LIFE_TICKS,
            sees_from: NOTHING_SEES,
            reset: Reset::Sensor,
        }
    }

    /// The option called `name` on the command line (one of [`Memory::NAMES`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "off" => Some(Memory::Off),
            "sensor" => Some(Memory::sensor()),
            "robot" => Some(Memory::robot()),
            "peak" => Some(Memory::peak()),
            "odometry" => Some(Memory::Odometry),
            _ => None,
        }
    }

    /// Its name on the command line, or `None` for a trace with other constants (from a
    /// settings file).
    pub fn name(self) -> Option<&'static str> {
        Self::NAMES
            .into_iter()
            .find(|n| Self::from_name(n) == Some(self))
    }

    /// Whether this is the paper's learner (settings files leave it out then, so that they
    /// read as they always did).
    pub fn is_off(&self) -> bool {
        *self == Memory::Off
    }

    /// Numbers the learner perceives per tick: the 8 readings, and the odometry's.
    pub fn dims(&self) -> usize {
        match self {
            Memory::Odometry => 8 + odometry::DIMS,
            _ => 8,
        }
    }

    /// Checks the constants, naming the first that is out of range.
    pub fn validate(&self) -> Result<(), LearnError> {
        let Memory::Trace {
            half_life_ticks,
            sees_from,
            ..
        } = *self
        else {
            return Ok(());
        };
        if !(half_life_ticks.is_finite() && half_life_ticks > 0.0) {
            return Err(LearnError::Memory {
                field: "half_life_ticks",
                value: half_life_ticks,
                expected: "a positive number of ticks",
            });
        }
        if !(0.0..=NOTHING_SEES).contains(&sees_from) {
            return Err(LearnError::Memory {
                field: "sees_from",
                value: sees_from,
                expected: "a reading in 0..=1024",
            });
        }
        Ok(())
    }

    /// What the learner sees at every tick of a drive, in tick order, from an empty memory:
    /// each tick's readings and the command applied in it.
    pub fn percepts<'a>(
        self,
        ticks: impl IntoIterator<Item = (&'a [f64; 8], Action)>,
    ) -> Vec<Percept> {
        let mut trace = Trace::new(self);
        ticks
            .into_iter()
            .map(|(r, applied)| {
                let p = trace.sense(r);
                trace.moved(applied);
                p
            })
            .collect()
    }
}

/// The memory of one drive: what the learner sees, tick after tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Factor the memory keeps per tick (1 with no memory: unused then).
    keep: f64,
    /// Readings from which a sensor sees (−∞ with no memory: all of them).
    sees_from: f64,
    reset: Reset,
    /// The last percept's readings.
    m: [f64; 8],
    /// The wheels since a sensor last saw, with [`Memory::Odometry`].
    odometry: Option<DeadReckoning>,
}

impl Trace {
    /// An empty memory of kind `memory` (nothing seen yet).
    pub fn new(memory: Memory) -> Self {
        let (keep, sees_from, reset) = match memory {
            Memory::Off | Memory::Odometry => (1.0, f64::NEG_INFINITY, Reset::Sensor),
            Memory::Trace {
                half_life_ticks,
                sees_from,
                reset,
            } => ((-1.0 / half_life_ticks).exp2(), sees_from, reset),
        };
        Self {
            keep,
            sees_from,
            reset,
            m: [0.0; 8],
            odometry: (memory == Memory::Odometry).then(DeadReckoning::default),
        }
    }

    /// The next tick's percept from its `readings`. A reading that is not a finite number
    /// passes unchanged (the learner refuses it) and leaves that sensor's memory as it was.
    pub fn sense(&mut self, readings: &[f64; 8]) -> Percept {
        Percept {
            readings: self.remember(readings),
            odometry: self
                .odometry
                .as_mut()
                .map_or([0.0; odometry::DIMS], |d| d.sense(readings)),
        }
    }

    /// Tells the memory the command applied in the tick just sensed (only odometry uses it).
    pub fn moved(&mut self, applied: Action) {
        if let Some(d) = &mut self.odometry {
            d.moved(applied);
        }
    }

    /// The readings through the memory of what the sensors saw.
    fn remember(&mut self, readings: &[f64; 8]) -> [f64; 8] {
        let robot_sees = self.reset == Reset::Robot
            && readings
                .iter()
                .any(|&r| r.is_finite() && r >= self.sees_from);
        std::array::from_fn(|i| {
            let r = readings[i];
            if !r.is_finite() {
                return r;
            }
            self.m[i] = if robot_sees || r >= self.sees_from {
                r
            } else {
                r.max(self.keep * self.m[i])
            };
            self.m[i]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn no_memory_passes_readings_through_to_the_bit() {
        let mut t = Trace::new(Memory::Off);
        for r in [[0.0; 8], [1023.0; 8], [3.5; 8], [0.0; 8]] {
            assert_eq!(t.remember(&r), r);
        }
    }

    #[test]
    fn a_wall_lost_at_once_fades_with_the_half_life() {
        let mut t = Trace::new(Memory::sensor());
        let mut wall = [0.0; 8];
        wall[5] = 330.0; // 22 mm off the wall on the right
        assert_eq!(t.remember(&wall)[5], 330.0);
        let mut m = 0.0;
        for _ in 0..16 {
            m = t.remember(&[0.0; 8])[5];
        }
        assert!(
            (m - 165.0).abs() < 1e-9,
            "half after one half-life, got {m}"
        );
    }

    #[test]
    fn sighted_readings_pass_unchanged_and_reset_the_memory() {
        let mut t = Trace::new(Memory::sensor());
        t.remember(&[900.0; 8]);
        // A reading that sees (≥ 50) is itself, however much more was seen before.
        assert_eq!(t.remember(&[60.0; 8]), [60.0; 8]);
        // So a wall leaving gradually leaves a memory near the threshold.
        assert!(t.remember(&[0.0; 8]).iter().all(|&m| m < 60.0));
    }

    #[test]
    fn the_robot_remembers_only_while_it_is_blind() {
        let mut t = Trace::new(Memory::robot());
        let mut wall = [0.0; 8];
        wall[5] = 330.0;
        t.remember(&wall);
        // Another sensor sees: the percept is the readings, the lost wall forgotten.
        let mut front = [0.0; 8];
        front[2] = 80.0;
        assert_eq!(t.remember(&front), front);
        // Blind: the last sighted readings, fading; the same blind readings with another
        // past read otherwise.
        let m = t.remember(&[0.0; 8]);
        assert!(m[2] > 70.0 && m[5] == 0.0, "{m:?}");
        let mut other = Trace::new(Memory::robot());
        other.remember(&wall);
        assert!(other.remember(&[0.0; 8])[5] > 300.0);
    }

    #[test]
    fn the_peak_keeps_every_sensor() {
        let mut t = Trace::new(Memory::peak());
        t.remember(&[900.0; 8]);
        let m = t.remember(&[60.0; 8]);
        assert!(m.iter().all(|&v| v > 850.0), "{m:?}");
    }

    #[test]
    fn invalid_readings_pass_and_keep_the_memory() {
        let mut t = Trace::new(Memory::sensor());
        t.remember(&[400.0; 8]);
        let mut r = [0.0; 8];
        r[2] = f64::NAN;
        let m = t.remember(&r);
        assert!(m[2].is_nan());
        r[2] = 0.0;
        assert!(t.remember(&r)[2] > 300.0, "the memory of sensor 3 survived");
    }

    #[test]
    fn names_round_trip_and_constants_are_checked() {
        for n in Memory::NAMES {
            assert_eq!(Memory::from_name(n).and_then(Memory::name), Some(n));
        }
        assert_eq!(Memory::from_name("vote"), None);
        let other = Memory::Trace {
            half_life_ticks: 3.0,
            sees_from: 50.0,
            reset: Reset::Robot,
        };
        assert_eq!(other.name(), None);
        assert_eq!(other.validate(), Ok(()));
        for (bad, field) in [
            ((0.0, 50.0), "half_life_ticks"),
            ((f64::INFINITY, 50.0), "half_life_ticks"),
            ((16.0, -1.0), "sees_from"),
            ((16.0, f64::NAN), "sees_from"),
        ] {
            let m = Memory::Trace {
                half_life_ticks: bad.0,
                sees_from: bad.1,
                reset: Reset::Sensor,
            };
            assert!(
                matches!(m.validate(), Err(LearnError::Memory { field: f, .. }) if f == field),
                "{bad:?}"
            );
        }
    }

    /// The readings `memory` passes at each tick of `rs`, the robot standing still.
    fn readings_through(memory: Memory, rs: &[[f64; 8]]) -> Vec<[f64; 8]> {
        let still = rs.iter().map(|r| (r, Action::default()));
        memory.percepts(still).iter().map(|p| p.readings).collect()
    }

    fn readings() -> impl Strategy<Value = Vec<[f64; 8]>> {
        prop::collection::vec(prop::array::uniform8(0.0..=1023.0f64), 1..60)
    }

    proptest! {
        /// The memory never reads below the reading, never above the largest reading seen,
        /// and a sensor that sees reads itself.
        #[test]
        fn the_trace_is_bounded(
            rs in readings(),
            h in 0.5..100.0f64,
            theta in 0.0..=1024.0f64,
            robot in any::<bool>(),
        ) {
            let reset = if robot { Reset::Robot } else { Reset::Sensor };
            let memory = Memory::Trace { half_life_ticks: h, sees_from: theta, reset };
            let mut top = [0.0f64; 8];
            for (r, m) in rs.iter().zip(readings_through(memory, &rs)) {
                for i in 0..8 {
                    top[i] = top[i].max(r[i]);
                    prop_assert!(m[i] >= r[i] && m[i] <= top[i]);
                    if r[i] >= theta {
                        prop_assert_eq!(m[i], r[i]);
                    }
                }
                if robot && r.iter().any(|&v| v >= theta) {
                    prop_assert_eq!(m, *r);
                }
            }
        }

        /// Blind ticks after a wall tell how long ago it was lost: the memory falls
        /// strictly, by the factor γ per tick, so two blind states with different pasts
        /// differ.
        #[test]
        fn blind_memories_decay_by_gamma(seen in 100.0..=1023.0f64, k in 1usize..40) {
            let memory = Memory::sensor();
            let mut rs = vec![[seen; 8]];
            rs.extend(std::iter::repeat_n([0.0; 8], k));
            let ms = readings_through(memory, &rs);
            let gamma = (-1.0 / HALF_LIFE_TICKS).exp2();
            for w in ms.windows(2) {
                prop_assert!(w[1][0] < w[0][0]);
                prop_assert!((w[1][0] - gamma * w[0][0]).abs() < 1e-9);
            }
            let open = readings_through(memory, &vec![[0.0; 8]; k + 1]);
            prop_assert!(ms[k][0] > open[k][0]);
        }
    }
}
