//! Streaming a table through the two maps and scoring its coherence.
//!
//! - [`normalize`]: per-dimension scaling;
//! - [`stream`]: both maps with the exact incremental MQE (eq. 2), every row by default
//!   (`mqe_every = K` refreshes it after each episode's first row, every K rows and at every
//!   episode end), one thread per map; per episode this gives the paper's eq. 3;
//! - [`incoherence`]: the score the ranking uses, and its evidence (support);
//! - [`rank`]: ranks, and the ranking's stability across sensor-map seeds.
//!
//! The raw eq. 3 predictions are not a fair per-episode score: an episode late in the stream
//! adds its MQE to a bigger sum (the map reshuffles more old examples as it learns), and a
//! map quantizing its own data well says nothing about whether actions follow the sensors —
//! an operator repeating a few clean actions at random is easy to quantize. So the ranking
//! uses a different score, computed once the stream is done, from the final sensor map:
//!
//! **incoherence** of an episode = the mean distance of its actions from what the *other*
//! episodes did in the same sensor state (see [`incoherence`]), divided by the data set's
//! overall spread of actions (mean distance from the mean action). 0 means its actions are
//! exactly what the rest of the data does in those states; about 1 means they are no closer
//! to that than to the average action, i.e. unrelated to the sensors. Leaving the episode's
//! own rows out keeps it from vouching for itself. An **operator** is scored against the
//! *other operators* only, for the same reason: their own other episodes are no evidence for
//! them. (Measured in `tests/robust.rs`, an operator who always gives the average action and
//! supplies 29 % of the data: their episodes scored 1.02 against everyone else's episodes, 1.35
//! times the noisiest careful operator's; scored against the other operators they score 1.37,
//! 1.73 times.) The score depends on the final BMUs only, not on where an
//! episode sits in the stream, and is in normalized action units so it compares across data
//! sets. With only two episodes each is judged by the other alone, and the score cannot tell
//! which one is careless.

pub mod incoherence;
pub mod normalize;
pub mod rank;
pub mod stream;

use coherence_learn::{regions_of, Monitor};
use coherence_som::{MqeTracker, Som, SomParams};
use serde::Serialize;

pub use normalize::Normalize;
pub use rank::Stability;

use crate::error::AnalyzeError;
use crate::input::Table;

/// How to analyse.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeConfig {
    /// Scaling.
    pub normalize: Normalize,
    /// The sensor map (its dimension follows the data).
    pub sensor_map: SomParams,
    /// The action map.
    pub action_map: SomParams,
    /// Exact MQE every this many rows (1 = after every row, as the paper).
    pub mqe_every: usize,
    /// Sensor-map seeds for the ranking's stability (the reported map's and the next ones);
    /// below 2, none is measured.
    pub stability_seeds: usize,
}

impl Default for AnalyzeConfig {
    fn default() -> Self {
        Self {
            normalize: Normalize::Minmax,
            sensor_map: SomParams {
                seed: 1,
                ..SomParams::with_grid(10, 10)
            },
            // As fine as the sensor map: data sets' action spaces are not known to be small, and
            // fewer examples per node keeps the exact MQE cheap.
            action_map: SomParams {
                seed: 2,
                ..SomParams::with_grid(10, 10)
            },
            mqe_every: 1,
            stability_seeds: 5,
        }
    }
}

/// The MQE of both maps after a row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MqeRow {
    /// Rows learned so far.
    pub p: usize,
    /// Episode of the last row learned.
    pub episode: String,
    /// Sensor-map MQE.
    pub mqe_sensor: f64,
    /// Action-map MQE.
    pub mqe_action: f64,
}

/// The score of one episode (or operator).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Score {
    /// Episode or operator name.
    pub name: String,
    /// Operator of the episode (episodes only, when an operator column was given).
    pub operator: Option<String>,
    /// Rows.
    pub examples: usize,
    /// eq. 3 of the sensor map over the episode's rows (raw, position-dependent).
    pub prediction_sensor: f64,
    /// eq. 3 of the action map.
    pub prediction_action: f64,
    /// The coherence score (higher = less coherent), against the nearest states the others
    /// visited; see the module docs.
    pub incoherence: f64,
    /// Fraction of its rows in states the others visited (see [`incoherence`]).
    pub support: f64,
    /// Whether enough of its rows are supported to rank it.
    pub supported: bool,
    /// 1 = most coherent; none when unsupported.
    pub rank: Option<usize>,
}

/// A sensor region with inconsistent actions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionRow {
    /// Sensor node.
    pub node: usize,
    /// Rows whose sensor BMU it is.
    pub examples: usize,
    /// RMS distance of their (normalized) actions from their mean.
    pub spread: f64,
    /// Their mean action, in the data's own units.
    pub mean_action: Vec<f64>,
    /// Their data-row numbers (from 1), at most 50.
    pub rows: Vec<usize>,
}

/// Everything the analyzer reports.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// MQE series.
    pub mqe: Vec<MqeRow>,
    /// Per episode, in order of first appearance.
    pub episodes: Vec<Score>,
    /// Per operator (empty without an operator column).
    pub operators: Vec<Score>,
    /// Sensor regions, widest action spread first.
    pub regions: Vec<RegionRow>,
    /// The data set's mean incoherence over all rows.
    pub overall_incoherence: f64,
    /// How stable the episode ranking is across sensor-map seeds.
    pub stability: Option<Stability>,
    /// The trained maps.
    pub sensor_map: MqeTracker,
    /// The trained action map.
    pub action_map: MqeTracker,
}

/// Per-episode incoherence under a plain sensor map trained with another seed.
fn episode_scores_with_seed(
    table: &Table,
    params: &SomParams,
    xs: &[f64],
    xa: &[f64],
    norm: f64,
) -> Result<Vec<f64>, AnalyzeError> {
    let (ds, da) = (table.sensor_dim(), table.action_dim());
    let mut som = Som::new(params.clone().validate()?, ds)?;
    let mut moved = Vec::new();
    for x in xs.chunks_exact(ds) {
        som.train(x, &mut moved)?;
    }
    let bmus: Vec<u32> = xs.chunks_exact(ds).map(|x| som.bmu(x).0 as u32).collect();
    let ne = table.episode_names.len();
    let res = incoherence::residuals(&som, &bmus, (xs, ds), (xa, da), &table.episode, ne);
    Ok(incoherence::by_group(&res, &table.episode, ne, norm)
        .into_iter()
        .map(|g| g.1)
        .collect())
}

/// Analyses `table`; `progress(rows_done)` is called as the stream advances.
pub fn analyze(
    table: &Table,
    config: &AnalyzeConfig,
    progress: &mut dyn FnMut(usize),
) -> Result<Analysis, AnalyzeError> {
    let (ds, da, n) = (table.sensor_dim(), table.action_dim(), table.len());
    if n == 0 || ds == 0 || da == 0 {
        return Err(AnalyzeError::Usage(
            "nothing to analyse: no rows, or no sensor or action dimensions".into(),
        ));
    }
    let xs = normalize::apply(
        &table.sensors,
        ds,
        &normalize::scaling(&table.sensors, ds, config.normalize),
    );
    let action_scale = normalize::scaling(&table.actions, da, config.normalize);
    let xa = normalize::apply(&table.actions, da, &action_scale);
    let bounds = stream::checkpoints(&table.episode, config.mqe_every);
    let (sensor, action) = stream::run(
        (config.sensor_map.clone().validate()?, &xs, ds),
        (config.action_map.clone().validate()?, &xa, da),
        &bounds,
        progress,
    )?;
    let mut monitor = Monitor::new();
    let mut mqe = Vec::with_capacity(bounds.len());
    for (i, &(_, end)) in bounds.iter().enumerate() {
        let ep = table.episode[end - 1];
        monitor.record(ep, sensor.mqe[i], action.mqe[i]);
        mqe.push(MqeRow {
            p: end,
            episode: table.episode_names[ep as usize].clone(),
            mqe_sensor: sensor.mqe[i],
            mqe_action: action.mqe[i],
        });
    }
    let (sensor, action) = (sensor.tracker, action.tracker);
    let norm = incoherence::action_spread(&xa, da);
    let ne = table.episode_names.len();
    let bmus = sensor.bmus();
    let res = incoherence::residuals(sensor.som(), bmus, (&xs, ds), (&xa, da), &table.episode, ne);
    let predictions = monitor.predictions(0, (ne as u32).saturating_sub(1));
    let mut first = vec![usize::MAX; ne];
    for (r, &e) in table.episode.iter().enumerate() {
        first[e as usize] = first[e as usize].min(r);
    }
    let mut episodes: Vec<Score> = incoherence::by_group(&res, &table.episode, ne, norm)
        .into_iter()
        .enumerate()
        .map(|(e, (rows, inc, support))| Score {
            name: table.episode_names[e].clone(),
            operator: table.operator.as_ref().and_then(|o| {
                o.get(first[e])
                    .map(|&op| table.operator_names[op as usize].clone())
            }),
            examples: rows,
            prediction_sensor: predictions.get(e).map_or(0.0, |p| p.sensor),
            prediction_action: predictions.get(e).map_or(0.0, |p| p.action),
            incoherence: inc,
            support,
            supported: support >= incoherence::MIN_SUPPORT,
            rank: None,
        })
        .collect();
    rank::rank(&mut episodes);
    let mut operators: Vec<Score> = match &table.operator {
        None => Vec::new(),
        Some(op) => {
            let no = table.operator_names.len();
            let res = incoherence::residuals(sensor.som(), bmus, (&xs, ds), (&xa, da), op, no);
            incoherence::by_group(&res, op, no, norm)
                .into_iter()
                .enumerate()
                .map(|(o, (rows, inc, support))| {
                    let name = &table.operator_names[o];
                    let mine = || {
                        episodes
                            .iter()
                            .filter(|s| s.operator.as_deref() == Some(name.as_str()))
                    };
                    Score {
                        name: name.clone(),
                        operator: None,
                        examples: rows,
                        prediction_sensor: mine().map(|s| s.prediction_sensor).sum(),
                        prediction_action: mine().map(|s| s.prediction_action).sum(),
                        incoherence: inc,
                        support,
                        supported: support >= incoherence::MIN_SUPPORT,
                        rank: None,
                    }
                })
                .collect()
        }
    };
    rank::rank(&mut operators);
    let stability = if config.stability_seeds >= 2 {
        let base = config.sensor_map.seed;
        let seeds: Vec<u64> = (0..config.stability_seeds as u64)
            .map(|k| base.wrapping_add(k))
            .collect();
        let main: Vec<f64> = episodes.iter().map(|s| s.incoherence).collect();
        // The other seeds' plain maps train independently, in parallel.
        let others: Vec<Result<Vec<f64>, AnalyzeError>> = std::thread::scope(|scope| {
            let handles: Vec<_> = seeds[1..]
                .iter()
                .map(|&seed| {
                    let params = SomParams {
                        seed,
                        ..config.sensor_map.clone()
                    };
                    let (xs, xa) = (&xs, &xa);
                    scope.spawn(move || episode_scores_with_seed(table, &params, xs, xa, norm))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join().unwrap_or_else(|p| {
                        Err(AnalyzeError::Internal(format!(
                            "a stability map's thread panicked: {}",
                            stream::panic_message(p.as_ref())
                        )))
                    })
                })
                .collect()
        });
        let mut all = vec![main];
        for o in others {
            all.push(o?);
        }
        let ranked: Vec<usize> = (0..ne).filter(|&e| episodes[e].supported).collect();
        Some(rank::stability(seeds, &all, &ranked))
    } else {
        None
    };
    let regions = regions_of(sensor.som().nodes(), bmus, &xa, da)
        .into_iter()
        .map(|r| RegionRow {
            node: r.node,
            examples: r.examples,
            spread: r.spread,
            mean_action: r
                .mean_action
                .iter()
                .enumerate()
                .map(|(c, v)| v / action_scale[c].1 + action_scale[c].0)
                .collect(),
            rows: r
                .members
                .iter()
                .take(50)
                .map(|&k| table.source_row[k])
                .collect(),
        })
        .collect();
    let overall = res.action.iter().sum::<f64>() / n as f64 / norm;
    Ok(Analysis {
        mqe,
        episodes,
        operators,
        regions,
        overall_incoherence: overall,
        stability,
        sensor_map: sensor,
        action_map: action,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coarse_checkpoints_still_give_every_episode_a_prediction() {
        let mut t = Table {
            sensor_names: vec!["s".into()],
            action_names: vec!["a".into()],
            episode_names: (0..4).map(|e| e.to_string()).collect(),
            ..Table::default()
        };
        for k in 0..800 {
            let s = ((k * 7) % 50) as f64 / 50.0;
            t.sensors.push(s);
            t.actions.push(s);
            t.episode.push((k / 200) as u32);
            t.source_row.push(k + 1);
        }
        let config = AnalyzeConfig {
            mqe_every: 1000,
            ..AnalyzeConfig::default()
        };
        let a = analyze(&t, &config, &mut |_| {}).unwrap();
        assert_eq!(a.mqe.len(), 8);
        for e in &a.episodes {
            assert!(e.prediction_sensor > 0.0, "{e:?}");
            assert!(e.prediction_action > 0.0, "{e:?}");
        }
    }
}
