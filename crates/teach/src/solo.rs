//! A learned behaviour driving alone, for evaluation.

use coherence_learn::{Noise, Policy, Trace};
use coherence_sim::{Arena, Pose, Robot, SimConfig};
use serde::Serialize;

use crate::behavior::Behavior;
use crate::run::{executable, rngs, to_wheels, Periods};

/// The learned behaviour running alone for one period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SoloRun {
    /// Whether the lap was completed in the time limit (wandering: always true).
    pub finished: bool,
    /// Fraction of the lap completed, by winding angle, in [0, 1] (1 when finished).
    pub progress: f64,
    /// Time taken (the limit if unfinished), s.
    pub time_s: f64,
    /// Mean body-to-wall distance, mm.
    pub mean_wall_distance_mm: f64,
    /// Separate wall contacts.
    pub collisions: u32,
    /// Distance travelled, mm.
    pub travelled_mm: f64,
    /// Positions, mm.
    pub path: Vec<(f64, f64)>,
    /// Body-to-wall distance at every tick, mm.
    pub clearances: Vec<f64>,
}

/// Runs `policy` (a learned behaviour, or a closure of the readings) alone from `start` for
/// one lap (wall following, within `limit_s`) or one period (wandering). The policy sees the
/// sensors through `noise`'s sensor noise, as a learner did while learning, and through its
/// memory ([`Policy::memory`]), empty at the start.
#[allow(clippy::too_many_arguments)]
pub fn solo_run(
    policy: &dyn Policy,
    behavior: Behavior,
    arena: &Arena,
    sim: &SimConfig,
    start: Pose,
    noise: &Noise,
    limit_s: f64,
    seed: u64,
) -> SoloRun {
    let [mut sim_rng, _, mut noise_rng] = rngs(seed);
    let mut robot = Robot::new(start, arena);
    let mut periods = Periods {
        behavior,
        laps: arena.lap_counter(start.position()),
        lap_ticks: 0,
        limit_ticks: (limit_s / sim.dt_s).ceil() as u64,
        ended_progress: 0.0,
    };
    let mut readings = [0.0; 8];
    let mut trace = Trace::new(policy.memory());
    let (mut clearance, mut collisions, mut touching, mut travelled) = (0.0, 0u32, false, 0.0);
    let mut path = vec![(start.x, start.y)];
    let mut clearances = Vec::new();
    loop {
        robot.sense(arena, sim, &mut sim_rng, &mut readings);
        noise.corrupt_sensors(&mut readings, &mut noise_rng);
        let c = robot.wall_clearance(arena);
        clearance += c;
        clearances.push(c);
        let action = executable(policy.act(&trace.sense(&readings)), sim);
        trace.moved(action);
        let report = robot.step(arena, sim, to_wheels(action));
        if report.collided && !touching {
            collisions += 1;
        }
        touching = report.collided;
        travelled += report.travelled_mm;
        let p = robot.pose();
        path.push((p.x, p.y));
        if let Some(finished) = periods.tick(p.position(), arena) {
            let n = periods.lap_ticks as f64;
            let progress = if finished {
                1.0
            } else {
                periods.ended_progress
            };
            return SoloRun {
                finished,
                progress,
                time_s: n * sim.dt_s,
                mean_wall_distance_mm: clearance / n,
                collisions,
                travelled_mm: travelled,
                path,
                clearances,
            };
        }
    }
}
