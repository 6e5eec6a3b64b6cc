//! LeRobot data set folders, codebase v3.0 (`data/chunk-XXX/file-YYY.parquet`, tasks in
//! `meta/tasks.parquet`) and v2.x (one file per episode, `data/chunk-XXX/episode_NNNNNN.parquet`,
//! `meta/episodes.jsonl` and `meta/tasks.jsonl`).
//!
//! Every data file is read, in chunk and file order (their names are zero-padded, so name
//! order is that order). `meta/info.json` gives the frame rate, the features' element names
//! (which name the sensor and action dimensions) and the frame total, which must match the
//! rows read. The operator may be a data column or, with `--operator-col task`, the task of
//! each frame (through `task_index`). A data set written by `coherence export` has an
//! `under_control` feature; only the frames under teacher control (the examples) are scored.

use std::path::{Path, PathBuf};

use arrow_array::Array;
use coherence_learn::guard::catch_quietly;
use serde_json::Value;

use super::table::{Builder, Sink, Table};
use super::{parquet, Request};
use crate::error::AnalyzeError;

/// The flag feature of our own export: 1 when the teacher held the stick.
pub const UNDER_CONTROL: &str = "under_control";

/// Whether `dir` looks like a LeRobot data set.
pub fn is_dataset(dir: &Path) -> bool {
    dir.join("meta/info.json").is_file()
}

fn layout(file: &Path, message: impl Into<String>) -> AnalyzeError {
    AnalyzeError::Layout {
        file: file.display().to_string(),
        message: message.into(),
    }
}

/// `meta/info.json`, parsed.
struct Info {
    version: String,
    fps: f64,
    features: serde_json::Map<String, Value>,
    total_frames: Option<u64>,
}

fn read_info(dir: &Path) -> Result<Info, AnalyzeError> {
    let path = dir.join("meta/info.json");
    let text = std::fs::read_to_string(&path).map_err(|e| AnalyzeError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    let v: Value =
        serde_json::from_str(&text).map_err(|e| layout(&path, format!("not JSON: {e}")))?;
    let version = v["codebase_version"]
        .as_str()
        .ok_or_else(|| {
            layout(
                &path,
                "no 'codebase_version' (expected \"v3.0\" or \"v2.1\")",
            )
        })?
        .to_string();
    let fps = v["fps"]
        .as_f64()
        .filter(|f| *f > 0.0)
        .ok_or_else(|| layout(&path, "'fps' must be a positive number"))?;
    let features = v["features"]
        .as_object()
        .cloned()
        .ok_or_else(|| layout(&path, "'features' must be an object"))?;
    Ok(Info {
        version,
        fps,
        features,
        total_frames: v["total_frames"].as_u64(),
    })
}

/// The element names of a feature: a list of strings, or (v2.x) an object whose first value
/// is one, e.g. `{"motors": [...]}`.
fn element_names(feature: &Value) -> Option<Vec<String>> {
    let names = &feature["names"];
    let list = match names {
        Value::Array(_) => names,
        Value::Object(m) => m.values().next()?,
        _ => return None,
    };
    list.as_array()?
        .iter()
        .map(|n| n.as_str().map(str::to_string))
        .collect()
}

/// Every `.parquet` file under `dir`, in path order.
fn parquet_files(dir: &Path) -> Result<Vec<PathBuf>, AnalyzeError> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| AnalyzeError::Io {
            file: d.display().to_string(),
            message: e.to_string(),
        })?;
        for entry in entries.flatten() {
            let p = entry.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "parquet") {
                out.push(p);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Task strings by task index.
fn read_tasks(dir: &Path, version: &str) -> Result<Vec<(i128, String)>, AnalyzeError> {
    if version.starts_with("v2") {
        let path = dir.join("meta/tasks.jsonl");
        let text = std::fs::read_to_string(&path).map_err(|e| AnalyzeError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        return text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(k, l)| {
                let v: Value = serde_json::from_str(l)
                    .map_err(|e| layout(&path, format!("line {}: {e}", k + 1)))?;
                match (v["task_index"].as_i64(), v["task"].as_str()) {
                    (Some(i), Some(t)) => Ok((i128::from(i), t.to_string())),
                    _ => Err(layout(
                        &path,
                        format!("line {}: expected task_index and task", k + 1),
                    )),
                }
            })
            .collect();
    }
    let path = dir.join("meta/tasks.parquet");
    let mut reader = catch_quietly(|| parquet::open(&path).map(|b| b.build()))
        .ok_or_else(|| layout(&path, "damaged Parquet metadata"))??
        .map_err(|e| layout(&path, format!("not a readable Parquet file: {e}")))?;
    let mut out = Vec::new();
    while let Some(batch) = parquet::next_batch(&path, &mut reader)? {
        let (Some(index), Some(task)) = (
            batch.column_by_name("task_index"),
            batch.column_by_name("task"),
        ) else {
            return Err(layout(&path, "expected columns task_index and task"));
        };
        let base = out.len();
        for i in 0..batch.num_rows() {
            let bad = |column: &str, expected: &str, array: &dyn Array| {
                let row = base + i + 1;
                let found = cell_kind(array, i);
                let message = format!(
                    "data row {row}, column '{column}': expected {expected}, found {found}"
                );
                layout(&path, message)
            };
            let k = parquet::integer(index.as_ref(), i)
                .ok_or_else(|| bad("task_index", "an integer", index.as_ref()))?;
            let t = parquet::string(task.as_ref(), i)
                .ok_or_else(|| bad("task", "a string", task.as_ref()))?;
            out.push((k, t.to_string()));
        }
    }
    Ok(out)
}

/// What a cell holds, for an error: null, or its Arrow type.
fn cell_kind(array: &dyn Array, i: usize) -> String {
    if array.is_null(i) {
        "null".into()
    } else {
        array.data_type().to_string()
    }
}

/// Frames per episode listed in v2.x `meta/episodes.jsonl`.
fn v2_episode_frames(dir: &Path) -> Result<u64, AnalyzeError> {
    let path = dir.join("meta/episodes.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|e| AnalyzeError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    })?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            serde_json::from_str::<Value>(l)
                .ok()
                .and_then(|v| v["length"].as_u64())
                .ok_or_else(|| layout(&path, format!("line {}: expected a 'length'", k + 1)))
        })
        .sum()
}

/// Reads the LeRobot data set in `dir` (into `sink`, if given).
pub fn read(dir: &Path, request: &Request, sink: Option<Sink<'_>>) -> Result<Table, AnalyzeError> {
    let info = read_info(dir)?;
    let info_path = dir.join("meta/info.json");
    if !(info.version.starts_with("v3") || info.version.starts_with("v2")) {
        return Err(layout(
            &info_path,
            format!(
                "codebase_version {} is not supported (v3.0 and v2.1 are)",
                info.version
            ),
        ));
    }
    let files = parquet_files(&dir.join("data"))?;
    if files.is_empty() {
        return Err(layout(&dir.join("data"), "no Parquet data files"));
    }
    // `task` is not a data column: it is the task of the frame's task_index.
    let columns = parquet::column_names(&files[0])?;
    let operator_is_task =
        request.operator.as_deref() == Some("task") && !columns.iter().any(|c| c == "task");
    let mut spec = super::lerobot_spec(request);
    if operator_is_task {
        spec.operator = Some("task_index".into());
    }
    spec.filter = info
        .features
        .contains_key(UNDER_CONTROL)
        .then(|| UNDER_CONTROL.to_string());
    let mut b = Builder::new(&spec, sink)?;
    for (name, feature) in &info.features {
        if let Some(names) = element_names(feature) {
            b.feature_names.insert(name.clone(), names);
        }
    }
    for f in &files {
        parquet::read_into(f, &mut b)?;
    }
    let expected = if info.version.starts_with("v2") {
        Some(v2_episode_frames(dir)?)
    } else {
        info.total_frames
    };
    if let Some(total) = expected {
        if total != b.rows_seen as u64 {
            return Err(layout(
                &info_path,
                format!(
                    "the metadata lists {total} frames, the {} data files hold {}",
                    files.len(),
                    b.rows_seen
                ),
            ));
        }
    }
    let mut table = b.finish()?;
    table.fps = Some(info.fps);
    if operator_is_task {
        let tasks = read_tasks(dir, &info.version)?;
        for name in &mut table.operator_names {
            let task = tasks
                .iter()
                .find(|(i, _)| i.to_string() == *name)
                .ok_or_else(|| layout(dir, format!("task_index {name} is not in the tasks")))?;
            *name = task.1.clone();
        }
    }
    Ok(table)
}
