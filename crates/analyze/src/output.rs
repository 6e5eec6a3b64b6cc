//! The analyzer's output files: `mqe.csv`, `episodes.csv`, `operators.csv`, `regions.csv`,
//! `dimensions.csv`, both maps' weights, the figures and `summary.json`. [`write_dir`] decides which files an
//! analysis writes into its folder; each table also has a writer to any `Write`.

use std::io::Write;
use std::path::Path;

use coherence_files::write_atomic;

use serde::Serialize;

use crate::error::AnalyzeError;
use crate::input::Table;
use crate::score::{Analysis, Score, Stability};

fn csv_err(file: &str) -> impl Fn(csv::Error) -> AnalyzeError + '_ {
    move |e| AnalyzeError::Io {
        file: file.to_string(),
        message: e.to_string(),
    }
}

/// Writes every output file of `a` over `table` into `dir` but `summary.json` (whose
/// timings include this writing: [`write_summary`]), each whole or not at all.
pub fn write_dir(dir: &Path, a: &Analysis, table: &Table) -> Result<(), AnalyzeError> {
    write_atomic(&dir.join("mqe.csv"), |w| write_mqe(a, w))?;
    write_atomic(&dir.join("episodes.csv"), |w| write_episodes(a, w))?;
    if !a.operators.is_empty() {
        write_atomic(&dir.join("operators.csv"), |w| write_operators(a, w))?;
    }
    write_atomic(&dir.join("regions.csv"), |w| write_regions(a, table, w))?;
    write_atomic(&dir.join("dimensions.csv"), |w| {
        write_dimensions(a, table, w)
    })?;
    write_atomic(&dir.join("sensor_map.json"), |w| {
        w.write_all(a.sensor_map.to_json().as_bytes())
    })?;
    write_atomic(&dir.join("action_map.json"), |w| {
        w.write_all(a.action_map.to_json().as_bytes())
    })?;
    for (name, fig) in crate::figures::figures(a) {
        for ext in ["png", "svg"] {
            coherence_plot::save(&fig, &dir.join(format!("{name}.{ext}")))?;
        }
    }
    Ok(())
}

/// Writes `summary.json` into `dir`.
pub fn write_summary(dir: &Path, summary: &Summary) -> Result<(), AnalyzeError> {
    Ok(write_atomic(&dir.join("summary.json"), |w| {
        serde_json::to_writer_pretty(w, summary)
    })?)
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
        "support",
        "evidence",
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
            s.prediction_sensor
                .map(|v| v.to_string())
                .unwrap_or_default(),
            s.prediction_action
                .map(|v| v.to_string())
                .unwrap_or_default(),
            s.incoherence.to_string(),
            s.support.to_string(),
            evidence(s).to_string(),
            s.rank.map(|r| r.to_string()).unwrap_or_default(),
        ]);
        w.write_record(&row).map_err(&e)?;
    }
    w.flush().map_err(|x| e(x.into()))
}

/// What the score of `s` rests on: `supported` (ranked), or `unsupported` (most of its rows
/// are in states no other episode visited: its incoherence is measured against the nearest
/// states they did visit, and it gets no rank).
fn evidence(s: &Score) -> &'static str {
    if s.supported {
        "supported"
    } else {
        "unsupported"
    }
}

/// Writes `episodes.csv`: `episode, [operator,] examples, prediction_sensor,
/// prediction_action, incoherence, support, evidence, rank` (rank empty when unsupported; the
/// predictions empty when streamed, which has no MQE series).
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

/// Writes `dimensions.csv`: `kind, name, operator, dimension, score, typical, flagged` —
/// per episode (kind `episode`, with its operator) and per operator (kind `operator`), every
/// sensor dimension's score (about 1 when it reads as the others' same sensor does in the
/// same situation), the median score of that dimension over its kind, and whether it is an
/// outlier (see [`crate::score::dimensions`]).
pub fn write_dimensions<W: Write>(a: &Analysis, table: &Table, out: W) -> Result<(), AnalyzeError> {
    let e = csv_err("dimensions.csv");
    let mut w = csv::Writer::from_writer(out);
    w.write_record([
        "kind",
        "name",
        "operator",
        "dimension",
        "score",
        "typical",
        "flagged",
    ])
    .map_err(&e)?;
    let d = &a.dimensions;
    let mut kinds = vec![("episode", &a.episodes, &d.episodes)];
    if let Some(o) = &d.operators {
        kinds.push(("operator", &a.operators, o));
    }
    for (kind, scores, f) in kinds {
        for ((s, g), flags) in scores.iter().zip(&f.scores).zip(&f.flags) {
            for (i, name) in table.sensor_names.iter().enumerate() {
                w.write_record([
                    kind.to_string(),
                    s.name.clone(),
                    s.operator.clone().unwrap_or_default(),
                    name.clone(),
                    g[i].to_string(),
                    f.typical[i].to_string(),
                    flags[i].to_string(),
                ])
                .map_err(&e)?;
            }
        }
    }
    w.flush().map_err(|x| e(x.into()))
}

/// Most flagged episode dimensions named one by one in `summary.json`; the rest are counted.
pub const DIMENSION_SENTENCES: usize = 20;

/// The diagnosis in words: each flagged operator dimension, then each flagged episode
/// dimension (up to [`DIMENSION_SENTENCES`]).
pub fn dimension_findings(a: &Analysis, table: &Table) -> Vec<String> {
    let d = &a.dimensions;
    let name = |i: usize| table.sensor_names.get(i).map_or("?", String::as_str);
    let flagged = |f: &crate::score::dimensions::Flagged| -> Vec<(usize, usize)> {
        f.flags
            .iter()
            .enumerate()
            .flat_map(|(g, fl)| {
                fl.iter()
                    .enumerate()
                    .filter(|x| *x.1)
                    .map(move |(i, _)| (g, i))
            })
            .collect()
    };
    let mut out = Vec::new();
    if let Some(ops) = &d.operators {
        for (o, i) in flagged(ops) {
            out.push(format!(
                "sensor {} of operator {} looks unrelated to the other operators' {}: in the same \
                 situations (judged by the other sensors) it reads {:.1} times as far from theirs \
                 as they read from each other, where an operator's is typically {:.1} \
                 (drifting, stuck or decoupled)",
                name(i),
                a.operators.get(o).map_or("?", |s| s.name.as_str()),
                name(i),
                ops.scores[o][i],
                ops.typical[i],
            ));
        }
    }
    let episodes = flagged(&d.episodes);
    for &(e, i) in episodes.iter().take(DIMENSION_SENTENCES) {
        let s = &a.episodes[e];
        let by = s
            .operator
            .as_ref()
            .map_or(String::new(), |o| format!(" (operator {o})"));
        out.push(format!(
            "sensor {} of episode {}{by} looks unrelated to the others' {}: it reads {:.1} times \
             as far from theirs in the same situations as they read from each other, where an \
             episode's is typically {:.1}",
            name(i),
            s.name,
            name(i),
            d.episodes.scores[e][i],
            d.episodes.typical[i],
        ));
    }
    if episodes.len() > DIMENSION_SENTENCES {
        out.push(format!(
            "and {} more flagged episode dimensions (dimensions.csv lists them all)",
            episodes.len() - DIMENSION_SENTENCES
        ));
    }
    out
}

/// What `incoherence` means, as `summary.json` says it.
pub const INCOHERENCE_DEFINITION: &str = "how much extra variance the episode's actions have beyond how much the other episodes' actions disagree among themselves in the same sensor state (sensor-map BMU, or the nearest node they visited), each action dimension in units of that state's own variance (shrunk toward the data set's by 3 rows' worth) and each row weighted by that state's precision, so a state the sensors cannot tell apart from others (where everyone disagrees) counts little and a state where the others agree counts much; each row's squared deviation counts at most 9 variances; reported as 1 + extra variance / the data set's typical variance (not clipped: a careful episode can score below 1, even below 0, as the others' disagreement includes their own noise): about 1 = it differs from the others as much as they differ among themselves, well above 1 = its actions do not follow the sensors as the others' do; operators are compared with the other operators; an episode with most of its rows in states the others did not visit is unsupported and not ranked";

/// The summary of an analysis.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// What was given as input.
    pub input: String,
    /// The data files read, in order.
    pub files: Vec<String>,
    /// Frames per second, when the data set says.
    pub fps: Option<f64>,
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
    /// Most coherent episodes first (up to 5, at most half the ranked episodes).
    pub most_coherent_episodes: Vec<String>,
    /// Least coherent episodes first (as many; none that ties with a most coherent one).
    pub least_coherent_episodes: Vec<String>,
    /// Why no episodes are named, when none are.
    pub ranking_note: Option<String>,
    /// Episodes whose states the others did not visit: not ranked.
    pub unsupported_episodes: Vec<String>,
    /// Spearman between the episode rankings from several sensor-map seeds.
    pub ranking_stability: Option<Stability>,
    /// Operators, most coherent first.
    pub operator_ranking: Vec<String>,
    /// Sensor dimensions that read unlike the same dimension elsewhere, in words.
    pub dimensions: Vec<String>,
    /// What the reader noticed about the input (e.g. a recording cut off by a crash).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub input_notes: Vec<String>,
    /// How the score is defined.
    pub incoherence_definition: String,
    /// Wall-clock seconds, by phase.
    pub seconds: Timings,
    /// Peak resident memory of the run up to this summary, MiB (where the system says).
    pub peak_rss_mib: Option<f64>,
}

impl Summary {
    /// What `coherence analyze` prints of it on one line: the size, the overall incoherence
    /// and the least coherent episodes (or why none are named).
    pub fn headline(&self) -> String {
        let least = if self.least_coherent_episodes.is_empty() {
            self.ranking_note.clone().unwrap_or_default()
        } else {
            format!(
                "least coherent: {}",
                self.least_coherent_episodes.join(", ")
            )
        };
        format!(
            "{} rows, {} episodes, overall incoherence {:.3}; {least}",
            self.rows, self.episodes, self.overall_incoherence
        )
    }
}

/// Wall-clock seconds of a run, by phase.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Timings {
    /// Reading the input into a table (streamed: only checking that the inputs exist; the
    /// reading is part of `analyze`).
    pub read: f64,
    /// Both maps, the scores and the stability maps (streamed: with the four reads).
    pub analyze: f64,
    /// Writing every output file but this summary.
    pub write: f64,
    /// All of it.
    pub total: f64,
}

/// The ranked scores, most coherent first.
fn by_rank(scores: &[Score]) -> Vec<&Score> {
    let mut v: Vec<&Score> = scores.iter().filter(|s| s.rank.is_some()).collect();
    v.sort_by_key(|s| s.rank);
    v
}

/// The most and least coherent of `ranked` (most coherent first), or why none are named:
/// with fewer than three ranked there is no majority to judge by, and when every score ties
/// there is no order.
fn extremes(ranked: &[&Score]) -> (Vec<String>, Vec<String>, Option<String>) {
    if ranked.len() < 3 {
        return (
            Vec::new(),
            Vec::new(),
            Some(format!(
                "{} ranked episode(s): each is judged only by the others, too few to name the \
                 most and least coherent",
                ranked.len()
            )),
        );
    }
    let (lo, hi) = (ranked[0].incoherence, ranked[ranked.len() - 1].incoherence);
    if hi - lo <= 1e-12 * hi.abs().max(1.0) {
        return (
            Vec::new(),
            Vec::new(),
            Some("every ranked episode has the same incoherence".into()),
        );
    }
    let k = (ranked.len() / 2).min(5);
    let most: Vec<&Score> = ranked[..k].to_vec();
    let bar = most.last().map_or(lo, |s| s.incoherence);
    let least = ranked
        .iter()
        .rev()
        .take(k)
        .filter(|s| s.incoherence > bar)
        .map(|s| s.name.clone())
        .collect();
    (most.iter().map(|s| s.name.clone()).collect(), least, None)
}

/// The summary of `a` over `table` read from `input`.
pub fn summary(a: &Analysis, table: &Table, input: &str, seconds: Timings) -> Summary {
    let ranked = by_rank(&a.episodes);
    let (most, least, note) = extremes(&ranked);
    Summary {
        input: input.to_string(),
        files: table.files.clone(),
        fps: table.fps,
        rows: a.rows,
        episodes: a.episodes.len(),
        operators: a.operators.len(),
        sensor_columns: table.sensor_names.clone(),
        action_columns: table.action_names.clone(),
        mqe_sensor: a.mqe_sensor,
        mqe_action: a.mqe_action,
        overall_incoherence: a.overall_incoherence,
        most_coherent_episodes: most,
        least_coherent_episodes: least,
        ranking_note: note,
        unsupported_episodes: a
            .episodes
            .iter()
            .filter(|s| !s.supported)
            .map(|s| s.name.clone())
            .collect(),
        ranking_stability: a.stability.clone(),
        operator_ranking: by_rank(&a.operators)
            .iter()
            .map(|s| s.name.clone())
            .collect(),
        dimensions: dimension_findings(a, table),
        input_notes: table.notes.clone(),
        incoherence_definition: INCOHERENCE_DEFINITION.into(),
        seconds,
        peak_rss_mib: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scores(values: &[f64]) -> Vec<Score> {
        let mut v: Vec<Score> = values
            .iter()
            .enumerate()
            .map(|(i, &x)| Score {
                name: format!("e{i}"),
                operator: None,
                examples: 10,
                prediction_sensor: None,
                prediction_action: None,
                incoherence: x,
                support: 1.0,
                supported: true,
                rank: None,
            })
            .collect();
        crate::score::rank::rank(&mut v);
        v
    }

    fn names(values: &[f64]) -> (Vec<String>, Vec<String>, Option<String>) {
        let s = scores(values);
        extremes(&by_rank(&s))
    }

    #[test]
    fn no_least_coherent_episodes_when_all_tie_or_there_are_two() {
        let (most, least, note) = names(&[0.3, 0.3, 0.3, 0.3]);
        assert!(most.is_empty() && least.is_empty());
        assert!(note.is_some_and(|n| n.contains("same incoherence")));
        let (most, least, note) = names(&[0.1, 0.9]);
        assert!(most.is_empty() && least.is_empty() && note.is_some());
        let (most, least, note) = names(&[0.4, 0.1, 0.9, 0.2]);
        assert_eq!(
            (most, least, note),
            (
                vec!["e1".into(), "e3".into()],
                vec!["e2".into(), "e0".into()],
                None
            )
        );
        // One outlier among ties: it is named, the tied ones are not called least coherent.
        let (most, least, _) = names(&[0.2, 0.2, 0.2, 0.2, 0.8]);
        assert_eq!((most.len(), least), (2, vec!["e4".to_string()]));
    }
}
