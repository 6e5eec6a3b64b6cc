//! CSV files with a header row, one record at a time through [`Builder::push`].

use std::path::Path;

use super::table::{Builder, Cells};
use crate::error::{AnalyzeError, Location};

struct Record<'a>(&'a csv::StringRecord);

impl Cells for Record<'_> {
    fn values(&self, c: usize, out: &mut Vec<f64>) -> Result<usize, String> {
        let text = &self.0[c];
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("'{text}' is not a number"))?;
        if !v.is_finite() {
            return Err(format!("{v} is not a finite number"));
        }
        out.push(v);
        Ok(1)
    }
    fn text(&self, c: usize) -> String {
        self.0[c].trim().to_string()
    }
}

/// Appends the rows of the CSV file at `path` to `b`.
pub(crate) fn read_into(path: &Path, b: &mut Builder) -> Result<(), AnalyzeError> {
    let file = path.display().to_string();
    let io = |e: csv::Error| AnalyzeError::Io {
        file: file.clone(),
        message: e.to_string(),
    };
    let mut reader = csv::ReaderBuilder::new()
        .flexible(false)
        .from_path(path)
        .map_err(io)?;
    let header: Vec<String> = reader
        .headers()
        .map_err(io)?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();
    let resolved = b.start_file(&file, &header, |_| false)?;
    let mut record = csv::StringRecord::new();
    let mut row = 0;
    loop {
        let line = reader.position().line();
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                return Err(match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        pos,
                        expected_len,
                        len,
                    } => AnalyzeError::Ragged {
                        file: file.clone(),
                        at: Location {
                            row: row + 1,
                            line: Some(pos.as_ref().map_or(line, |p| p.line())),
                        },
                        got: *len as usize,
                        expected: *expected_len as usize,
                    },
                    _ => io(e),
                })
            }
        }
        row += 1;
        let at = Location {
            row,
            line: record.position().map(|p| p.line()),
        };
        b.push(&Record(&record), &resolved, at)?;
    }
    Ok(())
}
