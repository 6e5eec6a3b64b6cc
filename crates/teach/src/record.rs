//! Session records as CSV, written to any writer (the caller decides where and how files are
//! placed).
//!
//! - `examples.csv`: every tick — `tick, lap, x_mm, y_mm, heading_rad, s1..s8` (as the learner
//!   saw them), `left, right` (executed command, Khepera units), `under_control` (1 when the
//!   tick is an example).
//! - `mqe.csv`: `p, lap, mqe_sensor, mqe_action` after every example.
//! - `laps.csv`: one row per period (0 = teleoperation).
//! - `session.json`: the settings ([`write_session_json`], the one writer of that file for
//!   `coherence teach`, `coherence serve` and the session folders `coherence analyze` makes
//!   of recordings).

use std::io::Write;
use std::path::Path;

use crate::error::TeachError;
use crate::session::{LapRecord, Session, SessionConfig, TickRecord};

fn err(what: &'static str) -> impl Fn(csv::Error) -> TeachError {
    move |source| TeachError::Write { what, source }
}

/// The header of `examples.csv`.
pub const EXAMPLES_HEADER: [&str; 16] = [
    "tick",
    "lap",
    "x_mm",
    "y_mm",
    "heading_rad",
    "s1",
    "s2",
    "s3",
    "s4",
    "s5",
    "s6",
    "s7",
    "s8",
    "left",
    "right",
    "under_control",
];

/// Writes `examples.csv`.
pub fn write_examples<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    write_ticks(&session.ticks, out)
}

/// Writes `ticks` as `examples.csv` (e.g. those of a recording read back).
pub fn write_ticks<W: Write>(ticks: &[TickRecord], out: W) -> Result<(), TeachError> {
    let e = err("examples.csv");
    let mut w = csv::Writer::from_writer(out);
    w.write_record(EXAMPLES_HEADER).map_err(&e)?;
    for t in ticks {
        let mut row = vec![
            t.tick.to_string(),
            t.lap.to_string(),
            t.pose.x.to_string(),
            t.pose.y.to_string(),
            t.pose.heading.to_string(),
        ];
        row.extend(t.sensors.iter().map(f64::to_string));
        row.extend([
            t.action.left.to_string(),
            t.action.right.to_string(),
            u8::from(t.under_control).to_string(),
        ]);
        w.write_record(&row).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Writes `mqe.csv`.
pub fn write_mqe<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    let e = err("mqe.csv");
    let mut w = csv::Writer::from_writer(out);
    for p in session.monitor.points() {
        w.serialize(p).map_err(&e)?;
    }
    if session.monitor.points().is_empty() {
        w.write_record(["p", "lap", "mqe_sensor", "mqe_action"])
            .map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Writes `laps.csv`.
pub fn write_laps<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    let e = err("laps.csv");
    let mut w = csv::Writer::from_writer(out);
    for l in &session.laps {
        w.serialize(l).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// The per-period table `coherence teach` and `coherence replay` print: one row per period
/// (0 = teleoperation) with interventions, examples, eq. 3 for both maps, time, wall
/// distance, collisions and whether the lap was completed.
pub fn lap_table(laps: &[LapRecord]) -> String {
    let mut out = String::from(
        "lap  interventions  examples  eq3_sensor  eq3_action  time_s  wall_mm  collisions  finished\n",
    );
    for l in laps {
        out.push_str(&format!(
            "{:>3}  {:>13}  {:>8}  {:>10.5}  {:>10.5}  {:>6.1}  {:>7.1}  {:>10}  {}\n",
            l.lap,
            l.interventions,
            l.examples,
            l.prediction_sensor,
            l.prediction_action,
            l.lap_time_s,
            l.mean_wall_distance_mm,
            l.collisions,
            if l.finished { "yes" } else { "no" },
        ));
    }
    out
}

/// [`coherence_files::write_atomic`] with the session crate's error.
pub fn write_atomic<E: std::fmt::Display>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), E>,
) -> Result<(), TeachError> {
    coherence_files::write_atomic(path, fill).map_err(|e| TeachError::File {
        path: e.path,
        message: e.message,
    })
}

/// Writes `examples.csv`, `mqe.csv` and `laps.csv` of `session` into the folder `dir`, each
/// file whole or not at all.
pub fn write_csv_files(session: &Session, dir: &Path) -> Result<(), TeachError> {
    write_atomic(&dir.join("examples.csv"), |w| write_examples(session, w))?;
    write_atomic(&dir.join("mqe.csv"), |w| write_mqe(session, w))?;
    write_atomic(&dir.join("laps.csv"), |w| write_laps(session, w))
}

/// Who taught a session, as `session.json` records it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TaughtBy<'a> {
    /// A synthetic teacher of this expertise in [0, 1] (`coherence teach`).
    Synthetic {
        /// The teacher's expertise.
        expertise: f64,
    },
    /// A person at the browser UI (`coherence serve`), by the name they gave.
    Person {
        /// The name.
        name: &'a str,
    },
}

/// Writes `session.json` of a session run with `config` into the folder `dir`: behaviour,
/// case, seed, laps, `feed_teleop`, arena, the control tick `tick_s` and who taught it (`source` and `expertise` or
/// `teacher`). `coherence analyze` and `coherence export` read it back.
pub fn write_session_json(
    dir: &Path,
    config: &SessionConfig,
    taught_by: TaughtBy<'_>,
) -> Result<(), TeachError> {
    let mut about = serde_json::json!({
        "behavior": config.behavior.name(),
        "case": config.case.number(),
        "seed": config.seed,
        "laps": config.laps,
        "feed_teleop": config.feed_teleop,
        "arena": config.arena.name(),
        "tick_s": config.sim.dt_s,
    });
    match taught_by {
        TaughtBy::Synthetic { expertise } => {
            about["source"] = "coherence teach".into();
            about["expertise"] = expertise.into();
        }
        TaughtBy::Person { name } => {
            about["source"] = "coherence serve".into();
            about["teacher"] = name.into();
        }
    }
    write_atomic(&dir.join("session.json"), |w| {
        serde_json::to_writer_pretty(w, &about)
    })
}
