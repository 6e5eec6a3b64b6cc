//! A simulated Khepera robot in a walled arena: what the teacher drives and the learner senses.
//!
//! This crate owns the world and nothing that learns from it:
//! - [`Arena`]: closed rings of wall [`Segment`]s loaded from TOML (format in [`arena`]) or
//!   built in (`paper`, `square`, `maze`), checked once with errors that name the line and wall.
//! - [`Robot`]: a 55 mm Khepera body with differential drive in Khepera units
//!   ([`WheelCommand`]), collisions that slide or stop but never pass through a wall, and eight
//!   IR sensors ([`sensors`]) numbered as in the paper's Fig. 3.
//! - [`LapCounter`]: laps by winding angle around the arena's centre, counted only in the
//!   arena's [`Direction`].
//! - [`SimParams`]: every tunable, with units; [`khepera`]: the robot's fixed numbers (tick,
//!   reading range, speed limit) that every crate uses.
//!
//! Determinism: a robot's motion depends only on its pose, the arena, the parameters and the
//! commands; sensor noise draws from the generator passed in, so the same seed gives the same
//! readings bit for bit. Stepping and sensing allocate nothing once a robot exists.
//!
//! ```
//! use coherence_sim::{Arena, Robot, SimConfig, WheelCommand};
//! use rand::{rngs::SmallRng, SeedableRng};
//!
//! let arena = Arena::builtin("paper").expect("built-in");
//! let params = SimConfig::default();
//! let mut robot = Robot::new(arena.starts()[0], &arena);
//! let mut rng = SmallRng::seed_from_u64(7);
//! let mut readings = [0.0; 8];
//! robot.sense(&arena, &params, &mut rng, &mut readings);
//! // The paper arena's first start has the wall on the robot's right: sensor 6 sees it.
//! assert!(readings[5] > 100.0 && readings[0] < 50.0);
//! robot.step(&arena, &params, WheelCommand::new(10.0, 10.0));
//! assert!(robot.pose().x > arena.starts()[0].x);
//! ```
#![deny(missing_docs)]

pub mod arena;
pub mod bench;
mod error;
mod fan;
pub mod geometry;
pub mod khepera;
mod laps;
mod near;
mod params;
mod robot;
pub mod sensors;
mod wall;

pub use arena::{builtin_names, Arena};
pub use error::ArenaError;
pub use geometry::{Segment, Vec2};
pub use laps::{Direction, LapCounter};
pub use params::{SensorParams, SimConfig, SimParamError, SimParams, MAX_RAYS, MAX_SUBSTEPS};
pub use robot::{Pose, Robot, TickReport, WheelCommand, BODY_RADIUS_MM};
pub use sensors::{Readings, MOUNTS, SENSOR_COUNT};
