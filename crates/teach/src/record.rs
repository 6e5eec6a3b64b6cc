//! A session's folder, written through the session record's one owner
//! (`coherence-record`): the tables `examples.csv`, `mqe.csv` and `laps.csv`, and
//! `session.json` ([`write_session_json`], the one writer of that file for `coherence teach`
//! and `coherence serve`). This module only turns a [`Session`] into the record's rows.

use std::io::Write;
use std::path::Path;

use coherence_record::{tables, SessionDir, SessionJson};
pub use coherence_record::{write_atomic, TaughtBy};

use crate::error::TeachError;
use crate::session::{LapRecord, Session, TickRecord};
use crate::SessionConfig;

/// Writes `examples.csv`.
pub fn write_examples<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    write_ticks(&session.ticks, out)
}

/// Writes `ticks` as `examples.csv` (e.g. those of a recording read back).
pub fn write_ticks<W: Write>(ticks: &[TickRecord], out: W) -> Result<(), TeachError> {
    Ok(tables::write_examples(
        ticks.iter().map(TickRecord::row),
        out,
    )?)
}

/// Writes `mqe.csv`.
pub fn write_mqe<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    Ok(tables::write_mqe(session.monitor.points(), out)?)
}

/// Writes `laps.csv`.
pub fn write_laps<W: Write>(session: &Session, out: W) -> Result<(), TeachError> {
    Ok(tables::write_laps(&session.laps, out)?)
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

/// "K examples, N interventions in lap 1, M in lap L", naming lap 1 once when it is also
/// the last. The examples are the ticks taught, as the files count them; a takeover's
/// backfill ([`coherence_learn::Takeover`]) teaches more, which are named apart.
pub fn summary(session: &Session) -> String {
    let ticks = session.monitor.points().len();
    let examples = match session.learner.len().saturating_sub(ticks) {
        0 => format!("{ticks} examples"),
        n => format!("{ticks} examples (and {n} of the robot's own ticks before its takeovers)"),
    };
    format!("{examples}, {}", interventions(session))
}

/// "N interventions in lap 1, M in lap L".
fn interventions(session: &Session) -> String {
    let of = |lap: u32| {
        session
            .laps
            .get(lap as usize)
            .map_or(0, |l| l.interventions)
    };
    let last = session.config.laps;
    let first = format!("{} interventions in lap 1", of(1));
    if last > 1 {
        format!("{first}, {} in lap {last}", of(last))
    } else {
        first
    }
}

/// Writes `examples.csv`, `mqe.csv` and `laps.csv` of `session` into the folder `dir`, each
/// file whole or not at all.
pub fn write_csv_files(session: &Session, dir: &Path) -> Result<(), TeachError> {
    Ok(tables::write_all(
        &SessionDir::new(dir),
        session.ticks.iter().map(TickRecord::row),
        session.monitor.points(),
        &session.laps,
    )?)
}

/// The `session.json` of a session run with `config`: behaviour, case, seed, laps,
/// `feed_teleop`, arena, the control tick `tick_s` and who taught it.
pub fn session_json(config: &SessionConfig, taught_by: TaughtBy<'_>) -> SessionJson {
    SessionJson {
        arena: Some(config.arena.name().to_string()),
        behavior: Some(config.behavior.name().to_string()),
        case: Some(config.case.number()),
        feed_teleop: config.feed_teleop,
        laps: Some(config.laps),
        seed: Some(config.seed),
        tick_s: Some(config.sim.dt_s),
        ..SessionJson::default()
    }
    .taught_by(taught_by)
}

/// Writes [`session_json`] into the folder `dir`. `coherence analyze` and `coherence export`
/// read it back.
pub fn write_session_json(
    dir: &Path,
    config: &SessionConfig,
    taught_by: TaughtBy<'_>,
) -> Result<(), TeachError> {
    Ok(session_json(config, taught_by).write(&SessionDir::new(dir))?)
}
