//! Writing a LeRobot data set, codebase v3.0, as lerobot 0.6 lays it out
//! (`lerobot/datasets/utils.py`: `DEFAULT_DATA_PATH`, `DEFAULT_EPISODES_PATH`,
//! `DEFAULT_TASKS_PATH`, `INFO_PATH`, `STATS_PATH`):
//!
//! - `data/chunk-000/file-000.parquet`: one row per frame, `observation.state` and `action`
//!   as fixed-size float32 lists, `timestamp` (float32 s from the episode start),
//!   `frame_index`, `episode_index`, `index`, `task_index` (int64), and any flag column;
//!   a new file starts at an episode boundary once a file holds `frames_per_file` frames,
//!   at most 1000 files per chunk (`chunks_size`);
//! - `meta/info.json`: `codebase_version` "v3.0", `fps`, typed `features` with `shape` and
//!   element `names`, `total_episodes`, `total_frames`, `total_tasks`, `chunks_size`,
//!   file-size limits, `data_path`, `video_path` (null), `robot_type`, `splits`;
//! - `meta/tasks.parquet`: `task_index`, `task`, with the pandas metadata that makes `task`
//!   the index LeRobot looks tasks up by;
//! - `meta/episodes/chunk-000/file-000.parquet`: per episode its `tasks`, `length`, data
//!   file, `dataset_from_index` / `dataset_to_index` and `stats/<feature>/<stat>` columns;
//! - `meta/stats.json`: the statistics of the whole data set.
//!
//! `coherence export` writes it into a staging folder that appears whole or not at all.

use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{
    FixedSizeListBuilder, Float32Builder, Float64Builder, Int64Builder, ListBuilder, StringBuilder,
};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float32Array, Int64Array, RecordBatch, StringArray,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use serde_json::json;

use super::stats::FeatureStats;
use super::Frames;
use crate::error::AnalyzeError;

/// The codebase version written.
pub const CODEBASE_VERSION: &str = "v3.0";
/// Files per chunk folder (LeRobot's `DEFAULT_CHUNK_SIZE`).
pub const CHUNKS_SIZE: usize = 1000;
/// The data path template of `info.json`.
pub const DATA_PATH: &str = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet";

/// Where each episode's frames went.
struct Placement {
    chunk: usize,
    file: usize,
}

fn io(path: &Path, e: impl std::fmt::Display) -> AnalyzeError {
    AnalyzeError::Io {
        file: path.display().to_string(),
        message: e.to_string(),
    }
}

fn write_parquet(path: &Path, batches: &[RecordBatch]) -> Result<(), AnalyzeError> {
    let Some(first) = batches.first() else {
        return Ok(());
    };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
    }
    let f = std::fs::File::create(path).map_err(|e| io(path, e))?;
    let mut w = ArrowWriter::try_new(f, first.schema(), None).map_err(|e| io(path, e))?;
    for b in batches {
        w.write(b).map_err(|e| io(path, e))?;
    }
    w.close().map_err(|e| io(path, e))?;
    Ok(())
}

fn chunk_path(kind: &str, p: &Placement) -> String {
    format!("{kind}/chunk-{:03}/file-{:03}.parquet", p.chunk, p.file)
}

/// The scalar and list features of a frame, in column order, with their dimension.
fn feature_list(f: &Frames) -> Vec<(&'static str, &'static str, usize)> {
    let mut v = vec![
        ("observation.state", "float32", f.state_names.len()),
        ("action", "float32", f.action_names.len()),
    ];
    if f.under_control.is_some() {
        v.push((crate::input::lerobot::UNDER_CONTROL, "bool", 1));
    }
    v.extend([
        ("timestamp", "float32", 1),
        ("frame_index", "int64", 1),
        ("episode_index", "int64", 1),
        ("index", "int64", 1),
        ("task_index", "int64", 1),
    ]);
    v
}

/// Frame `r` of episode `e` starting at row `start`: the value of element `k` of `feature`.
fn value(f: &Frames, feature: &str, e: usize, start: usize, r: usize, k: usize) -> f64 {
    let row = start + r;
    match feature {
        "observation.state" => f64::from(f.state[row * f.state_names.len() + k]),
        "action" => f64::from(f.action[row * f.action_names.len() + k]),
        "timestamp" => f64::from(f.timestamp(r)),
        "frame_index" => r as f64,
        "episode_index" => e as f64,
        "index" => row as f64,
        "task_index" => f.episode_task[e] as f64,
        _ => f
            .under_control
            .as_ref()
            .map_or(0.0, |u| f64::from(u8::from(u[row]))),
    }
}

fn data_batch(
    f: &Frames,
    rows: std::ops::Range<usize>,
    episodes: &[(usize, usize, usize)],
) -> Result<RecordBatch, String> {
    let fixed = |values: &[f32], dim: usize| -> ArrayRef {
        let mut b = FixedSizeListBuilder::new(Float32Builder::new(), dim as i32)
            .with_field(Arc::new(Field::new("element", DataType::Float32, true)));
        for r in rows.clone() {
            b.values().append_slice(&values[r * dim..(r + 1) * dim]);
            b.append(true);
        }
        Arc::new(b.finish())
    };
    // (episode, its first row, its task) of each row in `rows`.
    let mut ep_of = Vec::with_capacity(rows.len());
    for &(e, start, len) in episodes {
        for r in start.max(rows.start)..(start + len).min(rows.end) {
            ep_of.push((e, r - start, f.episode_task[e]));
        }
    }
    let mut fields = vec![
        Field::new(
            "observation.state",
            DataType::FixedSizeList(
                Arc::new(Field::new("element", DataType::Float32, true)),
                f.state_names.len() as i32,
            ),
            true,
        ),
        Field::new(
            "action",
            DataType::FixedSizeList(
                Arc::new(Field::new("element", DataType::Float32, true)),
                f.action_names.len() as i32,
            ),
            true,
        ),
    ];
    let mut columns: Vec<ArrayRef> = vec![
        fixed(&f.state, f.state_names.len()),
        fixed(&f.action, f.action_names.len()),
    ];
    if let Some(u) = &f.under_control {
        fields.push(Field::new(
            crate::input::lerobot::UNDER_CONTROL,
            DataType::Boolean,
            true,
        ));
        columns.push(Arc::new(BooleanArray::from(u[rows.clone()].to_vec())));
    }
    fields.extend([
        Field::new("timestamp", DataType::Float32, true),
        Field::new("frame_index", DataType::Int64, true),
        Field::new("episode_index", DataType::Int64, true),
        Field::new("index", DataType::Int64, true),
        Field::new("task_index", DataType::Int64, true),
    ]);
    columns.extend([
        Arc::new(Float32Array::from_iter_values(
            ep_of.iter().map(|&(_, r, _)| f.timestamp(r)),
        )) as ArrayRef,
        Arc::new(Int64Array::from_iter_values(
            ep_of.iter().map(|&(_, r, _)| r as i64),
        )),
        Arc::new(Int64Array::from_iter_values(
            ep_of.iter().map(|&(e, _, _)| e as i64),
        )),
        Arc::new(Int64Array::from_iter_values(rows.clone().map(|r| r as i64))),
        Arc::new(Int64Array::from_iter_values(
            ep_of.iter().map(|&(_, _, t)| t as i64),
        )),
    ]);
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).map_err(|e| e.to_string())
}

fn tasks_batch(tasks: &[String]) -> Result<RecordBatch, String> {
    // The pandas metadata pyarrow writes for a frame indexed by `task`: LeRobot reads the
    // table with pandas and looks tasks up by that index.
    let pandas = json!({
        "index_columns": ["task"],
        "column_indexes": [{"name": null, "field_name": null, "pandas_type": "unicode",
                            "numpy_type": "object", "metadata": {"encoding": "UTF-8"}}],
        "columns": [
            {"name": "task_index", "field_name": "task_index", "pandas_type": "int64",
             "numpy_type": "int64", "metadata": null},
            {"name": "task", "field_name": "task", "pandas_type": "unicode",
             "numpy_type": "object", "metadata": null}],
        "attributes": {},
        "creator": {"library": "coherence", "version": env!("CARGO_PKG_VERSION")},
        "pandas_version": "2.3.3"
    });
    let schema = Schema::new(vec![
        Field::new("task_index", DataType::Int64, true),
        Field::new("task", DataType::Utf8, true),
    ])
    .with_metadata(std::collections::HashMap::from([(
        "pandas".to_string(),
        pandas.to_string(),
    )]));
    RecordBatch::try_new(
        Arc::new(schema),
        vec![
            Arc::new(Int64Array::from_iter_values(0..tasks.len() as i64)),
            Arc::new(StringArray::from_iter_values(tasks)),
        ],
    )
    .map_err(|e| e.to_string())
}

fn episodes_batch(
    f: &Frames,
    episodes: &[(usize, usize, usize)],
    placements: &[Placement],
    stats: &[Vec<FeatureStats>],
) -> Result<RecordBatch, String> {
    let features = feature_list(f);
    let n = episodes.len();
    let mut tasks = ListBuilder::new(StringBuilder::new());
    for &(e, _, _) in episodes {
        tasks.values().append_value(&f.tasks[f.episode_task[e]]);
        tasks.append(true);
    }
    let tasks = tasks.finish();
    let ints = |v: Vec<i64>| -> ArrayRef { Arc::new(Int64Array::from(v)) };
    let mut columns2: Vec<(Field, ArrayRef)> = vec![
        (
            Field::new("episode_index", DataType::Int64, true),
            ints((0..n as i64).collect()),
        ),
        (
            Field::new("tasks", tasks.data_type().clone(), true),
            Arc::new(tasks),
        ),
    ];
    columns2.push((
        Field::new("length", DataType::Int64, true),
        ints(episodes.iter().map(|e| e.2 as i64).collect()),
    ));
    columns2.push((
        Field::new("data/chunk_index", DataType::Int64, true),
        ints(placements.iter().map(|p| p.chunk as i64).collect()),
    ));
    columns2.push((
        Field::new("data/file_index", DataType::Int64, true),
        ints(placements.iter().map(|p| p.file as i64).collect()),
    ));
    columns2.push((
        Field::new("dataset_from_index", DataType::Int64, true),
        ints(episodes.iter().map(|e| e.1 as i64).collect()),
    ));
    columns2.push((
        Field::new("dataset_to_index", DataType::Int64, true),
        ints(episodes.iter().map(|e| (e.1 + e.2) as i64).collect()),
    ));
    for (fi, (name, _, _)) in features.iter().enumerate() {
        // LeRobot's column order: the moments, count, then the quantiles.
        let named: Vec<Vec<(&str, Vec<f64>)>> = stats.iter().map(|s| s[fi].named()).collect();
        for (si, (stat, _)) in named[0].iter().enumerate() {
            let mut b = ListBuilder::new(Float64Builder::new());
            for s in &named {
                b.values().append_slice(&s[si].1);
                b.append(true);
            }
            let a = b.finish();
            columns2.push((
                Field::new(format!("stats/{name}/{stat}"), a.data_type().clone(), true),
                Arc::new(a),
            ));
            if *stat == "std" {
                let mut b = ListBuilder::new(Int64Builder::new());
                for s in stats {
                    b.values().append_value(s[fi].count as i64);
                    b.append(true);
                }
                let a = b.finish();
                columns2.push((
                    Field::new(format!("stats/{name}/count"), a.data_type().clone(), true),
                    Arc::new(a),
                ));
            }
        }
    }
    columns2.push((
        Field::new("meta/episodes/chunk_index", DataType::Int64, true),
        ints(vec![0; n]),
    ));
    columns2.push((
        Field::new("meta/episodes/file_index", DataType::Int64, true),
        ints(vec![0; n]),
    ));
    let (fields, columns): (Vec<Field>, Vec<ArrayRef>) = columns2.into_iter().unzip();
    RecordBatch::try_new(Arc::new(Schema::new(fields)), columns).map_err(|e| e.to_string())
}

/// Frames per data file: about LeRobot's 100 MB default at 8 state and 2 action elements.
pub const FRAMES_PER_FILE: usize = 1_000_000;

/// What `coherence export` says of the data set it wrote of `frames`.
pub fn describe(frames: &Frames) -> String {
    format!(
        "LeRobot {CODEBASE_VERSION} data set, {} episodes, {} frames, {} examples (frames under \
         teacher control)",
        frames.episode_len.len(),
        frames.len(),
        frames.examples()
    )
}

/// Writes `frames` as a LeRobot v3.0 data set into the folder `dir` (created if missing;
/// the caller stages and commits it), starting a new data file after `frames_per_file`
/// frames at the next episode end.
pub fn write(frames: &Frames, dir: &Path, frames_per_file: usize) -> Result<(), AnalyzeError> {
    frames.check()?;
    write_into(frames, dir, frames_per_file.max(1))
}

fn write_into(f: &Frames, dir: &Path, frames_per_file: usize) -> Result<(), AnalyzeError> {
    // (episode, first row, length)
    let mut episodes = Vec::with_capacity(f.episode_len.len());
    let mut start = 0;
    for (e, &len) in f.episode_len.iter().enumerate() {
        episodes.push((e, start, len));
        start += len;
    }
    // Group episodes into files.
    let mut groups: Vec<Vec<(usize, usize, usize)>> = vec![Vec::new()];
    let mut in_file = 0;
    for &ep in &episodes {
        if in_file >= frames_per_file {
            groups.push(Vec::new());
            in_file = 0;
        }
        if let Some(g) = groups.last_mut() {
            g.push(ep);
        }
        in_file += ep.2;
    }
    let mut placements = Vec::with_capacity(episodes.len());
    for (k, g) in groups.iter().enumerate() {
        let p = Placement {
            chunk: k / CHUNKS_SIZE,
            file: k % CHUNKS_SIZE,
        };
        let path = dir.join(chunk_path("data", &p));
        let (first, last) = match (g.first(), g.last()) {
            (Some(a), Some(b)) => (a.1, b.1 + b.2),
            _ => continue,
        };
        let mut batches = Vec::new();
        let mut s = first;
        while s < last {
            let e = (s + 65_536).min(last);
            batches.push(data_batch(f, s..e, g).map_err(|m| io(&path, m))?);
            s = e;
        }
        write_parquet(&path, &batches)?;
        placements.extend(g.iter().map(|_| Placement {
            chunk: p.chunk,
            file: p.file,
        }));
    }
    let features = feature_list(f);
    let stats: Vec<Vec<FeatureStats>> = episodes
        .iter()
        .map(|&(e, start, len)| {
            features
                .iter()
                .map(|&(name, _, dim)| {
                    FeatureStats::of(len, dim, |r, k| value(f, name, e, start, r, k))
                })
                .collect()
        })
        .collect();
    let meta = dir.join("meta");
    let ep_path = meta.join("episodes/chunk-000/file-000.parquet");
    let batch = episodes_batch(f, &episodes, &placements, &stats).map_err(|m| io(&ep_path, m))?;
    write_parquet(&ep_path, &[batch])?;
    let tasks_path = meta.join("tasks.parquet");
    let batch = tasks_batch(&f.tasks).map_err(|m| io(&tasks_path, m))?;
    write_parquet(&tasks_path, &[batch])?;

    let mut all_stats = serde_json::Map::new();
    for (fi, (name, _, _)) in features.iter().enumerate() {
        let parts: Vec<FeatureStats> = stats.iter().map(|s| s[fi].clone()).collect();
        all_stats.insert(name.to_string(), FeatureStats::aggregate(&parts).to_json());
    }
    let mut feature_json = serde_json::Map::new();
    for &(name, dtype, dim) in &features {
        let names = match name {
            "observation.state" => json!(f.state_names),
            "action" => json!(f.action_names),
            _ => serde_json::Value::Null,
        };
        feature_json.insert(
            name.to_string(),
            json!({"dtype": dtype, "shape": [dim], "names": names}),
        );
    }
    let info = json!({
        "codebase_version": CODEBASE_VERSION,
        "fps": f.fps,
        "features": feature_json,
        "total_episodes": episodes.len(),
        "total_frames": f.len(),
        "total_tasks": f.tasks.len(),
        "chunks_size": CHUNKS_SIZE,
        "data_files_size_in_mb": 100,
        "video_files_size_in_mb": 200,
        "data_path": DATA_PATH,
        "video_path": null,
        "robot_type": f.robot_type,
        "splits": {"train": format!("0:{}", episodes.len())},
    });
    let write_json = |name: &str, v: &serde_json::Value| -> Result<(), AnalyzeError> {
        let path = meta.join(name);
        let text = serde_json::to_string_pretty(v).map_err(|e| io(&path, e))?;
        std::fs::write(&path, text).map_err(|e| io(&path, e))
    };
    write_json("info.json", &info)?;
    write_json("stats.json", &serde_json::Value::Object(all_stats))
}
