//! The control loop of a session, one tick at a time, and the whole protocol run through it.

use coherence_learn::{Action, Backlog, LearnStep, Learner, Monitor, Noise, Percept, Trace};
use coherence_sim::{Arena, LapCounter, Pose, Robot, SimConfig, WheelCommand};
use rand::rngs::SmallRng;
use rand::SeedableRng;

use crate::behavior::{Behavior, WANDER_PERIOD_TICKS};
use crate::config::SessionConfig;
use crate::error::TeachError;
use crate::joystick::Joystick;
use crate::session::{LapRecord, Session, TickRecord};
use crate::teacher::{Teacher, View};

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

pub(crate) fn to_wheels(a: Action) -> WheelCommand {
    WheelCommand::new(a.left, a.right)
}

/// Clamps a command to what the wheels can do, so that what is recorded is what ran.
pub(crate) fn executable(a: Action, sim: &SimConfig) -> Action {
    let m = sim.max_speed_units;
    Action {
        left: a.left.clamp(-m, m),
        right: a.right.clamp(-m, m),
    }
}

/// What a held stick drives: its command through the case's action noise, clamped to what
/// the wheels can do. One rule for a session's ticks and for a teacher driving alone, so that
/// the two drive alike.
pub(crate) fn stick_command(
    stick: Joystick,
    noise: &Noise,
    rng: &mut SmallRng,
    sim: &SimConfig,
) -> Action {
    executable(noise.corrupt_action(stick.to_action(), rng), sim)
}

/// Tracks the current period and when it ends.
#[derive(Debug, Clone)]
pub(crate) struct Periods {
    pub(crate) behavior: Behavior,
    pub(crate) laps: LapCounter,
    pub(crate) lap_ticks: u64,
    pub(crate) limit_ticks: u64,
    /// Progress of the last period that ended unfinished, in [0, 1] (the fraction of a lap
    /// driven in the arena's direction).
    pub(crate) ended_progress: f64,
}

impl Periods {
    /// Advances one tick at `pos`; returns `Some(finished)` when the period ends.
    pub(crate) fn tick(&mut self, pos: coherence_sim::Vec2, arena: &Arena) -> Option<bool> {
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
    sim: SimConfig,
    noise: Noise,
    /// The noise from the switch's period on, built when the session starts so that the
    /// switch cannot fail.
    switched: Option<(u32, Noise)>,
    learner: Learner,
    /// What the learner remembers of the readings, kept over every tick whoever drives.
    trace: Trace,
    /// The robot's own last percepts, taught at a takeover if the learner says
    /// ([`coherence_learn::Takeover`]).
    backlog: Backlog,
    monitor: Monitor,
    robot: Robot,
    periods: Periods,
    ticks: Vec<TickRecord>,
    laps: Vec<LapRecord>,
    lap: u32,
    lap_start: usize,
    /// Examples learned in the current period (periods of examples end at their count).
    period_examples: u32,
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
    /// MQE of both maps after the tick's example `(sensor, action)`, when it was learned
    /// (after the examples a takeover teaches before it too, [`coherence_learn::Takeover`]).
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
        let switched = match config.case_switch {
            Some(s) => Some((s.lap, Noise::new(s.case, config.noise.clone())?)),
            None => None,
        };
        Ok(Self {
            sim: config.sim_config()?,
            noise: Noise::new(config.case, config.noise.clone())?,
            switched,
            learner: Learner::new(&config.learner)?,
            trace: Trace::new(config.learner.memory),
            backlog: Backlog::new(config.learner.takeover),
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
            period_examples: 0,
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

    /// The simulator parameters in force, checked.
    pub fn sim(&self) -> &SimConfig {
        &self.sim
    }

    /// The learner as it stands.
    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    /// The session's noise, as its learner sees it.
    pub fn noise(&self) -> &Noise {
        &self.noise
    }

    /// MQE after every tick taught so far (after all the tick's examples).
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
        let (arena, sim) = (&self.config.arena, &self.sim);
        let mut seen = [0.0; 8];
        self.robot.sense(arena, sim, &mut self.sim_rng, &mut seen);
        self.noise.corrupt_sensors(&mut seen, &mut self.noise_rng);
        // What the learner sees: the readings through its memory (the readings themselves
        // for the paper's learner). The tick records the readings.
        let percept = self.trace.sense(&seen);
        let stick = stick.filter(|s| s.engaged());
        let under_control = stick.is_some();
        let correcting = under_control && correcting.unwrap_or(true);
        let action = match stick {
            Some(s) => stick_command(s, &self.noise, &mut self.noise_rng, sim),
            None if self.lap == 0 => Action::default(),
            None => executable(self.learner.act_percept(&percept), sim),
        };
        self.trace.moved(action);
        let mut mqe = None;
        if let Some(step) = teach_tick(
            &mut self.learner,
            &mut self.backlog,
            &self.config,
            self.lap,
            &percept,
            stick.map(|_| action),
        )? {
            // One point per tick taught, after all its examples: what a recording holds.
            self.monitor
                .record(self.lap, step.mqe_sensor, step.mqe_action);
            mqe = Some((step.mqe_sensor, step.mqe_action));
            self.period_examples += 1;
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
        let ended = self.periods.tick(self.robot.pose().position(), arena);
        let ended = match self.config.period_examples.filter(|_| self.lap > 0) {
            // A period of examples ends full, or unfinished at the time limit; a lap driven
            // meanwhile does not end it.
            Some(n) if self.period_examples >= n => Some(true),
            Some(_) => ended.filter(|finished| !finished),
            None => ended,
        };
        let lap_ended = ended.map(|finished| self.close_period(finished));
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
        if let Some((_, noise)) = self.switched.take_if(|(lap, _)| *lap == self.lap) {
            self.noise = noise;
        }
        self.lap_start = self.ticks.len();
        self.periods.lap_ticks = 0;
        self.period_examples = 0;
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

/// What one tick at `percept` in `lap` teaches, the session and its replay alike: `held` is
/// the command when the teacher held the stick. The teleoperation lap (unless
/// `feed_teleop`) teaches only its readings, which a relevance-weighted learner sets its
/// weights from; a held tick teaches its command, after the robot's own last percepts when it
/// is a takeover ([`coherence_learn::Takeover`]). Only interactive laps have such percepts:
/// in the teleoperation lap a tick without a stick is the robot standing still, not driving.
/// The step of the tick's last example, when it taught one.
pub(crate) fn teach_tick(
    learner: &mut Learner,
    backlog: &mut Backlog,
    config: &SessionConfig,
    lap: u32,
    percept: &Percept,
    held: Option<Action>,
) -> Result<Option<LearnStep>, TeachError> {
    let taught = lap > 0 || config.feed_teleop;
    if !taught {
        learner.observe(&percept.readings);
    }
    let before = backlog.tick(percept, held.is_some(), taught && lap > 0);
    let Some(action) = held.filter(|_| taught) else {
        return Ok(None);
    };
    for p in &before {
        learner.learn_percept(p, action)?;
    }
    Ok(Some(learner.learn_percept(percept, action)?))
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
/// as it stands then. For a learner without odometry that is the one batch learning from the
/// examples of periods `1..=period` builds ([`Learner::batch`] replays examples through the
/// same online steps; an example carries no odometry), so evaluating it there avoids
/// relearning every prefix.
pub fn run_session_with(
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    progress: &mut dyn FnMut(u32, u64),
    lap_done: &mut dyn FnMut(u32, &Learner),
) -> Result<Session, TeachError> {
    drive(config, teacher, &mut |run, step, _| {
        progress(step.tick.lap, step.tick.tick);
        if let Some(rec) = step.lap_ended {
            lap_done(rec.lap, run.learner());
        }
        Ok(())
    })
}

/// What [`drive`] calls after every tick: the run, the tick and the teacher's stick.
pub(crate) type EachTick<'a> =
    dyn FnMut(&SessionRun, &Step, Option<Joystick>) -> Result<(), TeachError> + 'a;

/// Runs a whole session with `teacher`, calling `each(run, step, stick)` after every tick
/// with the stick the teacher held: the one loop behind [`run_session_with`] and
/// [`crate::mcap_record::run_recorded`].
pub(crate) fn drive(
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    each: &mut EachTick<'_>,
) -> Result<Session, TeachError> {
    let mut run = SessionRun::new(config)?;
    while !run.done() {
        let stick = run.decide(teacher);
        let step = run.step_marked(stick, teacher.correcting())?;
        each(&run, &step, stick)?;
        if let Some(rec) = step.lap_ended {
            // The next period is the teacher's trial `rec.lap + 2` (the teleoperation lap
            // is trial 1).
            teacher.practise(rec.lap + 2);
        }
    }
    Ok(run.finish())
}

/// Counts rising edges of a flag over ticks.
pub(crate) fn rising_edges(ticks: &[TickRecord], flag: impl Fn(&TickRecord) -> bool) -> u32 {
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

pub(crate) fn summarize(lap: u32, ticks: &[TickRecord], finished: bool, dt: f64) -> LapRecord {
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
