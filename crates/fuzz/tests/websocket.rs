//! WebSocket client messages: every message kind with fields of the right and the wrong
//! types, out-of-range and non-finite numbers, unknown fields and types, nesting and plain
//! garbage. `parse` returns a message or an error that says what was expected, never a panic,
//! and a stick it accepts holds finite numbers.

use coherence_server::{parse, ClientMsg};
use proptest::prelude::*;
use serde_json::{json, Value};

/// A JSON value of any type, sometimes deeply nested.
fn any_json() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<f64>().prop_map(|v| json!(v)),
        any::<i64>().prop_map(Value::from),
        "[ -~]{0,12}".prop_map(Value::from),
    ];
    leaf.prop_recursive(4, 32, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::from),
            prop::collection::btree_map("[a-z]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// A message object: a known or unknown type, the fields it needs (with good or bad values),
/// sometimes a field too many.
fn message() -> impl Strategy<Value = String> {
    let kind = prop::sample::select(vec![
        "stick", "start", "pause", "resume", "reset", "solo", "hello", "", "STICK",
    ]);
    let number = prop_oneof![
        4 => -2.0f64..2.0,
        1 => prop::sample::select(vec![1e308, -1e308, 0.0]),
    ];
    (
        kind,
        number.clone(),
        number,
        any_json(),
        prop::option::weighted(0.2, ("[a-z]{1,6}", any_json())),
        any::<u8>(),
    )
        .prop_map(|(kind, forward, turn, odd, extra, pick)| {
            let mut m = serde_json::Map::new();
            m.insert("type".into(), kind.into());
            match kind {
                "stick" => {
                    m.insert("forward".into(), json!(forward));
                    m.insert(
                        "turn".into(),
                        if pick % 5 == 0 {
                            odd.clone()
                        } else {
                            json!(turn)
                        },
                    );
                }
                "start" => {
                    let mode = ["teleop", "interactive", "both"][usize::from(pick) % 3];
                    m.insert("mode".into(), mode.into());
                }
                "reset" => {
                    m.insert(
                        "behavior".into(),
                        ["wall-following", "wandering", "x"][usize::from(pick) % 3].into(),
                    );
                    m.insert("case".into(), json!(pick % 6));
                    m.insert("arena".into(), "paper".into());
                    m.insert(
                        "teacher".into(),
                        if pick % 7 == 0 {
                            odd.clone()
                        } else {
                            "ann".into()
                        },
                    );
                }
                _ => {}
            }
            if let Some((k, v)) = extra {
                m.insert(k, v);
            }
            let text = Value::Object(m).to_string();
            // Sometimes the text itself is broken: cut, or with a non-finite literal.
            match pick % 11 {
                0 => text.chars().take(usize::from(pick) % 20).collect(),
                1 => text.replacen(&format!("{forward}"), "NaN", 1),
                _ => text,
            }
        })
}

fn input() -> impl Strategy<Value = String> {
    prop_oneof![
        6 => message(),
        1 => any_json().prop_map(|v| v.to_string()),
        1 => "\\PC{0,64}",
    ]
}

#[test]
fn websocket_messages_never_panic_and_accepted_sticks_are_finite() {
    coherence_fuzz::explore("websocket", input(), |text| {
        match parse(&text) {
            Ok(ClientMsg::Stick { forward, turn }) => {
                prop_assert!(forward.is_finite() && turn.is_finite(), "{text}");
            }
            Ok(_) => {}
            Err(e) => prop_assert!(!e.is_empty()),
        }
        Ok(())
    });
}

#[test]
fn the_generator_makes_messages_the_server_accepts_too() {
    let accepted = coherence_fuzz::sample(&input(), 500)
        .iter()
        .filter(|t| parse(t).is_ok())
        .count();
    assert!(
        accepted >= 50,
        "only {accepted} of 500 generated messages parse"
    );
}
