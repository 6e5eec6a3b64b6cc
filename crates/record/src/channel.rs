//! The channels of a recording: each [`Channel`] has one topic and one message type
//! ([`Message`]), and its JSON Schema (`jsonschema` encoding, so that Foxglove shows and plots
//! it) is derived from that type rather than re-listed by hand.
//!
//! Channels: `/pose` (pose before the tick's command, clearance, contact), `/ir` (the eight
//! readings as the learner saw them), `/stick` (the teacher's stick, if held, and the
//! executed command), `/control` (whether the tick is an example), `/mqe` (both maps' MQE
//! after each example) and `/laps` (each period's summary as it ends).

use coherence_learn::MqePoint;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::rows::LapRecord;

/// A channel of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Channel {
    /// [`PoseMsg`].
    Pose,
    /// [`IrMsg`].
    Ir,
    /// [`StickMsg`].
    Stick,
    /// [`ControlMsg`].
    Control,
    /// [`MqePoint`].
    Mqe,
    /// [`LapRecord`].
    Laps,
}

impl Channel {
    /// Every channel, in the order a recording declares them.
    pub const ALL: [Channel; 6] = [
        Channel::Pose,
        Channel::Ir,
        Channel::Stick,
        Channel::Control,
        Channel::Mqe,
        Channel::Laps,
    ];

    /// The topic.
    pub fn topic(self) -> &'static str {
        match self {
            Channel::Pose => "/pose",
            Channel::Ir => "/ir",
            Channel::Stick => "/stick",
            Channel::Control => "/control",
            Channel::Mqe => "/mqe",
            Channel::Laps => "/laps",
        }
    }

    /// The channel of `topic`, if it is one.
    pub fn of_topic(topic: &str) -> Option<Channel> {
        Self::ALL.into_iter().find(|c| c.topic() == topic)
    }

    /// The schema's name.
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Pose => "coherence.Pose",
            Channel::Ir => "coherence.Ir",
            Channel::Stick => "coherence.Stick",
            Channel::Control => "coherence.Control",
            Channel::Mqe => "coherence.Mqe",
            Channel::Laps => "coherence.Lap",
        }
    }

    /// The JSON Schema of the channel's messages.
    pub fn schema(self) -> String {
        match self {
            Channel::Pose => schema_of::<PoseMsg>(),
            Channel::Ir => schema_of::<IrMsg>(),
            Channel::Stick => schema_of::<StickMsg>(),
            Channel::Control => schema_of::<ControlMsg>(),
            Channel::Mqe => schema_of::<MqePoint>(),
            Channel::Laps => schema_of::<LapRecord>(),
        }
    }
}

/// A message type of a recording: its channel, and a sample whose serialized form has every
/// field with a value of the field's JSON type, from which the schema is derived.
pub trait Message: Serialize + DeserializeOwned {
    /// The channel it goes on.
    const CHANNEL: Channel;
    /// A value with every field present.
    fn sample() -> Self;
}

/// `/pose`: the pose before the tick's command, the clearance and contact.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct PoseMsg {
    pub tick: u64,
    pub lap: u32,
    pub x_mm: f64,
    pub y_mm: f64,
    pub heading_rad: f64,
    pub clearance_mm: f64,
    pub collided: bool,
}

/// `/ir`: the eight readings as the learner saw them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct IrMsg {
    pub tick: u64,
    pub readings: [f64; 8],
}

/// `/stick`: the teacher's stick (zero when not held) and the executed command.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct StickMsg {
    pub tick: u64,
    pub forward: f64,
    pub turn: f64,
    pub left: f64,
    pub right: f64,
}

/// `/control`: whether the tick is an example.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct ControlMsg {
    pub tick: u64,
    pub under_control: bool,
    /// Whether the held stick was a correction (what interventions count); recordings made
    /// before it was recorded lack it, and then it equals `under_control`.
    #[serde(default)]
    pub correcting: Option<bool>,
}

/// Message types whose default value already has every field present.
macro_rules! sampled_by_default {
    ($($ty:ty => $channel:ident),* $(,)?) => {
        $(impl Message for $ty {
            const CHANNEL: Channel = Channel::$channel;
            fn sample() -> Self {
                Self::default()
            }
        })*
    };
}

sampled_by_default!(PoseMsg => Pose, IrMsg => Ir, StickMsg => Stick, LapRecord => Laps);

impl Message for ControlMsg {
    const CHANNEL: Channel = Channel::Control;
    fn sample() -> Self {
        Self {
            correcting: Some(false),
            ..Self::default()
        }
    }
}

impl Message for MqePoint {
    const CHANNEL: Channel = Channel::Mqe;
    fn sample() -> Self {
        Self {
            p: 0,
            lap: 0,
            mqe_sensor: 0.0,
            mqe_action: 0.0,
        }
    }
}

/// The JSON Schema of one serialized value: integers (serde writes unsigned fields without a
/// fraction), numbers, booleans, and fixed-length arrays of them.
fn type_of(v: &Value) -> Value {
    match v {
        Value::Bool(_) => json!({ "type": "boolean" }),
        Value::Number(n) if n.is_f64() => json!({ "type": "number" }),
        Value::Number(_) => json!({ "type": "integer" }),
        Value::Array(items) => {
            let item = items.first().map_or(json!({ "type": "number" }), type_of);
            json!({
                "type": "array", "items": item, "minItems": items.len(), "maxItems": items.len()
            })
        }
        other => unreachable!("recorded messages hold numbers and flags, not {other}"),
    }
}

/// The schema of `M`, from the fields its sample serializes to.
fn schema_of<M: Message>() -> String {
    let sample = serde_json::to_value(M::sample())
        .unwrap_or_else(|e| unreachable!("a recorded message serializes: {e}"));
    let Value::Object(fields) = sample else {
        unreachable!("recorded messages are structs")
    };
    let properties: serde_json::Map<String, Value> = fields
        .iter()
        .map(|(k, v)| (k.clone(), type_of(v)))
        .collect();
    let required: Vec<&String> = fields.keys().collect();
    json!({
        "title": M::CHANNEL.schema_name(),
        "type": "object",
        "properties": properties,
        "required": required,
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_a_schema_that_requires_its_fields() {
        for c in Channel::ALL {
            let s: Value = serde_json::from_str(&c.schema()).unwrap();
            assert_eq!(s["title"], c.schema_name());
            assert_eq!(Channel::of_topic(c.topic()), Some(c));
            let props = s["properties"].as_object().unwrap();
            assert_eq!(s["required"].as_array().unwrap().len(), props.len());
        }
        let pose: Value = serde_json::from_str(&Channel::Pose.schema()).unwrap();
        assert_eq!(pose["properties"]["tick"]["type"], "integer");
        assert_eq!(pose["properties"]["x_mm"]["type"], "number");
        assert_eq!(pose["properties"]["collided"]["type"], "boolean");
        let ir: Value = serde_json::from_str(&Channel::Ir.schema()).unwrap();
        assert_eq!(ir["properties"]["readings"]["maxItems"], 8);
        let control: Value = serde_json::from_str(&Channel::Control.schema()).unwrap();
        assert_eq!(control["properties"]["correcting"]["type"], "boolean");
    }
}
