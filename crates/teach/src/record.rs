//! Session records as CSV, written to any writer (the caller decides where and how files are
//! placed).
//!
//! - `examples.csv`: every tick — `tick, lap, x_mm, y_mm, heading_rad, s1..s8` (as the learner
//!   saw them), `left, right` (executed command, Khepera units), `under_control` (1 when the
//!   tick is an example).
//! - `mqe.csv`: `p, lap, mqe_sensor, mqe_action` after every example.
//! - `laps.csv`: one row per period (0 = teleoperation).

use std::io::Write;

use crate::error::TeachError;
use crate::session::Session;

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
    let e = err("examples.csv");
    let mut w = csv::Writer::from_writer(out);
    w.write_record(EXAMPLES_HEADER).map_err(&e)?;
    for t in &session.ticks {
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
