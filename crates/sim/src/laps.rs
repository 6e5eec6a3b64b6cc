//! Lap counting by winding angle around the arena's centre.
//!
//! Each tick adds the (wrapped) change of the robot's bearing from the centre to a running
//! winding angle. A lap is complete each time the winding reaches another full turn in the
//! arena's [`Direction`]; driving back unwinds, so dithering in place never counts as
//! progress, and a robot that turns round and circles the other way only digs itself a hole
//! it must drive out of before its next lap counts.

use std::f64::consts::TAU;

use serde::Deserialize;

use crate::geometry::{wrap_angle, Vec2};

/// The way laps are driven around an arena's centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Counter-clockwise (seen from above, y up): the outer wall on the robot's right, as
    /// wall following is taught. The default.
    #[default]
    CounterClockwise,
    /// Clockwise.
    Clockwise,
}

impl Direction {
    /// +1 for counter-clockwise, −1 for clockwise: the sign of a winding angle in this
    /// direction.
    pub fn sign(self) -> f64 {
        match self {
            Direction::CounterClockwise => 1.0,
            Direction::Clockwise => -1.0,
        }
    }

    /// The name used in arena files.
    pub fn name(self) -> &'static str {
        match self {
            Direction::CounterClockwise => "counter-clockwise",
            Direction::Clockwise => "clockwise",
        }
    }
}

/// The winding state of one robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LapCounter {
    center: Vec2,
    direction: Direction,
    last_bearing: f64,
    winding: f64,
    laps: u32,
}

impl LapCounter {
    /// Starts counting laps in `direction` from position `start` around `center`.
    pub fn new(center: Vec2, start: Vec2, direction: Direction) -> Self {
        Self {
            center,
            direction,
            last_bearing: bearing(center, start),
            winding: 0.0,
            laps: 0,
        }
    }

    /// Records the robot at `pos`; returns true when this completes a new lap.
    pub fn update(&mut self, pos: Vec2) -> bool {
        let b = bearing(self.center, pos);
        self.winding += wrap_angle(b - self.last_bearing);
        self.last_bearing = b;
        // Negative (driven the wrong way) saturates to 0 laps.
        let done = (self.forward() / TAU).floor() as u32;
        if done > self.laps {
            self.laps = done;
            true
        } else {
            false
        }
    }

    /// Completed laps.
    pub fn laps(&self) -> u32 {
        self.laps
    }

    /// How much of the lap after the completed ones has been driven in the arena's
    /// direction, in [0, 1] (0 after driving the wrong way).
    pub fn progress(&self) -> f64 {
        (self.forward() / TAU - f64::from(self.laps)).clamp(0.0, 1.0)
    }

    /// Winding in the counted direction, radians.
    fn forward(&self) -> f64 {
        self.winding * self.direction.sign()
    }

    /// Signed winding angle so far (radians, counter-clockwise positive).
    pub fn winding(&self) -> f64 {
        self.winding
    }
}

fn bearing(center: Vec2, p: Vec2) -> f64 {
    (p.y - center.y).atan2(p.x - center.x)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle(counter: &mut LapCounter, turns: f64, dir: f64) -> u32 {
        let mut completed = 0;
        let steps = (turns * 100.0) as usize;
        for i in 1..=steps {
            let a = dir * i as f64 / 100.0 * TAU;
            if counter.update(Vec2::new(100.0 * a.cos(), 100.0 * a.sin())) {
                completed += 1;
            }
        }
        completed
    }

    fn counter(direction: Direction) -> LapCounter {
        LapCounter::new(Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0), direction)
    }

    #[test]
    fn counts_laps_in_the_arenas_direction() {
        let mut ccw = counter(Direction::CounterClockwise);
        assert_eq!(circle(&mut ccw, 2.5, 1.0), 2);
        assert_eq!(ccw.laps(), 2);
        assert!((ccw.progress() - 0.5).abs() < 1e-9, "{}", ccw.progress());
        let mut cw = counter(Direction::Clockwise);
        assert_eq!(circle(&mut cw, 1.2, -1.0), 1);
    }

    #[test]
    fn laps_driven_against_the_direction_do_not_count() {
        // Regression: the counter took the winding's absolute value, so a robot that turned
        // back and circled the wrong way scored laps.
        let mut c = counter(Direction::CounterClockwise);
        assert_eq!(circle(&mut c, 2.5, -1.0), 0);
        assert_eq!(c.laps(), 0);
        assert_eq!(c.progress(), 0.0);
        let mut c = counter(Direction::Clockwise);
        assert_eq!(circle(&mut c, 1.5, 1.0), 0);
    }

    #[test]
    fn turning_back_across_the_line_scores_no_lap() {
        // Most of a lap forwards, then back over the start line and on the wrong way: the
        // line is crossed again, but the winding in the arena's direction never reaches a
        // full turn.
        let mut c = counter(Direction::CounterClockwise);
        let mut laps = 0;
        let at = |turns: f64| {
            let a = turns * TAU;
            Vec2::new(100.0 * a.cos(), 100.0 * a.sin())
        };
        for i in 1..=90 {
            laps += u32::from(c.update(at(i as f64 / 100.0)));
        }
        for i in (-150..90).rev() {
            laps += u32::from(c.update(at(i as f64 / 100.0)));
        }
        assert_eq!(laps, 0);
        assert_eq!(c.progress(), 0.0);
        // Driving forwards again must first undo the wrong-way turn and a half.
        for i in -150..=-1 {
            laps += u32::from(c.update(at(i as f64 / 100.0)));
        }
        assert_eq!(laps, 0);
        for i in 0..=101 {
            laps += u32::from(c.update(at(i as f64 / 100.0)));
        }
        assert_eq!(laps, 1);
    }

    #[test]
    fn going_back_and_forth_is_not_a_lap() {
        let mut c = counter(Direction::CounterClockwise);
        for i in 0..1000 {
            let a = ((i % 40) as f64 - 20.0).abs() / 40.0;
            c.update(Vec2::new(100.0 * a.cos(), 100.0 * a.sin()));
        }
        assert_eq!(c.laps(), 0);
    }
}
