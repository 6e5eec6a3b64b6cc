//! Passes over the rows, a chunk at a time, with one thread per map: the statistics that
//! scale the data, the training of plain maps, and the two scoring passes of
//! [`incoherence`](super::incoherence). The same code serves a table held in memory (one
//! chunk) and a data set streamed from its files (many), so both give the same scores.

use coherence_learn::{Region, RegionStats};
use coherence_som::Som;

use super::incoherence::{spread_of, GroupResiduals, NodeSums};
use super::normalize::{apply, ColumnStats};
use crate::error::AnalyzeError;
use crate::input::{Chunk, Sink, Table};

/// One full pass over the data set: every chunk, in stream order, into the sink; returns the
/// table's names (no rows).
pub type Pass<'a> = &'a mut dyn FnMut(Sink<'_>) -> Result<Table, AnalyzeError>;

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
fn finish_chunk(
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
pub type Task<'s> = (&'static str, Box<dyn FnOnce() + Send + 's>);

/// Runs every task on its own thread and waits for all; a panic is an internal error
/// naming the task.
pub fn run_all(tasks: Vec<Task<'_>>) -> Result<(), AnalyzeError> {
    std::thread::scope(|scope| {
        let handles: Vec<_> = tasks
            .into_iter()
            .map(|(name, task)| (name, scope.spawn(task)))
            .collect();
        let mut first = Ok(());
        for (name, h) in handles {
            if let Err(p) = h.join() {
                if first.is_ok() {
                    first = Err(AnalyzeError::Internal(format!(
                        "the {name} thread panicked: {}",
                        panic_message(p.as_ref())
                    )));
                }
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
    sensors: ColumnStats,
    actions: ColumnStats,
}

impl Shape {
    /// The scaling `how` asks for.
    pub fn scaling(&self, how: super::Normalize) -> Scaling {
        Scaling {
            sensors: self.sensors.scaling(how),
            actions: self.actions.scaling(how),
        }
    }
}

/// Counts the rows and gathers the column statistics.
pub fn shape(pass: Pass<'_>) -> Result<Shape, AnalyzeError> {
    let mut shape: Option<Shape> = None;
    pass(&mut |c: Chunk<'_>| {
        let s = shape.get_or_insert_with(|| Shape {
            rows: 0,
            ds: c.ds,
            da: c.da,
            groups: Groups {
                episodes: 0,
                operators: c.operator.map(|_| 0),
            },
            last_episode: 0,
            sensors: ColumnStats::new(c.ds),
            actions: ColumnStats::new(c.da),
        });
        s.rows += c.len();
        let most = |v: &[u32]| v.iter().max().map_or(0, |&m| m as usize + 1);
        s.groups.episodes = s.groups.episodes.max(most(c.episode));
        if let (Some(o), Some(op)) = (s.groups.operators.as_mut(), c.operator) {
            *o = (*o).max(most(op));
        }
        s.last_episode = c.episode.last().copied().unwrap_or(s.last_episode);
        s.sensors.add(c.sensors);
        s.actions.add(c.actions);
        Ok(())
    })?;
    shape.ok_or_else(|| AnalyzeError::Usage("nothing to analyse: no rows".into()))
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
                let task: Box<dyn FnOnce() + Send + '_> = Box::new(move || {
                    let mut moved = Vec::new();
                    for x in rows.chunks_exact(dim) {
                        // The rows were checked finite when read and the map was built for
                        // this dimension, so training cannot fail.
                        let _ = som.train(x, &mut moved);
                    }
                });
                ("map-training", task)
            })
            .collect();
        finish_chunk(tasks, &mut done, c.len(), progress)
    })
    .map(|_| ())
}

/// The groups rows are scored against: episodes, and operators if there are any.
#[derive(Debug, Clone, Copy)]
pub struct Groups {
    /// Episodes.
    pub episodes: usize,
    /// Operators (none without an operator column).
    pub operators: Option<usize>,
}

/// What the scoring passes find.
#[derive(Debug, Clone)]
pub struct Scored {
    /// Per episode: rows, incoherence, support.
    pub episodes: Vec<(usize, f64, f64)>,
    /// Per operator, likewise (against the other operators).
    pub operators: Vec<(usize, f64, f64)>,
    /// The operator of each episode's first row.
    pub episode_operator: Vec<Option<u32>>,
    /// Per extra sensor map (the stability seeds), every episode's incoherence under it.
    pub stability: Vec<Vec<f64>>,
    /// The sensor regions (scaled actions; members are data-row numbers).
    pub regions: Vec<Region>,
    /// Mean incoherence over all rows.
    pub overall: f64,
    /// The final MQE (eq. 2) of the sensor map and of the action map.
    pub mqe: (f64, f64),
}

/// Accumulators of the reported sensor map.
struct Main {
    episodes: NodeSums,
    operators: Option<NodeSums>,
    regions: RegionStats,
    first_operator: Vec<Option<u32>>,
    distance: f64,
}

/// Scores every row with the trained maps: `sensor` (the reported map), `action`, and
/// `others` (sensor maps of other seeds, for the ranking's stability). Two passes.
pub fn score(
    pass: Pass<'_>,
    scaling: &Scaling,
    (sensor, action, others): (&Som, &Som, &[Som]),
    groups: Groups,
    progress: &mut dyn FnMut(usize),
) -> Result<Scored, AnalyzeError> {
    let (u, ds, da) = (sensor.nodes(), sensor.dim(), action.dim());
    let mut main = Main {
        episodes: NodeSums::new(u, groups.episodes, da, ds),
        operators: groups.operators.map(|o| NodeSums::new(u, o, da, ds)),
        regions: RegionStats::new(u, da, REGION_ROWS),
        first_operator: vec![None; groups.episodes],
        distance: 0.0,
    };
    let mut action_distance = 0.0;
    let mut other_sums: Vec<NodeSums> = others
        .iter()
        .map(|m| NodeSums::new(m.nodes(), groups.episodes, da, 0))
        .collect();
    let mut done = 0;
    pass(&mut |c: Chunk<'_>| {
        let (scaled, c) = (&scaling.apply(&c), &c);
        let row = |r: usize| scaled.row(r);
        let mut tasks: Vec<Task<'_>> = Vec::new();
        let m = &mut main;
        tasks.push((
            "sensor map's scoring",
            Box::new(move || {
                for r in 0..c.len() {
                    let (s, a) = row(r);
                    let (b, d) = sensor.bmu(s);
                    m.distance += d;
                    let ep = c.episode[r];
                    m.episodes.add(b as u32, ep, a, s);
                    if let (Some(sums), Some(op)) = (m.operators.as_mut(), c.operator) {
                        sums.add(b as u32, op[r], a, s);
                        m.first_operator[ep as usize].get_or_insert(op[r]);
                    }
                    m.regions.count(b, c.source_row[r], a);
                }
            }),
        ));
        let ad = &mut action_distance;
        tasks.push((
            "action map's",
            Box::new(move || {
                for r in 0..c.len() {
                    *ad += action.bmu(row(r).1).1;
                }
            }),
        ));
        for (som, sums) in others.iter().zip(other_sums.iter_mut()) {
            tasks.push((
                "stability map's",
                Box::new(move || {
                    for r in 0..c.len() {
                        let (s, a) = row(r);
                        sums.add(som.bmu(s).0 as u32, c.episode[r], a, &[]);
                    }
                }),
            ));
        }
        finish_chunk(tasks, &mut done, c.len(), progress)
    })?;

    let (total, rows) = main.episodes.action_total();
    let mean_action: Vec<f64> = total.iter().map(|t| t / rows.max(1.0)).collect();
    let region_means = main.regions.means();
    let mut ep_refs = main.episodes.references(sensor);
    let mut op_refs = main.operators.map(|s| s.references(sensor));
    let mut other_refs: Vec<_> = other_sums
        .into_iter()
        .zip(others)
        .map(|(s, som)| s.references(som))
        .collect();
    let mut ep_res = GroupResiduals::new(groups.episodes, true);
    let mut op_res = groups.operators.map(|o| GroupResiduals::new(o, true));
    let mut other_res: Vec<GroupResiduals> = others
        .iter()
        .map(|_| GroupResiduals::new(groups.episodes, false))
        .collect();
    let mut regions = main.regions;
    let mut spread_sum = 0.0;
    let mut done = 0;
    pass(&mut |c: Chunk<'_>| {
        let (scaled, c) = (&scaling.apply(&c), &c);
        let row = |r: usize| scaled.row(r);
        let mut tasks: Vec<Task<'_>> = Vec::new();
        let (refs, res, op_refs, op_res) = (&mut ep_refs, &mut ep_res, &mut op_refs, &mut op_res);
        let (regions, region_means, spread_sum, mean_action) =
            (&mut regions, &region_means, &mut spread_sum, &mean_action);
        tasks.push((
            "sensor map's scoring",
            Box::new(move || {
                for r in 0..c.len() {
                    let (s, a) = row(r);
                    let b = sensor.bmu(s).0 as u32;
                    res.add(c.episode[r], refs.residual(b, c.episode[r], a, s));
                    if let (Some(refs), Some(res), Some(op)) =
                        (op_refs.as_mut(), op_res.as_mut(), c.operator)
                    {
                        res.add(op[r], refs.residual(b, op[r], a, s));
                    }
                    regions.deviate(b as usize, a, region_means);
                    *spread_sum += coherence_som::distance(a, mean_action);
                }
            }),
        ));
        for (refs, res) in other_refs.iter_mut().zip(other_res.iter_mut()) {
            tasks.push((
                "stability map's",
                Box::new(move || {
                    for r in 0..c.len() {
                        let (s, a) = row(r);
                        let b = refs.som().bmu(s).0 as u32;
                        res.add(c.episode[r], refs.residual(b, c.episode[r], a, s));
                    }
                }),
            ));
        }
        finish_chunk(tasks, &mut done, c.len(), progress)
    })?;

    let n = rows as usize;
    let norm = spread_of(spread_sum, n);
    let (residual_sum, _) = ep_res.total();
    // eq. 2: the distances' sum over the map's nodes × dimension.
    let mqe = |sum: f64, m: &Som| sum / (m.nodes() * m.dim()) as f64;
    Ok(Scored {
        episodes: ep_res.finish(norm),
        operators: op_res.map_or_else(Vec::new, |r| r.finish(norm)),
        episode_operator: main.first_operator,
        stability: other_res
            .into_iter()
            .map(|r| r.finish(norm).into_iter().map(|g| g.1).collect())
            .collect(),
        regions: regions.finish(),
        overall: residual_sum / n.max(1) as f64 / norm,
        mqe: (mqe(main.distance, sensor), mqe(action_distance, action)),
    })
}
