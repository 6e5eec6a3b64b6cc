//! The CSV tables of a session folder, written to any writer or, whole or not at all, into
//! the folder: `examples.csv` (every tick), `mqe.csv` (MQE after every example) and
//! `laps.csv` (one row per period, 0 = teleoperation), under the headers of
//! [`crate::columns`]; [`LiveTables`] appends them while a session runs.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use coherence_learn::MqePoint;
use serde::Serialize;

use crate::columns;
use crate::error::RecordError;
use crate::layout::SessionDir;
use crate::rows::{LapRecord, TickRow};

fn err(what: &'static str) -> impl Fn(csv::Error) -> RecordError {
    move |source| RecordError::Write { what, source }
}

/// A CSV writer that has written `header`; rows follow without one of their own.
fn table<W: Write>(
    out: W,
    header: &[&str],
    what: &'static str,
) -> Result<csv::Writer<W>, RecordError> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out);
    w.write_record(header).map_err(err(what))?;
    Ok(w)
}

/// One `examples.csv` row.
fn example_record(t: &TickRow) -> Vec<String> {
    let mut row = vec![
        t.tick.to_string(),
        t.lap.to_string(),
        t.x_mm.to_string(),
        t.y_mm.to_string(),
        t.heading_rad.to_string(),
    ];
    row.extend(t.sensors.iter().map(f64::to_string));
    row.extend([
        t.left.to_string(),
        t.right.to_string(),
        u8::from(t.under_control).to_string(),
    ]);
    row
}

/// Writes `examples.csv`.
pub fn write_examples<W: Write>(
    ticks: impl IntoIterator<Item = TickRow>,
    out: W,
) -> Result<(), RecordError> {
    let e = err(SessionDir::EXAMPLES);
    let mut w = table(out, &columns::EXAMPLES, SessionDir::EXAMPLES)?;
    for t in ticks {
        w.write_record(example_record(&t)).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Writes `rows` under `header` as the table `what`, each row serialised by its fields.
fn write_rows<W: Write, T: Serialize>(
    rows: &[T],
    out: W,
    header: &[&str],
    what: &'static str,
) -> Result<(), RecordError> {
    let e = err(what);
    let mut w = table(out, header, what)?;
    for row in rows {
        w.serialize(row).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Writes `mqe.csv`.
pub fn write_mqe<W: Write>(points: &[MqePoint], out: W) -> Result<(), RecordError> {
    write_rows(points, out, &columns::MQE, SessionDir::MQE)
}

/// Writes `laps.csv`.
pub fn write_laps<W: Write>(laps: &[LapRecord], out: W) -> Result<(), RecordError> {
    write_rows(laps, out, &columns::LAPS, SessionDir::LAPS)
}

/// Writes the three tables into `dir`, each file whole or not at all.
pub fn write_all(
    dir: &SessionDir,
    ticks: impl IntoIterator<Item = TickRow>,
    points: &[MqePoint],
    laps: &[LapRecord],
) -> Result<(), RecordError> {
    write_atomic(&dir.examples(), |w| write_examples(ticks, w))?;
    write_atomic(&dir.mqe(), |w| write_mqe(points, w))?;
    write_atomic(&dir.laps(), |w| write_laps(laps, w))
}

/// The three tables of a session folder written as the session runs: each row is appended
/// as it happens and every [`LiveTables::flush`] hands them to the operating system, so a
/// crash loses at most what came after the last flush. When the session ends, [`write_all`]
/// replaces them whole (its period summaries carry the final eq. 3 predictions).
pub struct LiveTables {
    examples: csv::Writer<BufWriter<File>>,
    mqe: csv::Writer<BufWriter<File>>,
    laps: csv::Writer<BufWriter<File>>,
}

/// Room for far more than a second of rows, so that the rows reach the file only at a
/// flush, in one write: a crash then never leaves half a line.
pub const LIVE_BUFFER_BYTES: usize = 1 << 20;

impl LiveTables {
    /// Creates the three files in `dir`, each with its header.
    pub fn create(dir: &SessionDir) -> Result<Self, RecordError> {
        let open = |path: std::path::PathBuf, header: &[&str], what| {
            let file = File::create(&path).map_err(|e| RecordError::File {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
            table(
                BufWriter::with_capacity(LIVE_BUFFER_BYTES, file),
                header,
                what,
            )
        };
        Ok(Self {
            examples: open(dir.examples(), &columns::EXAMPLES, SessionDir::EXAMPLES)?,
            mqe: open(dir.mqe(), &columns::MQE, SessionDir::MQE)?,
            laps: open(dir.laps(), &columns::LAPS, SessionDir::LAPS)?,
        })
    }

    /// Appends a tick to `examples.csv`.
    pub fn tick(&mut self, t: &TickRow) -> Result<(), RecordError> {
        (self.examples.write_record(example_record(t))).map_err(err(SessionDir::EXAMPLES))
    }

    /// Appends an MQE point to `mqe.csv`.
    pub fn mqe(&mut self, p: &MqePoint) -> Result<(), RecordError> {
        self.mqe.serialize(p).map_err(err(SessionDir::MQE))
    }

    /// Appends a period summary to `laps.csv`.
    pub fn lap(&mut self, l: &LapRecord) -> Result<(), RecordError> {
        self.laps.serialize(l).map_err(err(SessionDir::LAPS))
    }

    /// Hands every row so far to the operating system.
    pub fn flush(&mut self) -> Result<(), RecordError> {
        for (w, what) in [
            (&mut self.examples, SessionDir::EXAMPLES),
            (&mut self.mqe, SessionDir::MQE),
            (&mut self.laps, SessionDir::LAPS),
        ] {
            w.flush().map_err(|x| err(what)(x.into()))?;
        }
        Ok(())
    }
}

/// [`coherence_files::write_atomic`] (whole or not at all) with the record's error.
pub fn write_atomic<E: std::fmt::Display>(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> Result<(), E>,
) -> Result<(), RecordError> {
    coherence_files::write_atomic(path, fill).map_err(|e| RecordError::File {
        path: e.path,
        message: e.message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header serde writes for `T`'s fields.
    fn serde_header<T: serde::Serialize>(row: &T) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(row).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        text.lines().next().unwrap_or_default().to_string()
    }

    #[test]
    fn the_column_constants_are_the_row_types_field_names() {
        let mqe = MqePoint {
            p: 1,
            lap: 1,
            mqe_sensor: 0.0,
            mqe_action: 0.0,
        };
        assert_eq!(serde_header(&mqe), columns::MQE.join(","));
        assert_eq!(serde_header(&LapRecord::default()), columns::LAPS.join(","));
    }

    #[test]
    fn empty_tables_still_have_their_headers() {
        let mut out = Vec::new();
        write_mqe(&[], &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "p,lap,mqe_sensor,mqe_action\n"
        );
        let mut out = Vec::new();
        write_examples([TickRow::default()], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert_eq!(
            text.lines().next(),
            Some(columns::EXAMPLES.join(",").as_str())
        );
        assert_eq!(text.lines().nth(1), Some("0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0"));
    }
}
