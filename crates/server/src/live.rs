//! One live session: a thread of its own that steps the shared control loop
//! ([`coherence_teach::SessionRun`]) at 10 Hz with the person's stick as the teacher input,
//! records every tick, and reports to its tab over a `tokio::sync` channel.
//!
//! Modes: `ready` (nothing runs until the teacher presses a start button or moves the
//! stick), `running`, `paused`, `done` (the protocol's laps are over: the recording is
//! finished, a solo lap or a reset remain). The session ends when its input channel closes
//! (tab closed, idle, at the session limit, server shutting down); the recording is finished then.
//!
//! A recording that cannot be written (the record dir is unwritable, the disk is full) is
//! reported once, to the log and to the tab, and the session goes on unrecorded. A `solo`
//! lap runs on the session's own thread (a few milliseconds for a 120 s lap), so at most one
//! runs per session; one more within [`SOLO_EVERY`] is refused with a message.

use std::sync::atomic::{AtomicU64, AtomicUsize};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use coherence_eval::{evaluate, Driven, EvalSettings, Reference};
use coherence_learn::{regions, NoiseCase};
use coherence_sim::khepera::MAX_READING;
use coherence_sim::{BODY_RADIUS_MM, MOUNTS};
use coherence_teach::{Behavior, Joystick, SessionConfig, SessionRun, Step, TeachError, DEAD_ZONE};
use tokio::sync::Notify;

use crate::advice::stop_advice;
use crate::config::ServerConfig;
use crate::outbox::{Outbox, Traffic};
use crate::protocol::{
    ClientMsg, Hello, LapMsg, RegionMsg, ServerMsg, Settings, SoloMsg, StartMode, TickMsg,
};
use crate::recording::Recording;
use crate::settings::{
    behavior_choices, case_choices, fresh_run, session_config, session_seed, slug, TEACHER_NAME_MAX,
};
use crate::words;

/// Regions are recomputed after this many new examples (2 s of teaching at 10 Hz).
const REGIONS_EVERY: usize = 20;
/// Regions shown, widest spread first; a region needs this many examples to be judged.
const REGIONS_SHOWN: usize = 3;
const REGION_MIN_EXAMPLES: usize = 5;
/// At most one solo lap per session this often: a teacher looks at the path for a while
/// before asking again, and each answer is a path of about 45 kB.
pub const SOLO_EVERY: Duration = Duration::from_secs(2);

/// What every session shares.
pub struct Shared {
    /// The settings.
    pub config: ServerConfig,
    /// eq. 4's weights: the built-in reference's.
    pub reference: Reference,
    /// Sessions running now.
    pub live: AtomicUsize,
    /// Sessions started since the server started (numbers them, seeds them).
    pub started: AtomicU64,
    /// What tabs that fell behind were not sent.
    pub traffic: Arc<Traffic>,
    /// Connections refused because `max_connections` were open.
    pub refused_connections: AtomicU64,
    /// Signalled whenever a session ends.
    pub ended: Notify,
}

impl Shared {
    /// Shared state for `config`. A broken built-in reference is refused here rather than
    /// showing every solo lap without its eq. 4 score.
    pub fn new(config: ServerConfig) -> Result<Self, coherence_eval::EvalError> {
        Ok(Self {
            config,
            reference: Reference::builtin()?,
            live: AtomicUsize::new(0),
            started: AtomicU64::new(0),
            traffic: Arc::default(),
            refused_connections: AtomicU64::new(0),
            ended: Notify::new(),
        })
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Ready,
    Running,
    Paused,
    Done,
}

impl Mode {
    fn name(self) -> &'static str {
        match self {
            Mode::Ready => "ready",
            Mode::Running => "running",
            Mode::Paused => "paused",
            Mode::Done => "done",
        }
    }
}

/// Where the current session's recording stands.
enum Record {
    /// Opened at the first tick.
    NotYet,
    Open(Box<Recording>),
    /// Could not be written; reported once, the session goes on unrecorded.
    Failed,
    /// Finished (the protocol's laps are over, or the session ended).
    Finished,
}

pub(crate) struct Live {
    shared: Arc<Shared>,
    id: u64,
    number: u64,
    settings: Settings,
    run: SessionRun,
    mode: Mode,
    stick: Option<(Joystick, Instant)>,
    recording: Record,
    folder: String,
    last_solo: Option<Instant>,
    /// Where each example was given, mm (for the regions overlay).
    places: crate::places::Places,
    regions_at: usize,
    out: Outbox,
}

impl Live {
    pub(crate) fn new(shared: Arc<Shared>, id: u64, settings: Settings, out: Outbox) -> Self {
        let seed = session_seed(id, 0);
        let config = session_config(&shared.config, &settings, seed).unwrap_or_else(|_| {
            SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, seed)
        });
        let run = fresh_run(&config);
        let mut live = Self {
            folder: String::new(),
            shared,
            id,
            number: 0,
            settings,
            run,
            mode: Mode::Ready,
            stick: None,
            recording: Record::NotYet,
            last_solo: None,
            places: crate::places::Places::default(),
            regions_at: 0,
            out,
        };
        live.begin(config);
        live
    }

    /// Starts a new session numbered after the last, and says hello.
    fn begin(&mut self, config: SessionConfig) {
        self.number += 1;
        let secs = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        self.folder = format!(
            "session-{secs}-{}-{}-{}",
            self.id,
            self.number,
            slug(&self.settings.teacher)
        );
        self.run = fresh_run(&config);
        self.recording = Record::NotYet;
        self.mode = Mode::Ready;
        self.stick = None;
        self.places.clear();
        self.regions_at = 0;
        let arena = &config.arena;
        let hello = Hello {
            settings: self.settings.clone(),
            arenas: self
                .shared
                .config
                .arenas
                .iter()
                .map(|a| a.name().to_string())
                .collect(),
            walls: arena
                .walls()
                .iter()
                .map(|w| [w.a.x, w.a.y, w.b.x, w.b.y])
                .collect(),
            center: [arena.center().x, arena.center().y],
            start: {
                let p = self.run.pose();
                [p.x, p.y, p.heading]
            },
            laps: config.laps,
            tick_s: config.sim.dt_s,
            sensor_angles: MOUNTS.map(|m| m.direction_deg.to_radians()),
            sensor_max: MAX_READING,
            dead_zone: DEAD_ZONE,
            behaviors: behavior_choices(),
            cases: case_choices(),
            teacher_max: TEACHER_NAME_MAX,
            body_radius_mm: BODY_RADIUS_MM,
            sensor_range_mm: config.sim.sensor.range_mm,
            recording: self.folder.clone(),
        };
        self.send(ServerMsg::Hello(Box::new(hello)));
        self.send_state();
    }

    pub(crate) fn run(&mut self, rx: Receiver<ClientMsg>) {
        let tick = self.shared.config.tick;
        let mut next = Instant::now() + tick;
        loop {
            loop {
                let now = Instant::now();
                if now >= next {
                    break;
                }
                match rx.recv_timeout(next - now) {
                    Ok(msg) => self.handle(msg),
                    Err(RecvTimeoutError::Timeout) => break,
                    Err(RecvTimeoutError::Disconnected) => {
                        self.finish_recording();
                        return;
                    }
                }
            }
            // A late tick is not made up for: the clock runs at most 10 Hz.
            next = (next + tick).max(Instant::now());
            if self.mode == Mode::Running {
                self.step();
            }
        }
    }

    fn send(&self, msg: ServerMsg) {
        self.out.push(msg);
    }

    fn send_state(&self) {
        self.send(ServerMsg::State {
            mode: self.mode.name(),
            lap: self.run.lap(),
        });
    }

    fn error(&self, message: String) {
        self.send(ServerMsg::Error {
            message,
            fatal: false,
        });
    }

    fn set_mode(&mut self, mode: Mode) {
        if self.mode != mode {
            self.mode = mode;
            self.send_state();
        }
    }

    fn handle(&mut self, msg: ClientMsg) {
        match msg {
            ClientMsg::Stick { forward, turn } => {
                let stick = Joystick::new(forward, turn);
                self.stick = Some((stick, Instant::now()));
                if stick.engaged() && self.mode == Mode::Ready {
                    self.set_mode(Mode::Running);
                }
            }
            ClientMsg::Start { mode } => {
                if self.mode == Mode::Done {
                    return self.error("the protocol's laps are over: reset to teach again".into());
                }
                if mode == StartMode::Interactive && self.run.lap() == 0 {
                    if let Some(rec) = self.run.end_period() {
                        let tick = self.run.ticks().len() as u64;
                        self.write("recording stopped", |r| r.lap(tick, &rec));
                        self.lap_ended(rec);
                    }
                }
                self.set_mode(Mode::Running);
            }
            ClientMsg::Pause => {
                if self.mode == Mode::Running {
                    self.set_mode(Mode::Paused);
                }
            }
            ClientMsg::Resume => {
                if self.mode == Mode::Paused {
                    self.set_mode(Mode::Running);
                }
            }
            ClientMsg::Reset(settings) => {
                match session_config(
                    &self.shared.config,
                    &settings,
                    session_seed(self.id, self.number),
                ) {
                    Ok(config) => {
                        self.finish_recording();
                        self.settings = settings;
                        self.begin(config);
                    }
                    Err(e) => self.error(e),
                }
            }
            ClientMsg::Solo => self.solo(),
        }
    }

    fn held_stick(&self) -> Option<Joystick> {
        self.stick
            .filter(|(_, at)| at.elapsed() < self.shared.config.stick_timeout)
            .map(|(s, _)| s)
            .filter(Joystick::engaged)
    }

    fn step(&mut self) {
        let stick = self.held_stick();
        let step = match self.run.step(stick) {
            Ok(s) => s,
            Err(e) => {
                self.error(format!("the session stopped: {e}"));
                self.set_mode(Mode::Paused);
                return;
            }
        };
        self.record(&step, stick);
        self.places.tick(self.run.ticks(), self.run.learner().len());
        let pose = self.run.pose();
        self.send(ServerMsg::Tick(Box::new(TickMsg {
            tick: step.tick.tick,
            lap: step.tick.lap,
            pose: [pose.x, pose.y, pose.heading],
            sensors: step.tick.sensors,
            action: [step.tick.action.left, step.tick.action.right],
            teacher: step.tick.under_control,
            mqe: step.mqe.map(|(s, a)| [s, a]),
            examples: self.run.learner().len(),
        })));
        if let Some(rec) = step.lap_ended {
            self.lap_ended(rec);
        }
        if self.run.learner().len() >= self.regions_at + REGIONS_EVERY {
            self.send_regions();
        }
        if self.run.done() {
            self.finish_recording();
            self.set_mode(Mode::Done);
        }
    }

    fn record(&mut self, step: &Step, stick: Option<Joystick>) {
        if matches!(self.recording, Record::NotYet) {
            let dir = self.shared.config.record_dir.join(&self.folder);
            match Recording::open(dir, self.run.config(), &self.settings.teacher) {
                Ok(r) => self.recording = Record::Open(Box::new(r)),
                Err(e) => return self.recording_failed("cannot record this session", &e),
            }
        }
        self.write("recording stopped", |r| r.tick(step, stick));
    }

    /// Writes to the open recording, if there is one; a failure is reported as `what`.
    fn write(&mut self, what: &str, f: impl FnOnce(&mut Recording) -> Result<(), TeachError>) {
        if let Record::Open(r) = &mut self.recording {
            if let Err(e) = f(r) {
                self.recording_failed(what, &e);
            }
        }
    }

    /// Reports a recording that cannot be written, once (to the log and the tab), and goes
    /// on without it: a full disk must not end a teaching session, nor flood the tab.
    fn recording_failed(&mut self, what: &str, e: &TeachError) {
        self.recording = Record::Failed;
        eprintln!(
            "coherence serve: session {} ({}): {what}: {e}; it goes on unrecorded",
            self.id, self.folder
        );
        self.error(format!(
            "{what}: {e}. The session goes on, but it is not recorded."
        ));
    }

    fn lap_ended(&mut self, rec: coherence_teach::LapRecord) {
        let ended = rec.lap;
        let examples = self.run.learner().len();
        let stop = stop_advice(&self.run, ended);
        self.send(ServerMsg::Lap(Box::new(LapMsg {
            record: rec,
            examples,
            stop,
        })));
        self.send_regions();
    }

    fn send_regions(&mut self) {
        let learner = self.run.learner();
        self.regions_at = learner.len();
        let som = learner.sensor_map().som();
        let shown = regions(learner)
            .into_iter()
            .filter(|r| r.examples >= REGION_MIN_EXAMPLES)
            .take(REGIONS_SHOWN)
            .map(|r| {
                let step = (r.members.len() / 40).max(1);
                RegionMsg {
                    text: words::describe(&r, som.node(r.node)),
                    spread: r.spread,
                    examples: r.examples,
                    points: r
                        .members
                        .iter()
                        .step_by(step)
                        .filter_map(|&k| self.places.get(k))
                        .collect(),
                }
            })
            .collect();
        self.send(ServerMsg::Regions { regions: shown });
    }

    fn solo(&mut self) {
        if let Some(ago) = self.last_solo.map(|t| t.elapsed()) {
            if ago < SOLO_EVERY {
                return self.error(format!(
                    "solo lap refused: the last one was {:.1} s ago; at most one every {} s",
                    ago.as_secs_f64(),
                    SOLO_EVERY.as_secs()
                ));
            }
        }
        if self.run.learner().is_empty() {
            return self.error(
                "nothing learned yet: teach in interactive learning before letting it drive alone"
                    .into(),
            );
        }
        self.last_solo = Some(Instant::now());
        let config = self.run.config();
        let learner = self.run.learner();
        let settings = EvalSettings {
            starts: 1,
            ..EvalSettings::default()
        };
        let eval = evaluate(
            Driven::Learned(&learner.frozen()),
            config.behavior,
            &config.arena,
            self.run.sim(),
            self.run.noise(),
            &settings,
        );
        let performance = match config.behavior {
            Behavior::WallFollowing => eval
                .performances(&self.shared.reference, &settings)
                .first()
                .copied(),
            Behavior::Wandering => None,
        };
        if let Some(run) = eval.runs.first() {
            // Foxglove draws the solo path from the recording, at the tick it was asked for.
            let tick = self.run.ticks().len() as u64;
            let path = run.path.clone();
            self.write("recording stopped", |r| r.solo_path(tick, &path));
            let msg = SoloMsg {
                path: run.path.iter().map(|&(x, y)| [x, y]).collect(),
                finished: run.finished,
                time_s: run.time_s,
                mean_wall_distance_mm: run.mean_wall_distance_mm,
                collisions: run.collisions,
                performance,
            };
            self.send(ServerMsg::Solo(Box::new(msg)));
        }
    }

    fn finish_recording(&mut self) {
        let Record::Open(mut recording) = std::mem::replace(&mut self.recording, Record::Finished)
        else {
            return;
        };
        let mut run = self.run.clone();
        let lap = match run.end_period() {
            Some(rec) => recording.lap(run.ticks().len() as u64, &rec),
            None => Ok(()),
        };
        if let Err(e) = lap.and_then(|()| recording.finish(&run.finish()).map(|_| ())) {
            self.recording_failed("finishing the recording", &e);
        }
    }
}
