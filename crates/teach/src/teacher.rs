//! Synthetic teachers: people-like drivers of the joystick for wall following and wandering.
//!
//! A teacher sees what a person sees — the overhead view: the robot's pose and the walls —
//! not the IR readings. From it they judge distances (ray casts over the arena, up to 300 mm)
//! and decide, each tick, whether they are unhappy with what the robot does and, if they
//! hold the stick, where to push it.
//!
//! An `expertise` in [0, 1] sets how people fall short of a perfect controller:
//! - **reaction delay**: they act on what they saw `2 + 3·(1 − e)` ticks ago (0.2–0.5 s);
//! - **motor noise**: a low-pass tremor of standard deviation `0.02 + 0.12·(1 − e)` on each
//!   stick axis;
//! - **over-correction**: steering gain `1 + 0.6·(1 − e)` times the right one, which with the
//!   delay makes novices weave;
//! - **tolerance**: they let the robot's lateral error grow to `12 + 18·(1 − e)` mm (wall
//!   following) before they take over, and let go only once it is within 30 % of that (but
//!   no closer than 6 mm, what the eye can judge) and the robot runs parallel to the wall;
//! - **hold time**: once they take over they keep the stick for at least
//!   `5 + 15·(1 − e)` ticks;
//! - **drifting intent**: the distance they aim for wanders slowly by up to
//!   `±(2 + 10·(1 − e))` mm, so they are not perfectly consistent with themselves;
//! - **trust**: "the user and the robot simultaneously adapted to each other" (paper, §IV-C).
//!   Trust in [0, 1] grows by 1/300 for every tick the robot drives itself, falls by 0.1 at
//!   every takeover, and widens the tolerance by up to 50 %: a teacher who has watched the
//!   robot cope lets it correct small errors itself.

use std::collections::VecDeque;

use coherence_sim::{geometry::Vec2, Arena, Pose, Segment, BODY_RADIUS_MM};
use rand::rngs::SmallRng;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::behavior::Behavior;
use crate::joystick::Joystick;

/// Named expertise levels.
pub mod preset {
    /// A first-time user.
    pub const NOVICE: f64 = 0.2;
    /// Someone who has driven a robot before.
    pub const INTERMEDIATE: f64 = 0.5;
    /// A skilled operator.
    pub const EXPERT: f64 = 0.9;
}

/// The human factors derived from an expertise level.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Style {
    /// Expertise in [0, 1].
    pub expertise: f64,
    /// Perception-to-action delay, ticks.
    pub delay_ticks: usize,
    /// Tremor standard deviation per axis.
    pub motor_sd: f64,
    /// Steering gain relative to a well-tuned one.
    pub gain: f64,
    /// Error tolerated before taking over, mm.
    pub tolerance_mm: f64,
    /// Minimum ticks of control once taken.
    pub hold_ticks: u32,
    /// Amplitude of the drifting target distance, mm.
    pub drift_mm: f64,
}

impl Style {
    /// The style of a teacher of `expertise` (clamped to [0, 1]).
    pub fn from_expertise(expertise: f64) -> Self {
        let e = expertise.clamp(0.0, 1.0);
        let lack = 1.0 - e;
        Self {
            expertise: e,
            delay_ticks: 2 + (3.0 * lack).round() as usize,
            motor_sd: 0.02 + 0.12 * lack,
            gain: 1.0 + 0.6 * lack,
            tolerance_mm: 12.0 + 18.0 * lack,
            hold_ticks: 5 + (15.0 * lack).round() as u32,
            drift_mm: 2.0 + 10.0 * lack,
        }
    }
}

/// What a teacher sees in one tick.
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    /// The arena (the walls on screen).
    pub arena: &'a Arena,
    /// The robot's pose.
    pub pose: Pose,
    /// Whether the robot touched a wall in the last tick.
    pub collided: bool,
    /// Distance the robot moved in the last tick, mm.
    pub travelled_mm: f64,
}

/// A teacher: decides each tick whether to hold the stick, and where.
pub trait Teacher {
    /// The stick for this tick; `None` (or a centred stick) leaves the robot to itself.
    fn decide(&mut self, view: &View<'_>, rng: &mut SmallRng) -> Option<Joystick>;
}

/// Clearances a person judges from the overhead view, body edge to wall, mm (capped).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Percept {
    right: f64,
    front: f64,
    front_left: f64,
    front_right: f64,
    collided: bool,
    slow: bool,
    /// Bearing of the nearest boundary point relative to the heading, and its clearance.
    nearest_bearing: f64,
    nearest: f64,
}

const SIGHT_MM: f64 = 300.0;
/// Clearance an expert wall follower keeps between body and wall.
const FOLLOW_TARGET_MM: f64 = 18.0;

fn clearance(walls: &[Segment], pose: Pose, angle: f64) -> f64 {
    let origin = pose.position();
    let dir = Vec2::from_angle(pose.heading + angle);
    walls
        .iter()
        .filter_map(|w| w.ray_hit(origin, dir, SIGHT_MM))
        .fold(SIGHT_MM, f64::min)
        - BODY_RADIUS_MM
}

fn perceive(view: &View<'_>) -> Percept {
    let a = |deg: f64| clearance(view.arena.walls(), view.pose, deg.to_radians());
    // Perpendicular distance to the boundary on the right from three glances: the wall being
    // followed is the boundary, and an obstacle on the right is the wrong wall.
    let b = |deg: f64| clearance(view.arena.boundary_walls(), view.pose, deg.to_radians());
    let right = [(-90.0f64, b(-90.0)), (-60.0, b(-60.0)), (-120.0, b(-120.0))]
        .iter()
        .map(|&(deg, c)| (c + BODY_RADIUS_MM) * deg.to_radians().sin().abs() - BODY_RADIUS_MM)
        .fold(f64::INFINITY, f64::min);
    let pos = view.pose.position();
    // Wall following means following the boundary: that is the wall a lost teacher seeks.
    let closest = view
        .arena
        .boundary_walls()
        .iter()
        .map(|w| w.closest_point(pos))
        .min_by(|a, b| a.minus(pos).length().total_cmp(&b.minus(pos).length()))
        .unwrap_or(pos);
    let to_wall = closest.minus(pos);
    Percept {
        nearest_bearing: coherence_sim::geometry::wrap_angle(
            to_wall.y.atan2(to_wall.x) - view.pose.heading,
        ),
        nearest: to_wall.length() - BODY_RADIUS_MM,
        right,
        front: a(0.0).min(a(15.0)).min(a(-15.0)),
        front_left: a(40.0),
        front_right: a(-40.0),
        collided: view.collided,
        slow: view.travelled_mm < 0.5,
    }
}

/// A synthetic teacher of one behaviour and expertise.
#[derive(Debug, Clone)]
pub struct SyntheticTeacher {
    behavior: Behavior,
    style: Style,
    seen: VecDeque<Percept>,
    in_control: bool,
    hold_left: u32,
    slow_ticks: u32,
    tremor: (f64, f64),
    target_offset: f64,
    wander_turn: f64,
    last_right: Option<f64>,
    trust: f64,
}

impl SyntheticTeacher {
    /// A teacher of `behavior` with `expertise` in [0, 1].
    pub fn new(behavior: Behavior, expertise: f64) -> Self {
        Self {
            behavior,
            style: Style::from_expertise(expertise),
            seen: VecDeque::new(),
            in_control: false,
            hold_left: 0,
            slow_ticks: 0,
            tremor: (0.0, 0.0),
            target_offset: 0.0,
            wander_turn: 0.0,
            last_right: None,
            trust: 0.0,
        }
    }

    /// The teacher's human factors.
    pub fn style(&self) -> Style {
        self.style
    }

    /// Whether the teacher would be unhappy with the situation `p`, and the command they want.
    fn judge(&mut self, p: &Percept, rng: &mut SmallRng) -> (bool, Joystick, bool) {
        match self.behavior {
            Behavior::WallFollowing => self.judge_wall(p, rng),
            Behavior::Wandering => self.judge_wander(p, rng),
        }
    }

    /// Returns (unhappy, desired stick, settled) for wall following.
    fn judge_wall(&mut self, p: &Percept, rng: &mut SmallRng) -> (bool, Joystick, bool) {
        let s = self.style;
        let tolerance = s.tolerance_mm * (1.0 + 0.5 * self.trust);
        self.target_offset = (0.98 * self.target_offset
            + 0.6 * rng.sample::<f64, _>(StandardNormal))
        .clamp(-s.drift_mm, s.drift_mm);
        let target = FOLLOW_TARGET_MM + self.target_offset;
        let err = p.right - target;
        let rate = self.last_right.map_or(0.0, |last| (p.right - last) / 0.1);
        self.last_right = Some(p.right);
        let lost = p.right > 70.0;
        let (forward, turn) = if p.front < 35.0 {
            (0.1, 0.9)
        } else if lost {
            // Head for the nearest wall so that it comes up on the right: aim to put it at
            // −90°, cutting in at up to 60° while still far from it.
            let approach = 60f64.to_radians() * ((p.nearest - target) / 80.0).clamp(0.0, 1.0);
            let want = p.nearest_bearing + std::f64::consts::FRAC_PI_2 - approach;
            let err = coherence_sim::geometry::wrap_angle(-want);
            (
                (0.4 - 0.2 * err.abs().min(1.0)).max(0.1),
                (-1.2 * err).clamp(-0.8, 0.8),
            )
        } else {
            let mut turn = -s.gain * (0.008 * err + 0.005 * rate.clamp(-150.0, 150.0));
            if p.front < 90.0 {
                turn += 0.7 * (1.0 - (p.front - 35.0) / 55.0);
            }
            let turn = turn.clamp(-0.8, 0.8);
            (0.45 * (1.0 - 0.5 * turn.abs()), turn)
        };
        let unhappy =
            err.abs() > tolerance || p.front < 30.0 || p.collided || lost || self.slow_ticks > 3;
        // They let go once the robot is on target and running parallel to the wall.
        let settled = err.abs() < (0.3 * s.tolerance_mm).max(6.0)
            && rate.abs() < 20.0
            && p.front > 60.0
            && !lost
            && !p.collided;
        (unhappy, Joystick::new(forward, turn), settled)
    }

    /// Returns (unhappy, desired stick, settled) for wandering.
    fn judge_wander(&mut self, p: &Percept, rng: &mut SmallRng) -> (bool, Joystick, bool) {
        let s = self.style;
        self.wander_turn = (0.95 * self.wander_turn + 0.05 * rng.sample::<f64, _>(StandardNormal))
            .clamp(-0.3, 0.3);
        let near = p.front.min(p.front_left).min(p.front_right);
        let danger = (45.0 - 0.5 * s.tolerance_mm) * (1.0 - 0.3 * self.trust);
        let (forward, turn) = if near < 70.0 {
            let away = if p.front_left < p.front_right {
                -0.8
            } else {
                0.8
            };
            (
                0.15 + 0.25 * (near / 70.0).clamp(0.0, 1.0),
                away * s.gain.min(1.25),
            )
        } else {
            (0.45, self.wander_turn)
        };
        let unhappy = near < danger || p.collided || self.slow_ticks > 3;
        let settled = near > 90.0 && !p.collided;
        (unhappy, Joystick::new(forward, turn), settled)
    }
}

impl Teacher for SyntheticTeacher {
    fn decide(&mut self, view: &View<'_>, rng: &mut SmallRng) -> Option<Joystick> {
        let now = perceive(view);
        self.seen.push_back(now);
        while self.seen.len() > self.style.delay_ticks + 1 {
            self.seen.pop_front();
        }
        // They react to what they saw a moment ago.
        let p = self.seen[0];
        self.slow_ticks = if p.slow { self.slow_ticks + 1 } else { 0 };
        let (unhappy, desired, settled) = self.judge(&p, rng);
        if self.in_control {
            self.hold_left = self.hold_left.saturating_sub(1);
            if self.hold_left == 0 && settled {
                self.in_control = false;
            }
        } else if unhappy {
            self.in_control = true;
            self.hold_left = self.style.hold_ticks;
            self.trust = (self.trust - 0.1).max(0.0);
        }
        if !self.in_control {
            self.trust = (self.trust + 1.0 / 300.0).min(1.0);
            return None;
        }
        let sd = self.style.motor_sd;
        self.tremor = (
            0.7 * self.tremor.0 + 0.3 * sd * 1.8 * rng.sample::<f64, _>(StandardNormal),
            0.7 * self.tremor.1 + 0.3 * sd * 1.8 * rng.sample::<f64, _>(StandardNormal),
        );
        let mut stick = Joystick::new(
            desired.forward + self.tremor.0,
            desired.turn + self.tremor.1,
        );
        if !stick.engaged() {
            // A hand on the stick is never perfectly centred while driving.
            stick.forward = crate::joystick::DEAD_ZONE;
        }
        Some(stick)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn style_scales_with_expertise() {
        let novice = Style::from_expertise(preset::NOVICE);
        let expert = Style::from_expertise(preset::EXPERT);
        assert!(novice.delay_ticks > expert.delay_ticks);
        assert!(novice.motor_sd > expert.motor_sd);
        assert!(novice.tolerance_mm > expert.tolerance_mm);
        assert!(novice.hold_ticks > expert.hold_ticks);
        assert_eq!(Style::from_expertise(7.0), Style::from_expertise(1.0));
    }

    #[test]
    fn perceives_the_wall_on_the_right() {
        let arena = Arena::builtin("paper").unwrap_or_else(|| unreachable!());
        let view = View {
            arena: &arena,
            pose: Pose::new(500.0, 55.0, 0.0),
            collided: false,
            travelled_mm: 5.0,
        };
        let p = perceive(&view);
        assert!((p.right - 27.5).abs() < 1.0, "{p:?}");
        assert!(p.front > 150.0, "{p:?}"); // the −15° glance meets the floor wall at ~185 mm
    }
}
