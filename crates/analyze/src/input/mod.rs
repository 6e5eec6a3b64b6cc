//! Reading demonstration data into one [`Table`]: CSV and Parquet files (list columns expand
//! to their elements), several files or a folder of them as one data set, LeRobot data set
//! folders ([`lerobot`]), the session folders `coherence teach` writes ([`session`]) and the
//! recordings `coherence serve` makes (`.mcap`, read as their session).
//!
//! [`open`] is the one entry point: it looks at each input and picks the reader. A new
//! format adds a reader module and one arm in [`open`].

mod csv;
pub mod lerobot;
mod parquet;
mod recording;
pub mod session;
mod table;

use std::path::{Path, PathBuf};

use table::Builder;
pub use table::{Chunk, ColumnSpec, Sink, Table, CHUNK_ROWS};

use crate::error::AnalyzeError;

/// What the user asked for; each format fills in its own defaults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Request {
    /// Sensor columns (empty = the format's default).
    pub sensors: Vec<String>,
    /// Action columns (empty = the format's default).
    pub actions: Vec<String>,
    /// Episode column.
    pub episode: Option<String>,
    /// Operator column (`task` in a LeRobot data set = each frame's task).
    pub operator: Option<String>,
    /// Order column.
    pub order: Option<String>,
    /// Session folders: include the teleoperation lap (default: as the session's learner did).
    pub include_teleop: Option<bool>,
}

/// LeRobot's columns, where the request names none: `observation.state`, `action`,
/// `episode_index`.
fn lerobot_spec(request: &Request) -> ColumnSpec {
    ColumnSpec {
        sensors: request.sensors_or("observation.state"),
        actions: request.actions_or("action"),
        episode: Some(
            request
                .episode
                .clone()
                .unwrap_or_else(|| "episode_index".into()),
        ),
        operator: request.operator.clone(),
        order: request.order.clone(),
        ..ColumnSpec::default()
    }
}

impl Request {
    fn sensors_or(&self, default: &str) -> Vec<String> {
        if self.sensors.is_empty() {
            vec![default.to_string()]
        } else {
            self.sensors.clone()
        }
    }
    fn actions_or(&self, default: &str) -> Vec<String> {
        if self.actions.is_empty() {
            vec![default.to_string()]
        } else {
            self.actions.clone()
        }
    }
}

fn is_parquet(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .is_some_and(|e| e == "parquet" || e == "pq")
}

fn is_table_file(path: &Path) -> bool {
    is_parquet(path)
        || path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
}

/// The CSV and Parquet files in `dir`, by name.
fn table_files(dir: &Path) -> Result<Vec<PathBuf>, AnalyzeError> {
    let entries = std::fs::read_dir(dir).map_err(|e| AnalyzeError::Io {
        file: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut files: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_file() && is_table_file(p))
        .collect();
    files.sort();
    Ok(files)
}

/// Reads `inputs` as one data set: a LeRobot data set folder, a session folder, or any
/// number of CSV / Parquet files and folders of them (read in the order given, each folder's
/// files by name).
pub fn open(inputs: &[PathBuf], request: &Request) -> Result<Table, AnalyzeError> {
    read_inputs(inputs, request, None)
}

/// Reads `inputs` as [`open`] does but hands the rows to `sink` in chunks, in stream order,
/// without keeping them; returns the table's names, fps and files with no rows. Each call
/// reads the files again.
pub fn stream(
    inputs: &[PathBuf],
    request: &Request,
    sink: Sink<'_>,
) -> Result<Table, AnalyzeError> {
    read_inputs(inputs, request, Some(sink))
}

/// Fails on the first input that does not exist.
pub fn check_inputs(inputs: &[PathBuf]) -> Result<(), AnalyzeError> {
    match inputs.iter().find(|p| !p.exists()) {
        Some(p) => Err(AnalyzeError::Io {
            file: p.display().to_string(),
            message: "no such file or folder".into(),
        }),
        None => Ok(()),
    }
}

fn read_inputs(
    inputs: &[PathBuf],
    request: &Request,
    sink: Option<Sink<'_>>,
) -> Result<Table, AnalyzeError> {
    check_inputs(inputs)?;
    let whole = |p: &Path| {
        recording::is_recording(p)
            || p.is_dir() && (lerobot::is_dataset(p) || session::is_session(p))
    };
    match inputs {
        [] => return Err(AnalyzeError::Usage("no input given".into())),
        [one] if lerobot::is_dataset(one) => return lerobot::read(one, request, sink),
        [one] if session::is_session(one) => return session::read(one, request, sink),
        [one] if recording::is_recording(one) => return recording::read(one, request, sink),
        _ => {}
    }
    if let Some(p) = inputs.iter().find(|p| whole(p)) {
        return Err(AnalyzeError::Usage(format!(
            "{}: a LeRobot data set, session folder or recording must be the only input",
            p.display()
        )));
    }
    let mut files = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let inside = table_files(p)?;
            if inside.is_empty() {
                return Err(AnalyzeError::Usage(format!(
                    "{}: not a LeRobot data set (no meta/info.json), not a session folder (no \
                     examples.csv), and no .csv or .parquet files in it",
                    p.display()
                )));
            }
            files.extend(inside);
        } else {
            files.push(p.clone());
        }
    }
    let all_parquet = files.iter().all(|f| is_parquet(f));
    let spec = if request.sensors.is_empty() && request.actions.is_empty() && all_parquet {
        // LeRobot-style Parquet (for example one data file of a data set) needs no flags.
        lerobot_spec(request)
    } else if request.sensors.is_empty() || request.actions.is_empty() {
        return Err(AnalyzeError::Usage(
            "give both --sensor-cols and --action-cols (or neither, for LeRobot-style Parquet \
             files, a LeRobot data set or a session folder)"
                .into(),
        ));
    } else {
        ColumnSpec {
            sensors: request.sensors.clone(),
            actions: request.actions.clone(),
            episode: request.episode.clone(),
            operator: request.operator.clone(),
            order: request.order.clone(),
            ..ColumnSpec::default()
        }
    };
    read_files(&files, &spec, sink)
}

/// Reads `files` (by extension: `.parquet` / `.pq`, else CSV) into one table, or into `sink`.
pub fn read_files(
    files: &[PathBuf],
    spec: &ColumnSpec,
    sink: Option<Sink<'_>>,
) -> Result<Table, AnalyzeError> {
    let mut b = Builder::new(spec, sink)?;
    for f in files {
        if is_parquet(f) {
            parquet::read_into(f, &mut b)?;
        } else {
            csv::read_into(f, &mut b)?;
        }
    }
    b.finish()
}

/// Reads one file by its extension.
pub fn read(path: &Path, spec: &ColumnSpec) -> Result<Table, AnalyzeError> {
    read_files(&[path.to_path_buf()], spec, None)
}
