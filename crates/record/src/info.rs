//! The settings a recording carries: its `session` metadata record and the metadata of its
//! `/pose` channel (for readers that see only messages). MCAP metadata is a map of strings;
//! this is its one typed reading and writing.

use std::collections::BTreeMap;

use coherence_learn::{LearnerConfig, NoiseParams};

use crate::about::{SessionJson, TaughtBy};
use crate::error::RecordError;
use crate::rows::check_tick_s;

/// A recording's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionInfo {
    /// Behaviour taught, by its name.
    pub behavior: String,
    /// Noise case 1..4.
    pub case: u8,
    /// The arena's name.
    pub arena: String,
    /// Who taught it (a person's name, or what kind of synthetic teacher).
    pub teacher: String,
    /// Seed of every random draw.
    pub seed: u64,
    /// Interactive laps after the teleoperation lap.
    pub laps: u32,
    /// Whether the learner learned from the teleoperation lap.
    pub feed_teleop: bool,
    /// The control tick, seconds.
    pub tick_s: f64,
    /// The learner's settings.
    pub learner: LearnerConfig,
    /// The noise's settings.
    pub noise: NoiseParams,
}

/// The key recordings made before the tick was called `tick_s` everywhere used for it.
const LEGACY_TICK_KEY: &str = "dt_s";

impl SessionInfo {
    /// The metadata map.
    pub fn to_metadata(&self) -> BTreeMap<String, String> {
        let json = |v: Result<String, serde_json::Error>| {
            v.unwrap_or_else(|e| unreachable!("settings of plain numbers serialize: {e}"))
        };
        [
            ("behavior", self.behavior.clone()),
            ("case", self.case.to_string()),
            ("arena", self.arena.clone()),
            ("teacher", self.teacher.clone()),
            ("seed", self.seed.to_string()),
            ("laps", self.laps.to_string()),
            ("feed_teleop", self.feed_teleop.to_string()),
            ("tick_s", self.tick_s.to_string()),
            ("learner", json(serde_json::to_string(&self.learner))),
            ("noise", json(serde_json::to_string(&self.noise))),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
    }

    /// Reads the metadata map, naming the first key that is missing or malformed.
    pub fn from_metadata(info: &BTreeMap<String, String>) -> Result<Self, RecordError> {
        let field = |key: &'static str| {
            info.get(key).ok_or_else(|| RecordError::Field {
                field: key,
                expected: "a value (the recording's metadata has none)".into(),
            })
        };
        let bad = |field: &'static str, expected: String| RecordError::Field { field, expected };
        let parse = |key: &'static str, want: &str| {
            let text = field(key)?;
            Ok::<_, RecordError>((text, format!("{want}, not '{text}'")))
        };
        let (t, want) = parse("case", "a noise case 1, 2, 3 or 4")?;
        let case = t
            .parse::<u8>()
            .ok()
            .filter(|c| (1..=4).contains(c))
            .ok_or_else(|| bad("case", want))?;
        let (t, want) = parse("seed", "an unsigned integer")?;
        let seed = t.parse().map_err(|_| bad("seed", want))?;
        let (t, want) = parse("laps", "an unsigned integer")?;
        let laps = t.parse().map_err(|_| bad("laps", want))?;
        let (t, want) = parse("feed_teleop", "true or false")?;
        let feed_teleop = t.parse().map_err(|_| bad("feed_teleop", want))?;
        let tick = info
            .get("tick_s")
            .or_else(|| info.get(LEGACY_TICK_KEY))
            .ok_or_else(|| {
                bad(
                    "tick_s",
                    "a value (the recording's metadata has none)".into(),
                )
            })?;
        let tick_s = tick
            .parse::<f64>()
            .map_err(|_| bad("tick_s", format!("a number of seconds, not '{tick}'")))
            .and_then(check_tick_s)?;
        let learner = serde_json::from_str(field("learner")?)
            .map_err(|e| bad("learner", format!("learner settings as JSON ({e})")))?;
        let noise = serde_json::from_str(field("noise")?)
            .map_err(|e| bad("noise", format!("noise settings as JSON ({e})")))?;
        Ok(Self {
            behavior: field("behavior")?.clone(),
            case,
            arena: field("arena")?.clone(),
            teacher: info.get("teacher").cloned().unwrap_or_default(),
            seed,
            laps,
            feed_teleop,
            tick_s,
            learner,
            noise,
        })
    }

    /// The `session.json` of the session folder this recording belongs to (a person taught
    /// it at the browser UI).
    pub fn about(&self) -> SessionJson {
        SessionJson {
            arena: Some(self.arena.clone()),
            behavior: Some(self.behavior.clone()),
            case: Some(self.case),
            feed_teleop: self.feed_teleop,
            laps: Some(self.laps),
            seed: Some(self.seed),
            tick_s: Some(self.tick_s),
            ..SessionJson::default()
        }
        .taught_by(TaughtBy::Person {
            name: &self.teacher,
        })
    }
}
