//! Lap counting by winding angle around the arena's centre.
//!
//! Each tick adds the (wrapped) change of the robot's bearing from the centre to a running
//! winding angle. A lap is complete each time the winding reaches another full turn, in
//! whichever direction the robot travels; driving back unwinds, so dithering in place never
//! counts as progress.

use std::f64::consts::TAU;

use crate::geometry::{wrap_angle, Vec2};

/// The winding state of one robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LapCounter {
    center: Vec2,
    last_bearing: f64,
    winding: f64,
    laps: u32,
}

impl LapCounter {
    /// Starts counting from position `start` around `center`.
    pub fn new(center: Vec2, start: Vec2) -> Self {
        Self {
            center,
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
        let done = (self.winding.abs() / TAU).floor() as u32;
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

    #[test]
    fn counts_laps_in_either_direction() {
        let mut ccw = LapCounter::new(Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0));
        assert_eq!(circle(&mut ccw, 2.5, 1.0), 2);
        assert_eq!(ccw.laps(), 2);
        let mut cw = LapCounter::new(Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0));
        assert_eq!(circle(&mut cw, 1.2, -1.0), 1);
    }

    #[test]
    fn going_back_and_forth_is_not_a_lap() {
        let mut c = LapCounter::new(Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0));
        for i in 0..1000 {
            let a = ((i % 40) as f64 - 20.0).abs() / 40.0;
            c.update(Vec2::new(100.0 * a.cos(), 100.0 * a.sin()));
        }
        assert_eq!(c.laps(), 0);
    }
}
