//! Streaming a table through the two maps and scoring its coherence.
//!
//! - [`normalize`]: per-dimension scaling;
//! - [`series`]: both maps with the exact incremental MQE (eq. 2), every row by default
//!   (`mqe_every = K` refreshes it after each episode's first row, every K rows and at every
//!   episode end), one thread per map; per episode this gives the paper's eq. 3;
//! - [`incoherence`]: the score the ranking uses, and its evidence (support);
//! - [`reference`](mod@reference): what the others did in each sensor state, from sums that stream;
//! - [`passes`]: chunked passes over the rows — column statistics and plain map training —
//!   and [`scoring`] the two scoring passes, shared by a table in memory and a streamed data
//!   set (streamed, each pass reads a chunk ahead on a thread of its own);
//! - [`dimensions`]: which sensor dimensions of an episode or operator read unlike the same
//!   dimension elsewhere;
//! - [`rank`]: ranks, and the ranking's stability across sensor-map seeds.
//!
//! Two ways to run. [`analyze`] holds the table and tracks the exact MQE after every row (or
//! checkpoint), which eq. 3 needs; its cost grows with the rows already seen. [`analyze_stream`]
//! reads the data set four times and holds none of it — statistics, training, two scoring
//! passes — so memory stays bounded: per row only the state gaps that decide support (4 bytes
//! for the episodes, 4 for the operators, and 4 more while the median is found), besides each
//! map's sums per (node, group) pair that occurs and the diagnosis's per (masked node,
//! operator or episode) pair and sensor dimension. Every later pass must read the rows the
//! first did (count, row numbers, episodes), or the run stops: the files changed meanwhile.
//! The maps train on the same rows in the same order, so the scores, ranks, regions,
//! diagnosis and stability are the same as in memory, bit for bit; there is no MQE series, only each map's final MQE (the
//! same up to summation order: in memory the tracker sums per node, streamed it sums by row),
//! and no eq. 3.
//!
//! The raw eq. 3 predictions are not a fair per-episode score: an episode late in the stream
//! adds its MQE to a bigger sum (the map reshuffles more old examples as it learns), and a
//! map quantizing its own data well says nothing about whether actions follow the sensors —
//! an operator repeating a few clean actions at random is easy to quantize. So the ranking
//! uses a different score, computed once the stream is done, from the final sensor map:
//!
//! **incoherence** of an episode = how much *extra* variance its actions have beyond what
//! the *other* episodes disagree among themselves in the same sensor states, estimated by
//! the score test of a Gaussian model that weights each row by the precision of its state
//! (a state the sensors cannot tell apart counts little), action dimension by action
//! dimension (derived in [`incoherence`]): 1 + extra / typical disagreement. About 1
//! means its actions differ from the rest as much as the rest differ among themselves; well
//! above 1, its actions do not follow the sensors the way everyone else's do. Leaving the
//! episode's own rows out keeps it from vouching for itself;
//! with an operator column its operator's other episodes are left out too (they share its
//! hand, and its robot's broken sensors), and an **operator** is scored against the *other
//! operators* only, for the same reason. The score depends on
//! the final BMUs only, not on where an episode sits in the stream, and has no unit, so it
//! compares across data sets. `overall_incoherence` is still the data set's mean residual over
//! its global action spread. With only two episodes each is judged by the other alone, and the
//! score cannot tell
//! which one is careless.

mod config;
pub mod dimensions;
pub mod incoherence;
pub mod normalize;
pub mod passes;
pub mod rank;
pub mod reference;
mod report;
pub mod scoring;
pub mod series;

use coherence_learn::Monitor;
use coherence_som::Som;
use serde::Serialize;

pub use config::{AnalyzeConfig, MAX_STABILITY_SEEDS};
pub use normalize::Normalize;
pub use rank::Stability;

use crate::error::AnalyzeError;
use crate::input::{Chunk, Sink, Table};
use passes::{Feeds, SendPass};
use report::{assemble, Assembly};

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
    /// eq. 3 of the sensor map over the episode's rows (raw, position-dependent); none
    /// without an MQE series (streaming).
    pub prediction_sensor: Option<f64>,
    /// eq. 3 of the action map.
    pub prediction_action: Option<f64>,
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
    /// Their data-row numbers (from 1), at most [`passes::REGION_ROWS`].
    pub rows: Vec<usize>,
}

/// Everything the analyzer reports.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Rows analysed.
    pub rows: usize,
    /// MQE series (streaming: one row, the final MQE).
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
    /// Final sensor-map MQE (eq. 2).
    pub mqe_sensor: f64,
    /// Final action-map MQE.
    pub mqe_action: f64,
    /// Which sensor dimensions read unlike the same dimension elsewhere.
    pub dimensions: dimensions::Dimensions,
    /// The trained sensor map.
    pub sensor_map: Som,
    /// The trained action map.
    pub action_map: Som,
}

fn check_dims(rows: usize, ds: usize, da: usize) -> Result<(), AnalyzeError> {
    if rows == 0 || ds == 0 || da == 0 {
        return Err(AnalyzeError::Usage(
            "nothing to analyse: no rows, or no sensor or action dimensions".into(),
        ));
    }
    Ok(())
}

/// Analyses `table` in memory with the MQE series; `progress(rows_done)` is called as the
/// series advances.
pub fn analyze(
    table: &Table,
    config: &AnalyzeConfig,
    progress: &mut dyn FnMut(usize),
) -> Result<Analysis, AnalyzeError> {
    config.validate()?;
    let (ds, da, n) = (table.sensor_dim(), table.action_dim(), table.len());
    check_dims(n, ds, da)?;
    let meta = table.meta();
    let mut whole = |sink: Sink<'_>| -> Result<Table, AnalyzeError> {
        sink(Chunk::of(table))?;
        Ok(meta.clone())
    };
    let shape = passes::shape(&mut whole)?;
    let scaling = shape.scaling(config.normalize)?;
    let scaled = scaling.apply(&Chunk::of(table));
    let bounds = series::checkpoints(&table.episode, config.mqe_every);
    let (sensor, action) = series::run(
        (config.sensor_map.clone().validate()?, &scaled.sensors, ds),
        (config.action_map.clone().validate()?, &scaled.actions, da),
        &bounds,
        progress,
    )?;
    drop(scaled);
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
    let ne = table.episode_names.len();
    let predictions = monitor.predictions(0, (ne as u32).saturating_sub(1));
    let mut others: Vec<(Feeds, Som)> = config
        .other_maps(ds)?
        .into_iter()
        .map(|m| (Feeds::Sensors, m))
        .collect();
    passes::train(&mut whole, &scaling, &mut others, &mut |_| {})?;
    let others: Vec<Som> = others.into_iter().map(|m| m.1).collect();
    let (final_sensor, final_action) = (sensor.tracker.mqe(), action.tracker.mqe());
    let (sensor, action) = (sensor.tracker.into_som(), action.tracker.into_som());
    let scored = scoring::score(
        &mut whole,
        &scaling,
        (&sensor, &action, &others),
        &shape.groups,
        &mut |_| {},
    )?;
    Ok(assemble(Assembly {
        meta: &meta,
        rows: n,
        config,
        scaling: &scaling,
        scored,
        predictions: Some(predictions.iter().map(|p| (p.sensor, p.action)).collect()),
        mqe,
        final_mqe: (final_sensor, final_action),
        maps: (sensor, action),
    }))
}

/// Which pass of [`analyze_stream`] is running, and the rows it has read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamProgress {
    /// 1 to 4: column statistics, training, scoring, scoring.
    pub pass: usize,
    /// Rows read in this pass.
    pub rows: usize,
    /// The data set's rows, once the first pass has counted them.
    pub of: Option<usize>,
}

/// The passes of [`analyze_stream`].
pub const STREAM_PASSES: usize = 4;

/// Analyses a data set streamed by `pass` (each call reads it once, in order, and returns
/// the table's names with no rows; it runs on a thread of its own, reading ahead of the
/// scoring) without holding it; see the module docs. Returns the
/// analysis and the table's names.
pub fn analyze_stream(
    pass: SendPass<'_>,
    config: &AnalyzeConfig,
    progress: &mut dyn FnMut(StreamProgress),
) -> Result<(Analysis, Table), AnalyzeError> {
    config.validate()?;
    // Each pass reads on a thread of its own while this one scores (see `read_ahead`).
    let mut pass = |sink: Sink<'_>| passes::read_ahead(&mut *pass, sink);
    let mut counting = |rows| {
        progress(StreamProgress {
            pass: 1,
            rows,
            of: None,
        })
    };
    let mut counted = 0;
    let shape = passes::shape(&mut |sink: Sink<'_>| {
        pass(&mut |c: Chunk<'_>| {
            counted += c.len();
            counting(counted);
            sink(c)
        })
    })?;
    let (ds, da, n) = (shape.ds, shape.da, shape.rows);
    check_dims(n, ds, da)?;
    let scaling = shape.scaling(config.normalize)?;
    let of = Some(n);
    let mut maps = vec![
        (
            Feeds::Sensors,
            Som::new(config.sensor_map.clone().validate()?, ds)?,
        ),
        (
            Feeds::Actions,
            Som::new(config.action_map.clone().validate()?, da)?,
        ),
    ];
    maps.extend(
        config
            .other_maps(ds)?
            .into_iter()
            .map(|m| (Feeds::Sensors, m)),
    );
    // Every later pass must read the rows the first one did, or the maps and the sums it
    // sized would not fit them.
    let changed = || {
        AnalyzeError::Usage(
            "the data set changed while it was read: a later pass read other rows than the \
             first; analyse it when nothing is writing to it"
                .into(),
        )
    };
    let mut checked = |sink: Sink<'_>| -> Result<Table, AnalyzeError> {
        let mut seen = passes::Fingerprint::default();
        let meta = pass(&mut |c: Chunk<'_>| {
            if c.ds != ds || c.da != da || !shape.groups.covers(&c) {
                return Err(changed());
            }
            seen.add(&c);
            sink(c)
        })?;
        if seen != shape.fingerprint {
            return Err(changed());
        }
        Ok(meta)
    };
    passes::train(&mut checked, &scaling, &mut maps, &mut |rows| {
        progress(StreamProgress { pass: 2, rows, of })
    })?;
    let mut maps = maps.into_iter().map(|m| m.1);
    let (Some(sensor), Some(action)) = (maps.next(), maps.next()) else {
        return Err(AnalyzeError::Internal("the maps went missing".into()));
    };
    let others: Vec<Som> = maps.collect();
    let mut scoring = 3;
    let mut meta = None;
    let scored = scoring::score(
        &mut |sink: Sink<'_>| {
            let m = checked(sink)?;
            meta = Some(m.clone());
            Ok(m)
        },
        &scaling,
        (&sensor, &action, &others),
        &shape.groups,
        &mut |rows| {
            progress(StreamProgress {
                pass: scoring,
                rows,
                of,
            });
            if rows == n {
                scoring += 1;
            }
        },
    )?;
    let meta = meta.ok_or_else(|| AnalyzeError::Internal("no scoring pass ran".into()))?;
    let final_mqe = scored.mqe;
    let last = MqeRow {
        p: n,
        episode: meta
            .episode_names
            .get(shape.last_episode as usize)
            .cloned()
            .unwrap_or_default(),
        mqe_sensor: final_mqe.0,
        mqe_action: final_mqe.1,
    };
    let analysis = assemble(Assembly {
        meta: &meta,
        rows: n,
        config,
        scaling: &scaling,
        scored,
        predictions: None,
        mqe: vec![last],
        final_mqe,
        maps: (sensor, action),
    });
    Ok((analysis, meta))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_setting() {
        let field = |f: &dyn Fn(&mut AnalyzeConfig)| {
            let mut c = AnalyzeConfig::default();
            f(&mut c);
            match c.validate() {
                Err(AnalyzeError::Config { field, .. }) => field,
                other => panic!("{other:?}"),
            }
        };
        assert!(AnalyzeConfig::default().validate().is_ok());
        assert_eq!(field(&|c| c.sensor_map.width = 1 << 33), "sensor_map");
        assert_eq!(field(&|c| c.action_map.height = 0), "action_map");
        assert_eq!(field(&|c| c.mqe_every = 0), "mqe_every");
        assert_eq!(field(&|c| c.stability_seeds = 101), "stability_seeds");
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
            assert!(e.prediction_sensor.is_some_and(|p| p > 0.0), "{e:?}");
            assert!(e.prediction_action.is_some_and(|p| p > 0.0), "{e:?}");
        }
    }
}
