//! The Khepera body: pose, differential-drive kinematics, collisions and sensing.
//!
//! Kinematics: wheel commands in Khepera units (1 unit = 8 mm/s, clamped to ±20) drive a
//! differential-drive body of wheel base 53 mm; each control tick is integrated in
//! [`crate::SimParams::substeps`] midpoint sub-steps. Collisions: after each sub-step the body circle
//! is pushed out of any wall it overlaps along the wall's normal, which makes it slide along
//! walls; if a corner leaves it overlapping after a few pushes, the sub-step is undone and the
//! robot stops there. A sub-step moves at most a few mm, far less than the body radius, so the
//! body can never tunnel through a wall.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::arena::Arena;
use crate::fan::Fan;
use crate::geometry::{wrap_angle, Vec2};
use crate::near::NearWalls;
use crate::params::SimConfig;
use crate::sensors::{self, Readings, SensorGeometry};

/// Khepera body radius (diameter 55 mm).
pub const BODY_RADIUS_MM: f64 = 27.5;

/// Position (mm) and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x in mm.
    pub x: f64,
    /// y in mm.
    pub y: f64,
    /// Heading in radians, wrapped to (−π, π].
    pub heading: f64,
}

impl Pose {
    /// A pose; the heading is wrapped.
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Self {
            x,
            y,
            heading: wrap_angle(heading),
        }
    }
    /// The position as a point.
    pub fn position(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }
}

/// Left and right wheel speeds in Khepera units (clamped to ±[`crate::SimParams::max_speed_units`]).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct WheelCommand {
    /// Left wheel, units.
    pub left: f64,
    /// Right wheel, units.
    pub right: f64,
}

impl WheelCommand {
    /// A command from its two wheel speeds.
    pub const fn new(left: f64, right: f64) -> Self {
        Self { left, right }
    }
}

/// What happened during one control tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TickReport {
    /// Whether the body touched a wall during the tick.
    pub collided: bool,
    /// Distance travelled in mm.
    pub travelled_mm: f64,
}

/// One simulated robot. Holds only its pose and scratch lists reused every tick, so stepping
/// and sensing allocate nothing; robots are independent and can step in parallel.
#[derive(Debug, Clone)]
pub struct Robot {
    pose: Pose,
    /// Walls near the robot: sensing and the next tick share one gathering.
    near: NearWalls,
    /// The sensors' rays placed at the pose, refilled at every reading.
    fan: Box<Fan>,
    geometry: Option<SensorGeometry>,
}

/// Pushes per sub-step before a stuck body is stopped instead.
const MAX_PUSHES: usize = 4;
/// Small extra clearance after a push, so round-off cannot leave the body touching.
const PUSH_SLACK_MM: f64 = 1e-7;

impl Robot {
    /// A robot at `pose` in `arena`.
    pub fn new(pose: Pose, arena: &Arena) -> Self {
        Self {
            pose,
            near: NearWalls::new(arena),
            fan: Box::default(),
            geometry: None,
        }
    }

    /// The current pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Advances one control tick under `cmd`.
    pub fn step(&mut self, arena: &Arena, params: &SimConfig, cmd: WheelCommand) -> TickReport {
        let max = params.max_speed_units;
        let left = cmd.left.clamp(-max, max) * params.speed_unit_mm_s;
        let right = cmd.right.clamp(-max, max) * params.speed_unit_mm_s;
        let v = 0.5 * (left + right);
        let omega = (right - left) / params.wheel_base_mm;
        let substeps = params.substeps;
        let h = params.dt_s / substeps as f64;
        let reach = BODY_RADIUS_MM + (left.abs().max(right.abs())) * params.dt_s + 1.0;
        // Scan once for both sensing and stepping when the caller senses first, as it usually does.
        let reach = reach.max(BODY_RADIUS_MM + params.sensor.range_mm);
        let near = self.near.gather(arena, self.pose, reach);
        let walls = arena.wall_consts();
        let mut report = TickReport::default();
        let mut pos = self.pose.position();
        // Rotate the mid-step direction by a fixed increment instead of a sine and cosine per
        // sub-step.
        let mut dir = Vec2::from_angle(self.pose.heading + 0.5 * omega * h);
        let (turn_sin, turn_cos) = (omega * h).sin_cos();
        for _ in 0..substeps {
            let start = pos;
            let mut next = pos.plus(dir.scale(v * h));
            let mut clear = false;
            for _ in 0..MAX_PUSHES {
                let mut pushed = false;
                for &k in near {
                    let w = &walls[k as usize];
                    if w.surely_farther(next, BODY_RADIUS_MM) {
                        continue;
                    }
                    let c = w.closest_point(next);
                    let away = next.minus(c);
                    let d = away.length();
                    if d < BODY_RADIUS_MM {
                        report.collided = true;
                        pushed = true;
                        if d > 0.0 {
                            next = c.plus(away.scale((BODY_RADIUS_MM + PUSH_SLACK_MM) / d));
                        }
                    }
                }
                if !pushed {
                    clear = true;
                    break;
                }
            }
            if !clear {
                next = start;
            }
            report.travelled_mm += next.minus(start).length();
            pos = next;
            dir = Vec2::new(
                dir.x * turn_cos - dir.y * turn_sin,
                dir.x * turn_sin + dir.y * turn_cos,
            );
        }
        self.pose = Pose::new(pos.x, pos.y, self.pose.heading + omega * params.dt_s);
        report
    }

    /// Reads the eight IR sensors into `out`.
    pub fn sense<R: Rng + ?Sized>(
        &mut self,
        arena: &Arena,
        params: &SimConfig,
        rng: &mut R,
        out: &mut Readings,
    ) {
        self.near
            .gather(arena, self.pose, BODY_RADIUS_MM + params.sensor.range_mm);
        if !self
            .geometry
            .as_ref()
            .is_some_and(|g| g.matches(&params.sensor, BODY_RADIUS_MM))
        {
            self.geometry = Some(SensorGeometry::new(&params.sensor, BODY_RADIUS_MM));
        }
        let Some(geom) = self.geometry.as_ref() else {
            return;
        };
        sensors::read(
            &params.sensor,
            geom,
            arena.wall_consts(),
            self.near.list(),
            self.pose.position(),
            self.pose.heading,
            rng,
            &mut self.fan,
            out,
        );
    }

    /// Distance from the body's edge to the nearest wall, in mm.
    ///
    /// Right after [`Robot::sense`] the walls it gathered answer this without a scan of the
    /// arena (the same value, bit for bit).
    pub fn wall_clearance(&self, arena: &Arena) -> f64 {
        let nearest = self
            .near
            .nearest_distance(arena, self.pose)
            .unwrap_or_else(|| arena.nearest_wall_distance(self.pose.position()));
        nearest - BODY_RADIUS_MM
    }
}
