//! Reading demonstration data: CSV, Parquet (list columns expand to their elements), and the
//! session folders `coherence teach` writes, into one in-memory table of rows.
//!
//! Parquet is read one record batch at a time and each batch's values are appended to the
//! row-major buffers the maps learn from, then the batch is dropped: the decoded columns are
//! never held twice.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;

use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::error::AnalyzeError;

/// Which columns hold what.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ColumnSpec {
    /// Sensor columns (a Parquet list column stands for all its elements).
    pub sensors: Vec<String>,
    /// Action columns (likewise).
    pub actions: Vec<String>,
    /// Episode identifier (any type); none = one episode.
    pub episode: Option<String>,
    /// Operator identifier (any type).
    pub operator: Option<String>,
    /// Column giving the stream order; rows are sorted by it (stably). None = file order.
    pub order: Option<String>,
    /// Keep only rows where this column equals 1 (session folders: `under_control`).
    pub filter: Option<String>,
}

/// The rows to analyse, in stream order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Names of the sensor dimensions (list elements as `name[i]`).
    pub sensor_names: Vec<String>,
    /// Names of the action dimensions.
    pub action_names: Vec<String>,
    /// Row-major sensor values.
    pub sensors: Vec<f64>,
    /// Row-major action values.
    pub actions: Vec<f64>,
    /// Episode index of each row (into `episode_names`).
    pub episode: Vec<u32>,
    /// Episode names in order of first appearance.
    pub episode_names: Vec<String>,
    /// Operator index of each row, if an operator column was given.
    pub operator: Option<Vec<u32>>,
    /// Operator names in order of first appearance.
    pub operator_names: Vec<String>,
    /// Data-row number in the file (from 1) of each row.
    pub source_row: Vec<usize>,
}

impl Table {
    /// Rows.
    pub fn len(&self) -> usize {
        self.source_row.len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.source_row.is_empty()
    }
    /// Sensor dimension.
    pub fn sensor_dim(&self) -> usize {
        self.sensor_names.len()
    }
    /// Action dimension.
    pub fn action_dim(&self) -> usize {
        self.action_names.len()
    }
}

/// Interns identifiers in order of first appearance.
#[derive(Default)]
struct Names {
    index: HashMap<String, u32>,
    names: Vec<String>,
}

impl Names {
    fn id(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        let i = self.names.len() as u32;
        self.index.insert(name.to_string(), i);
        self.names.push(name.to_string());
        i
    }
}

/// Accumulates rows from any source, then orders them.
struct Builder {
    file: String,
    spec: ColumnSpec,
    table: Table,
    episodes: Names,
    operators: Names,
    order: Vec<f64>,
}

impl Builder {
    fn new(file: &str, spec: &ColumnSpec) -> Result<Self, AnalyzeError> {
        if spec.sensors.is_empty() || spec.actions.is_empty() {
            return Err(AnalyzeError::Usage(
                "give at least one sensor column and one action column".into(),
            ));
        }
        Ok(Self {
            file: file.to_string(),
            spec: spec.clone(),
            table: Table {
                operator: spec.operator.as_ref().map(|_| Vec::new()),
                ..Table::default()
            },
            episodes: Names::default(),
            operators: Names::default(),
            order: Vec::new(),
        })
    }

    fn finish(mut self) -> Result<Table, AnalyzeError> {
        if self.table.is_empty() {
            return Err(AnalyzeError::Empty { file: self.file });
        }
        if self.spec.episode.is_none() {
            self.episodes.id("all");
        }
        self.table.episode_names = self.episodes.names;
        self.table.operator_names = self.operators.names;
        if self.spec.order.is_some() {
            let mut idx: Vec<usize> = (0..self.table.len()).collect();
            idx.sort_by(|&a, &b| self.order[a].total_cmp(&self.order[b]));
            let t = &self.table;
            let (ds, da) = (t.sensor_dim(), t.action_dim());
            let permute = |v: &[f64], d: usize| {
                idx.iter()
                    .flat_map(|&i| v[i * d..(i + 1) * d].to_vec())
                    .collect::<Vec<f64>>()
            };
            let sensors = permute(&t.sensors, ds);
            let actions = permute(&t.actions, da);
            let episode = idx.iter().map(|&i| t.episode[i]).collect();
            let operator = t
                .operator
                .as_ref()
                .map(|o| idx.iter().map(|&i| o[i]).collect());
            let source_row = idx.iter().map(|&i| t.source_row[i]).collect();
            self.table = Table {
                sensors,
                actions,
                episode,
                operator,
                source_row,
                ..std::mem::take(&mut self.table)
            };
        }
        Ok(self.table)
    }

    fn bad(&self, row: usize, column: &str, message: impl Into<String>) -> AnalyzeError {
        AnalyzeError::BadCell {
            file: self.file.clone(),
            row,
            column: column.to_string(),
            message: message.into(),
        }
    }

    fn number(&self, row: usize, column: &str, text: &str) -> Result<f64, AnalyzeError> {
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| self.bad(row, column, format!("'{text}' is not a number")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.bad(row, column, format!("{v} is not a finite number")))
        }
    }
}

/// The positions of the requested columns among `names`.
struct Resolved {
    sensors: Vec<usize>,
    actions: Vec<usize>,
    episode: Option<usize>,
    operator: Option<usize>,
    order: Option<usize>,
    filter: Option<usize>,
}

fn resolve(spec: &ColumnSpec, names: &[String], file: &str) -> Result<Resolved, AnalyzeError> {
    let find = |name: &str| {
        names
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| AnalyzeError::MissingColumn {
                file: file.to_string(),
                column: name.to_string(),
                available: names.join(", "),
            })
    };
    let all = |cols: &[String]| cols.iter().map(|c| find(c)).collect::<Result<Vec<_>, _>>();
    let opt = |c: &Option<String>| c.as_deref().map(find).transpose();
    Ok(Resolved {
        sensors: all(&spec.sensors)?,
        actions: all(&spec.actions)?,
        episode: opt(&spec.episode)?,
        operator: opt(&spec.operator)?,
        order: opt(&spec.order)?,
        filter: opt(&spec.filter)?,
    })
}

/// Reads a CSV file with a header row.
pub fn read_csv(path: &Path, spec: &ColumnSpec) -> Result<Table, AnalyzeError> {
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
    let mut b = Builder::new(&file, spec)?;
    let Resolved {
        sensors: sensor_ix,
        actions: action_ix,
        episode: episode_ix,
        operator: operator_ix,
        order: order_ix,
        filter: filter_ix,
    } = resolve(spec, &header, &file)?;
    b.table.sensor_names = spec.sensors.clone();
    b.table.action_names = spec.actions.clone();
    let mut record = csv::StringRecord::new();
    let mut row = 0;
    loop {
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
                        line: pos.as_ref().map_or(0, |p| p.line()),
                        got: *len as usize,
                        expected: *expected_len as usize,
                    },
                    _ => io(e),
                })
            }
        }
        row += 1;
        if let Some(f) = filter_ix {
            if b.number(row, &header[f], &record[f])? != 1.0 {
                continue;
            }
        }
        for &i in &sensor_ix {
            let v = b.number(row, &header[i], &record[i])?;
            b.table.sensors.push(v);
        }
        for &i in &action_ix {
            let v = b.number(row, &header[i], &record[i])?;
            b.table.actions.push(v);
        }
        let ep = episode_ix.map_or("all", |i| &record[i]).to_string();
        let id = b.episodes.id(&ep);
        b.table.episode.push(id);
        if let Some(i) = operator_ix {
            let id = b.operators.id(&record[i]);
            if let Some(o) = b.table.operator.as_mut() {
                o.push(id);
            }
        }
        if let Some(i) = order_ix {
            let v = b.number(row, &header[i], &record[i])?;
            b.order.push(v);
        }
        b.table.source_row.push(row);
    }
    b.finish()
}

/// One value of a scalar column as text (for identifiers) or a number.
fn cell_text(array: &ArrayRef, i: usize) -> String {
    use arrow_array::cast::AsArray;
    use arrow_array::types::*;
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
        _ => scalar(array, i).map(|v| v.to_string()).unwrap_or_default(),
    }
}

/// A numeric scalar, `None` for nulls and non-numeric types.
fn scalar(array: &dyn Array, i: usize) -> Option<f64> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::*;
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

/// The values of row `i` of a scalar or list column, appended to `out`; returns how many.
fn values(array: &ArrayRef, i: usize, out: &mut Vec<f64>) -> Result<usize, String> {
    use arrow_array::cast::AsArray;
    let push_all = |inner: ArrayRef, out: &mut Vec<f64>| -> Result<usize, String> {
        for j in 0..inner.len() {
            match scalar(inner.as_ref(), j) {
                Some(v) if v.is_finite() => out.push(v),
                Some(v) => return Err(format!("element {j} is {v}, not a finite number")),
                None => return Err(format!("element {j} is null or not numeric")),
            }
        }
        Ok(inner.len())
    };
    if array.is_null(i) {
        return Err("null value".into());
    }
    match array.data_type() {
        DataType::List(_) => push_all(array.as_list::<i32>().value(i), out),
        DataType::LargeList(_) => push_all(array.as_list::<i64>().value(i), out),
        DataType::FixedSizeList(_, _) => push_all(array.as_fixed_size_list().value(i), out),
        t => match scalar(array.as_ref(), i) {
            Some(v) if v.is_finite() => {
                out.push(v);
                Ok(1)
            }
            Some(v) => Err(format!("{v} is not a finite number")),
            None => Err(format!("type {t} is not numeric")),
        },
    }
}

/// Reads a Parquet file, batch by batch.
pub fn read_parquet(path: &Path, spec: &ColumnSpec) -> Result<Table, AnalyzeError> {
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
    let Resolved {
        sensors: sensor_ix,
        actions: action_ix,
        episode: episode_ix,
        operator: operator_ix,
        order: order_ix,
        filter: filter_ix,
    } = resolve(spec, &names, &file)?;
    let reader = builder
        .with_batch_size(8192)
        .build()
        .map_err(|e| io(e.to_string()))?;
    let mut b = Builder::new(&file, spec)?;
    // Widths of each requested column, fixed by the first row (list columns may be wide).
    let mut widths: Vec<Option<usize>> = vec![None; sensor_ix.len() + action_ix.len()];
    let mut row = 0usize;
    for batch in reader {
        let batch: RecordBatch = batch.map_err(|e| io(e.to_string()))?;
        for i in 0..batch.num_rows() {
            row += 1;
            if let Some(fi) = filter_ix {
                if scalar(batch.column(fi).as_ref(), i) != Some(1.0) {
                    continue;
                }
            }
            for (slot, &ci) in sensor_ix.iter().chain(&action_ix).enumerate() {
                let is_sensor = slot < sensor_ix.len();
                let target = if is_sensor {
                    &mut b.table.sensors
                } else {
                    &mut b.table.actions
                };
                let got =
                    values(batch.column(ci), i, target).map_err(|m| AnalyzeError::BadCell {
                        file: file.clone(),
                        row,
                        column: names[ci].clone(),
                        message: m,
                    })?;
                match widths[slot] {
                    None => widths[slot] = Some(got),
                    Some(w) if w != got => {
                        return Err(AnalyzeError::ListLength {
                            file: file.clone(),
                            row,
                            column: names[ci].clone(),
                            got,
                            expected: w,
                        });
                    }
                    Some(_) => {}
                }
            }
            let ep =
                episode_ix.map_or_else(|| "all".to_string(), |c| cell_text(batch.column(c), i));
            let id = b.episodes.id(&ep);
            b.table.episode.push(id);
            if let Some(c) = operator_ix {
                let id = b.operators.id(&cell_text(batch.column(c), i));
                if let Some(o) = b.table.operator.as_mut() {
                    o.push(id);
                }
            }
            if let Some(c) = order_ix {
                let v =
                    scalar(batch.column(c).as_ref(), i).ok_or_else(|| AnalyzeError::BadCell {
                        file: file.clone(),
                        row,
                        column: names[c].clone(),
                        message: "not a number".into(),
                    })?;
                b.order.push(v);
            }
            b.table.source_row.push(row);
        }
    }
    let expand = |cols: &[usize], widths: &[Option<usize>]| -> Vec<String> {
        cols.iter()
            .zip(widths)
            .flat_map(|(&c, w)| {
                let w = w.unwrap_or(1);
                let list = matches!(
                    schema.field(c).data_type(),
                    DataType::List(_) | DataType::LargeList(_) | DataType::FixedSizeList(_, _)
                );
                let name = &names[c];
                (0..w)
                    .map(|k| {
                        if list {
                            format!("{name}[{k}]")
                        } else {
                            name.clone()
                        }
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    b.table.sensor_names = expand(&sensor_ix, &widths[..sensor_ix.len()]);
    b.table.action_names = expand(&action_ix, &widths[sensor_ix.len()..]);
    b.finish()
}

/// The column spec of a session folder written by `coherence teach`: the examples (ticks
/// under teacher control) of `examples.csv`, one episode per lap.
pub fn session_spec() -> ColumnSpec {
    ColumnSpec {
        sensors: (1..=8).map(|i| format!("s{i}")).collect(),
        actions: vec!["left".into(), "right".into()],
        episode: Some("lap".into()),
        operator: None,
        order: None,
        filter: Some("under_control".into()),
    }
}

/// Reads a file by its extension (`.parquet` / `.pq`, else CSV).
pub fn read(path: &Path, spec: &ColumnSpec) -> Result<Table, AnalyzeError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("parquet") | Some("pq") => read_parquet(path, spec),
        _ => read_csv(path, spec),
    }
}
