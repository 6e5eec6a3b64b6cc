//! Session recordings as MCAP: one JSON message per channel and tick, each channel with a
//! JSON Schema (`jsonschema` encoding) so that Foxglove shows and plots it, and a summary
//! section (statistics, channel and chunk indexes) written when the recording is finished.
//!
//! Channels: `/pose` (pose before the tick's command, clearance, contact), `/ir` (the eight
//! readings as the learner saw them), `/stick` (the teacher's stick, if held, and the
//! executed command), `/control` (whether the tick is an example), `/mqe` (both maps' MQE
//! after each example) and `/laps` (each period's summary as it ends). The session's settings
//! are in a metadata record `session` and, for readers that see only messages, in the
//! metadata of the `/pose` channel.
//!
//! Chunks are closed and flushed every [`FLUSH_TICKS`] ticks (1 s at 10 Hz), so a crash
//! loses at most the last second: [`read_recording`] reads a file without a summary up to
//! its last whole chunk and says so in [`Recording::complete`].
//!
//! Log times are `start_ns` (chosen by the caller: wall clock for a person's session, 0 for
//! reproducible records) plus the tick's simulated time.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use coherence_learn::guard::catch_quietly;
use coherence_learn::{Action, MqePoint};
use coherence_sim::Pose;
use serde::{Deserialize, Serialize};

use crate::error::TeachError;
use crate::joystick::Joystick;
use crate::session::{LapRecord, Step, TickRecord};

/// Ticks between two flushed chunks.
pub const FLUSH_TICKS: u64 = 10;

/// The channels every recording has, in the order they are declared.
pub const TOPICS: [&str; 6] = ["/pose", "/ir", "/stick", "/control", "/mqe", "/laps"];

#[derive(Serialize, Deserialize)]
struct PoseMsg {
    tick: u64,
    lap: u32,
    x_mm: f64,
    y_mm: f64,
    heading_rad: f64,
    clearance_mm: f64,
    collided: bool,
}

#[derive(Serialize, Deserialize)]
struct IrMsg {
    tick: u64,
    readings: [f64; 8],
}

#[derive(Serialize, Deserialize)]
struct StickMsg {
    tick: u64,
    forward: f64,
    turn: f64,
    left: f64,
    right: f64,
}

#[derive(Serialize, Deserialize)]
struct ControlMsg {
    tick: u64,
    under_control: bool,
    /// Whether the held stick was a correction (what interventions count).
    #[serde(default)]
    correcting: Option<bool>,
}

fn number_schema(title: &str, fields: &[(&str, &str)]) -> String {
    let props: serde_json::Map<String, serde_json::Value> = fields
        .iter()
        .map(|(name, ty)| {
            let v = match *ty {
                "array8" => serde_json::json!({
                    "type": "array", "items": {"type": "number"}, "minItems": 8, "maxItems": 8
                }),
                t => serde_json::json!({ "type": t }),
            };
            ((*name).to_string(), v)
        })
        .collect();
    let required: Vec<&str> = fields.iter().map(|(n, _)| *n).collect();
    serde_json::json!({
        "title": title,
        "type": "object",
        "properties": props,
        "required": required,
    })
    .to_string()
}

fn schemas() -> [(&'static str, String); 6] {
    [
        (
            "coherence.Pose",
            number_schema(
                "coherence.Pose",
                &[
                    ("tick", "integer"),
                    ("lap", "integer"),
                    ("x_mm", "number"),
                    ("y_mm", "number"),
                    ("heading_rad", "number"),
                    ("clearance_mm", "number"),
                    ("collided", "boolean"),
                ],
            ),
        ),
        (
            "coherence.Ir",
            number_schema(
                "coherence.Ir",
                &[("tick", "integer"), ("readings", "array8")],
            ),
        ),
        (
            "coherence.Stick",
            number_schema(
                "coherence.Stick",
                &[
                    ("tick", "integer"),
                    ("forward", "number"),
                    ("turn", "number"),
                    ("left", "number"),
                    ("right", "number"),
                ],
            ),
        ),
        (
            "coherence.Control",
            number_schema(
                "coherence.Control",
                &[
                    ("tick", "integer"),
                    ("under_control", "boolean"),
                    ("correcting", "boolean"),
                ],
            ),
        ),
        (
            "coherence.Mqe",
            number_schema(
                "coherence.Mqe",
                &[
                    ("p", "integer"),
                    ("lap", "integer"),
                    ("mqe_sensor", "number"),
                    ("mqe_action", "number"),
                ],
            ),
        ),
        (
            "coherence.Lap",
            number_schema(
                "coherence.Lap",
                &[
                    ("lap", "integer"),
                    ("interventions", "integer"),
                    ("examples", "integer"),
                    ("prediction_sensor", "number"),
                    ("prediction_action", "number"),
                    ("lap_time_s", "number"),
                    ("mean_wall_distance_mm", "number"),
                    ("collisions", "integer"),
                    ("finished", "boolean"),
                ],
            ),
        ),
    ]
}

fn mcap_err(what: &'static str) -> impl Fn(mcap::McapError) -> TeachError {
    move |source| TeachError::Mcap { what, source }
}

/// Writes a session's ticks to an MCAP file as they happen.
pub struct McapRecorder<W: Write + Seek> {
    writer: mcap::Writer<W>,
    channels: [u16; 6],
    sequence: u32,
    start_ns: u64,
    dt_ns: u64,
    examples: usize,
}

impl<W: Write + Seek> McapRecorder<W> {
    /// Starts a recording into `out`. `info` (behaviour, case, arena, teacher, seed …) goes
    /// into the `session` metadata; `dt_s` is the tick length.
    pub fn new(
        out: W,
        info: &BTreeMap<String, String>,
        start_ns: u64,
        dt_s: f64,
    ) -> Result<Self, TeachError> {
        let e = mcap_err("starting the recording");
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .create(out)
            .map_err(&e)?;
        let mut channels = [0u16; 6];
        for (i, ((name, schema), topic)) in schemas().iter().zip(TOPICS).enumerate() {
            let id = writer
                .add_schema(name, "jsonschema", schema.as_bytes())
                .map_err(&e)?;
            let meta = if i == 0 {
                info.clone()
            } else {
                BTreeMap::new()
            };
            channels[i] = writer.add_channel(id, topic, "json", &meta).map_err(&e)?;
        }
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "session".into(),
                metadata: info.clone(),
            })
            .map_err(&e)?;
        Ok(Self {
            writer,
            channels,
            sequence: 0,
            start_ns,
            dt_ns: (dt_s * 1e9).round() as u64,
            examples: 0,
        })
    }

    fn put<T: Serialize>(&mut self, channel: usize, tick: u64, msg: &T) -> Result<(), TeachError> {
        let data = serde_json::to_vec(msg).map_err(|e| TeachError::Recording {
            message: format!("encoding a {} message: {e}", TOPICS[channel]),
        })?;
        let time = self.start_ns + tick * self.dt_ns;
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: self.channels[channel],
                    sequence: self.sequence,
                    log_time: time,
                    publish_time: time,
                },
                &data,
            )
            .map_err(mcap_err("writing a message"))
    }

    /// Records one tick; `stick` is what the teacher held (if anything).
    pub fn tick(&mut self, step: &Step, stick: Option<Joystick>) -> Result<(), TeachError> {
        let t = &step.tick;
        self.put(
            0,
            t.tick,
            &PoseMsg {
                tick: t.tick,
                lap: t.lap,
                x_mm: t.pose.x,
                y_mm: t.pose.y,
                heading_rad: t.pose.heading,
                clearance_mm: t.clearance_mm,
                collided: t.collided,
            },
        )?;
        self.put(
            1,
            t.tick,
            &IrMsg {
                tick: t.tick,
                readings: t.sensors,
            },
        )?;
        let s = stick.unwrap_or_default();
        self.put(
            2,
            t.tick,
            &StickMsg {
                tick: t.tick,
                forward: s.forward,
                turn: s.turn,
                left: t.action.left,
                right: t.action.right,
            },
        )?;
        self.put(
            3,
            t.tick,
            &ControlMsg {
                tick: t.tick,
                under_control: t.under_control,
                correcting: Some(t.correcting),
            },
        )?;
        if let Some((mqe_sensor, mqe_action)) = step.mqe {
            self.examples += 1;
            let p = MqePoint {
                p: self.examples,
                lap: t.lap,
                mqe_sensor,
                mqe_action,
            };
            self.put(4, t.tick, &p)?;
        }
        if let Some(lap) = step.lap_ended {
            self.lap(t.tick, &lap)?;
        }
        if (t.tick + 1) % FLUSH_TICKS == 0 {
            self.writer.flush().map_err(mcap_err("flushing a chunk"))?;
        }
        Ok(())
    }

    /// Records a period that ended outside a tick (e.g. cut short by the teacher).
    pub fn lap(&mut self, tick: u64, lap: &LapRecord) -> Result<(), TeachError> {
        self.put(5, tick, lap)
    }

    /// Writes the summary section and the footer; returns the inner writer.
    pub fn finish(mut self) -> Result<W, TeachError> {
        self.writer
            .finish()
            .map_err(mcap_err("finishing the recording"))?;
        Ok(self.writer.into_inner())
    }
}

/// A recording read back.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The `session` settings.
    pub info: BTreeMap<String, String>,
    /// Every tick.
    pub ticks: Vec<TickRecord>,
    /// MQE after every example, as recorded.
    pub mqe: Vec<MqePoint>,
    /// Period summaries, as recorded when each ended.
    pub laps: Vec<LapRecord>,
    /// Whether the file ends with its summary and footer (false: the recording was cut off,
    /// e.g. by a crash; what was read is every whole chunk before the cut).
    pub complete: bool,
}

#[derive(Default)]
struct Partial {
    pose: Option<PoseMsg>,
    ir: Option<[f64; 8]>,
    action: Option<Action>,
    control: Option<(bool, bool)>,
}

fn parse<'a, T: Deserialize<'a>>(topic: &str, seq: u32, data: &'a [u8]) -> Result<T, TeachError> {
    serde_json::from_slice(data).map_err(|e| TeachError::Recording {
        message: format!("{topic} message {seq}: {e}"),
    })
}

/// What a recording the `mcap` crate cannot make sense of is reported as.
fn damaged() -> TeachError {
    TeachError::Recording {
        message: "the recording is damaged: the MCAP reader could not make sense of it".into(),
    }
}

/// Reads an MCAP recording written by [`McapRecorder`].
///
/// The `mcap` crate's reader can panic on a damaged file (fuzzing found a length
/// underflow in its linear reader after a single flipped byte), so every call into it is
/// guarded: a panic there is caught, without printing it, and reported as a damaged
/// recording, not a crash. This crate's own code is not guarded, so a bug in it still shows.
pub fn read_recording(bytes: &[u8]) -> Result<Recording, TeachError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(TeachError::Recording {
            message: "not an MCAP file (it does not start with the MCAP magic bytes)".into(),
        });
    }
    let complete = catch_quietly(|| mcap::read::footer(bytes).is_ok()).ok_or_else(damaged)?;
    let mut stream = catch_quietly(|| mcap::MessageStream::new(bytes))
        .ok_or_else(damaged)?
        .map_err(mcap_err("reading the recording"))?;
    let mut info = BTreeMap::new();
    let mut partial: BTreeMap<u64, Partial> = BTreeMap::new();
    let (mut mqe, mut laps) = (Vec::new(), Vec::new());
    while let Some(message) = catch_quietly(|| stream.next()).ok_or_else(damaged)? {
        let m = match message {
            Ok(m) => m,
            // A cut-off file ends in a broken record; everything before it stands.
            Err(_) if !complete => break,
            Err(e) => return Err(mcap_err("reading a message")(e)),
        };
        let (topic, seq, data) = (m.channel.topic.as_str(), m.sequence, &m.data[..]);
        match topic {
            "/pose" => {
                if info.is_empty() {
                    info = m.channel.metadata.clone();
                }
                let p: PoseMsg = parse(topic, seq, data)?;
                let tick = p.tick;
                partial.entry(tick).or_default().pose = Some(p);
            }
            "/ir" => {
                let p: IrMsg = parse(topic, seq, data)?;
                partial.entry(p.tick).or_default().ir = Some(p.readings);
            }
            "/stick" => {
                let p: StickMsg = parse(topic, seq, data)?;
                partial.entry(p.tick).or_default().action = Some(Action {
                    left: p.left,
                    right: p.right,
                });
            }
            "/control" => {
                let p: ControlMsg = parse(topic, seq, data)?;
                let correcting = p.correcting.unwrap_or(p.under_control);
                partial.entry(p.tick).or_default().control = Some((p.under_control, correcting));
            }
            "/mqe" => mqe.push(parse::<MqePoint>(topic, seq, data)?),
            "/laps" => laps.push(parse::<LapRecord>(topic, seq, data)?),
            other => {
                return Err(TeachError::Recording {
                    message: format!("message {seq} on unknown channel {other}"),
                })
            }
        }
    }
    let mut ticks = Vec::with_capacity(partial.len());
    for (tick, p) in partial {
        let whole = p.pose.is_some() && p.ir.is_some() && p.action.is_some() && p.control.is_some();
        if !complete && !whole {
            // A cut-off file may end inside a tick: what came before it stands.
            break;
        }
        let missing = |what: &str| TeachError::Recording {
            message: format!("tick {tick} has no {what} message"),
        };
        let pose = p.pose.ok_or_else(|| missing("/pose"))?;
        let (under_control, correcting) = p.control.ok_or_else(|| missing("/control"))?;
        ticks.push(TickRecord {
            tick,
            lap: pose.lap,
            pose: Pose {
                x: pose.x_mm,
                y: pose.y_mm,
                heading: pose.heading_rad,
            },
            sensors: p.ir.ok_or_else(|| missing("/ir"))?,
            action: p.action.ok_or_else(|| missing("/stick"))?,
            under_control,
            correcting,
            collided: pose.collided,
            clearance_mm: pose.clearance_mm,
        });
    }
    Ok(Recording {
        info,
        ticks,
        mqe,
        laps,
        complete,
    })
}

/// The `session` metadata of a recording of `config`, taught by `teacher`.
pub fn session_info(config: &crate::SessionConfig, teacher: &str) -> BTreeMap<String, String> {
    let learner = serde_json::to_string(&config.learner).unwrap_or_default();
    let noise = serde_json::to_string(&config.noise).unwrap_or_default();
    [
        ("behavior", config.behavior.name().to_string()),
        ("case", config.case.number().to_string()),
        ("arena", config.arena.name().to_string()),
        ("teacher", teacher.to_string()),
        ("seed", config.seed.to_string()),
        ("laps", config.laps.to_string()),
        ("feed_teleop", config.feed_teleop.to_string()),
        ("dt_s", config.sim.dt_s.to_string()),
        ("learner", learner),
        ("noise", noise),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect()
}

/// The session configuration a recording's `session` metadata describes (the arena is the
/// built-in one of that name, else `paper`: replaying needs only the recorded ticks).
pub fn config_from_info(
    info: &BTreeMap<String, String>,
) -> Result<crate::SessionConfig, TeachError> {
    let field = |key: &str| {
        info.get(key).ok_or_else(|| TeachError::Recording {
            message: format!("session metadata has no '{key}'"),
        })
    };
    let bad = |key: &str, want: &str| TeachError::Recording {
        message: format!("session metadata '{key}': expected {want}"),
    };
    let behavior = crate::Behavior::from_name(field("behavior")?)
        .ok_or_else(|| bad("behavior", &crate::Behavior::expected()))?;
    let case = field("case")?
        .parse::<u8>()
        .ok()
        .and_then(coherence_learn::NoiseCase::from_number)
        .ok_or_else(|| bad("case", "1, 2, 3 or 4"))?;
    let seed = field("seed")?
        .parse()
        .map_err(|_| bad("seed", "an unsigned integer"))?;
    let mut config = crate::SessionConfig::new(behavior, case, seed);
    config.laps = field("laps")?
        .parse()
        .map_err(|_| bad("laps", "an unsigned integer"))?;
    config.feed_teleop = field("feed_teleop")?
        .parse()
        .map_err(|_| bad("feed_teleop", "true or false"))?;
    config.learner = serde_json::from_str(field("learner")?)
        .map_err(|e| bad("learner", &format!("learner settings as JSON ({e})")))?;
    config.noise = serde_json::from_str(field("noise")?)
        .map_err(|e| bad("noise", &format!("noise settings as JSON ({e})")))?;
    let dt: f64 = field("dt_s")?
        .parse()
        .map_err(|_| bad("dt_s", "a number"))?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(bad("dt_s", "a positive number of seconds"));
    }
    config.sim.dt_s = dt;
    if let Some(arena) = coherence_sim::Arena::builtin(field("arena")?) {
        config.arena = arena;
    }
    Ok(config)
}
