//! Session recordings as MCAP, written while a session runs and read back, through the
//! session record's channels (`coherence_record::Channel`: `/pose`, `/ir`, `/stick`,
//! `/control`, `/mqe`, `/laps`, each with a JSON Schema so that Foxglove shows and plots
//! it). The session's settings are in a metadata record `session` and, for readers that see
//! only messages, in the metadata of the `/pose` channel ([`session_info`]).
//!
//! Chunks are closed and flushed every [`FLUSH_TICKS`] ticks (1 s at 10 Hz), so a crash
//! loses at most the last second: [`read_recording`] reads a file without a summary up to
//! its last whole chunk and says so in `Recording::complete`. With [`McapRecorder::with_tables`]
//! the CSV tables of the session folder are appended and flushed at the same moments.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use coherence_learn::{MqePoint, NoiseCase};
use coherence_record::foxglove::SceneGeometry;
use coherence_record::tables::LiveTables;
use coherence_record::{RecordError, RecordWriter, SessionInfo};
use coherence_sim::sensors::central_rays;
use coherence_sim::{Arena, Segment, BODY_RADIUS_MM};

use crate::behavior::Behavior;
use crate::error::TeachError;
use crate::joystick::Joystick;
use crate::run::Step;
use crate::session::{LapRecord, Session, TickRecord};
use crate::teacher::Teacher;
use crate::SessionConfig;

/// Ticks between two flushed chunks.
pub const FLUSH_TICKS: u64 = 10;

/// Writes a session's ticks to an MCAP file as they happen.
pub struct McapRecorder<W: Write + Seek> {
    writer: RecordWriter<W>,
    tables: Option<LiveTables>,
    examples: usize,
    /// The walls and the sensor range the Foxglove rays are drawn with, once added.
    view: Option<(Vec<Segment>, f64)>,
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording into `out` of a session whose settings are `info`; log times
    /// start at `start_ns`.
    pub fn new(out: W, info: &SessionInfo, start_ns: u64) -> Result<Self, TeachError> {
        Ok(Self {
            writer: RecordWriter::new(out, info, start_ns)?,
            tables: None,
            examples: 0,
            view: None,
        })
    }

    /// Also appends every row to `tables` as it is recorded.
    pub fn with_tables(mut self, tables: LiveTables) -> Self {
        self.tables = Some(tables);
        self
    }

    /// A recording of a session of `config` taught by `teacher`, with the channels
    /// Foxglove's 3D panel draws: the arena, the robot and its sensors' rays
    /// (`coherence_record::foxglove`).
    pub fn for_session(
        out: W,
        config: &SessionConfig,
        teacher: &str,
        start_ns: u64,
    ) -> Result<Self, TeachError> {
        let mut rec = Self::new(out, &session_info(config, teacher), start_ns)?;
        let walls = config.arena.walls().to_vec();
        rec.writer.add_foxglove(&SceneGeometry {
            walls: walls.iter().map(|w| [w.a.x, w.a.y, w.b.x, w.b.y]).collect(),
            body_radius_mm: BODY_RADIUS_MM,
        })?;
        rec.view = Some((walls, config.sim.sensor.range_mm));
        Ok(rec)
    }

    /// Records one tick; `stick` is what the teacher held (if anything).
    pub fn tick(&mut self, step: &Step, stick: Option<Joystick>) -> Result<(), TeachError> {
        let t = &step.tick;
        let s = stick.unwrap_or_default();
        let row = t.row();
        self.writer.write_tick(&row, (s.forward, s.turn))?;
        if let Some(tables) = &mut self.tables {
            tables.tick(&row)?;
        }
        if let Some((walls, range)) = &self.view {
            let rays = central_rays(
                walls,
                t.pose.position(),
                t.pose.heading,
                BODY_RADIUS_MM,
                *range,
            )
            .map(|(a, b)| [a.x, a.y, b.x, b.y]);
            self.writer.write_view(&row, &rays)?;
        }
        if let Some((mqe_sensor, mqe_action)) = step.mqe {
            self.examples += 1;
            let p = MqePoint {
                p: self.examples,
                lap: t.lap,
                mqe_sensor,
                mqe_action,
            };
            self.writer.write(t.tick, &p)?;
            if let Some(tables) = &mut self.tables {
                tables.mqe(&p)?;
            }
        }
        if let Some(lap) = step.lap_ended {
            self.lap(t.tick, &lap)?;
        }
        if (t.tick + 1) % FLUSH_TICKS == 0 {
            self.writer.flush()?;
            if let Some(tables) = &mut self.tables {
                tables.flush()?;
            }
        }
        Ok(())
    }

    /// Records a period that ended outside a tick (e.g. cut short by the teacher).
    pub fn lap(&mut self, tick: u64, lap: &LapRecord) -> Result<(), TeachError> {
        self.writer.write(tick, lap)?;
        if let Some(tables) = &mut self.tables {
            tables.lap(lap)?;
        }
        Ok(())
    }

    /// Records the path of a solo run through `points` (mm), logged at `tick`: drawn by
    /// Foxglove when the recording has its channels ([`McapRecorder::for_session`]).
    pub fn solo_path(&mut self, tick: u64, points: &[(f64, f64)]) -> Result<(), TeachError> {
        Ok(self.writer.write_solo_path(tick, points)?)
    }

    /// Writes the summary section and the footer; returns the inner writer.
    pub fn finish(self) -> Result<W, TeachError> {
        Ok(self.writer.finish()?)
    }
}

/// A recording read back, its ticks as the session's.
pub type Recording = coherence_record::Recording<TickRecord>;

/// Reads an MCAP recording written by [`McapRecorder`] (see
/// `coherence_record::read_recording`).
pub fn read_recording(bytes: &[u8]) -> Result<Recording, TeachError> {
    Ok(coherence_record::read_recording(bytes)?.map_ticks(TickRecord::from_row))
}

/// The settings of a recording of `config`, taught by `teacher`.
pub fn session_info(config: &SessionConfig, teacher: &str) -> SessionInfo {
    SessionInfo {
        behavior: config.behavior.name().to_string(),
        case: config.case.number(),
        arena: config.arena.name().to_string(),
        teacher: teacher.to_string(),
        seed: config.seed,
        laps: config.laps,
        feed_teleop: config.feed_teleop,
        tick_s: config.sim.dt_s,
        learner: config.learner.clone(),
        noise: config.noise.clone(),
    }
}

/// The session configuration a recording's `session` metadata describes. Its arena must be
/// a built-in one: a recording names its arena but does not hold it, and an arena taken
/// for another would give a session that was never taught.
pub fn config_from_info(info: &BTreeMap<String, String>) -> Result<SessionConfig, TeachError> {
    let info = SessionInfo::from_metadata(info)?;
    let bad = |field, expected: String| TeachError::Record(RecordError::Field { field, expected });
    let behavior = Behavior::from_name(&info.behavior).ok_or_else(|| {
        bad(
            "behavior",
            format!("{}, not '{}'", Behavior::expected(), info.behavior),
        )
    })?;
    let case = NoiseCase::from_number(info.case)
        .ok_or_else(|| bad("case", format!("1, 2, 3 or 4, not {}", info.case)))?;
    let arena = Arena::builtin(&info.arena).ok_or_else(|| {
        bad(
            "arena",
            format!(
                "a built-in arena ({}), not '{}'",
                coherence_sim::builtin_names().join(", "),
                info.arena
            ),
        )
    })?;
    let mut config = SessionConfig::new(behavior, case, info.seed);
    config.laps = info.laps;
    config.feed_teleop = info.feed_teleop;
    config.learner = info.learner;
    config.noise = info.noise;
    config.sim.dt_s = info.tick_s;
    config.arena = arena;
    Ok(config)
}

/// Runs a whole session with `teacher`, recording it into `recorder` as it goes;
/// `progress(period, tick)` is called every tick.
pub fn run_recorded<W: Write + Seek>(
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    progress: &mut dyn FnMut(u32, u64),
    recorder: &mut McapRecorder<W>,
) -> Result<Session, TeachError> {
    crate::run::drive(config, teacher, &mut |_, step, stick| {
        progress(step.tick.lap, step.tick.tick);
        recorder.tick(step, stick)
    })
}

/// Runs a whole session with `teacher` as [`run_recorded`] does, recording it into a new
/// file at `path` (log times from 0, so that the same flags give the same file); `teacher`
/// names who taught in the recording.
pub fn run_recorded_to_file(
    path: &std::path::Path,
    config: &SessionConfig,
    teacher: &mut dyn Teacher,
    taught_by: &str,
    progress: &mut dyn FnMut(u32, u64),
) -> Result<Session, TeachError> {
    let failed = |e: std::io::Error| TeachError::File {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let file = std::fs::File::create(path).map_err(failed)?;
    let mut recorder =
        McapRecorder::for_session(std::io::BufWriter::new(file), config, taught_by, 0)?;
    let session = run_recorded(config, teacher, progress, &mut recorder)?;
    recorder.finish()?.flush().map_err(failed)?;
    Ok(session)
}
