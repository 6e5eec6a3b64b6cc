//! Passes over the rows, a chunk at a time, with one thread per map: the statistics that
//! scale the data and the training of plain maps; [`scoring`](super::scoring) has the two
//! scoring passes. The same code serves a table held in memory (one
//! chunk) and a data set streamed from its files (many), so both give the same scores. A
//! streamed pass reads on a thread of its own, a chunk ahead of the work ([`read_ahead`]).

use coherence_som::Som;

use super::normalize::{apply, ColumnStats};
use crate::error::AnalyzeError;
use crate::input::{Chunk, Sink, Table};

/// One full pass over the data set: every chunk, in stream order, into the sink; returns the
/// table's names (no rows).
pub type Pass<'a> = &'a mut dyn FnMut(Sink<'_>) -> Result<Table, AnalyzeError>;

/// A pass that can run on a thread of its own: what [`read_ahead`] takes.
pub type SendPass<'a> = &'a mut (dyn FnMut(Sink<'_>) -> Result<Table, AnalyzeError> + Send);

/// A chunk's rows, owned, to be handed from the reading thread to the one that takes them.
#[derive(Default)]
struct Owned {
    ds: usize,
    da: usize,
    sensors: Vec<f64>,
    actions: Vec<f64>,
    episode: Vec<u32>,
    operator: Option<Vec<u32>>,
    source_row: Vec<usize>,
}

impl Owned {
    /// Holds a copy of `c`, in the buffers it already has.
    fn fill(&mut self, c: &Chunk<'_>) {
        fn copy<T: Copy>(to: &mut Vec<T>, from: &[T]) {
            to.clear();
            to.extend_from_slice(from);
        }
        (self.ds, self.da) = (c.ds, c.da);
        copy(&mut self.sensors, c.sensors);
        copy(&mut self.actions, c.actions);
        copy(&mut self.episode, c.episode);
        copy(&mut self.source_row, c.source_row);
        match c.operator {
            Some(o) => copy(self.operator.get_or_insert_with(Vec::new), o),
            None => self.operator = None,
        }
    }

    fn chunk(&self) -> Chunk<'_> {
        Chunk {
            ds: self.ds,
            da: self.da,
            sensors: &self.sensors,
            actions: &self.actions,
            episode: &self.episode,
            operator: self.operator.as_deref(),
            source_row: &self.source_row,
        }
    }
}

/// Runs `pass` on a thread of its own, which reads and decodes the next chunk while `sink`
/// takes this one: the reading was a tenth of a streamed run's work, done while every
/// scoring thread waited. The chunks reach `sink` in the same order, so nothing else
/// changes. The hand-over waits for `sink` to take each chunk, so one more chunk than
/// before is held (the one handed over) besides the one the reader is filling. An error of
/// `sink` stops the reading and is the one returned (the reader's, then, only follows
/// from it).
pub fn read_ahead(pass: SendPass<'_>, sink: Sink<'_>) -> Result<Table, AnalyzeError> {
    let (tx, rx) = std::sync::mpsc::sync_channel::<Owned>(0);
    // Taken chunks go back to the reader to be filled again: new buffers for every chunk,
    // allocated on one thread and freed on another, left more memory resident.
    let (back, taken_back) = std::sync::mpsc::sync_channel::<Owned>(2);
    std::thread::scope(|scope| {
        let reader = scope.spawn(move || {
            pass(&mut |c: Chunk<'_>| {
                let mut owned = taken_back.try_recv().unwrap_or_default();
                owned.fill(&c);
                tx.send(owned)
                    .map_err(|_| AnalyzeError::Internal("the rows were no longer taken".into()))
            })
        });
        let mut taken = Ok(());
        for owned in rx.iter() {
            taken = sink(owned.chunk());
            if taken.is_err() {
                break;
            }
            // The reader holds at most two, so there is room; if not, the buffers go.
            let _ = back.try_send(owned);
        }
        drop(rx);
        let read = reader.join().unwrap_or_else(|p| {
            Err(AnalyzeError::Internal(format!(
                "the reading thread panicked: {}",
                panic_message(p.as_ref())
            )))
        });
        taken?;
        read
    })
}

/// Region rows kept per node, for `regions.csv`.
pub const REGION_ROWS: usize = 50;

/// Per-column scaling of the sensors and the actions.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaling {
    /// Sensor columns' `(offset, scale)`.
    pub sensors: Vec<(f64, f64)>,
    /// Action columns'.
    pub actions: Vec<(f64, f64)>,
}

impl Scaling {
    /// The chunk's sensors and actions, scaled.
    pub fn apply(&self, c: &Chunk<'_>) -> Scaled {
        Scaled {
            sensors: apply(c.sensors, c.ds, &self.sensors),
            actions: apply(c.actions, c.da, &self.actions),
            ds: c.ds,
            da: c.da,
        }
    }
}

/// A chunk's rows, scaled.
#[derive(Debug, Clone)]
pub struct Scaled {
    /// Row-major sensor values.
    pub sensors: Vec<f64>,
    /// Row-major action values.
    pub actions: Vec<f64>,
    ds: usize,
    da: usize,
}

impl Scaled {
    /// Row `r`'s sensors and action.
    pub fn row(&self, r: usize) -> (&[f64], &[f64]) {
        (
            &self.sensors[r * self.ds..(r + 1) * self.ds],
            &self.actions[r * self.da..(r + 1) * self.da],
        )
    }
}

/// Runs a chunk's tasks, then reports the rows done so far.
pub(super) fn finish_chunk(
    tasks: Vec<Task<'_>>,
    done: &mut usize,
    rows: usize,
    progress: &mut dyn FnMut(usize),
) -> Result<(), AnalyzeError> {
    run_all(tasks)?;
    *done += rows;
    progress(*done);
    Ok(())
}

/// What a panic carried, as text.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "no message".into())
}

/// Work for one thread, and its name for the error if it panics.
pub type Task<'s> = (
    &'static str,
    Box<dyn FnOnce() -> Result<(), AnalyzeError> + Send + 's>,
);

/// Runs every task on its own thread and waits for all; returns the first error, a panic
/// being an internal error naming the task.
pub fn run_all(tasks: Vec<Task<'_>>) -> Result<(), AnalyzeError> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = tasks
            .into_iter()
            .map(|(name, task)| (name, scope.spawn(task)))
            .collect();
        let mut first = Ok(());
        for (name, h) in handles {
            let done = h.join().unwrap_or_else(|p| {
                Err(AnalyzeError::Internal(format!(
                    "the {name} thread panicked: {}",
                    panic_message(p.as_ref())
                )))
            });
            if first.is_ok() {
                first = done;
            }
        }
        first
    })
}

/// What a statistics pass learns about a data set: its size, dimensions and column ranges.
#[derive(Debug, Clone)]
pub struct Shape {
    /// Rows.
    pub rows: usize,
    /// Sensor dimension.
    pub ds: usize,
    /// Action dimension.
    pub da: usize,
    /// Episodes and operators (by the largest index seen).
    pub groups: Groups,
    /// Episode of the last row.
    pub last_episode: u32,
    /// The table's names (no rows), as the pass returned them.
    pub names: Table,
    /// What identifies the rows this pass read.
    pub fingerprint: Fingerprint,
    sensors: ColumnStats,
    actions: ColumnStats,
}

impl Shape {
    /// The scaling `how` asks for; a column that cannot be scaled is a usage error naming it.
    pub fn scaling(&self, how: super::Normalize) -> Result<Scaling, AnalyzeError> {
        let named = |names: &[String], (c, lo, hi): (usize, f64, f64)| {
            let name = names.get(c).map_or("?", String::as_str);
            AnalyzeError::Usage(format!(
                "column '{name}': its values, from {lo} to {hi}, are too far apart to scale in \
                 floating point; rescale the column"
            ))
        };
        Ok(Scaling {
            sensors: self
                .sensors
                .scaling(how)
                .map_err(|e| named(&self.names.sensor_names, e))?,
            actions: self
                .actions
                .scaling(how)
                .map_err(|e| named(&self.names.action_names, e))?,
        })
    }
}

/// What identifies the rows of a pass: how many, and the sums of their data-row numbers and
/// episodes. A later pass that reads other rows (files changed while they were read) shows
/// a different one.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Fingerprint {
    rows: usize,
    source_rows: u64,
    episodes: u64,
}

impl Fingerprint {
    /// Adds the rows of `c`.
    pub fn add(&mut self, c: &Chunk<'_>) {
        self.rows += c.len();
        for (&r, &e) in c.source_row.iter().zip(c.episode) {
            self.source_rows = self.source_rows.wrapping_add(r as u64);
            self.episodes = self.episodes.wrapping_add(u64::from(e));
        }
    }
}

/// Counts the rows and gathers the column statistics.
pub fn shape(pass: Pass<'_>) -> Result<Shape, AnalyzeError> {
    let mut shape: Option<Shape> = None;
    let names = pass(&mut |c: Chunk<'_>| {
        let s = shape.get_or_insert_with(|| Shape {
            rows: 0,
            ds: c.ds,
            da: c.da,
            groups: Groups {
                episodes: Vec::new(),
                operators: c.operator.map(|_| Vec::new()),
            },
            last_episode: 0,
            names: Table::default(),
            fingerprint: Fingerprint::default(),
            sensors: ColumnStats::new(c.ds),
            actions: ColumnStats::new(c.da),
        });
        s.rows += c.len();
        s.fingerprint.add(&c);
        s.groups.count(&c);
        s.last_episode = c.episode.last().copied().unwrap_or(s.last_episode);
        s.sensors.add(c.sensors);
        s.actions.add(c.actions);
        Ok(())
    })?;
    let mut shape =
        shape.ok_or_else(|| AnalyzeError::Usage("nothing to analyse: no rows".into()))?;
    shape.names = names;
    Ok(shape)
}

/// Which map a [`train`] task feeds: the sensors or the actions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Feeds {
    /// The scaled sensor vectors.
    Sensors,
    /// The scaled actions.
    Actions,
}

/// Trains every map, in stream order, on what it feeds on; `progress(rows)` after each chunk.
pub fn train(
    pass: Pass<'_>,
    scaling: &Scaling,
    maps: &mut [(Feeds, Som)],
    progress: &mut dyn FnMut(usize),
) -> Result<(), AnalyzeError> {
    let mut done = 0;
    pass(&mut |c: Chunk<'_>| {
        let scaled = scaling.apply(&c);
        let (xs, xa) = (&scaled.sensors, &scaled.actions);
        let tasks = maps
            .iter_mut()
            .map(|(feeds, som)| {
                let (rows, dim) = match feeds {
                    Feeds::Sensors => (xs, c.ds),
                    Feeds::Actions => (xa, c.da),
                };
                let task: Box<dyn FnOnce() -> Result<(), AnalyzeError> + Send + '_> =
                    Box::new(move || {
                        let mut moved = Vec::new();
                        for x in rows.chunks_exact(dim) {
                            som.train(x, &mut moved)?;
                        }
                        Ok(())
                    });
                ("map-training", task)
            })
            .collect();
        finish_chunk(tasks, &mut done, c.len(), progress)
    })
    .map(|_| ())
}

/// The groups rows are scored against: episodes, and operators if there are any, with the
/// rows of each.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Groups {
    /// Rows of each episode.
    pub episodes: Vec<usize>,
    /// Rows of each operator (none without an operator column).
    pub operators: Option<Vec<usize>>,
}

impl Groups {
    /// Counts the rows of `c` under their groups.
    fn count(&mut self, c: &Chunk<'_>) {
        let add = |rows: &mut Vec<usize>, ids: &[u32]| {
            for &g in ids {
                let g = g as usize;
                if g >= rows.len() {
                    rows.resize(g + 1, 0);
                }
                rows[g] += 1;
            }
        };
        add(&mut self.episodes, c.episode);
        if let (Some(rows), Some(ids)) = (self.operators.as_mut(), c.operator) {
            add(rows, ids);
        }
    }

    /// Whether every row of `c` belongs to a group counted here.
    pub fn covers(&self, c: &Chunk<'_>) -> bool {
        let within = |ids: &[u32], n: usize| ids.iter().all(|&g| (g as usize) < n);
        within(c.episode, self.episodes.len())
            && match (&self.operators, c.operator) {
                (Some(rows), Some(ids)) => within(ids, rows.len()),
                (None, None) => true,
                _ => false,
            }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn read_ahead_hands_on_every_chunk_in_order_and_stops_at_the_takers_error() {
        let t = Table {
            sensor_names: vec!["s".into()],
            action_names: vec!["a".into()],
            episode_names: vec!["e".into()],
            sensors: (0..10).map(f64::from).collect(),
            actions: (0..10).map(|k| f64::from(k) / 2.0).collect(),
            episode: vec![0; 10],
            source_row: (1..=10).collect(),
            ..Table::default()
        };
        let mut pass = |sink: Sink<'_>| -> Result<Table, AnalyzeError> {
            for lo in (0..10).step_by(3) {
                let hi = (lo + 3).min(10);
                sink(Chunk::of(&t).rows(lo, hi))?;
            }
            Ok(t.meta())
        };
        let mut seen = Vec::new();
        let names = read_ahead(&mut pass, &mut |c| {
            seen.extend(c.source_row.iter().zip(c.actions).map(|(&r, &a)| (r, a)));
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(names, t.meta());
        let all: Vec<(usize, f64)> = t
            .source_row
            .iter()
            .copied()
            .zip(t.actions.clone())
            .collect();
        assert_eq!(seen, all);
        let mut taken = 0;
        let stopped = read_ahead(&mut pass, &mut |_| {
            taken += 1;
            if taken == 2 {
                return Err(AnalyzeError::Usage("stop".into()));
            }
            Ok(())
        });
        assert!(
            matches!(&stopped, Err(AnalyzeError::Usage(m)) if m == "stop"),
            "{stopped:?}"
        );
        assert_eq!(taken, 2);
    }
}
