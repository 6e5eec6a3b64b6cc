//! Throughput of the simulator: robot-steps per second (sense all 8 sensors with noise, then
//! step) on one core and on all cores, for `coherence bench sim`, and what it prints: each
//! rate as the best and the median repeat, as JSON ([`SimBench::summary`]) or as a Markdown
//! table ([`SimBench::markdown`], to which the CLI adds the command, date and machine).

use std::time::Instant;

use rand::rngs::SmallRng;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::Serialize;

use crate::arena::Arena;
use crate::params::SimConfig;
use crate::robot::{Robot, WheelCommand};
use crate::sensors::Readings;

/// Result of one benchmark run: each rate once per timed repeat, after one warm-up.
#[derive(Debug, Clone, Serialize)]
pub struct SimBench {
    /// Arena used.
    pub arena: String,
    /// Robot-steps timed on one core per repeat.
    pub single_core_steps: u64,
    /// Robot-steps per second on one core, one per repeat.
    pub single_core_steps_per_s: Vec<f64>,
    /// Worker threads used for the parallel run.
    pub threads: usize,
    /// Robots stepped in parallel.
    pub parallel_robots: usize,
    /// Robot-steps timed in parallel per repeat.
    pub parallel_steps: u64,
    /// Robot-steps per second on all cores, one per repeat.
    pub all_cores_steps_per_s: Vec<f64>,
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
fn run_one(arena: &Arena, params: &SimConfig, seed: u64, steps: u64) -> (u64, u64) {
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

/// Rates of `body` (which returns the robot-steps it ran) over one untimed run and then
/// `repeats` timed ones.
fn rates(repeats: usize, mut body: impl FnMut() -> u64) -> Vec<f64> {
    body();
    (0..repeats.max(1))
        .map(|_| {
            let t = Instant::now();
            let steps = body();
            steps as f64 / t.elapsed().as_secs_f64()
        })
        .collect()
}

/// Times `steps` robot-steps on one core, then `steps × threads` spread over `robots` robots
/// on the rayon pool; each after a warm-up, `repeats` times.
pub fn run(
    arena: &Arena,
    params: &SimConfig,
    steps: u64,
    robots: usize,
    repeats: usize,
) -> SimBench {
    let mut collisions = 0;
    let single = rates(repeats, || {
        let (ran, hit) = run_one(arena, params, 1, steps);
        collisions = hit;
        ran
    });
    let threads = rayon::current_num_threads();
    let robots = robots.max(threads);
    let per_robot = (steps * threads as u64).div_ceil(robots as u64);
    let parallel = rates(repeats, || {
        (0..robots as u64)
            .into_par_iter()
            .map(|i| run_one(arena, params, 100 + i, per_robot).0)
            .sum()
    });
    SimBench {
        arena: arena.name().to_string(),
        single_core_steps: steps,
        single_core_steps_per_s: single,
        threads,
        parallel_robots: robots,
        parallel_steps: per_robot * robots as u64,
        all_cores_steps_per_s: parallel,
        collision_fraction: collisions as f64 / steps as f64,
    }
}

/// The best (highest, the fastest repeat) and the median of some rates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rate {
    /// Highest rate.
    pub best: f64,
    /// Median rate (mean of the middle two for an even count).
    pub median: f64,
}

impl Rate {
    /// The rate of `samples` (NaN for none).
    pub fn of(samples: &[f64]) -> Self {
        let mut v = samples.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = match n {
            0 => f64::NAN,
            _ if n % 2 == 1 => v[n / 2],
            _ => 0.5 * (v[n / 2 - 1] + v[n / 2]),
        };
        Self {
            best: v.last().copied().unwrap_or(f64::NAN),
            median,
        }
    }
}

/// What `coherence bench sim` prints as JSON.
#[derive(Debug, Clone, Serialize)]
pub struct SimSummary {
    /// Arena used.
    pub arena: String,
    /// Timed repeats after the warm-up.
    pub repeats: usize,
    /// Robot-steps timed on one core per repeat.
    pub single_core_steps: u64,
    /// Robot-steps per second on one core.
    pub single_core_steps_per_s: Rate,
    /// Worker threads of the parallel run.
    pub threads: usize,
    /// Robots stepped in parallel.
    pub parallel_robots: usize,
    /// Robot-steps timed in parallel per repeat.
    pub parallel_steps: u64,
    /// Robot-steps per second on all cores.
    pub all_cores_steps_per_s: Rate,
    /// Median rate on all cores over the median on one.
    pub parallel_speedup_of_medians: f64,
    /// Fraction of ticks in contact with a wall.
    pub collision_fraction: f64,
}

impl SimBench {
    /// The rates reduced to best and median.
    pub fn summary(&self) -> SimSummary {
        let (one, all) = (
            Rate::of(&self.single_core_steps_per_s),
            Rate::of(&self.all_cores_steps_per_s),
        );
        SimSummary {
            arena: self.arena.clone(),
            repeats: self.single_core_steps_per_s.len(),
            single_core_steps: self.single_core_steps,
            single_core_steps_per_s: one,
            threads: self.threads,
            parallel_robots: self.parallel_robots,
            parallel_steps: self.parallel_steps,
            all_cores_steps_per_s: all,
            parallel_speedup_of_medians: all.median / one.median,
            collision_fraction: self.collision_fraction,
        }
    }

    /// The Markdown table (without the line naming the command, date and machine).
    pub fn markdown(&self) -> String {
        let s = self.summary();
        let (one, all) = (s.single_core_steps_per_s, s.all_cores_steps_per_s);
        format!(
            "Median (best) over {} repeats after a warm-up, arena `{}`.\n\n\
             | run | robot-steps/s |\n|---|---|\n\
             | one core | {:.2} M ({:.2} M) |\n\
             | {} threads, {} robots | {:.2} M ({:.2} M) |\n",
            s.repeats,
            s.arena,
            one.median / 1e6,
            one.best / 1e6,
            s.threads,
            s.parallel_robots,
            all.median / 1e6,
            all.best / 1e6,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rates_take_the_highest_and_the_middle() {
        assert_eq!(
            Rate::of(&[5.0, 1.0, 3.0]),
            Rate {
                best: 5.0,
                median: 3.0
            }
        );
        assert_eq!(Rate::of(&[4.0, 1.0, 3.0, 2.0]).median, 2.5);
    }

    #[test]
    fn the_table_shows_medians_and_bests_in_millions() {
        let b = SimBench {
            arena: "paper".into(),
            single_core_steps: 10,
            single_core_steps_per_s: vec![2e6, 1e6, 3e6],
            threads: 2,
            parallel_robots: 64,
            parallel_steps: 20,
            all_cores_steps_per_s: vec![4e6, 5e6],
            collision_fraction: 0.1,
        };
        let md = b.markdown();
        assert!(md.starts_with("Median (best) over 3 repeats after a warm-up, arena `paper`."));
        assert!(md.contains("| one core | 2.00 M (3.00 M) |"), "{md}");
        assert!(
            md.contains("| 2 threads, 64 robots | 4.50 M (5.00 M) |"),
            "{md}"
        );
        assert_eq!(b.summary().parallel_speedup_of_medians, 2.25);
    }
}
