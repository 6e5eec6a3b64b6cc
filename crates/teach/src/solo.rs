//! A lap driven alone, for evaluation: by a learned behaviour, or by a synthetic teacher at
//! the stick with no learner at all, the yardstick of what its own driving scores. One setup
//! ([`Solo`]) and one loop serve both drivers ([`Driver`]).

use coherence_learn::{Action, Noise, Policy, Trace};
use coherence_sim::{Arena, Pose, Robot, SimConfig};
use serde::Serialize;

use crate::behavior::Behavior;
use crate::run::{executable, rngs, stick_command, to_wheels, Periods};
use crate::teacher::{Teacher, View};

/// One period driven alone, by a learned behaviour or by a teacher with no learner.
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

/// Who drives a run alone.
pub enum Driver<'a> {
    /// A learned behaviour (or a closure of the readings). It sees the sensors through the
    /// noise's sensor noise, as a learner did while learning, and through its memory
    /// ([`Policy::memory`]), empty at the start.
    Learned(&'a dyn Policy),
    /// A synthetic teacher at the stick, as it drives the teleoperation lap: it sees the
    /// overhead view, not the sensors, holds the stick throughout, and its commands go
    /// through the noise's action noise; a released stick stands the robot still. Nothing is
    /// learned: scored like a learner, it says what the teacher's own driving is worth.
    Teacher(&'a mut dyn Teacher),
}

/// What a run alone is set up with, whoever drives it: one lap (wall following, within
/// `limit_s`) or one period (wandering) in `arena`, through `noise`.
#[derive(Debug, Clone, Copy)]
pub struct Solo<'a> {
    /// What is driven.
    pub behavior: Behavior,
    /// The arena.
    pub arena: &'a Arena,
    /// The simulator.
    pub sim: &'a SimConfig,
    /// The noise case the driver sees (sensors) or acts through (a teacher's commands).
    pub noise: &'a Noise,
    /// Wall following: an unfinished lap ends at this many seconds.
    pub limit_s: f64,
}

/// A driver with what it keeps from tick to tick.
enum Driving<'a> {
    Learned(&'a dyn Policy, Trace),
    Teacher(&'a mut dyn Teacher),
}

impl Solo<'_> {
    /// Drives from `start`, every random draw from `seed`: sense, ask the driver, move, until
    /// the period ends.
    pub fn run(&self, driver: Driver<'_>, start: Pose, seed: u64) -> SoloRun {
        let (arena, sim, noise) = (self.arena, self.sim, self.noise);
        let [mut sim_rng, mut teacher_rng, mut noise_rng] = rngs(seed);
        let mut robot = Robot::new(start, arena);
        let mut periods = Periods {
            behavior: self.behavior,
            laps: arena.lap_counter(start.position()),
            lap_ticks: 0,
            limit_ticks: (self.limit_s / sim.dt_s).ceil() as u64,
            ended_progress: 0.0,
        };
        // A learned driver acts on its memory of the readings too, and a run alone starts it
        // empty, as an evaluation lap must not inherit the teaching session's.
        let mut driving = match driver {
            Driver::Learned(policy) => Driving::Learned(policy, Trace::new(policy.memory())),
            Driver::Teacher(teacher) => Driving::Teacher(teacher),
        };
        let mut readings = [0.0; 8];
        let (mut clearance, mut collisions, mut touching, mut travelled) = (0.0, 0u32, false, 0.0);
        let mut last_travelled = 0.0;
        let mut path = vec![(start.x, start.y)];
        let mut clearances = Vec::new();
        loop {
            robot.sense(arena, sim, &mut sim_rng, &mut readings);
            let c = robot.wall_clearance(arena);
            clearance += c;
            clearances.push(c);
            let action = match &mut driving {
                Driving::Learned(policy, trace) => {
                    noise.corrupt_sensors(&mut readings, &mut noise_rng);
                    let action = executable(policy.act(&trace.sense(&readings)), sim);
                    trace.moved(action);
                    action
                }
                Driving::Teacher(teacher) => {
                    let view = View {
                        arena,
                        pose: robot.pose(),
                        collided: touching,
                        travelled_mm: last_travelled,
                        teleop: true,
                    };
                    match teacher
                        .decide(&view, &mut teacher_rng)
                        .filter(|s| s.engaged())
                    {
                        Some(s) => stick_command(s, noise, &mut noise_rng, sim),
                        None => Action::default(),
                    }
                }
            };
            let report = robot.step(arena, sim, to_wheels(action));
            if report.collided && !touching {
                collisions += 1;
            }
            touching = report.collided;
            last_travelled = report.travelled_mm;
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::joystick::Joystick;
    use crate::teacher::{preset, SyntheticTeacher};
    use rand::rngs::SmallRng;

    fn paper() -> Arena {
        Arena::builtin("paper").unwrap_or_else(|| unreachable!("built in"))
    }

    fn alone<'a>(arena: &'a Arena, sim: &'a SimConfig, noise: &'a Noise, limit_s: f64) -> Solo<'a> {
        Solo {
            behavior: Behavior::WallFollowing,
            arena,
            sim,
            noise,
            limit_s,
        }
    }

    #[test]
    fn an_expert_teacher_alone_drives_a_lap_near_the_wall_the_same_way_each_time() {
        let arena = paper();
        let sim = SimConfig::default();
        let start = arena.starts()[0];
        let noise = Noise::none();
        let solo = alone(&arena, &sim, &noise, 120.0);
        let run = || {
            let mut t = SyntheticTeacher::new(Behavior::WallFollowing, preset::EXPERT);
            solo.run(Driver::Teacher(&mut t), start, 5)
        };
        let r = run();
        assert!(
            r.finished && r.progress == 1.0,
            "{:?}",
            (r.finished, r.time_s)
        );
        // An expert keeps the wall inside the sensors' 50 mm and never stops for long.
        assert!(
            r.mean_wall_distance_mm > 5.0 && r.mean_wall_distance_mm < 50.0,
            "{}",
            r.mean_wall_distance_mm
        );
        assert!(r.time_s < 60.0, "{}", r.time_s);
        assert_eq!(r, run(), "the same seed drives the same lap");
    }

    #[test]
    fn a_teacher_alone_drives_its_teleoperation_lap_tick_for_tick() {
        use coherence_learn::NoiseCase;
        let config = {
            let mut c = crate::SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 7);
            c.laps = 1;
            c
        };
        let teacher = || SyntheticTeacher::new(Behavior::WallFollowing, preset::INTERMEDIATE);
        let session = crate::run_session(&config, &mut teacher(), &mut |_, _| {})
            .unwrap_or_else(|e| panic!("{e}"));
        let teleop: Vec<Pose> = session
            .ticks
            .iter()
            .filter(|t| t.lap == 0)
            .map(|t| t.pose)
            .collect();
        let (sim, noise) = (
            config.sim_config().unwrap_or_else(|e| panic!("{e}")),
            Noise::none(),
        );
        let alone = alone(&config.arena, &sim, &noise, config.lap_time_limit_s).run(
            Driver::Teacher(&mut teacher()),
            config.arena.starts()[config.start],
            config.seed,
        );
        // The session's teleoperation lap: the same generators, view and stick, nothing learned.
        assert!(session.laps[0].finished && alone.finished);
        assert_eq!(
            alone.path.len(),
            teleop.len() + 1,
            "the start, then a pose a tick"
        );
        for (tick, (p, q)) in teleop.iter().zip(&alone.path).enumerate() {
            assert_eq!((p.x, p.y), *q, "tick {tick}");
        }
        assert_eq!(
            alone.mean_wall_distance_mm,
            session.laps[0].mean_wall_distance_mm
        );
    }

    #[test]
    fn action_noise_moves_the_teacher_alone() {
        use coherence_learn::{NoiseCase, NoiseParams};
        let arena = paper();
        let noisy =
            Noise::new(NoiseCase::Case3, NoiseParams::default()).unwrap_or_else(|e| panic!("{e}"));
        let sim = SimConfig::default();
        let run = |noise: &Noise| {
            let mut t = SyntheticTeacher::new(Behavior::WallFollowing, preset::EXPERT);
            alone(&arena, &sim, noise, 120.0).run(Driver::Teacher(&mut t), arena.starts()[0], 5)
        };
        assert_ne!(run(&Noise::none()).path, run(&noisy).path);
    }

    /// A teacher who never holds the stick.
    struct Absent;
    impl Teacher for Absent {
        fn decide(&mut self, _: &View<'_>, _: &mut SmallRng) -> Option<Joystick> {
            None
        }
    }

    #[test]
    fn a_released_stick_leaves_the_robot_standing_until_the_limit() {
        let arena = paper();
        let (sim, noise) = (SimConfig::default(), Noise::none());
        let r = alone(&arena, &sim, &noise, 3.0).run(
            Driver::Teacher(&mut Absent),
            arena.starts()[0],
            1,
        );
        assert!(!r.finished);
        assert_eq!(r.travelled_mm, 0.0);
        assert_eq!(r.clearances.len(), 30, "3 s of 0.1 s ticks");
    }
}
