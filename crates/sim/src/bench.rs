//! Throughput of the simulator: robot-steps per second (sense all 8 sensors with noise, then
//! step) on one core and on all cores, for `coherence bench sim`.

use std::time::Instant;

use rand::rngs::SmallRng;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use crate::arena::Arena;
use crate::params::SimParams;
use crate::robot::{Robot, WheelCommand};
use crate::sensors::Readings;

/// Result of one benchmark run.
#[derive(Debug, Clone, Serialize)]
pub struct SimBench {
    /// Arena used.
    pub arena: String,
    /// Robot-steps timed on one core.
    pub single_core_steps: u64,
    /// Robot-steps per second on one core.
    pub single_core_steps_per_s: f64,
    /// Worker threads used for the parallel run.
    pub threads: usize,
    /// Robots stepped in parallel.
    pub parallel_robots: usize,
    /// Robot-steps timed in parallel.
    pub parallel_steps: u64,
    /// Robot-steps per second on all cores.
    pub all_cores_steps_per_s: f64,
    /// all-cores rate ÷ single-core rate, measured in this run.
    pub parallel_speedup: f64,
    /// Fraction of ticks in contact with a wall (shows the collision code was exercised).
    pub collision_fraction: f64,
}

/// A Braitenberg avoider: fast, deterministic, and it visits walls often enough to exercise
/// the collision and sensing code.
fn avoider(r: &Readings) -> WheelCommand {
    let left = r[0] + r[1] + r[2];
    let right = r[3] + r[4] + r[5];
    WheelCommand::new(
        12.0 + (left - right) / 150.0,
        12.0 + (right - left) / 150.0 - r[2] / 100.0,
    )
}

/// Runs `steps` robot-steps of one robot, returning (steps, collisions).
fn run_one(arena: &Arena, params: &SimParams, seed: u64, steps: u64) -> (u64, u64) {
    let mut rng = SmallRng::seed_from_u64(seed);
    let start = arena.starts()[seed as usize % arena.starts().len()];
    let mut robot = Robot::new(start, arena);
    let mut readings = [0.0; 8];
    let mut collisions = 0;
    for _ in 0..steps {
        robot.sense(arena, params, &mut rng, &mut readings);
        if robot.step(arena, params, avoider(&readings)).collided {
            collisions += 1;
        }
    }
    (steps, collisions)
}

/// Times `steps` robot-steps on one core, then `steps × threads` spread over `robots` robots
/// on the rayon pool.
pub fn run(arena: &Arena, params: &SimParams, steps: u64, robots: usize) -> SimBench {
    let t = Instant::now();
    let (single, collisions) = run_one(arena, params, 1, steps);
    let single_s = t.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    let robots = robots.max(threads);
    let per_robot = (steps * threads as u64).div_ceil(robots as u64);
    let t = Instant::now();
    let parallel: u64 = (0..robots as u64)
        .into_par_iter()
        .map(|i| run_one(arena, params, 100 + i, per_robot).0)
        .sum();
    let par_s = t.elapsed().as_secs_f64();
    let single_rate = single as f64 / single_s;
    let par_rate = parallel as f64 / par_s;
    SimBench {
        arena: arena.name().to_string(),
        single_core_steps: single,
        single_core_steps_per_s: single_rate,
        threads,
        parallel_robots: robots,
        parallel_steps: parallel,
        all_cores_steps_per_s: par_rate,
        parallel_speedup: par_rate / single_rate,
        collision_fraction: collisions as f64 / single as f64,
    }
}
