//! A recorded teaching session as a LeRobot-style Parquet data set.
//!
//! One row per example (tick under teacher control) of `examples.csv`: `observation.state`
//! (the 8 IR readings as the learner saw them, float32 list), `action` (the two wheel speeds,
//! float32 list), `timestamp` (s from the episode start), `frame_index` (within the episode),
//! `episode_index` (the lap), `index` (global), `task_index` (0), and the session's `teacher`
//! (expertise) and `case` from `session.json` when present.

use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{Float32Builder, ListBuilder};
use arrow_array::{ArrayRef, Float32Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;

use crate::error::AnalyzeError;
use crate::input::{read_csv, session_spec};

/// Parquet bytes of the session in `dir`, and the number of rows.
pub fn lerobot_parquet(dir: &Path) -> Result<(Vec<u8>, usize), AnalyzeError> {
    let examples = dir.join("examples.csv");
    let mut spec = session_spec();
    spec.order = Some("tick".into());
    let table = read_csv(&examples, &spec)?;
    let (teacher, case) = match std::fs::read_to_string(dir.join("session.json")) {
        Ok(text) => {
            let v: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| AnalyzeError::Io {
                    file: dir.join("session.json").display().to_string(),
                    message: e.to_string(),
                })?;
            (
                v["expertise"]
                    .as_f64()
                    .map(|e| format!("synthetic expertise {e:.2}"))
                    .unwrap_or_default(),
                v["case"].as_i64().unwrap_or(0),
            )
        }
        Err(_) => (String::new(), 0),
    };
    let n = table.len();
    let list = |values: &[f64], dim: usize| -> ArrayRef {
        let mut b = ListBuilder::new(Float32Builder::new()).with_field(Arc::new(Field::new(
            "item",
            DataType::Float32,
            false,
        )));
        for r in 0..n {
            for v in &values[r * dim..(r + 1) * dim] {
                b.values().append_value(*v as f32);
            }
            b.append(true);
        }
        Arc::new(b.finish())
    };
    let mut frame = Vec::with_capacity(n);
    let mut count_in_episode = std::collections::HashMap::new();
    for &e in &table.episode {
        let c = count_in_episode.entry(e).or_insert(0i64);
        frame.push(*c);
        *c += 1;
    }
    let episode: Vec<i64> = table
        .episode
        .iter()
        .map(|&e| {
            table.episode_names[e as usize]
                .parse()
                .unwrap_or(i64::from(e))
        })
        .collect();
    let item = |t| Arc::new(Field::new("item", t, false));
    let schema = Arc::new(Schema::new(vec![
        Field::new(
            "observation.state",
            DataType::List(item(DataType::Float32)),
            false,
        ),
        Field::new("action", DataType::List(item(DataType::Float32)), false),
        Field::new("timestamp", DataType::Float32, false),
        Field::new("frame_index", DataType::Int64, false),
        Field::new("episode_index", DataType::Int64, false),
        Field::new("index", DataType::Int64, false),
        Field::new("task_index", DataType::Int64, false),
        Field::new("teacher", DataType::Utf8, false),
        Field::new("case", DataType::Int64, false),
    ]));
    let columns: Vec<ArrayRef> = vec![
        list(&table.sensors, table.sensor_dim()),
        list(&table.actions, table.action_dim()),
        Arc::new(Float32Array::from_iter_values(
            frame.iter().map(|&f| f as f32 * 0.1),
        )),
        Arc::new(Int64Array::from(frame)),
        Arc::new(Int64Array::from(episode)),
        Arc::new(Int64Array::from_iter_values(0..n as i64)),
        Arc::new(Int64Array::from(vec![0i64; n])),
        Arc::new(StringArray::from(vec![teacher; n])),
        Arc::new(Int64Array::from(vec![case; n])),
    ];
    let err = |e: String| AnalyzeError::Io {
        file: "data.parquet".into(),
        message: e,
    };
    let batch = RecordBatch::try_new(schema.clone(), columns).map_err(|e| err(e.to_string()))?;
    let mut bytes = Vec::new();
    let mut w = ArrowWriter::try_new(&mut bytes, schema, None).map_err(|e| err(e.to_string()))?;
    w.write(&batch).map_err(|e| err(e.to_string()))?;
    w.close().map_err(|e| err(e.to_string()))?;
    Ok((bytes, n))
}
