//! The in-memory table of rows the maps learn from, and the one per-row path every reader
//! feeds it through ([`Builder::push`]): CSV records and Parquet batches differ only in how
//! a cell is turned into numbers or text ([`Cells`]). Given a [`Sink`], the builder hands the
//! rows on in [`Chunk`]s of [`CHUNK_ROWS`] instead of keeping them, so a data set larger than
//! memory streams through.

use std::collections::HashMap;

use crate::error::{AnalyzeError, Location};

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
    /// Keep only rows where this column equals 1 or true (session folders and our LeRobot
    /// export: `under_control`, the ticks that are examples).
    pub filter: Option<String>,
    /// Episodes to leave out, by identifier (a session's teleoperation lap, `0`).
    pub exclude_episodes: Vec<String>,
}

/// The rows to analyse, in stream order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Table {
    /// Names of the sensor dimensions (list elements as `name[i]` unless the data set names
    /// them).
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
    /// Data-row number of each row (from 1), counted over all input files in reading order.
    pub source_row: Vec<usize>,
    /// Frames per second, when the data set says (LeRobot `info.json`).
    pub fps: Option<f64>,
    /// The files read, in order.
    pub files: Vec<String>,
    /// What the reader noticed about the input that a user should know (e.g. a recording cut
    /// off by a crash).
    pub notes: Vec<String>,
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
    /// The names, fps and files, without the rows (what a streaming read returns).
    pub fn meta(&self) -> Table {
        Table {
            sensor_names: self.sensor_names.clone(),
            action_names: self.action_names.clone(),
            episode_names: self.episode_names.clone(),
            operator: self.operator.as_ref().map(|_| Vec::new()),
            operator_names: self.operator_names.clone(),
            fps: self.fps,
            files: self.files.clone(),
            notes: self.notes.clone(),
            ..Table::default()
        }
    }
}

/// Rows per [`Chunk`] when streaming: large enough that per-chunk work (spawning a thread per
/// map) is negligible, small enough to leave memory to the data set's statistics. A streamed
/// chunk is held up to four times: as the reader fills it, as handed over and as taken
/// (`score::passes::read_ahead`; 96 bytes a row each at 8 + 2 dimensions with an operator
/// column), and scaled (80). The scoring's threads also keep freed memory of their own, more
/// the larger the chunks. In a streamed 1 M-row run (`coherence analyze --stream`, contended
/// machine, load 1.6–3) the peak was 70–75 MiB on main (65 536 rows, no reading ahead);
/// here 71–85 MiB at 32 768 rows, 66–71 MiB at 16 384. The scores do not depend on the
/// chunks (`score::scoring`'s tests).
pub const CHUNK_ROWS: usize = 16_384;

/// Consecutive rows in stream order, as a [`Table`] holds them.
#[derive(Debug, Clone, Copy)]
pub struct Chunk<'a> {
    /// Sensor dimension.
    pub ds: usize,
    /// Action dimension.
    pub da: usize,
    /// Row-major sensor values.
    pub sensors: &'a [f64],
    /// Row-major action values.
    pub actions: &'a [f64],
    /// Episode index of each row.
    pub episode: &'a [u32],
    /// Operator index of each row, if an operator column was given.
    pub operator: Option<&'a [u32]>,
    /// Data-row number of each row (from 1).
    pub source_row: &'a [usize],
}

impl<'a> Chunk<'a> {
    /// All the rows of `table`.
    pub fn of(table: &'a Table) -> Self {
        Self::with_dims(table, table.sensor_dim(), table.action_dim())
    }
    fn with_dims(table: &'a Table, ds: usize, da: usize) -> Self {
        Self {
            ds,
            da,
            sensors: &table.sensors,
            actions: &table.actions,
            episode: &table.episode,
            operator: table.operator.as_deref(),
            source_row: &table.source_row,
        }
    }
    /// Rows `lo..hi` of this chunk, as a reader hands a table on in pieces.
    pub fn rows(&self, lo: usize, hi: usize) -> Chunk<'a> {
        let (ds, da) = (self.ds, self.da);
        Chunk {
            ds,
            da,
            sensors: &self.sensors[lo * ds..hi * ds],
            actions: &self.actions[lo * da..hi * da],
            episode: &self.episode[lo..hi],
            operator: self.operator.map(|o| &o[lo..hi]),
            source_row: &self.source_row[lo..hi],
        }
    }
    /// Rows.
    pub fn len(&self) -> usize {
        self.episode.len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.episode.is_empty()
    }
}

/// Where a streaming read delivers its rows.
pub type Sink<'a> = &'a mut dyn FnMut(Chunk<'_>) -> Result<(), AnalyzeError>;

/// Interns identifiers in order of first appearance.
#[derive(Default)]
pub(crate) struct Names {
    index: HashMap<String, u32>,
    pub(crate) names: Vec<String>,
}

impl Names {
    pub(crate) fn id(&mut self, name: &str) -> u32 {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        let i = self.names.len() as u32;
        self.index.insert(name.to_string(), i);
        self.names.push(name.to_string());
        i
    }
}

/// One row of a source, cell by cell.
pub(crate) trait Cells {
    /// Appends the numbers of column `c` (a list column gives all its elements) to `out` and
    /// returns how many; the message says what is wrong with the cell.
    fn values(&self, c: usize, out: &mut Vec<f64>) -> Result<usize, String>;
    /// Column `c` as an identifier.
    fn text(&self, c: usize) -> String;
}

/// The positions of the requested columns among a file's columns.
pub(crate) struct Resolved {
    sensors: Vec<usize>,
    actions: Vec<usize>,
    episode: Option<usize>,
    operator: Option<usize>,
    order: Option<usize>,
    filter: Option<usize>,
    names: Vec<String>,
}

/// Accumulates rows from any number of files, then orders them; or, with a sink, passes them
/// on a chunk at a time.
pub(crate) struct Builder<'a> {
    file: String,
    spec: ColumnSpec,
    table: Table,
    episodes: Names,
    operators: Names,
    order: Vec<f64>,
    /// Width of each requested sensor then action column, fixed by the first row.
    widths: Vec<Option<usize>>,
    /// Whether each requested column is a list (names its elements `name[i]`).
    lists: Vec<bool>,
    /// Element names a data set gives for a column (LeRobot `features.*.names`).
    pub(crate) feature_names: HashMap<String, Vec<String>>,
    /// Rows seen in all files, kept or not.
    pub(crate) rows_seen: usize,
    /// Rows kept, in all chunks.
    kept: usize,
    sink: Option<Sink<'a>>,
    scratch: Vec<f64>,
}

impl<'a> Builder<'a> {
    /// A builder that keeps the rows (`sink` = none) or streams them into `sink`.
    pub(crate) fn new(spec: &ColumnSpec, sink: Option<Sink<'a>>) -> Result<Self, AnalyzeError> {
        if spec.sensors.is_empty() || spec.actions.is_empty() {
            return Err(AnalyzeError::Usage(
                "give at least one sensor column and one action column".into(),
            ));
        }
        if sink.is_some() && spec.order.is_some() {
            return Err(AnalyzeError::Usage(
                "--order-col sorts the whole data set, which streaming cannot hold: sort the \
                 files by it, or analyse without --stream"
                    .into(),
            ));
        }
        let columns = spec.sensors.len() + spec.actions.len();
        Ok(Self {
            file: String::new(),
            spec: spec.clone(),
            table: Table {
                operator: spec.operator.as_ref().map(|_| Vec::new()),
                ..Table::default()
            },
            episodes: Names::default(),
            operators: Names::default(),
            order: Vec::new(),
            widths: vec![None; columns],
            lists: vec![false; columns],
            feature_names: HashMap::new(),
            rows_seen: 0,
            kept: 0,
            sink,
            scratch: Vec::new(),
        })
    }

    /// Hands the rows held so far to the sink, if any, and forgets them.
    fn flush(&mut self) -> Result<(), AnalyzeError> {
        let Some(sink) = self.sink.as_mut() else {
            return Ok(());
        };
        if self.table.is_empty() {
            return Ok(());
        }
        let widths = |slots: std::ops::Range<usize>| -> usize {
            slots.map(|s| self.widths[s].unwrap_or(0)).sum()
        };
        let ns = self.spec.sensors.len();
        let (ds, da) = (widths(0..ns), widths(ns..self.widths.len()));
        sink(Chunk::with_dims(&self.table, ds, da))?;
        let t = &mut self.table;
        t.sensors.clear();
        t.actions.clear();
        t.episode.clear();
        t.source_row.clear();
        if let Some(o) = t.operator.as_mut() {
            o.clear();
        }
        Ok(())
    }

    /// Starts a file with columns `names`; `is_list(i)` says whether column `i` holds lists.
    pub(crate) fn start_file(
        &mut self,
        file: &str,
        names: &[String],
        is_list: impl Fn(usize) -> bool,
    ) -> Result<Resolved, AnalyzeError> {
        self.file = file.to_string();
        self.table.files.push(file.to_string());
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
        let r = Resolved {
            sensors: all(&self.spec.sensors)?,
            actions: all(&self.spec.actions)?,
            episode: opt(&self.spec.episode)?,
            operator: opt(&self.spec.operator)?,
            order: opt(&self.spec.order)?,
            filter: opt(&self.spec.filter)?,
            names: names.to_vec(),
        };
        for (slot, &c) in r.sensors.iter().chain(&r.actions).enumerate() {
            self.lists[slot] = is_list(c);
        }
        Ok(r)
    }

    fn bad(&self, at: Location, column: &str, message: String) -> AnalyzeError {
        AnalyzeError::BadCell {
            file: self.file.clone(),
            at,
            column: column.to_string(),
            message,
        }
    }

    /// One number from column `c`.
    fn number(
        &mut self,
        row: &impl Cells,
        c: usize,
        r: &Resolved,
        at: Location,
    ) -> Result<f64, AnalyzeError> {
        self.scratch.clear();
        match row.values(c, &mut self.scratch) {
            Ok(1) => Ok(self.scratch[0]),
            Ok(n) => Err(self.bad(at, &r.names[c], format!("{n} values, expected one number"))),
            Err(m) => Err(self.bad(at, &r.names[c], m)),
        }
    }

    /// The one per-row path: filter, sensors, actions, episode, operator, order.
    pub(crate) fn push(
        &mut self,
        row: &impl Cells,
        r: &Resolved,
        at: Location,
    ) -> Result<(), AnalyzeError> {
        self.rows_seen += 1;
        if let Some(f) = r.filter {
            if self.number(row, f, r, at)? != 1.0 {
                return Ok(());
            }
        }
        let episode = match r.episode {
            Some(c) => row.text(c),
            None => "all".to_string(),
        };
        if self.spec.exclude_episodes.contains(&episode) {
            return Ok(());
        }
        for (slot, &c) in r.sensors.iter().chain(&r.actions).enumerate() {
            let target = if slot < r.sensors.len() {
                &mut self.table.sensors
            } else {
                &mut self.table.actions
            };
            let got = row
                .values(c, target)
                .map_err(|m| self.bad(at, &r.names[c], m))?;
            match self.widths[slot] {
                None => self.widths[slot] = Some(got),
                Some(w) if w != got => {
                    return Err(AnalyzeError::ListLength {
                        file: self.file.clone(),
                        at,
                        column: r.names[c].clone(),
                        got,
                        expected: w,
                    });
                }
                Some(_) => {}
            }
        }
        let id = self.episodes.id(&episode);
        self.table.episode.push(id);
        if let Some(c) = r.operator {
            let id = self.operators.id(&row.text(c));
            if let Some(o) = self.table.operator.as_mut() {
                o.push(id);
            }
        }
        if let Some(c) = r.order {
            let v = self.number(row, c, r, at)?;
            self.order.push(v);
        }
        self.table.source_row.push(self.rows_seen);
        self.kept += 1;
        if self.sink.is_some() && self.table.len() >= CHUNK_ROWS {
            self.flush()?;
        }
        Ok(())
    }

    /// Names of the requested columns' dimensions: a data set's own names where it gives
    /// them for every element, else `name[i]` for list elements and the column name.
    fn dimension_names(&self, columns: &[String], slots: std::ops::Range<usize>) -> Vec<String> {
        columns
            .iter()
            .zip(slots)
            .flat_map(|(name, slot)| {
                let w = self.widths[slot].unwrap_or(1);
                match self.feature_names.get(name) {
                    Some(given) if given.len() == w => given.clone(),
                    _ if self.lists[slot] => (0..w).map(|k| format!("{name}[{k}]")).collect(),
                    _ => vec![name.clone()],
                }
            })
            .collect()
    }

    /// The table; when streaming, the rows left are delivered first and the table returned
    /// holds everything but the rows.
    pub(crate) fn finish(mut self) -> Result<Table, AnalyzeError> {
        self.flush()?;
        if self.kept == 0 {
            return Err(AnalyzeError::Empty {
                file: self.table.files.join(", "),
            });
        }
        let ns = self.spec.sensors.len();
        let na = self.spec.actions.len();
        self.table.sensor_names = self.dimension_names(&self.spec.sensors, 0..ns);
        self.table.action_names = self.dimension_names(&self.spec.actions, ns..ns + na);
        self.table.episode_names = std::mem::take(&mut self.episodes.names);
        self.table.operator_names = std::mem::take(&mut self.operators.names);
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
}
