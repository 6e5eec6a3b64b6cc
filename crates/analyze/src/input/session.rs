//! Session folders written by `coherence teach` and `coherence serve`: `examples.csv` (every
//! tick) and `session.json` (behaviour, case, expertise, whether the learner was fed the
//! teleoperation lap), read through the session record's types (`coherence-record`).
//!
//! The examples are the ticks under teacher control (`under_control = 1`), one episode per
//! lap. The teleoperation lap (lap 0) counts only when the session's learner learned from it
//! (`feed_teleop` in `session.json`), unless the request says otherwise, so `teach`,
//! `export` and `analyze` count the same examples (the ticks held; a learner with
//! `--takeover backfill` also learned the robot's own ticks before each takeover, which
//! `teach`'s first line counts and the files leave to the ticks they are).

use std::path::Path;

use coherence_record::{columns, RecordError, RecordStatus, SessionDir, SessionJson};

use super::table::{ColumnSpec, Sink, Table};
use super::Request;
use crate::error::AnalyzeError;

/// The lap of pure teleoperation.
pub const TELEOP_LAP: &str = "0";

/// Whether `dir` is a session folder.
pub fn is_session(dir: &Path) -> bool {
    SessionDir::is_session(dir)
}

/// A session record's error, as the analyzer reports it: naming the file.
pub(crate) fn record_error(file: &Path, e: RecordError) -> AnalyzeError {
    match e {
        // Errors of files the record reads already name them.
        RecordError::File { path, message } => AnalyzeError::Layout {
            file: path,
            message,
        },
        other => AnalyzeError::Layout {
            file: file.display().to_string(),
            message: other.to_string(),
        },
    }
}

/// Frames per second for a LeRobot export: one frame per tick (the recorded one, else the
/// legacy 0.1 s), which LeRobot needs to be a whole number per second. `file` names
/// `session.json` in the error.
pub fn fps(about: &SessionJson, file: &Path) -> Result<u32, AnalyzeError> {
    let bad = |message: String| AnalyzeError::Layout {
        file: file.display().to_string(),
        message,
    };
    let tick = about.tick_s().map_err(|e| bad(e.to_string()))?;
    let fps = 1.0 / tick;
    let whole = fps.round();
    if (fps - whole).abs() > 1e-9 * whole || whole < 1.0 {
        return Err(bad(format!(
            "'tick_s' {tick}: expected a tick that makes a whole number of frames per second"
        )));
    }
    Ok(whole as u32)
}

/// The session as a task sentence (LeRobot tasks are sentences).
pub fn task(about: &SessionJson) -> String {
    let mut task = about
        .behavior
        .clone()
        .unwrap_or_else(|| "teaching".into())
        .replace('_', " ");
    if let Some(c) = about.case {
        task.push_str(&format!(", noise case {c}"));
    }
    if let Some(e) = about.expertise {
        task.push_str(&format!(", synthetic teacher of expertise {e:.2}"));
    }
    task
}

/// Reads `session.json` in `dir` (defaults when the folder has none; an error naming it
/// when it cannot be read).
pub fn about(dir: &Path) -> Result<SessionJson, AnalyzeError> {
    SessionJson::read_or_default(dir).map_err(|e| record_error(&SessionDir::new(dir).about(), e))
}

/// The columns of `examples.csv`: sensors, actions and laps; `examples_only` keeps the
/// ticks under teacher control; the teleoperation lap is left out unless `teleop`.
pub fn spec(examples_only: bool, teleop: bool) -> ColumnSpec {
    ColumnSpec {
        sensors: columns::SENSORS.map(String::from).to_vec(),
        actions: columns::ACTIONS.map(String::from).to_vec(),
        episode: Some(columns::LAP.into()),
        operator: None,
        order: None,
        filter: examples_only.then(|| columns::UNDER_CONTROL.into()),
        exclude_episodes: if teleop {
            Vec::new()
        } else {
            vec![TELEOP_LAP.into()]
        },
    }
}

/// Whether the teleoperation lap counts: as asked, else as the session's learner did.
pub fn teleop_included(about: &SessionJson, request: &Request) -> bool {
    request.include_teleop.unwrap_or(about.feed_teleop)
}

/// The error for column flags given with a session (folder or recording), whose columns
/// are fixed.
pub(crate) fn refuse_columns(input: &Path, request: &Request) -> Result<(), AnalyzeError> {
    if request.sensors.is_empty() && request.actions.is_empty() {
        return Ok(());
    }
    Err(AnalyzeError::Usage(format!(
        "{}: a session has fixed columns; drop --sensor-cols and --action-cols",
        input.display()
    )))
}

/// Reads the examples of the session in `dir` (into `sink`, if given).
pub fn read(dir: &Path, request: &Request, sink: Option<Sink<'_>>) -> Result<Table, AnalyzeError> {
    refuse_columns(dir, request)?;
    let about = about(dir)?;
    let teleop = teleop_included(&about, request);
    let mut table = super::read_files(
        &[SessionDir::new(dir).examples()],
        &spec(true, teleop),
        sink,
    )?;
    let folder = dir.display();
    match about.status {
        Some(RecordStatus::Recording) => table.notes.push(format!(
            "{folder}: session.json says the session was still being recorded (it is running, \
             or it was cut off by a crash): its tables hold the ticks up to its last second"
        )),
        Some(RecordStatus::Recovered) => table.notes.push(format!(
            "{folder}: rebuilt by `coherence recover` from a recording cut off before its end"
        )),
        None => {}
    }
    Ok(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_rate_comes_from_the_recorded_tick() {
        let file = Path::new("s/session.json");
        let with = |tick_s| SessionJson {
            tick_s,
            ..SessionJson::default()
        };
        assert_eq!(fps(&with(Some(0.1)), file).ok(), Some(10));
        assert_eq!(fps(&with(Some(0.02)), file).ok(), Some(50));
        // Sessions written before the tick was recorded.
        assert_eq!(fps(&with(None), file).ok(), Some(10));
        for bad in [Some(0.3), Some(0.0), Some(-0.1), Some(f64::NAN), Some(3.0)] {
            let e = fps(&with(bad), file)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                e.contains("s/session.json") && e.contains("tick_s"),
                "{bad:?}: {e}"
            );
        }
    }

    #[test]
    fn an_unreadable_session_json_is_an_error_naming_it() {
        let dir = std::env::temp_dir().join(format!("coherence-about-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("session.json")).unwrap();
        let e = about(&dir).err().map(|e| e.to_string()).unwrap_or_default();
        assert!(e.contains("session.json"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
