//! The teaching session: at 10 Hz the robot acts from what it has learned, the teacher may
//! take over, and every tick under the teacher's control is an example learned at once.
//!
//! Protocol (paper §IV-C): period 0 is one lap of pure teleoperation — the robot has no
//! behaviour of its own (it stands still whenever the stick is released), so the teacher
//! drives the whole lap ([`crate::View::teleop`]) and its interventions are the teacher's
//! corrective strokes (Fig. 4). It is not given to the learner unless
//! [`SessionConfig::feed_teleop`] says so: interactive learning starts from zero knowledge at
//! period 1 (Fig. 7's steep first phase). Then come [`SessionConfig::laps`] interactive
//! periods. Wall following counts laps by winding angle; a lap not finished within
//! [`SessionConfig::lap_time_limit_s`] ends there, unfinished. Wandering counts fixed periods
//! ([`crate::WANDER_PERIOD_TICKS`]).

use coherence_learn::{
    Action, Example, Learner, LearnerConfig, Monitor, Noise, NoiseCase, NoiseParams,
};
use coherence_sim::{Arena, LapCounter, Pose, Robot, SimParams, WheelCommand};
use rand::rngs::SmallRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::behavior::{Behavior, WANDER_PERIOD_TICKS};
use crate::error::TeachError;
use crate::joystick::Joystick;
use crate::teacher::{Teacher, View};

/// Everything a session needs.
#[derive(Debug, Clone)]
pub struct SessionConfig {
    /// What is taught.
    pub behavior: Behavior,
    /// Noise case of Table I.
    pub case: NoiseCase,
    /// Noise parameters.
    pub noise: NoiseParams,
    /// Interactive periods after the teleoperation lap (default 10).
    pub laps: u32,
    /// Whether the teleoperation lap's examples are learned too (default false).
    pub feed_teleop: bool,
    /// The arena.
    pub arena: Arena,
    /// Index of the start pose in the arena.
    pub start: usize,
    /// Simulator parameters.
    pub sim: SimParams,
    /// Learner parameters.
    pub learner: LearnerConfig,
    /// Wall following: a lap not finished in this many seconds ends unfinished (default 180,
    /// three times an expert's lap, so that slow teachers' laps are rarely cut short).
    pub lap_time_limit_s: f64,
    /// Seed of every random draw in the session.
    pub seed: u64,
}

/// Most interactive periods a session may have: ten times the paper's protocol is already
/// hours of teaching; more is a typing slip.
pub const MAX_LAPS: u32 = 1000;

impl SessionConfig {
    /// Checks every setting a session runs with (the learner's maps and association, the
    /// noise, the periods, the tick, the start pose), naming the first one out of range.
    /// [`SessionRun::new`] calls it; callers that turn flags or files into a configuration
    /// call it to refuse a bad one before any work starts.
    pub fn validate(&self) -> Result<(), TeachError> {
        let bad = |field, value: String, expected: &str| TeachError::Config {
            field,
            value,
            expected: expected.to_string(),
        };
        if !(1..=MAX_LAPS).contains(&self.laps) {
            return Err(bad(
                "laps",
                self.laps.to_string(),
                &format!("1 to {MAX_LAPS} interactive laps"),
            ));
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.lap_time_limit_s) {
            return Err(bad(
                "lap_time_limit_s",
                self.lap_time_limit_s.to_string(),
                "a positive number of seconds",
            ));
        }
        self.sim
            .validate()
            .map_err(|e| bad(e.field, e.value, e.expected))?;
        if self.start_pose().is_none() {
            return Err(TeachError::NoStart {
                index: self.start,
                count: self.arena.starts().len(),
            });
        }
        self.noise.validate()?;
        Learner::new(&self.learner)?;
        Ok(())
    }

    fn start_pose(&self) -> Option<Pose> {
        self.arena.starts().get(self.start).copied()
    }

    /// The defaults for `behavior` and `case` on the `paper` arena.
    pub fn new(behavior: Behavior, case: NoiseCase, seed: u64) -> Self {
        Self {
            behavior,
            case,
            noise: NoiseParams::default(),
            laps: 10,
            feed_teleop: false,
            arena: Arena::builtin("paper")
                .unwrap_or_else(|| unreachable!("the built-in arenas pass their own checks")),
            start: 0,
            sim: SimParams::default(),
            learner: LearnerConfig::default(),
            lap_time_limit_s: 180.0,
            seed,
        }
    }
}

/// One control tick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TickRecord {
    /// Tick from 0.
    pub tick: u64,
    /// Period: 0 teleoperation, 1.. interactive.
    pub lap: u32,
    /// Pose before the tick's command.
    pub pose: Pose,
    /// The 8 readings as the learner saw them (after sensor noise).
    pub sensors: [f64; 8],
    /// The command executed, Khepera units (after actuator noise if the teacher drove).
    pub action: Action,
    /// Whether the teacher held the stick: the tick is an example.
    pub under_control: bool,
    /// Whether the stick was a correction ([`crate::Teacher::correcting`]): interventions
    /// count these strokes. Outside teleoperation it equals `under_control`.
    pub correcting: bool,
    /// Whether the robot touched a wall during the tick.
    pub collided: bool,
    /// Body-to-nearest-wall distance, mm.
    pub clearance_mm: f64,
}

/// Summary of one period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LapRecord {
    /// Period.
    pub lap: u32,
    /// Separate stretches of teacher correction (in the teleoperation lap, where the teacher
    /// drives throughout, their corrective strokes).
    pub interventions: u32,
    /// Ticks under teacher control.
    pub examples: u32,
    /// eq. 3 for the sensor map.
    pub prediction_sensor: f64,
    /// eq. 3 for the action map.
    pub prediction_action: f64,
    /// Duration, s.
    pub lap_time_s: f64,
    /// Mean body-to-wall distance, mm.
    pub mean_wall_distance_mm: f64,
    /// Separate wall contacts.
    pub collisions: u32,
    /// Whether the lap was completed (always true for wandering periods).
    pub finished: bool,
}

/// A finished session.
#[derive(Debug, Clone)]
pub struct Session {
    /// Its configuration.
    pub config: SessionConfig,
    /// Every tick.
    pub ticks: Vec<TickRecord>,
    /// MQE after every example.
    pub monitor: Monitor,
    /// Per-period summaries, period 0 first.
    pub laps: Vec<LapRecord>,
    /// The learner as it ended.
    pub learner: Learner,
}

/// Independent generators for the parts of a session, all from one seed.
pub(crate) fn rngs(seed: u64) -> [SmallRng; 3] {
    let mut s = seed;
    let mut next = || {
        // splitmix64: decorrelates consecutive seeds.
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        SmallRng::seed_from_u64(z ^ (z >> 31))
    };
    [next(), next(), next()]
}

fn to_wheels(a: Action) -> WheelCommand {
    WheelCommand::new(a.left, a.right)
}

/// Clamps a command to what the wheels can do, so that what is recorded is what ran.
fn executable(a: Action, sim: &SimParams) -> Action {
    let m = sim.max_speed_units;
    Action {
        left: a.left.clamp(-m, m),
        right: a.right.clamp(-m, m),
    }
}

/// Tracks the current period and when it ends.
#[derive(Debug, Clone)]
struct Periods {
    behavior: Behavior,
    laps: LapCounter,
    lap_ticks: u64,
    limit_ticks: u64,
    /// Progress of the last period that ended unfinished, in [0, 1] (the fraction of a lap
    /// driven in the arena's direction).
    ended_progress: f64,
}

impl Periods {
    /// Advances one tick at `pos`; returns `Some(finished)` when the period ends.
    fn tick(&mut self, pos: coherence_sim::Vec2, arena: &Arena) -> Option<bool> {
        self.lap_ticks += 1;
        match self.behavior {
            Behavior::WallFollowing => {
                if self.laps.update(pos) {
                    self.laps = arena.lap_counter(pos);
                    Some(true)
                } else if self.lap_ticks >= self.limit_ticks {
                    self.ended_progress = self.laps.progress();
                    self.laps = arena.lap_counter(pos);
                    Some(false)
                } else {
                    None
                }
            }
            Behavior::Wandering => {
                (self.lap_ticks >= u64::from(WANDER_PERIOD_TICKS)).then_some(true)
            }
        }
    }
}

/// The control loop of a session, one tick at a time: the same loop for every teacher.
///
/// A synthetic teacher feeds it through [`run_session_with`]; a person's stick (the browser
/// UI) calls [`SessionRun::step`] directly. Each tick: sense, take the teacher's stick (a
/// centred or absent stick leaves the robot to itself — still in the teleoperation lap, its
/// learned behaviour afterwards), learn the tick if the teacher held the stick, move.
#[derive(Debug, Clone)]
pub struct SessionRun {
    config: SessionConfig,
    noise: Noise,
    learner: Learner,
    monitor: Monitor,
    robot: Robot,
    periods: Periods,
    ticks: Vec<TickRecord>,
    laps: Vec<LapRecord>,
    lap: u32,
    lap_start: usize,
    collided: bool,
    travelled: f64,
    tick: u64,
    sim_rng: SmallRng,
    teacher_rng: SmallRng,
    noise_rng: SmallRng,
}

/// What one tick of [`SessionRun::step`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The tick.
    pub tick: TickRecord,
    /// MQE of both maps after the tick's example `(sensor, action)`, when it was learned.
    pub mqe: Option<(f64, f64)>,
    /// The period that ended with this tick (its eq. 3 predictions are those of the
    /// examples so far; the final ones are in [`Session::laps`]).
    pub lap_ended: Option<LapRecord>,
}

impl SessionRun {
    /// A session at its first tick, from zero knowledge.
    pub fn new(config: &SessionConfig) -> Result<Self, TeachError> {
        config.validate()?;
        let arena = &config.arena;
        let start = config.start_pose().ok_or(TeachError::NoStart {
            index: config.start,
            count: arena.starts().len(),
        })?;
        let [sim_rng, teacher_rng, noise_rng] = rngs(config.seed);
        Ok(Self {
            noise: Noise::new(config.case, config.noise.clone())?,
            learner: Learner::new(&config.learner)?,
            monitor: Monitor::new(),
            robot: Robot::new(start, arena),
            periods: Periods {
                behavior: config.behavior,
                laps: arena.lap_counter(start.position()),
                lap_ticks: 0,
                limit_ticks: (config.lap_time_limit_s / config.sim.dt_s).ceil() as u64,
                ended_progress: 0.0,
            },
            ticks: Vec::new(),
            laps: Vec::new(),
            lap: 0,
            lap_start: 0,
            collided: false,
            travelled: 0.0,
            tick: 0,
            sim_rng,
            teacher_rng,
            noise_rng,
            config: config.clone(),
        })
    }

    /// Whether every period of the protocol has been run.
    pub fn done(&self) -> bool {
        self.lap > self.config.laps
    }

    /// The current period: 0 teleoperation, 1.. interactive.
    pub fn lap(&self) -> u32 {
        self.lap
    }

    /// The configuration.
    pub fn config(&self) -> &SessionConfig {
        &self.config
    }

    /// The learner as it stands.
    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    /// The session's noise, as its learner sees it.
    pub fn noise(&self) -> &Noise {
        &self.noise
    }

    /// MQE after every example so far.
    pub fn monitor(&self) -> &Monitor {
        &self.monitor
    }

    /// The robot's pose now.
    pub fn pose(&self) -> Pose {
        self.robot.pose()
    }

    /// Every tick so far.
    pub fn ticks(&self) -> &[TickRecord] {
        &self.ticks
    }

    /// The periods that have ended.
    pub fn laps(&self) -> &[LapRecord] {
        &self.laps
    }

    /// Asks a synthetic `teacher` for this tick's stick, from the overhead view.
    pub fn decide(&mut self, teacher: &mut dyn Teacher) -> Option<Joystick> {
        let view = View {
            arena: &self.config.arena,
            pose: self.robot.pose(),
            collided: self.collided,
            travelled_mm: self.travelled,
            teleop: self.lap == 0,
        };
        teacher.decide(&view, &mut self.teacher_rng)
    }

    /// Runs one tick with the teacher's `stick` (`None` or centred: the teacher lets go); a
    /// person's stick, where every tick held is a correction.
    pub fn step(&mut self, stick: Option<Joystick>) -> Result<Step, TeachError> {
        self.step_marked(stick, None)
    }

    /// [`SessionRun::step`] for a teacher who says whether the held stick is a correction
    /// ([`Teacher::correcting`]; `None`: it is).
    pub fn step_marked(
        &mut self,
        stick: Option<Joystick>,
        correcting: Option<bool>,
    ) -> Result<Step, TeachError> {
        let (arena, sim) = (&self.config.arena, &self.config.sim);
        let mut seen = [0.0; 8];
        self.robot.sense(arena, sim, &mut self.sim_rng, &mut seen);
        self.noise.corrupt_sensors(&mut seen, &mut self.noise_rng);
        let stick = stick.filter(|s| s.engaged());
        let under_control = stick.is_some();
        let correcting = under_control && correcting.unwrap_or(true);
        let action = match stick {
            Some(s) => executable(
                self.noise
                    .corrupt_action(s.to_action(), &mut self.noise_rng),
                sim,
            ),
            None if self.lap == 0 => Action::default(),
            None => executable(self.learner.act(&seen), sim),
        };
        let mut mqe = None;
        if under_control && (self.lap > 0 || self.config.feed_teleop) {
            let step = self.learner.learn(&Example {
                sensors: seen,
                action,
            })?;
            self.monitor
                .record(self.lap, step.mqe_sensor, step.mqe_action);
            mqe = Some((step.mqe_sensor, step.mqe_action));
        }
        let pose = self.robot.pose();
        let clearance_mm = self.robot.wall_clearance(arena);
        let report = self.robot.step(arena, sim, to_wheels(action));
        self.collided = report.collided;
        self.travelled = report.travelled_mm;
        let tick = TickRecord {
            tick: self.tick,
            lap: self.lap,
            pose,
            sensors: seen,
            action,
            under_control,
            correcting,
            collided: self.collided,
            clearance_mm,
        };
        self.ticks.push(tick);
        self.tick += 1;
        let lap_ended = self
            .periods
            .tick(self.robot.pose().position(), arena)
            .map(|finished| self.close_period(finished));
        Ok(Step {
            tick,
            mqe,
            lap_ended,
        })
    }

    /// Ends the current period now, unfinished: a person cuts the teleoperation lap short (or
    /// skips it) to start interactive learning, or a session stops mid-lap. An interactive
    /// period without a tick yet is left alone; so is a session that is done.
    pub fn end_period(&mut self) -> Option<LapRecord> {
        if self.done() || (self.lap > 0 && self.ticks.len() == self.lap_start) {
            return None;
        }
        let pos = self.robot.pose().position();
        self.periods.laps = self.config.arena.lap_counter(pos);
        Some(self.close_period(false))
    }

    fn close_period(&mut self, finished: bool) -> LapRecord {
        let mut rec = summarize(
            self.lap,
            &self.ticks[self.lap_start..],
            finished,
            self.config.sim.dt_s,
        );
        if let Some(p) = self.monitor.predictions(self.lap, self.lap).first() {
            rec.prediction_sensor = p.sensor;
            rec.prediction_action = p.action;
        }
        self.laps.push(rec);
        self.lap += 1;
        self.lap_start = self.ticks.len();
        self.periods.lap_ticks = 0;
        rec
    }

    /// The session as it stands, with eq. 3 for every period that has ended.
    pub fn finish(self) -> Session {
        let mut laps = self.laps;
        let last = laps.last().map_or(0, |l| l.lap);
        for (rec, pred) in laps.iter_mut().zip(self.monitor.predictions(0, last)) {
            rec.prediction_sensor = pred.sensor;
            rec.prediction_action = pred.action;
        }
        Session {
            config: self.config,
            ticks: self.ticks,
            monitor: self.monitor,
            laps,
            learner: self.learner,
        }
    }
}

/// Runs a whole session with `teacher`; `progress(period, tick)` is called every tick.
pub fn run_session(
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    progress: &mut dyn FnMut(u32, u64),
) -> Result<Session, TeachError> {
    run_session_with(config, teacher, progress, &mut |_, _| {})
}

/// [`run_session`], calling `lap_done(period, learner)` as each period ends with the learner
/// as it stands then. That learner is the one batch learning from the examples of periods
/// `1..=period` builds ([`Learner::batch`] replays examples through the same online steps), so
/// evaluating it there avoids relearning every prefix.
pub fn run_session_with(
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    progress: &mut dyn FnMut(u32, u64),
    lap_done: &mut dyn FnMut(u32, &Learner),
) -> Result<Session, TeachError> {
    let mut run = SessionRun::new(config)?;
    while !run.done() {
        let stick = run.decide(teacher);
        let step = run.step_marked(stick, teacher.correcting())?;
        progress(step.tick.lap, step.tick.tick);
        if let Some(rec) = step.lap_ended {
            lap_done(rec.lap, run.learner());
        }
    }
    Ok(run.finish())
}

/// Re-runs the examples of recorded `ticks` through a fresh learner, in order, as the session
/// learned them: the MQE series, eq. 3 and the period summaries, rebuilt from the ticks
/// alone. `finished` lists the recorded periods and whether each completed its lap; a
/// period without a record (cut off) counts as unfinished.
pub fn replay(
    config: &SessionConfig,
    ticks: Vec<TickRecord>,
    finished: &[LapRecord],
) -> Result<Session, TeachError> {
    let mut learner = Learner::new(&config.learner)?;
    let mut monitor = Monitor::new();
    for t in ticks
        .iter()
        .filter(|t| t.under_control && (t.lap > 0 || config.feed_teleop))
    {
        let step = learner.learn(&Example {
            sensors: t.sensors,
            action: t.action,
        })?;
        monitor.record(t.lap, step.mqe_sensor, step.mqe_action);
    }
    let laps = period_summaries(config, &ticks, finished, &monitor);
    Ok(Session {
        config: config.clone(),
        ticks,
        monitor,
        laps,
        learner,
    })
}

/// The summary of every period that has ticks or a record (a skipped teleoperation lap has no
/// ticks), in period order, in time linear in the ticks: ticks come in period order (sorted
/// copies are made only for a recording that is not), so each period is one slice of them.
fn period_summaries(
    config: &SessionConfig,
    ticks: &[TickRecord],
    finished: &[LapRecord],
    monitor: &Monitor,
) -> Vec<LapRecord> {
    let sorted: std::borrow::Cow<'_, [TickRecord]> = if ticks.is_sorted_by_key(|t| t.lap) {
        ticks.into()
    } else {
        let mut copy = ticks.to_vec();
        copy.sort_by_key(|t| t.lap);
        copy.into()
    };
    let recorded: std::collections::BTreeMap<u32, bool> =
        finished
            .iter()
            .fold(std::collections::BTreeMap::new(), |mut m, l| {
                *m.entry(l.lap).or_insert(false) |= l.finished;
                m
            });
    let mut slices = sorted.chunk_by(|a, b| a.lap == b.lap).peekable();
    let mut records = recorded.iter().peekable();
    let mut periods: Vec<(u32, &[TickRecord], bool)> = Vec::new();
    loop {
        let lap = match (slices.peek().map(|s| s[0].lap), records.peek()) {
            (None, None) => break,
            (Some(t), None) => t,
            (None, Some((&r, _))) => r,
            (Some(t), Some((&r, _))) => t.min(r),
        };
        let period = slices.next_if(|s| s[0].lap == lap).unwrap_or(&[]);
        let done = records.next_if(|(&r, _)| r == lap).is_some_and(|(_, &f)| f);
        periods.push((lap, period, done));
    }
    let laps: Vec<u32> = periods.iter().map(|p| p.0).collect();
    periods
        .iter()
        .zip(monitor.predictions_of(&laps))
        .map(|(&(lap, period, done), p)| {
            let mut rec = summarize(lap, period, done, config.sim.dt_s);
            rec.prediction_sensor = p.sensor;
            rec.prediction_action = p.action;
            rec
        })
        .collect()
}

/// Counts rising edges of a flag over ticks.
fn rising_edges(ticks: &[TickRecord], flag: impl Fn(&TickRecord) -> bool) -> u32 {
    let mut prev = false;
    let mut n = 0;
    for t in ticks {
        let f = flag(t);
        if f && !prev {
            n += 1;
        }
        prev = f;
    }
    n
}

fn summarize(lap: u32, ticks: &[TickRecord], finished: bool, dt: f64) -> LapRecord {
    let n = ticks.len().max(1) as f64;
    LapRecord {
        lap,
        interventions: rising_edges(ticks, |t| t.correcting),
        examples: ticks.iter().filter(|t| t.under_control).count() as u32,
        prediction_sensor: 0.0,
        prediction_action: 0.0,
        lap_time_s: ticks.len() as f64 * dt,
        mean_wall_distance_mm: ticks.iter().map(|t| t.clearance_mm).sum::<f64>() / n,
        collisions: rising_edges(ticks, |t| t.collided),
        finished,
    }
}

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

/// Runs `policy` (e.g. a learned behaviour, `|s| learner.act(s)`) alone from `start` for one
/// lap (wall following, within `limit_s`) or one period (wandering). The policy sees the
/// sensors through `noise`'s sensor noise, as a learner did while learning.
#[allow(clippy::too_many_arguments)]
pub fn solo_run(
    policy: &dyn Fn(&[f64; 8]) -> Action,
    behavior: Behavior,
    arena: &Arena,
    sim: &SimParams,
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
    let (mut clearance, mut collisions, mut touching, mut travelled) = (0.0, 0u32, false, 0.0);
    let mut path = vec![(start.x, start.y)];
    let mut clearances = Vec::new();
    loop {
        robot.sense(arena, sim, &mut sim_rng, &mut readings);
        noise.corrupt_sensors(&mut readings, &mut noise_rng);
        let c = robot.wall_clearance(arena);
        clearance += c;
        clearances.push(c);
        let report = robot.step(arena, sim, to_wheels(executable(policy(&readings), sim)));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_setting_out_of_range() {
        let ok = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 1);
        assert!(ok.validate().is_ok());
        let field_of = |c: &SessionConfig| match c.validate() {
            Err(TeachError::Config { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let mut c = ok.clone();
        c.laps = 0;
        assert_eq!(field_of(&c), "laps");
        c.laps = MAX_LAPS + 1;
        assert_eq!(field_of(&c), "laps");
        let mut c = ok.clone();
        c.lap_time_limit_s = f64::NAN;
        assert_eq!(field_of(&c), "lap_time_limit_s");
        let mut c = ok.clone();
        c.sim.dt_s = 0.0;
        assert_eq!(field_of(&c), "sim.dt_s");
        let mut c = ok.clone();
        c.start = 99;
        assert!(matches!(
            c.validate(),
            Err(TeachError::NoStart { index: 99, .. })
        ));
        let mut c = ok.clone();
        c.noise.action_mean = f64::INFINITY;
        assert!(matches!(c.validate(), Err(TeachError::Learn(_))));
        let mut c = ok;
        c.learner.sensor_map.width = 0;
        assert!(matches!(c.validate(), Err(TeachError::Learn(_))));
        assert!(SessionRun::new(&c).is_err(), "SessionRun::new validates");
    }

    #[test]
    fn period_summaries_do_not_depend_on_tick_order() {
        // A recording whose periods come out of order still gives one summary per period,
        // in period order, each over that period's ticks in their recorded order.
        let config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 1);
        let tick = |lap, clearance_mm, under_control| TickRecord {
            tick: 0,
            lap,
            pose: Pose::new(0.0, 0.0, 0.0),
            sensors: [0.0; 8],
            action: Action::default(),
            under_control,
            correcting: under_control,
            collided: false,
            clearance_mm,
        };
        let ticks = [
            tick(2, 10.0, true),
            tick(1, 20.0, false),
            tick(2, 30.0, false),
            tick(1, 40.0, true),
        ];
        let finished = [LapRecord {
            lap: 3,
            interventions: 0,
            examples: 0,
            prediction_sensor: 0.0,
            prediction_action: 0.0,
            lap_time_s: 0.0,
            mean_wall_distance_mm: 0.0,
            collisions: 0,
            finished: true,
        }];
        let laps = period_summaries(&config, &ticks, &finished, &Monitor::new());
        let got: Vec<(u32, u32, f64, bool)> = laps
            .iter()
            .map(|l| (l.lap, l.examples, l.mean_wall_distance_mm, l.finished))
            .collect();
        assert_eq!(
            got,
            vec![(1, 1, 30.0, false), (2, 1, 20.0, false), (3, 0, 0.0, true)]
        );
    }
}
