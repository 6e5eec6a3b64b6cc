//! Table II: the stopping rule applied to every wall-following session, summarised per case
//! beside the paper's values.

use coherence_learn::{stop_lap, NoiseCase, Prediction};
use coherence_teach::Behavior;
use serde::Serialize;

use crate::protocol::{case_number, StudyResults};
use crate::stats::{self, Summary};

/// One row of the paper's Table II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// Case.
    pub case: NoiseCase,
    /// Median stop lap.
    pub stop_lap: f64,
    /// eq. 4 at the stop lap.
    pub performance: f64,
    /// % performance lost.
    pub performance_lost_pct: f64,
    /// % examples saved.
    pub examples_saved_pct: f64,
}

const fn paper(
    case: NoiseCase,
    stop_lap: f64,
    performance: f64,
    performance_lost_pct: f64,
    examples_saved_pct: f64,
) -> PaperRow {
    PaperRow {
        case,
        stop_lap,
        performance,
        performance_lost_pct,
        examples_saved_pct,
    }
}

/// The paper's Table II.
pub const PAPER_TABLE2: [PaperRow; 4] = [
    paper(NoiseCase::Case1, 6.0, 2.02, 9.18, 50.8),
    paper(NoiseCase::Case2, 3.0, 4.43, 18.2, 151.0),
    paper(NoiseCase::Case3, 3.0, 2.32, -15.6, 87.0),
    paper(NoiseCase::Case4, 5.0, 4.01, -1.42, 91.0),
];

/// The paper's row for `case` ([`PAPER_TABLE2`] is in case order).
pub fn paper_row(case: NoiseCase) -> &'static PaperRow {
    &PAPER_TABLE2[usize::from(case.number()) - 1]
}

/// One row of Table II: medians and quartiles over subjects.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Row {
    /// Case.
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    /// Lap at which the stopping rule stops.
    pub stop_lap: Summary,
    /// eq. 4 at the stop lap.
    pub performance: Summary,
    /// (perf_j − perf_L) / perf_L, percent.
    pub performance_lost_pct: Summary,
    /// (E_L − E_j) / E_j, percent.
    pub examples_saved_pct: Summary,
}

/// What the stopping rule gives for one subject and case.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopOutcome {
    /// Subject.
    pub subject: usize,
    /// Case.
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    /// Stop lap j.
    pub stop_lap: u32,
    /// eq. 4 after lap j.
    pub performance: f64,
    /// eq. 4 after the last lap.
    pub final_performance: f64,
    /// Examples through lap j.
    pub examples_at_stop: u32,
    /// Examples through the last lap.
    pub examples_total: u32,
}

/// The stopping rule applied to every wall-following session.
pub fn stop_outcomes(results: &StudyResults) -> Vec<StopOutcome> {
    let mut out = Vec::new();
    let wf = Behavior::WallFollowing;
    for subject in results.subjects(wf) {
        for case in NoiseCase::ALL {
            let rows = results.session(wf, subject, case, 1..);
            let preds: Vec<Prediction> = rows
                .iter()
                .map(|r| Prediction {
                    lap: r.lap,
                    examples: r.examples as usize,
                    sensor: r.prediction_sensor,
                    action: r.prediction_action,
                })
                .collect();
            let (Some(j), Some(last)) = (stop_lap(&preds), rows.last()) else {
                continue;
            };
            let at = |lap: u32| rows.iter().find(|r| r.lap == lap);
            let (Some(pj), Some(pl)) = (at(j).and_then(|r| r.performance), last.performance) else {
                continue;
            };
            out.push(StopOutcome {
                subject,
                case,
                stop_lap: j,
                performance: pj,
                final_performance: pl,
                examples_at_stop: rows.iter().filter(|r| r.lap <= j).map(|r| r.examples).sum(),
                examples_total: rows.iter().map(|r| r.examples).sum(),
            });
        }
    }
    out
}

/// Table II from the stop outcomes.
pub fn table2(outcomes: &[StopOutcome]) -> Vec<Table2Row> {
    NoiseCase::ALL
        .into_iter()
        .filter_map(|case| {
            let o: Vec<&StopOutcome> = outcomes.iter().filter(|o| o.case == case).collect();
            let col =
                |f: &dyn Fn(&StopOutcome) -> f64| o.iter().map(|x| f(x)).collect::<Vec<f64>>();
            Some(Table2Row {
                case,
                stop_lap: stats::summary(&col(&|x| f64::from(x.stop_lap)))?,
                performance: stats::summary(&col(&|x| x.performance))?,
                performance_lost_pct: stats::summary(&col(&|x| {
                    100.0 * (x.performance - x.final_performance) / x.final_performance
                }))?,
                examples_saved_pct: stats::summary(&col(&|x| {
                    100.0 * f64::from(x.examples_total - x.examples_at_stop)
                        / f64::from(x.examples_at_stop.max(1))
                }))?,
            })
        })
        .collect()
}

/// Writes `table2.csv`: ours (median and quartiles) and the paper's value per column.
pub fn write_table2_csv(table: &[Table2Row], w: &mut dyn std::io::Write) -> csv::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record([
        "case",
        "stop_lap_median",
        "stop_lap_q1",
        "stop_lap_q3",
        "performance_median",
        "performance_q1",
        "performance_q3",
        "performance_lost_pct_median",
        "performance_lost_pct_q1",
        "performance_lost_pct_q3",
        "examples_saved_pct_median",
        "examples_saved_pct_q1",
        "examples_saved_pct_q3",
        "subjects",
        "paper_laps",
        "paper_performance",
        "paper_performance_lost_pct",
        "paper_examples_saved_pct",
    ])?;
    for t in table {
        let p = paper_row(t.case);
        let mut row = vec![t.case.number().to_string()];
        for s in [
            &t.stop_lap,
            &t.performance,
            &t.performance_lost_pct,
            &t.examples_saved_pct,
        ] {
            row.extend([s.median, s.q1, s.q3].map(|v| v.to_string()));
        }
        row.push(t.stop_lap.n.to_string());
        row.extend(
            [
                p.stop_lap,
                p.performance,
                p.performance_lost_pct,
                p.examples_saved_pct,
            ]
            .map(|v| v.to_string()),
        );
        out.write_record(&row)?;
    }
    out.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_rows_are_in_case_order() {
        for case in NoiseCase::ALL {
            assert_eq!(paper_row(case).case, case);
        }
    }
}
