//! Session folders written by `coherence teach`: `examples.csv` (every tick) and
//! `session.json` (behaviour, case, expertise, whether the learner was fed the
//! teleoperation lap).
//!
//! The examples are the ticks under teacher control (`under_control = 1`), one episode per
//! lap. The teleoperation lap (lap 0) counts only when the session's learner learned from it
//! (`feed_teleop` in `session.json`), unless the request says otherwise, so `teach`,
//! `export` and `analyze` count the same examples.

use std::path::Path;

use serde_json::Value;

use super::table::{ColumnSpec, Sink, Table};
use super::Request;
use crate::error::AnalyzeError;

/// The lap of pure teleoperation.
pub const TELEOP_LAP: &str = "0";

/// Whether `dir` is a session folder.
pub fn is_session(dir: &Path) -> bool {
    dir.join("examples.csv").is_file()
}

/// The control tick of sessions whose `session.json` predates its `tick_s`: every one of them
/// was taught at the simulator's 0.1 s tick, so that is what their rows mean.
pub const LEGACY_TICK_S: f64 = 0.1;

/// What `session.json` says (all optional: older sessions lack some fields).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct About {
    /// Behaviour taught.
    pub behavior: Option<String>,
    /// Noise case 1..4.
    pub case: Option<i64>,
    /// The synthetic teacher's expertise.
    pub expertise: Option<f64>,
    /// Whether the learner learned from the teleoperation lap.
    pub feed_teleop: bool,
    /// The control tick, seconds: one row of `examples.csv` per tick.
    pub tick_s: Option<f64>,
}

impl About {
    /// Frames per second for a LeRobot export: one frame per tick (the recorded one, else
    /// [`LEGACY_TICK_S`]), which LeRobot needs to be a whole number per second. `file` names
    /// `session.json` in the error.
    pub fn fps(&self, file: &Path) -> Result<u32, AnalyzeError> {
        let bad = |message: String| AnalyzeError::Layout {
            file: file.display().to_string(),
            message,
        };
        let tick = self.tick_s.unwrap_or(LEGACY_TICK_S);
        let fps = 1.0 / tick;
        let whole = fps.round();
        if !(tick > 0.0 && tick.is_finite()) || (fps - whole).abs() > 1e-9 * whole || whole < 1.0 {
            return Err(bad(format!(
                "'tick_s' {tick}: expected a tick that makes a whole number of frames per second"
            )));
        }
        Ok(whole as u32)
    }

    /// The session as a task sentence (LeRobot tasks are sentences).
    pub fn task(&self) -> String {
        let mut task = self
            .behavior
            .clone()
            .unwrap_or_else(|| "teaching".into())
            .replace('_', " ");
        if let Some(c) = self.case {
            task.push_str(&format!(", noise case {c}"));
        }
        if let Some(e) = self.expertise {
            task.push_str(&format!(", synthetic teacher of expertise {e:.2}"));
        }
        task
    }
}

/// Reads `session.json` in `dir` (defaults when it is absent).
pub fn about(dir: &Path) -> Result<About, AnalyzeError> {
    let path = dir.join("session.json");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(About::default());
    };
    let v: Value = serde_json::from_str(&text).map_err(|e| AnalyzeError::Layout {
        file: path.display().to_string(),
        message: format!("not JSON: {e}"),
    })?;
    Ok(About {
        behavior: v["behavior"].as_str().map(str::to_string),
        case: v["case"].as_i64(),
        expertise: v["expertise"].as_f64(),
        feed_teleop: v["feed_teleop"].as_bool().unwrap_or(false),
        tick_s: v["tick_s"].as_f64(),
    })
}

/// The columns of `examples.csv`: sensors, actions and laps; `examples_only` keeps the
/// ticks under teacher control; the teleoperation lap is left out unless `teleop`.
pub fn spec(examples_only: bool, teleop: bool) -> ColumnSpec {
    ColumnSpec {
        sensors: (1..=8).map(|i| format!("s{i}")).collect(),
        actions: vec!["left".into(), "right".into()],
        episode: Some("lap".into()),
        operator: None,
        order: None,
        filter: examples_only.then(|| "under_control".into()),
        exclude_episodes: if teleop {
            Vec::new()
        } else {
            vec![TELEOP_LAP.into()]
        },
    }
}

/// Whether the teleoperation lap counts: as asked, else as the session's learner did.
pub fn teleop_included(dir: &Path, request: &Request) -> Result<bool, AnalyzeError> {
    Ok(match request.include_teleop {
        Some(t) => t,
        None => about(dir)?.feed_teleop,
    })
}

/// Reads the examples of the session in `dir` (into `sink`, if given).
pub fn read(dir: &Path, request: &Request, sink: Option<Sink<'_>>) -> Result<Table, AnalyzeError> {
    if !request.sensors.is_empty() || !request.actions.is_empty() {
        return Err(AnalyzeError::Usage(format!(
            "{}: a session folder has fixed columns; drop --sensor-cols and --action-cols",
            dir.display()
        )));
    }
    let teleop = teleop_included(dir, request)?;
    super::read_files(&[dir.join("examples.csv")], &spec(true, teleop), sink)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_frame_rate_comes_from_the_recorded_tick() {
        let file = Path::new("s/session.json");
        let with = |tick_s| About {
            tick_s,
            ..About::default()
        };
        assert_eq!(with(Some(0.1)).fps(file).ok(), Some(10));
        assert_eq!(with(Some(0.02)).fps(file).ok(), Some(50));
        // Sessions written before the tick was recorded.
        assert_eq!(with(None).fps(file).ok(), Some(10));
        for bad in [Some(0.3), Some(0.0), Some(-0.1), Some(f64::NAN), Some(3.0)] {
            let e = with(bad)
                .fps(file)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                e.contains("s/session.json") && e.contains("tick_s"),
                "{bad:?}: {e}"
            );
        }
    }
}
