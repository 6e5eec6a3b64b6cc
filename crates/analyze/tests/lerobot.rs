//! LeRobot data sets: the fixture LeRobot itself wrote, the v2.1 layout, data sets split
//! over several files, and our export checked against the v3.0 layout rules on its own
//! (the check with LeRobot's own loader is `scripts/check-lerobot.sh`).

use std::collections::BTreeSet;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{Float32Builder, ListBuilder};
use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Int64Type};
use arrow_array::{Array, ArrayRef, Int64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use coherence_analyze::export::{lerobot, Frames};
use coherence_analyze::{analyze, input, AnalyzeConfig, Request, Table};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;

/// Written by lerobot 0.6.1 (`LeRobotDataset.create`, `add_frame`, `save_episode`,
/// `finalize`) with `tests/fixtures/make_lerobot_fixture.py`.
pub(crate) fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lerobot-v3")
}

pub(crate) fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("coherence-lerobot-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

pub(crate) fn by_task() -> Request {
    Request {
        operator: Some("task".into()),
        ..Request::default()
    }
}

fn batches(path: &Path) -> Vec<RecordBatch> {
    ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap())
        .unwrap()
        .build()
        .unwrap()
        .map(|b| b.unwrap())
        .collect()
}

fn ranks(t: &Table) -> Vec<(String, Option<usize>)> {
    let a = analyze(t, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    a.episodes
        .iter()
        .map(|s| (s.name.clone(), s.rank))
        .collect()
}

#[test]
fn the_dataset_lerobot_wrote_reads_with_its_names_fps_and_task_operators() {
    let t = input::open(&[fixture()], &by_task()).unwrap();
    assert_eq!(t.len(), 360);
    assert_eq!(t.episode_names, ["0", "1", "2", "3", "4", "5"]);
    assert_eq!(
        t.sensor_names,
        (1..=8).map(|i| format!("ir{i}")).collect::<Vec<_>>()
    );
    assert_eq!(t.action_names, ["left", "right"]);
    assert_eq!(t.fps, Some(10.0));
    assert_eq!(
        t.operator_names,
        ["ann", "bob", "cid"].map(|o| format!("wall following, operator {o}"))
    );
    let a = analyze(&t, &AnalyzeConfig::default(), &mut |_| {}).unwrap();
    let rank = |o: &str| {
        a.operators
            .iter()
            .find(|s| s.name.ends_with(o))
            .and_then(|s| s.rank)
    };
    eprintln!(
        "{:?}",
        a.operators
            .iter()
            .map(|s| (&s.name, s.incoherence))
            .collect::<Vec<_>>()
    );
    // cid ignores the state: the least coherent; ann (less noise than bob) the most.
    assert_eq!(
        (rank("ann"), rank("bob"), rank("cid")),
        (Some(1), Some(2), Some(3))
    );
    // A frame total that disagrees with the data is refused, naming the file.
    let copy = scratch("bad-total");
    copy_dir(&fixture(), &copy);
    let info = copy.join("meta/info.json");
    let text = std::fs::read_to_string(&info).unwrap();
    std::fs::write(
        &info,
        text.replace("\"total_frames\": 360", "\"total_frames\": 361"),
    )
    .unwrap();
    let e = input::open(std::slice::from_ref(&copy), &Request::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("info.json") && e.contains("361 frames") && e.contains("hold 360"),
        "{e}"
    );
    std::fs::remove_dir_all(&copy).ok();
}

pub(crate) fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// Writes rows `range` of `t` as a LeRobot-style Parquet file (list columns, episode_index,
/// frame_index, timestamp, index, task_index).
fn write_rows(t: &Table, rows: std::ops::Range<usize>, path: &Path) {
    let list = |v: &[f64], d: usize| -> ArrayRef {
        let mut b = ListBuilder::new(Float32Builder::new());
        for r in rows.clone() {
            b.values()
                .extend(v[r * d..(r + 1) * d].iter().map(|&x| Some(x as f32)));
            b.append(true);
        }
        Arc::new(b.finish())
    };
    let ep: Vec<i64> = rows
        .clone()
        .map(|r| t.episode_names[t.episode[r] as usize].parse().unwrap())
        .collect();
    let item = Arc::new(Field::new("item", DataType::Float32, true));
    let schema = Arc::new(Schema::new(vec![
        Field::new("observation.state", DataType::List(item.clone()), true),
        Field::new("action", DataType::List(item), true),
        Field::new("episode_index", DataType::Int64, true),
        Field::new("index", DataType::Int64, true),
        Field::new("task_index", DataType::Int64, true),
    ]));
    let task: Vec<i64> = rows
        .clone()
        .map(|r| t.operator.as_ref().map_or(0, |o| i64::from(o[r])))
        .collect();
    let cols: Vec<ArrayRef> = vec![
        list(&t.sensors, t.sensor_dim()),
        list(&t.actions, t.action_dim()),
        Arc::new(Int64Array::from(ep)),
        Arc::new(Int64Array::from_iter_values(rows.clone().map(|r| r as i64))),
        Arc::new(Int64Array::from(task)),
    ];
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let batch = RecordBatch::try_new(schema.clone(), cols).unwrap();
    let mut w = ArrowWriter::try_new(File::create(path).unwrap(), schema, None).unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
}

#[test]
fn the_v2_1_layout_of_one_file_per_episode_reads_the_same() {
    let v3 = input::open(&[fixture()], &by_task()).unwrap();
    let dir = scratch("v21");
    let mut episodes = String::new();
    for (e, name) in v3.episode_names.iter().enumerate() {
        let rows: Vec<usize> = (0..v3.len())
            .filter(|&r| v3.episode[r] as usize == e)
            .collect();
        let range = rows[0]..rows[rows.len() - 1] + 1;
        write_rows(
            &v3,
            range.clone(),
            &dir.join(format!("data/chunk-000/episode_{e:06}.parquet")),
        );
        episodes.push_str(&format!(
            "{{\"episode_index\": {name}, \"tasks\": [\"t\"], \"length\": {}}}\n",
            range.len()
        ));
    }
    std::fs::create_dir_all(dir.join("meta")).unwrap();
    std::fs::write(dir.join("meta/episodes.jsonl"), episodes).unwrap();
    let tasks: String = v3
        .operator_names
        .iter()
        .enumerate()
        .map(|(i, t)| format!("{{\"task_index\": {i}, \"task\": \"{t}\"}}\n"))
        .collect();
    std::fs::write(dir.join("meta/tasks.jsonl"), tasks).unwrap();
    // v2.1 names elements inside an object, as `{"motors": [...]}`.
    let info = serde_json::json!({
        "codebase_version": "v2.1", "fps": 10, "total_frames": 360,
        "data_path": "data/chunk-{episode_chunk:03d}/episode_{episode_index:06d}.parquet",
        "features": {
            "observation.state": {"dtype": "float32", "shape": [8], "names": {"motors": v3.sensor_names}},
            "action": {"dtype": "float32", "shape": [2], "names": {"motors": v3.action_names}},
        }
    });
    std::fs::write(dir.join("meta/info.json"), info.to_string()).unwrap();
    let v2 = input::open(std::slice::from_ref(&dir), &by_task()).unwrap();
    assert_eq!(v2.files.len(), 6);
    assert_eq!(
        (
            &v2.sensors,
            &v2.actions,
            &v2.episode,
            &v2.operator_names,
            &v2.sensor_names
        ),
        (
            &v3.sensors,
            &v3.actions,
            &v3.episode,
            &v3.operator_names,
            &v3.sensor_names
        )
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_dataset_split_over_files_scores_as_one_merged_file() {
    let whole = input::open(&[fixture()], &Request::default()).unwrap();
    let dir = scratch("split");
    // Three files that cut through episodes: rows of one episode in two files.
    for (k, range) in [0..100, 100..250, 250..360].into_iter().enumerate() {
        write_rows(&whole, range, &dir.join(format!("part-{k}.parquet")));
    }
    write_rows(&whole, 0..360, &dir.join("merged/all.parquet"));
    let split = input::open(std::slice::from_ref(&dir), &Request::default()).unwrap();
    let merged = input::open(&[dir.join("merged/all.parquet")], &Request::default()).unwrap();
    assert_eq!(split.files.len(), 3);
    assert_eq!(
        (&split.sensors, &split.episode, &split.episode_names),
        (&merged.sensors, &merged.episode, &merged.episode_names)
    );
    assert_eq!(ranks(&split), ranks(&merged));
    // The same files named one by one, in order, are the same data set.
    let files: Vec<PathBuf> = (0..3)
        .map(|k| dir.join(format!("part-{k}.parquet")))
        .collect();
    let listed = input::open(&files, &Request::default()).unwrap();
    assert_eq!(listed.sensors, merged.sensors);
    std::fs::remove_dir_all(&dir).ok();
}

/// Three episodes of different lengths, every other frame under control.
fn frames() -> Frames {
    let lens = [7usize, 12, 5];
    let n: usize = lens.iter().sum();
    Frames {
        fps: 10,
        robot_type: Some("khepera".into()),
        state_names: (1..=8).map(|i| format!("s{i}")).collect(),
        action_names: vec!["left".into(), "right".into()],
        state: (0..n * 8).map(|i| (i % 97) as f32).collect(),
        action: (0..n * 2).map(|i| (i % 13) as f32 - 6.0).collect(),
        under_control: Some((0..n).map(|r| r % 2 == 0).collect()),
        episode_len: lens.to_vec(),
        episode_task: vec![0, 1, 0],
        tasks: vec!["wall following".into(), "wandering".into()],
    }
}

fn column_names(path: &Path) -> Vec<String> {
    batches(path)[0]
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect()
}

#[test]
fn the_export_follows_the_v3_0_layout_rules() {
    let dir = scratch("layout");
    let out = dir.join("ds");
    let f = frames();
    // Two frames per file: each file still holds whole episodes.
    lerobot::write(&f, &out, 2).unwrap();
    let info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta/info.json")).unwrap())
            .unwrap();
    let lerobot_info: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture().join("meta/info.json")).unwrap())
            .unwrap();
    let keys = |v: &serde_json::Value| {
        v.as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect::<BTreeSet<_>>()
    };
    assert_eq!(
        keys(&info),
        keys(&lerobot_info),
        "info.json has the keys LeRobot writes"
    );
    assert_eq!(info["codebase_version"], "v3.0");
    assert_eq!(
        (
            info["total_episodes"].as_u64(),
            info["total_frames"].as_u64(),
            info["total_tasks"].as_u64()
        ),
        (Some(3), Some(24), Some(2))
    );
    for (name, ft) in info["features"].as_object().unwrap() {
        let shape = ft["shape"].as_array().unwrap();
        assert!(ft["dtype"].is_string() && !shape.is_empty(), "{name}: {ft}");
        if let Some(names) = ft["names"].as_array() {
            assert_eq!(names.len() as u64, shape[0].as_u64().unwrap(), "{name}");
        }
    }
    assert_eq!(info["features"]["observation.state"]["names"][3], "s4");
    // The fixture's features, as LeRobot types them, are ours too.
    for (name, ft) in lerobot_info["features"].as_object().unwrap() {
        assert_eq!(info["features"][name]["dtype"], ft["dtype"], "{name}");
    }

    // Episodes metadata: LeRobot's columns, contiguous ranges, data files that exist.
    let ep_path = out.join("meta/episodes/chunk-000/file-000.parquet");
    let ours: BTreeSet<String> = column_names(&ep_path).into_iter().collect();
    let theirs: BTreeSet<String> =
        column_names(&fixture().join("meta/episodes/chunk-000/file-000.parquet"))
            .into_iter()
            .collect();
    let missing: Vec<&String> = theirs.difference(&ours).collect();
    assert!(
        missing.is_empty(),
        "episode columns LeRobot writes and we do not: {missing:?}"
    );
    let ep = &batches(&ep_path)[0];
    let col = |name: &str| {
        ep.column_by_name(name)
            .unwrap()
            .as_primitive::<Int64Type>()
            .values()
            .to_vec()
    };
    let (from, to, len) = (
        col("dataset_from_index"),
        col("dataset_to_index"),
        col("length"),
    );
    assert_eq!(col("episode_index"), [0, 1, 2]);
    assert_eq!(len, [7, 12, 5]);
    assert_eq!((from[0], to[2]), (0, 24));
    for e in 0..3 {
        assert_eq!(to[e] - from[e], len[e]);
        if e > 0 {
            assert_eq!(from[e], to[e - 1]);
        }
    }
    let (chunks, files) = (col("data/chunk_index"), col("data/file_index"));
    assert_eq!(
        files,
        [0, 1, 2],
        "a new file at each episode end once two frames are written"
    );
    let template = info["data_path"].as_str().unwrap();
    for e in 0..3 {
        let path = template
            .replace("{chunk_index:03d}", &format!("{:03}", chunks[e]))
            .replace("{file_index:03d}", &format!("{:03}", files[e]));
        let data = batches(&out.join(&path));
        let rows: usize = data.iter().map(|b| b.num_rows()).sum();
        assert_eq!(rows as i64, len[e], "{path}");
        for b in &data {
            let ints = |n: &str| {
                b.column_by_name(n)
                    .unwrap()
                    .as_primitive::<Int64Type>()
                    .values()
                    .to_vec()
            };
            let ts = b
                .column_by_name("timestamp")
                .unwrap()
                .as_primitive::<Float32Type>()
                .values()
                .to_vec();
            let (fi, ei, gi) = (ints("frame_index"), ints("episode_index"), ints("index"));
            for r in 0..b.num_rows() {
                assert_eq!(
                    (fi[r], ei[r], gi[r]),
                    (r as i64, e as i64, from[e] + r as i64)
                );
                // Seconds since the episode start: exactly one tick per frame.
                assert_eq!(ts[r], (r as f64 / 10.0) as f32);
                if r > 0 {
                    assert!((f64::from(ts[r] - ts[r - 1]) - 0.1).abs() < 1e-6);
                }
            }
            let state = b.column_by_name("observation.state").unwrap();
            assert_eq!(
                state.data_type(),
                &DataType::FixedSizeList(
                    Arc::new(Field::new("element", DataType::Float32, true)),
                    8
                )
            );
        }
    }
    // Per-episode stats: min/max of the state's first element over episode 1's frames.
    let stat = |name: &str, e: usize| -> Vec<f64> {
        let l = ep.column_by_name(name).unwrap().as_list::<i32>().value(e);
        l.as_primitive::<arrow_array::types::Float64Type>()
            .values()
            .to_vec()
    };
    let firsts: Vec<f64> = (7..19).map(|r| f64::from(f.state[r * 8])).collect();
    assert_eq!(
        stat("stats/observation.state/min", 1)[0],
        firsts.iter().copied().fold(f64::INFINITY, f64::min)
    );
    assert_eq!(
        stat("stats/observation.state/max", 1)[0],
        firsts.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );

    // Tasks: the pandas index LeRobot looks tasks up by.
    let tasks_path = out.join("meta/tasks.parquet");
    let reader =
        ParquetRecordBatchReaderBuilder::try_new(File::open(&tasks_path).unwrap()).unwrap();
    let pandas = reader
        .schema()
        .metadata()
        .get("pandas")
        .cloned()
        .unwrap_or_default();
    assert!(pandas.contains("\"index_columns\":[\"task\"]"), "{pandas}");
    assert_eq!(column_names(&tasks_path), ["task_index", "task"]);

    // stats.json: every feature, with LeRobot's statistics.
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta/stats.json")).unwrap())
            .unwrap();
    for name in info["features"].as_object().unwrap().keys() {
        for s in ["min", "max", "mean", "std", "count", "q01", "q50", "q99"] {
            assert!(stats[name][s].is_array(), "stats.json {name}/{s}");
        }
    }
    assert_eq!(stats["index"]["count"][0], 24);
    assert_eq!(stats["index"]["max"][0], 23.0);

    // Read back by our own reader: only the frames under control, 12 of 24.
    let t = input::open(std::slice::from_ref(&out), &Request::default()).unwrap();
    assert_eq!(t.len(), 12);
    std::fs::remove_dir_all(&dir).ok();
}
