//! Streaming a table through the two maps and scoring its coherence.
//!
//! Rows go, in stream order, through a sensor SOM and an action SOM with the exact
//! incremental MQE of eq. 2 (every row by default; `mqe_every = K` refreshes the exact MQE
//! after each episode's first row, every K rows and at every episode end, for very large
//! data). The two maps learn independently, so they run on two threads. Per episode this
//! gives the paper's eq. 3 for each map.
//!
//! Those raw predictions are not a fair per-episode score: an episode late in the stream adds
//! its MQE to a bigger sum (the map reshuffles more old examples as it learns), and a map
//! quantizing its own data well says nothing about whether actions follow the sensors — an
//! operator repeating a few clean actions at random is easy to quantize. So the ranking uses
//! a different score, computed once the stream is done, from the final maps:
//!
//! **incoherence** of an episode = the mean distance of its actions from what the *other*
//! episodes did in the same sensor state (the mean action of the other episodes' examples
//! with the same sensor BMU, or of the nearest sensor node they reached), divided by the data
//! set's overall spread of actions (mean distance from the mean action). 0 means its actions
//! are exactly what the rest of the data does in those states — the same action for the same
//! sensor evidence; about 1 means its actions are no closer to that than to the average
//! action, i.e. unrelated to the sensors. Leaving the episode's own examples out keeps an
//! episode from vouching for itself. It depends on the final BMUs only, not on where the
//! episode sits in the stream, and is in normalized action units so it compares across data
//! sets. Operators get the same score over all their episodes' examples. The comparison needs
//! a majority to compare with: with only two episodes each is judged by the other alone, and
//! the score cannot tell which of the two is the careless one.

use coherence_learn::{regions_of, Monitor};
use coherence_som::{distance, MqeTracker, SomParams};
use serde::{Deserialize, Serialize};

use crate::error::AnalyzeError;
use crate::input::Table;

/// Per-dimension scaling before the maps see the data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Normalize {
    /// To [0, 1] by the column's minimum and maximum (a constant column maps to 0.5).
    #[default]
    Minmax,
    /// To mean 0.5 and standard deviation 0.25 (so most values fall in [0, 1]).
    Zscore,
    /// As is (values should already be about unit scale).
    None,
}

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
    /// The coherence score (higher = less coherent); see the module docs.
    pub incoherence: f64,
    /// 1 = most coherent.
    pub rank: usize,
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
    /// Their data-row numbers in the file (from 1), at most 50.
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
    /// The trained maps.
    pub sensor_map: MqeTracker,
    /// The trained action map.
    pub action_map: MqeTracker,
}

/// Per-column scaling `(offset, scale)`: `x' = (x − offset) · scale`.
fn scaling(values: &[f64], dim: usize, how: Normalize) -> Vec<(f64, f64)> {
    let rows = values.len() / dim.max(1);
    (0..dim)
        .map(|c| {
            let col = || (0..rows).map(|r| values[r * dim + c]);
            match how {
                Normalize::None => (0.0, 1.0),
                Normalize::Minmax => {
                    let (lo, hi) = col().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                        (a.min(v), b.max(v))
                    });
                    if hi > lo {
                        (lo, 1.0 / (hi - lo))
                    } else {
                        (lo - 0.5, 1.0)
                    }
                }
                Normalize::Zscore => {
                    let mean = col().sum::<f64>() / rows.max(1) as f64;
                    let sd = (col().map(|v| (v - mean).powi(2)).sum::<f64>() / rows.max(1) as f64)
                        .sqrt();
                    if sd > 0.0 {
                        (mean - 0.5 * 4.0 * sd, 1.0 / (4.0 * sd))
                    } else {
                        (mean - 0.5, 1.0)
                    }
                }
            }
        })
        .collect()
}

fn apply(values: &[f64], dim: usize, s: &[(f64, f64)]) -> Vec<f64> {
    values
        .iter()
        .enumerate()
        .map(|(i, v)| (v - s[i % dim].0) * s[i % dim].1)
        .collect()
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
    let xs = apply(
        &table.sensors,
        ds,
        &scaling(&table.sensors, ds, config.normalize),
    );
    let action_scale = scaling(&table.actions, da, config.normalize);
    let xa = apply(&table.actions, da, &action_scale);
    let mut sensor = MqeTracker::new(config.sensor_map.clone().validate()?, ds)?;
    let mut action = MqeTracker::new(config.action_map.clone().validate()?, da)?;
    let bounds = checkpoints(&table.episode, config.mqe_every);
    // The two maps learn independently: one thread each, the sensor map reporting progress.
    let (sensor_mqe, action_mqe) = std::thread::scope(|scope| {
        let action_run = scope.spawn(|| {
            bounds
                .iter()
                .map(|&(s, e)| action.train_batch(&xa[s * da..e * da]).map(|x| x.mqe))
                .collect::<Result<Vec<f64>, _>>()
        });
        let sensor_run = bounds
            .iter()
            .map(|&(s, e)| {
                let step = sensor.train_batch(&xs[s * ds..e * ds]).map(|x| x.mqe);
                if e % 4096 < e - s || e == n {
                    progress(e);
                }
                step
            })
            .collect::<Result<Vec<f64>, _>>();
        (sensor_run, action_run.join())
    });
    let sensor_mqe = sensor_mqe?;
    let action_mqe =
        action_mqe.map_err(|_| AnalyzeError::Usage("the action map's thread failed".into()))??;
    let mut monitor = Monitor::new();
    let mut mqe = Vec::with_capacity(bounds.len());
    for (i, &(_, end)) in bounds.iter().enumerate() {
        let ep = table.episode[end - 1];
        monitor.record(ep, sensor_mqe[i], action_mqe[i]);
        mqe.push(MqeRow {
            p: end,
            episode: table.episode_names[ep as usize].clone(),
            mqe_sensor: sensor_mqe[i],
            mqe_action: action_mqe[i],
        });
    }
    let residuals = residuals(table, &sensor, &xa, da);
    let spread = {
        let mut mean = vec![0.0; da];
        for r in 0..n {
            mean.iter_mut()
                .zip(&xa[r * da..(r + 1) * da])
                .for_each(|(m, v)| *m += v / n as f64);
        }
        (0..n)
            .map(|r| distance(&xa[r * da..(r + 1) * da], &mean))
            .sum::<f64>()
            / n as f64
    };
    let norm = if spread > 0.0 { spread } else { 1.0 };
    let episodes_n = table.episode_names.len() as u32;
    let predictions = monitor.predictions(0, episodes_n.saturating_sub(1));
    // One pass: rows, residual sums and first row per episode and per operator.
    let ne = table.episode_names.len();
    let no = table.operator_names.len();
    let (mut e_rows, mut e_sum, mut e_first) =
        (vec![0usize; ne], vec![0.0; ne], vec![usize::MAX; ne]);
    let (mut o_rows, mut o_sum) = (vec![0usize; no], vec![0.0; no]);
    for r in 0..n {
        let e = table.episode[r] as usize;
        e_rows[e] += 1;
        e_sum[e] += residuals[r];
        e_first[e] = e_first[e].min(r);
        if let Some(o) = &table.operator {
            o_rows[o[r] as usize] += 1;
            o_sum[o[r] as usize] += residuals[r];
        }
    }
    let mut episodes: Vec<Score> = (0..ne)
        .map(|e| Score {
            name: table.episode_names[e].clone(),
            operator: table.operator.as_ref().and_then(|o| {
                o.get(e_first[e])
                    .map(|&op| table.operator_names[op as usize].clone())
            }),
            examples: e_rows[e],
            prediction_sensor: predictions.get(e).map_or(0.0, |p| p.sensor),
            prediction_action: predictions.get(e).map_or(0.0, |p| p.action),
            incoherence: e_sum[e] / e_rows[e].max(1) as f64 / norm,
            rank: 0,
        })
        .collect();
    rank(&mut episodes);
    let mut operators: Vec<Score> = match &table.operator {
        None => Vec::new(),
        Some(_) => (0..no)
            .map(|op| {
                let name = &table.operator_names[op];
                let mine = || {
                    episodes
                        .iter()
                        .filter(|s| s.operator.as_deref() == Some(name.as_str()))
                };
                Score {
                    name: name.clone(),
                    operator: None,
                    examples: o_rows[op],
                    prediction_sensor: mine().map(|s| s.prediction_sensor).sum(),
                    prediction_action: mine().map(|s| s.prediction_action).sum(),
                    incoherence: o_sum[op] / o_rows[op].max(1) as f64 / norm,
                    rank: 0,
                }
            })
            .collect(),
    };
    rank(&mut operators);
    let regions = regions_of(sensor.som().nodes(), sensor.bmus(), &xa, da)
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
    let overall = residuals.iter().sum::<f64>() / n as f64 / norm;
    Ok(Analysis {
        mqe,
        episodes,
        operators,
        regions,
        overall_incoherence: overall,
        sensor_map: sensor,
        action_map: action,
    })
}

/// The row ranges `[start, end)` after each of which the exact MQE is refreshed: one per row
/// for `every = 1`; otherwise the first row of each episode alone (eq. 3 sums the increments
/// from an episode's first example to its last, so it needs a point there), then `every` rows
/// at a time, never spanning two episodes.
fn checkpoints(episode: &[u32], every: usize) -> Vec<(usize, usize)> {
    let k = every.max(1);
    let n = episode.len();
    let mut bounds = Vec::new();
    let mut start = 0;
    while start < n {
        let ep = episode[start];
        let first = start == 0 || episode[start - 1] != ep;
        let len = if first { 1 } else { k };
        let mut end = start + 1;
        while end < n && end - start < len && episode[end] == ep {
            end += 1;
        }
        bounds.push((start, end));
        start = end;
    }
    bounds
}

/// Ranks by incoherence, 1 = most coherent (ties by order).
fn rank(scores: &mut [Score]) {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| {
        scores[a]
            .incoherence
            .total_cmp(&scores[b].incoherence)
            .then(a.cmp(&b))
    });
    for (r, &i) in order.iter().enumerate() {
        scores[i].rank = r + 1;
    }
}

/// For every row, the distance of its action from the mean action the other episodes took in
/// its sensor state.
fn residuals(table: &Table, sensor: &MqeTracker, xa: &[f64], da: usize) -> Vec<f64> {
    let u = sensor.som().nodes();
    let n = table.len();
    let ne = table.episode_names.len();
    // Sums and counts per node, and per node and episode (sparse: sorted (node, episode) keys).
    let mut node_sum = vec![0.0; u * da];
    let mut node_count = vec![0usize; u];
    let mut keyed: Vec<(u32, u32, usize)> = (0..n)
        .map(|r| (sensor.bmus()[r], table.episode[r], r))
        .collect();
    keyed.sort_unstable();
    let mut part: std::collections::HashMap<(u32, u32), (usize, Vec<f64>)> =
        std::collections::HashMap::new();
    for &(b, e, r) in &keyed {
        let a = &xa[r * da..(r + 1) * da];
        node_count[b as usize] += 1;
        node_sum[b as usize * da..(b as usize + 1) * da]
            .iter_mut()
            .zip(a)
            .for_each(|(s, v)| *s += v);
        let entry = part.entry((b, e)).or_insert_with(|| (0, vec![0.0; da]));
        entry.0 += 1;
        entry.1.iter_mut().zip(a).for_each(|(s, v)| *s += v);
    }
    // Nodes by weight distance from each node, for the fallback.
    let som = sensor.som();
    let neighbours: Vec<Vec<usize>> = (0..u)
        .map(|i| {
            let mut o: Vec<usize> = (0..u).collect();
            o.sort_by(|&a, &b| {
                distance(som.node(i), som.node(a))
                    .total_cmp(&distance(som.node(i), som.node(b)))
                    .then(a.cmp(&b))
            });
            o
        })
        .collect();
    let others = |node: usize, e: u32| -> Option<(usize, Vec<f64>)> {
        let own = part.get(&(node as u32, e));
        let count = node_count[node] - own.map_or(0, |p| p.0);
        if count == 0 {
            return None;
        }
        let sum: Vec<f64> = (0..da)
            .map(|c| node_sum[node * da + c] - own.map_or(0.0, |p| p.1[c]))
            .collect();
        Some((count, sum))
    };
    (0..n)
        .map(|r| {
            let (b, e) = (sensor.bmus()[r] as usize, table.episode[r]);
            let a = &xa[r * da..(r + 1) * da];
            let reference = neighbours[b]
                .iter()
                .find_map(|&c| others(c, e))
                .or_else(|| {
                    // A single episode: nothing else to compare with but its own node.
                    (ne == 1).then(|| (node_count[b], node_sum[b * da..(b + 1) * da].to_vec()))
                });
            match reference {
                Some((count, sum)) => {
                    let mean: Vec<f64> = sum.iter().map(|s| s / count as f64).collect();
                    distance(a, &mean)
                }
                None => 0.0,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_start_every_episode_alone_and_never_span_two() {
        assert_eq!(
            checkpoints(&[0, 0, 0, 0, 0, 1, 1, 1], 3),
            [(0, 1), (1, 4), (4, 5), (5, 6), (6, 8)]
        );
        assert_eq!(checkpoints(&[0, 0, 1], 1), [(0, 1), (1, 2), (2, 3)]);
        // An episode that comes back later starts again.
        assert_eq!(
            checkpoints(&[0, 0, 1, 0], 10),
            [(0, 1), (1, 2), (2, 3), (3, 4)]
        );
        assert!(checkpoints(&[], 5).is_empty());
    }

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
