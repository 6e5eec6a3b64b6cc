//! The analyzer's output files, written to any writer: `mqe.csv`, `episodes.csv`,
//! `operators.csv`, `regions.csv` and `summary.json`.

use std::io::Write;

use serde::Serialize;

use crate::error::AnalyzeError;
use crate::input::Table;
use crate::score::{Analysis, Score};

fn csv_err(file: &str) -> impl Fn(csv::Error) -> AnalyzeError + '_ {
    move |e| AnalyzeError::Io {
        file: file.to_string(),
        message: e.to_string(),
    }
}

/// Writes `mqe.csv`: `p, episode, mqe_sensor, mqe_action`.
pub fn write_mqe<W: Write>(a: &Analysis, out: W) -> Result<(), AnalyzeError> {
    let e = csv_err("mqe.csv");
    let mut w = csv::Writer::from_writer(out);
    for r in &a.mqe {
        w.serialize(r).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

fn write_scores<W: Write>(
    scores: &[Score],
    with_operator: bool,
    key: &str,
    file: &str,
    out: W,
) -> Result<(), AnalyzeError> {
    let e = csv_err(file);
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec![key];
    if with_operator {
        header.push("operator");
    }
    header.extend([
        "examples",
        "prediction_sensor",
        "prediction_action",
        "incoherence",
        "rank",
    ]);
    w.write_record(&header).map_err(&e)?;
    for s in scores {
        let mut row = vec![s.name.clone()];
        if with_operator {
            row.push(s.operator.clone().unwrap_or_default());
        }
        row.extend([
            s.examples.to_string(),
            s.prediction_sensor.to_string(),
            s.prediction_action.to_string(),
            s.incoherence.to_string(),
            s.rank.to_string(),
        ]);
        w.write_record(&row).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Writes `episodes.csv`: `episode, [operator,] examples, prediction_sensor,
/// prediction_action, incoherence, rank`.
pub fn write_episodes<W: Write>(a: &Analysis, out: W) -> Result<(), AnalyzeError> {
    let with_operator = a.episodes.iter().any(|s| s.operator.is_some());
    write_scores(&a.episodes, with_operator, "episode", "episodes.csv", out)
}

/// Writes `operators.csv` (same columns, per operator).
pub fn write_operators<W: Write>(a: &Analysis, out: W) -> Result<(), AnalyzeError> {
    write_scores(&a.operators, false, "operator", "operators.csv", out)
}

/// Writes `regions.csv`: `node, examples, spread, mean_<action>…, rows` (rows `;`-separated).
pub fn write_regions<W: Write>(a: &Analysis, table: &Table, out: W) -> Result<(), AnalyzeError> {
    let e = csv_err("regions.csv");
    let mut w = csv::Writer::from_writer(out);
    let mut header = vec!["node".to_string(), "examples".into(), "spread".into()];
    header.extend(table.action_names.iter().map(|n| format!("mean_{n}")));
    header.push("rows".into());
    w.write_record(&header).map_err(&e)?;
    for r in &a.regions {
        let mut row = vec![
            r.node.to_string(),
            r.examples.to_string(),
            r.spread.to_string(),
        ];
        row.extend(r.mean_action.iter().map(f64::to_string));
        row.push(
            r.rows
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(";"),
        );
        w.write_record(&row).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// The summary of an analysis.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Input file.
    pub input: String,
    /// Rows analysed.
    pub rows: usize,
    /// Episodes.
    pub episodes: usize,
    /// Operators (0 without an operator column).
    pub operators: usize,
    /// Sensor dimensions, by name.
    pub sensor_columns: Vec<String>,
    /// Action dimensions, by name.
    pub action_columns: Vec<String>,
    /// Final sensor-map MQE (eq. 2).
    pub mqe_sensor: f64,
    /// Final action-map MQE.
    pub mqe_action: f64,
    /// Mean incoherence over all rows.
    pub overall_incoherence: f64,
    /// Most coherent episodes first (up to 5).
    pub most_coherent_episodes: Vec<String>,
    /// Least coherent episodes first (up to 5).
    pub least_coherent_episodes: Vec<String>,
    /// Operators, most coherent first.
    pub operator_ranking: Vec<String>,
    /// How the score is defined.
    pub incoherence_definition: String,
    /// Wall-clock seconds.
    pub seconds: f64,
}

fn by_rank(scores: &[Score]) -> Vec<&Score> {
    let mut v: Vec<&Score> = scores.iter().collect();
    v.sort_by_key(|s| s.rank);
    v
}

/// The summary of `a` over `table` read from `input`.
pub fn summary(a: &Analysis, table: &Table, input: &str, seconds: f64) -> Summary {
    let ranked = by_rank(&a.episodes);
    Summary {
        input: input.to_string(),
        rows: table.len(),
        episodes: a.episodes.len(),
        operators: a.operators.len(),
        sensor_columns: table.sensor_names.clone(),
        action_columns: table.action_names.clone(),
        mqe_sensor: a.sensor_map.mqe(),
        mqe_action: a.action_map.mqe(),
        overall_incoherence: a.overall_incoherence,
        most_coherent_episodes: ranked.iter().take(5).map(|s| s.name.clone()).collect(),
        least_coherent_episodes: ranked.iter().rev().take(5).map(|s| s.name.clone()).collect(),
        operator_ranking: by_rank(&a.operators).iter().map(|s| s.name.clone()).collect(),
        incoherence_definition: "mean distance of the episode's actions from the other episodes' mean action in the same sensor state (sensor-map BMU), divided by the data set's mean distance of actions from the mean action; 0 = fully coherent, about 1 = actions unrelated to the sensors".into(),
        seconds,
    }
}
