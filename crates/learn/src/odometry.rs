//! Odometry since the wall was lost: what a Khepera's wheel encoders tell it, as an option of
//! the learner's memory ([`crate::Memory::Odometry`]).
//!
//! Why (issue 19, item 2): a by-sight teacher steers by where the robot is on the map, also
//! where every reading is under 50 (32 % of its examples, against 4 % for band teachers).
//! Neither the readings nor a decaying memory of them tell those blind states apart
//! ([`crate::memory`]'s docs: R² of the blind turn 0.21 at best, from the pose 0.49). Where
//! the robot is since it lost the wall is what dead reckoning measures: how far it went and
//! how far it turned since a sensor last saw, from the wheel speeds it applied.
//!
//! The percept ([`DIMS`] numbers, appended to the sensor map's input; protocol and scaling
//! fixed before measuring in `odometry.md` next to this file):
//! - while any sensor sees (a reading ≥ [`crate::memory::SEES_FROM`]) all are 0, and the
//!   reckoning starts again from that tick;
//! - once every reading is under it, from the commands applied since the last tick a sensor
//!   saw, with the Khepera's nominal calibration (the [`khepera`] constants: what its own
//!   encoders are calibrated to, whatever the simulator's settings):
//!   1. the distance travelled forward over [`TRACK_MM`] (the paper arena's track, outer
//!      wall to the central obstacle: past it a blind robot has crossed the track), clamped
//!      to [−1, 1];
//!   2. the heading turned (left positive) over [`RIGHT_ANGLE_RAD`], clamped to [−2, 2]
//!      (a U-turn);
//!   3. the side the wall was last seen on: `Σ rᵢ sin βᵢ / Σ rᵢ` over the last sighted
//!      tick's readings, `βᵢ` the sensor's place on the body (right −, left +; 0 before
//!      anything was seen).
//!
//! Measured (protocol in `odometry.md`, committed before any run): `coherence study
//! --behavior wall-following [--teacher by-sight] --subjects 30 --seed S --heldout [--memory
//! odometry] [--association recent-medoid]`, case 1; eq. 4 of the learner after lap 10,
//! median \[IQR\] over 30 subjects, with the paired median change per subject and its
//! sign-test p (`coherence compare`, the report's own test) against the default learner and
//! against `--association recent-medoid`; stick: the teacher's share of lap 10's ticks
//! (median); held-out: next-lap error over laps 1–9 (median). Seed 1 was the tuning seed;
//! nothing was tuned.
//!
//! | seed | learner | by-sight eq. 4 | vs default | vs medoid | stick | held-out |
//! |---|---|---|---|---|---|---|
//! | 1 | default | 9.01 [3.96, 10.31] | — | — | 38 % | 3.61 |
//! | 1 | `--memory odometry` | 7.94 [4.04, 10.48] | −0.17, p = 0.86 | +1.20, p = 0.59 | 36 % | 3.57 |
//! | 1 | `--association recent-medoid` | 5.23 [2.84, 8.73] | −0.63, p = 0.043 | — | 35 % | 3.73 |
//! | 1 | both | 3.70 [2.60, 5.58] | −3.42, p = 0.043 | −0.94, p = 0.016 | 39 % | 3.56 |
//! | 2 | default | 6.65 [4.10, 9.32] | — | — | 29 % | 3.34 |
//! | 2 | `--memory odometry` | 7.80 [3.18, 9.93] | +0.22, p = 0.59 | +0.69, p = 0.043 | 32 % | 3.40 |
//! | 2 | `--association recent-medoid` | 4.20 [2.95, 6.30] | −0.79, p = 0.20 | — | 32 % | 3.75 |
//! | 2 | both | 3.96 [2.68, 7.67] | −1.41, p = 0.043 | −0.33, p = 0.59 | 33 % | 3.59 |
//! | 3 | default | 8.76 [2.84, 10.37] | — | — | 34 % | 3.47 |
//! | 3 | `--memory odometry` | 4.94 [2.88, 9.63] | −0.20, p = 0.20 | −0.17, p = 0.86 | 34 % | 3.48 |
//! | 3 | `--association recent-medoid` | 4.79 [2.78, 8.97] | −0.07, p = 0.86 | — | 35 % | 3.28 |
//! | 3 | both | 3.57 [2.68, 8.15] | −1.93, p = 0.20 | −0.12, p = 0.86 | 33 % | 3.69 |
//!
//! Band teachers (`--teacher band`, the default), eq. 4 after lap 10, stick, held-out:
//!
//! | seed | default | `--memory odometry` | both |
//! |---|---|---|---|
//! | 1 | 2.16 [1.96, 2.65], 40 %, 3.91 | 2.20 [2.01, 2.74] (+0.03, p = 0.36), 42 %, 4.08 (+0.11, p = 0.016) | — |
//! | 2 | 2.17 [2.07, 2.27], 40 %, 3.79 | 2.17 [2.02, 2.68] (−0.01, p = 0.59), 39 %, 3.76 | 2.23 [1.95, 2.72] (+0.02, p = 0.86), 44 %, 4.02 (+0.22, p = 0.099) |
//! | 3 | 2.14 [2.00, 2.48], 39 %, 3.85 | 2.21 [2.04, 2.76] (−0.05, p = 0.86), 39 %, 3.69 | 2.24 [1.96, 2.82] (−0.04, p = 0.59), 48 %, 3.95 (+0.20, p = 0.20) |
//!
//! **The bar is not met**, so no default changes and the browser test keeps the paper's
//! learner: by-sight eq. 4 with the option is 7.80 and 4.94 on seeds 2 and 3 (bar ≤ 2.6),
//! no significant change against the default on any seed. Band teachers keep their eq. 4
//! with it (2.17 and 2.21 on seeds 2 and 3, bar ≤ 2.3; with the medoid too 2.23 and 2.24). The teacher's stick share (29–42 %)
//! is under the bar's 50 % in every arm. Odometry with the medoid association is the best
//! by-sight learner measured (3.70 / 3.96 / 3.57; against the default −3.42 and −1.41 with
//! p = 0.043 on seeds 1 and 2, −1.93 with p = 0.20 on seed 3; against the medoid alone better
//! on every seed, significantly only on seed 1), still far from 2.6.
//!
//! The one variant the protocol allowed on seed 1, the percept without the side (distance and
//! heading only; built for the measurement, not kept), read a lower median there (5.55
//! [2.75, 10.44] against 7.94, paired −0.18, p = 0.86; against the default −0.00, p = 1.0;
//! held-out 3.95 against 3.57), so by the protocol it was run on seeds 2 and 3 as well:
//! 4.50 [2.77, 8.96] and 4.56 [2.72, 9.67] (against the default −1.23, p = 0.20, and −0.17,
//! p = 0.59; against the medoid −0.10, p = 0.86, and +0.12, p = 0.59; stick 30 % and 34 %;
//! band teachers 2.22 and 2.19, paired +0.04, p = 0.20, and −0.01, p = 1.0). It misses the bar as well, and differs from the option with
//! the side by no paired test on any seed (−0.18, −0.81, −0.13; p ≥ 0.36), so the option
//! keeps the side it was specified with.
//!
//! Why, measured:
//! - The percept holds what the teacher steers by. On the examples of one intermediate
//!   by-sight session with the default learner (`coherence teach --teacher by-sight
//!   --expertise intermediate`: 310 of its 960 examples blind), the leave-one-out
//!   10-nearest-neighbour R² of the blind turn (left minus right wheel) is −0.04 from the
//!   readings, 0.38 from the odometry percept (0.31 from distance and heading alone) and 0.44
//!   from the pose on the map. So dead reckoning recovers most of what the map tells the
//!   teacher, which no memory of readings did (0.21 at best).
//! - It does not change which robots fail. At lap 10 the same number of by-sight sessions
//!   finish all five evaluation laps with it as without (8 of 30 on seed 1) and as many finish
//!   none (11); with the medoid as well 18 finish all and 3 none (the medoid alone: 14 and 6).
//!   The odometry splits the blind states, but the recent mean still acts on the mean of the
//!   contradictory commands a blind node gathers; the medoid picks a command that was given.
//! - Where it fails: seed 1's subject 0 (expertise 0.79, eq. 4 10.77, a third of a lap in
//!   120 s; `study --subjects 1 --seed 1 --teacher by-sight --memory odometry`, `paths.csv`)
//!   goes round the first two corners, then loops for the rest of the run between the
//!   obstacle's north-east corner and the notch, never passing the notch's outside corner,
//!   where the by-sight teacher cuts across blind.
//! - In a session taught with the option (`coherence teach --teacher by-sight --expertise
//!   intermediate --memory odometry`) lap 5 ran into the 180 s limit with 1 567 examples: the
//!   robot stuck and the teacher at the stick; over that session the odometry's R² of the
//!   blind turn is 0.25 (pose 0.19).

use std::f64::consts::FRAC_PI_2;

use coherence_sim::{khepera, MOUNTS};

use crate::learner::Action;
use crate::memory::SEES_FROM;

/// Numbers in the odometry percept: distance, heading, side.
pub const DIMS: usize = 3;

/// The distance that reads 1, mm: the paper arena's track, outer wall to central obstacle.
pub const TRACK_MM: f64 = 200.0;

/// The heading turned that reads 1, rad: a right angle, each of the arena's turns.
pub const RIGHT_ANGLE_RAD: f64 = FRAC_PI_2;

/// The dead reckoning of one drive since a sensor last saw.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DeadReckoning {
    distance_mm: f64,
    heading_rad: f64,
    side: f64,
}

impl DeadReckoning {
    /// The odometry percept of a tick with `readings`: zeros if any sensor sees (and the
    /// reckoning starts again), else what the wheels did since one last saw. Readings that
    /// are not finite numbers count as not seeing (the learner refuses them anyway).
    pub fn sense(&mut self, readings: &[f64; 8]) -> [f64; DIMS] {
        let seen = |r: f64| r.is_finite() && r >= SEES_FROM;
        if readings.iter().any(|&r| seen(r)) {
            *self = Self {
                side: side_of(readings),
                ..Self::default()
            };
            return [0.0; DIMS];
        }
        [
            (self.distance_mm / TRACK_MM).clamp(-1.0, 1.0),
            (self.heading_rad / RIGHT_ANGLE_RAD).clamp(-2.0, 2.0),
            self.side,
        ]
    }

    /// Integrates one tick of the wheel command `applied` (a command that is not a finite
    /// number moves nothing).
    pub fn moved(&mut self, applied: Action) {
        let (l, r) = (applied.left, applied.right);
        if !(l.is_finite() && r.is_finite()) {
            return;
        }
        let mm = khepera::SPEED_UNIT_MM_S * khepera::TICK_S;
        self.distance_mm += (l + r) / 2.0 * mm;
        self.heading_rad += (r - l) * mm / khepera::WHEEL_BASE_MM;
    }
}

/// Where the wall is in `readings`: the readings' mean of the sine of each sensor's place.
fn side_of(readings: &[f64; 8]) -> f64 {
    let (sum, weight) = readings
        .iter()
        .zip(MOUNTS)
        .filter(|(r, _)| r.is_finite() && **r > 0.0)
        .fold((0.0, 0.0), |(s, w), (&r, m)| {
            (s + r * m.position_deg.to_radians().sin(), w + r)
        });
    if weight > 0.0 {
        sum / weight
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn right_wall() -> [f64; 8] {
        [0.0, 0.0, 0.0, 0.0, 120.0, 330.0, 200.0, 0.0]
    }

    #[test]
    fn sighted_ticks_read_zero_and_start_the_reckoning_again() {
        let mut d = DeadReckoning::default();
        for _ in 0..20 {
            d.moved(Action {
                left: 10.0,
                right: 10.0,
            });
        }
        assert_eq!(d.sense(&right_wall()), [0.0; DIMS]);
        let blind = d.sense(&[0.0; 8]);
        assert_eq!(blind[..2], [0.0, 0.0], "nothing moved since the wall");
        // On the right: sensors at −45°, −90° and −160° weighted by their readings.
        let s = |deg: f64| deg.to_radians().sin();
        let right = (120.0 * s(-45.0) + 330.0 * s(-90.0) + 200.0 * s(-160.0)) / 650.0;
        assert!(
            (blind[2] - right).abs() < 1e-12 && right < -0.7,
            "{blind:?}"
        );
    }

    #[test]
    fn a_right_angle_to_the_right_reads_minus_one() {
        // (π/2) / (ω per tick): right wheel 5 units slower, at 10 units forward.
        let mut d = DeadReckoning::default();
        d.sense(&right_wall());
        let turn = Action {
            left: 12.5,
            right: 7.5,
        };
        let per_tick = 5.0 * 0.8 / 53.0;
        let ticks = (FRAC_PI_2 / per_tick).round() as usize;
        for _ in 0..ticks {
            d.moved(turn);
        }
        let p = d.sense(&[0.0; 8]);
        assert!((p[1] + 1.0).abs() < 0.02, "{p:?}");
        // Forward 10 units for that many ticks: 8 mm a tick.
        assert!((p[0] - (ticks as f64 * 8.0 / TRACK_MM).min(1.0)).abs() < 1e-9);
    }

    #[test]
    fn the_side_is_where_the_wall_was() {
        let mut left = [0.0; 8];
        left[0] = 400.0;
        assert!((side_of(&left) - 1.0).abs() < 1e-12);
        assert_eq!(side_of(&[0.0; 8]), 0.0);
        let mut both = left;
        both[5] = 400.0;
        assert!(side_of(&both).abs() < 1e-12);
    }

    proptest! {
        /// Every number stays on its scale whatever the drive, and a tick that sees reads
        /// zeros.
        #[test]
        fn the_percept_is_bounded(
            ticks in prop::collection::vec(
                (prop::array::uniform8(0.0..=1023.0f64), -20.0..=20.0f64, -20.0..=20.0f64),
                1..200,
            ),
        ) {
            let mut d = DeadReckoning::default();
            for (r, left, right) in ticks {
                let p = d.sense(&r);
                prop_assert!(p[0].abs() <= 1.0 && p[1].abs() <= 2.0 && p[2].abs() <= 1.0);
                if r.iter().any(|&v| v >= SEES_FROM) {
                    prop_assert_eq!(p, [0.0; DIMS]);
                }
                d.moved(Action { left, right });
            }
        }
    }
}
