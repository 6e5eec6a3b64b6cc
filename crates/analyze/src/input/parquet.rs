//! Parquet files, one record batch at a time: each batch's values are appended to the
//! row-major buffers through [`Builder::push`] and the batch is dropped, so decoded columns
//! are never held twice. List columns (LeRobot's `observation.state`) expand to their
//! elements.

use std::fs::File;
use std::path::Path;

use arrow_array::cast::AsArray;
use arrow_array::types::*;
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use super::table::{Builder, Cells};
use crate::error::{AnalyzeError, Location};

/// A numeric scalar, `None` for nulls and non-numeric types.
fn scalar(array: &dyn Array, i: usize) -> Option<f64> {
    if array.is_null(i) {
        return None;
    }
    Some(match array.data_type() {
        DataType::Float64 => array.as_primitive::<Float64Type>().value(i),
        DataType::Float32 => f64::from(array.as_primitive::<Float32Type>().value(i)),
        DataType::Int64 => array.as_primitive::<Int64Type>().value(i) as f64,
        DataType::Int32 => f64::from(array.as_primitive::<Int32Type>().value(i)),
        DataType::Int16 => f64::from(array.as_primitive::<Int16Type>().value(i)),
        DataType::Int8 => f64::from(array.as_primitive::<Int8Type>().value(i)),
        DataType::UInt64 => array.as_primitive::<UInt64Type>().value(i) as f64,
        DataType::UInt32 => f64::from(array.as_primitive::<UInt32Type>().value(i)),
        DataType::UInt16 => f64::from(array.as_primitive::<UInt16Type>().value(i)),
        DataType::UInt8 => f64::from(array.as_primitive::<UInt8Type>().value(i)),
        DataType::Boolean => f64::from(u8::from(array.as_boolean().value(i))),
        _ => return None,
    })
}

fn is_list(t: &DataType) -> bool {
    matches!(
        t,
        DataType::List(_) | DataType::LargeList(_) | DataType::FixedSizeList(_, _)
    )
}

struct BatchRow<'a> {
    batch: &'a RecordBatch,
    i: usize,
}

impl Cells for BatchRow<'_> {
    fn values(&self, c: usize, out: &mut Vec<f64>) -> Result<usize, String> {
        let array: &ArrayRef = self.batch.column(c);
        let i = self.i;
        if array.is_null(i) {
            return Err("null value".into());
        }
        let inner = match array.data_type() {
            DataType::List(_) => array.as_list::<i32>().value(i),
            DataType::LargeList(_) => array.as_list::<i64>().value(i),
            DataType::FixedSizeList(_, _) => array.as_fixed_size_list().value(i),
            t => {
                return match scalar(array.as_ref(), i) {
                    Some(v) if v.is_finite() => {
                        out.push(v);
                        Ok(1)
                    }
                    Some(v) => Err(format!("{v} is not a finite number")),
                    None => Err(format!("type {t} is not numeric")),
                }
            }
        };
        for j in 0..inner.len() {
            match scalar(inner.as_ref(), j) {
                Some(v) if v.is_finite() => out.push(v),
                Some(v) => return Err(format!("element {j} is {v}, not a finite number")),
                None => return Err(format!("element {j} is null or not numeric")),
            }
        }
        Ok(inner.len())
    }

    fn text(&self, c: usize) -> String {
        let array = self.batch.column(c);
        let i = self.i;
        if array.is_null(i) {
            return String::new();
        }
        match array.data_type() {
            DataType::Utf8 => array.as_string::<i32>().value(i).to_string(),
            DataType::LargeUtf8 => array.as_string::<i64>().value(i).to_string(),
            DataType::Int64 => array.as_primitive::<Int64Type>().value(i).to_string(),
            DataType::Int32 => array.as_primitive::<Int32Type>().value(i).to_string(),
            DataType::UInt32 => array.as_primitive::<UInt32Type>().value(i).to_string(),
            DataType::UInt64 => array.as_primitive::<UInt64Type>().value(i).to_string(),
            _ => scalar(array.as_ref(), i)
                .map(|v| v.to_string())
                .unwrap_or_default(),
        }
    }
}

/// Appends the rows of the Parquet file at `path` to `b`.
pub(crate) fn read_into(path: &Path, b: &mut Builder) -> Result<(), AnalyzeError> {
    let file = path.display().to_string();
    let io = |m: String| AnalyzeError::Io {
        file: file.clone(),
        message: m,
    };
    let f = File::open(path).map_err(|e| io(e.to_string()))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f)
        .map_err(|e| io(format!("not a readable Parquet file: {e}")))?;
    let schema = builder.schema().clone();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let resolved = b.start_file(&file, &names, |c| is_list(schema.field(c).data_type()))?;
    let reader = builder
        .with_batch_size(8192)
        .build()
        .map_err(|e| io(e.to_string()))?;
    let mut reader = reader;
    let mut row = 0usize;
    loop {
        // The parquet crate can panic on damaged data (fuzzing found an `expect` in its
        // dictionary decoder after a few flipped bytes): that is a damaged file, not a crash.
        let next = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| reader.next()))
            .map_err(|_| io("damaged Parquet data: its pages could not be decoded".into()))?;
        let Some(batch) = next else { break };
        let batch: RecordBatch = batch.map_err(|e| io(e.to_string()))?;
        for i in 0..batch.num_rows() {
            row += 1;
            let at = Location { row, line: None };
            b.push(&BatchRow { batch: &batch, i }, &resolved, at)?;
        }
    }
    Ok(())
}

/// The names of a Parquet file's columns.
pub(crate) fn column_names(path: &Path) -> Result<Vec<String>, AnalyzeError> {
    let file = path.display().to_string();
    let f = File::open(path).map_err(|e| AnalyzeError::Io {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| AnalyzeError::Io {
        file,
        message: format!("not a readable Parquet file: {e}"),
    })?;
    Ok(builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect())
}
