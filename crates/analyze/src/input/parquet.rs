//! Parquet files, one record batch at a time: each batch's values are appended to the
//! row-major buffers through [`Builder::push`] and the batch is dropped, so decoded columns
//! are never held twice. List columns (LeRobot's `observation.state`) expand to their
//! elements.
//!
//! Writers store the same data in different Arrow types: pandas 3 (which LeRobot runs on)
//! writes `large_string`, others `Utf8View` or dictionary-encoded strings, and lists come as
//! `List`, `LargeList` or `FixedSizeList`. Every reader here takes them all, through the
//! `AsArray` helpers: arrow's `cast` lives in `arrow-cast`, which the parquet reader does not
//! otherwise build, and looking a cell up through a dictionary or a string view needs no
//! conversion of the whole column.

use std::fs::File;
use std::path::Path;

use arrow_array::cast::AsArray;
use arrow_array::types::*;
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::DataType;
use coherence_learn::guard::catch_quietly;
use parquet::arrow::arrow_reader::{ParquetRecordBatchReader, ParquetRecordBatchReaderBuilder};

use super::table::{Builder, Cells};
use crate::error::{AnalyzeError, Location};

/// The array and row that hold the value of `array` at row `i` (for a dictionary, the entry
/// its key points to), none for a null.
fn cell(array: &dyn Array, i: usize) -> Option<(&dyn Array, usize)> {
    if array.is_null(i) {
        return None;
    }
    let (values, j) = match array.as_any_dictionary_opt() {
        Some(d) => (
            d.values().as_ref(),
            usize::try_from(integer(d.keys(), i)?).ok()?,
        ),
        None => (array, i),
    };
    (!values.is_null(j)).then_some((values, j))
}

/// An integer cell, exactly (a dictionary of integers too); `None` for nulls and other types.
pub(crate) fn integer(array: &dyn Array, i: usize) -> Option<i128> {
    let (array, i) = cell(array, i)?;
    Some(match array.data_type() {
        DataType::Int64 => i128::from(array.as_primitive::<Int64Type>().value(i)),
        DataType::Int32 => i128::from(array.as_primitive::<Int32Type>().value(i)),
        DataType::Int16 => i128::from(array.as_primitive::<Int16Type>().value(i)),
        DataType::Int8 => i128::from(array.as_primitive::<Int8Type>().value(i)),
        DataType::UInt64 => i128::from(array.as_primitive::<UInt64Type>().value(i)),
        DataType::UInt32 => i128::from(array.as_primitive::<UInt32Type>().value(i)),
        DataType::UInt16 => i128::from(array.as_primitive::<UInt16Type>().value(i)),
        DataType::UInt8 => i128::from(array.as_primitive::<UInt8Type>().value(i)),
        _ => return None,
    })
}

/// A numeric cell (an integer, float or boolean, or a dictionary of them); `None` for nulls
/// and other types.
pub(crate) fn scalar(array: &dyn Array, i: usize) -> Option<f64> {
    let (array, i) = cell(array, i)?;
    Some(match array.data_type() {
        DataType::Float64 => array.as_primitive::<Float64Type>().value(i),
        DataType::Float32 => f64::from(array.as_primitive::<Float32Type>().value(i)),
        DataType::Float16 => f64::from(array.as_primitive::<Float16Type>().value(i)),
        DataType::Boolean => f64::from(u8::from(array.as_boolean().value(i))),
        // Rounds to the nearest f64, as `i64 as f64` and `u64 as f64` do.
        _ => integer(array, i)? as f64,
    })
}

/// A string cell (`Utf8`, `LargeUtf8`, `Utf8View`, or a dictionary of them); `None` for
/// nulls and other types.
pub(crate) fn string(array: &dyn Array, i: usize) -> Option<&str> {
    let (array, i) = cell(array, i)?;
    match array.data_type() {
        DataType::Utf8 => Some(array.as_string::<i32>().value(i)),
        DataType::LargeUtf8 => Some(array.as_string::<i64>().value(i)),
        DataType::Utf8View => Some(array.as_string_view().value(i)),
        _ => None,
    }
}

fn is_list(t: &DataType) -> bool {
    matches!(
        t,
        DataType::List(_) | DataType::LargeList(_) | DataType::FixedSizeList(_, _)
    )
}

/// Appends the rows `range` of `inner` (a list cell's elements) to `out` and returns how
/// many; the error names the first element that is null, not numeric or not finite, counted
/// from the cell's first. Floats with no nulls in the child array are read off its buffer
/// directly, the common case (LeRobot's float32 vectors); every other type cell by cell.
fn elements(
    inner: &dyn Array,
    range: std::ops::Range<usize>,
    out: &mut Vec<f64>,
) -> Result<usize, String> {
    let n = range.len();
    let finite = |j: usize, v: f64| -> Result<f64, String> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(format!("element {j} is {v}, not a finite number"))
        }
    };
    if inner.null_count() == 0 {
        if let Some(p) = inner.as_primitive_opt::<Float32Type>() {
            for (j, &v) in p.values()[range].iter().enumerate() {
                out.push(finite(j, f64::from(v))?);
            }
            return Ok(n);
        }
        if let Some(p) = inner.as_primitive_opt::<Float64Type>() {
            for (j, &v) in p.values()[range].iter().enumerate() {
                out.push(finite(j, v)?);
            }
            return Ok(n);
        }
    }
    for (j, k) in range.enumerate() {
        match scalar(inner, k) {
            Some(v) => out.push(finite(j, v)?),
            None => return Err(format!("element {j} is null or not numeric")),
        }
    }
    Ok(n)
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
        // The list's elements as a range of its child array's rows, not as a slice of it:
        // a slice builds an array per cell (a buffer and a reference count each), and each
        // element's type was looked up again; in a streamed run both showed in the profile.
        let (inner, range): (&dyn Array, std::ops::Range<usize>) = match array.data_type() {
            DataType::List(_) => {
                let list = array.as_list::<i32>();
                let o = list.value_offsets();
                (list.values().as_ref(), o[i] as usize..o[i + 1] as usize)
            }
            DataType::LargeList(_) => {
                let list = array.as_list::<i64>();
                let o = list.value_offsets();
                (list.values().as_ref(), o[i] as usize..o[i + 1] as usize)
            }
            DataType::FixedSizeList(_, _) => {
                let list = array.as_fixed_size_list();
                let start = list.value_offset_at(i);
                (
                    list.values().as_ref(),
                    start..start + list.value_length() as usize,
                )
            }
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
        elements(inner, range, out)
    }

    fn text(&self, c: usize) -> String {
        let array = self.batch.column(c).as_ref();
        let i = self.i;
        if let Some(s) = string(array, i) {
            return s.to_string();
        }
        if let Some(n) = integer(array, i) {
            return n.to_string();
        }
        scalar(array, i).map(|v| v.to_string()).unwrap_or_default()
    }
}

/// Opens the Parquet file at `path` for reading by record batches.
///
/// The parquet crate can panic on damaged data (fuzzing found `expect`s in its metadata and
/// dictionary decoders after a few flipped bytes): that is a damaged file, reported as such,
/// so every call into it runs under [`catch_quietly`]; see [`next_batch`].
pub(crate) fn open(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<File>, AnalyzeError> {
    let f = File::open(path).map_err(|e| damaged(path, e.to_string()))?;
    catch_quietly(|| ParquetRecordBatchReaderBuilder::try_new(f))
        .ok_or_else(|| damaged(path, "damaged Parquet metadata".into()))?
        .map_err(|e| damaged(path, format!("not a readable Parquet file: {e}")))
}

/// The next record batch of `reader`, none at the end.
pub(crate) fn next_batch(
    path: &Path,
    reader: &mut ParquetRecordBatchReader,
) -> Result<Option<RecordBatch>, AnalyzeError> {
    catch_quietly(|| reader.next())
        .ok_or_else(|| {
            damaged(
                path,
                "damaged Parquet data: its pages could not be decoded".into(),
            )
        })?
        .transpose()
        .map_err(|e| damaged(path, e.to_string()))
}

fn damaged(path: &Path, message: String) -> AnalyzeError {
    AnalyzeError::Io {
        file: path.display().to_string(),
        message,
    }
}

/// Appends the rows of the Parquet file at `path` to `b`.
pub(crate) fn read_into(path: &Path, b: &mut Builder) -> Result<(), AnalyzeError> {
    let builder = open(path)?;
    let schema = builder.schema().clone();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let file = path.display().to_string();
    let resolved = b.start_file(&file, &names, |c| is_list(schema.field(c).data_type()))?;
    let mut reader = catch_quietly(|| builder.with_batch_size(8192).build())
        .ok_or_else(|| damaged(path, "damaged Parquet metadata".into()))?
        .map_err(|e| damaged(path, e.to_string()))?;
    let mut row = 0usize;
    while let Some(batch) = next_batch(path, &mut reader)? {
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
    Ok(open(path)?
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::{Float32Array, Float64Array, Int16Array};

    #[test]
    fn list_elements_are_read_from_their_range_and_bad_ones_named() {
        let mut out = Vec::new();
        let floats = Float32Array::from(vec![9.0, 1.5, 2.5, 9.0]);
        assert_eq!(elements(&floats, 1..3, &mut out), Ok(2));
        assert_eq!(out, [1.5, 2.5]);
        let ints = Int16Array::from(vec![7, -3]);
        assert_eq!(elements(&ints, 0..2, &mut out), Ok(2));
        assert_eq!(out[2..], [7.0, -3.0]);
        let nan = Float32Array::from(vec![0.0, 1.0, f32::NAN]);
        assert_eq!(
            elements(&nan, 1..3, &mut out),
            Err("element 1 is NaN, not a finite number".into())
        );
        let null = Float64Array::from(vec![Some(1.0), None]);
        assert_eq!(
            elements(&null, 0..2, &mut out),
            Err("element 1 is null or not numeric".into())
        );
    }
}
