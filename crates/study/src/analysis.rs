//! Table II and the paper's findings, computed from the raw results.

use coherence_learn::{stop_lap, Prediction};
use coherence_teach::Behavior;
use serde::Serialize;

use crate::protocol::{per_lap, LapRow, StudyResults};
use crate::stats::{self, spearman, Summary};

/// The paper's Table II: case, stop lap, performance, % performance lost, % examples saved.
pub const PAPER_TABLE2: [(u8, f64, f64, f64, f64); 4] = [
    (1, 6.0, 2.02, 9.18, 50.8),
    (2, 3.0, 4.43, 18.2, 151.0),
    (3, 3.0, 2.32, -15.6, 87.0),
    (4, 5.0, 4.01, -1.42, 91.0),
];

/// One row of Table II: medians and quartiles over subjects.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Row {
    /// Case.
    pub case: u8,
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
    pub case: u8,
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

fn session_rows(
    results: &StudyResults,
    behavior: Behavior,
    subject: usize,
    case: u8,
) -> Vec<&LapRow> {
    let mut rows: Vec<&LapRow> = results
        .laps
        .iter()
        .filter(|r| {
            r.behavior == behavior.name() && r.subject == subject && r.case == case && r.lap >= 1
        })
        .collect();
    rows.sort_by_key(|r| r.lap);
    rows
}

fn subjects(results: &StudyResults, behavior: Behavior) -> Vec<usize> {
    let mut s: Vec<usize> = results
        .laps
        .iter()
        .filter(|r| r.behavior == behavior.name())
        .map(|r| r.subject)
        .collect();
    s.sort_unstable();
    s.dedup();
    s
}

/// The stopping rule applied to every wall-following session.
pub fn stop_outcomes(results: &StudyResults) -> Vec<StopOutcome> {
    let mut out = Vec::new();
    for subject in subjects(results, Behavior::WallFollowing) {
        for case in 1..=4u8 {
            let rows = session_rows(results, Behavior::WallFollowing, subject, case);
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
    (1..=4u8)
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

/// A claim of the paper checked against the study.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// The claim.
    pub claim: String,
    /// Whether the study reproduces it.
    pub holds: bool,
    /// The numbers it rests on.
    pub evidence: String,
}

fn median_at(table: &[(u8, Vec<(u32, Summary)>)], case: u8, lap: u32) -> Option<f64> {
    table
        .iter()
        .find(|(c, _)| *c == case)?
        .1
        .iter()
        .find(|(l, _)| *l == lap)
        .map(|(_, s)| s.median)
}

fn mean_over_laps(
    results: &StudyResults,
    behavior: Behavior,
    case: u8,
    laps: std::ops::RangeInclusive<u32>,
    f: impl Fn(&LapRow) -> f64,
) -> f64 {
    let v: Vec<f64> = results
        .laps
        .iter()
        .filter(|r| r.behavior == behavior.name() && r.case == case && laps.contains(&r.lap))
        .map(f)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// The paper's findings, each as holds / does not hold with its numbers.
pub fn findings(results: &StudyResults, table: &[Table2Row]) -> Vec<Finding> {
    let wf = Behavior::WallFollowing;
    let last = results
        .laps
        .iter()
        .filter(|r| r.behavior == wf.name())
        .map(|r| r.lap)
        .max()
        .unwrap_or(1);
    let iv = per_lap(results, wf, |r| Some(f64::from(r.interventions)));
    let perf = per_lap(results, wf, |r| r.performance);
    let mut out = Vec::new();

    let fall: Vec<(u8, f64, f64, f64)> = (1..=4u8)
        .map(|c| {
            (
                c,
                median_at(&iv, c, 0).unwrap_or(f64::NAN),
                median_at(&iv, c, 1).unwrap_or(f64::NAN),
                median_at(&iv, c, last).unwrap_or(f64::NAN),
            )
        })
        .collect();
    out.push(Finding {
        claim: format!("Interventions fall once learning starts (teleoperation lap → lap 1) and fall further by lap {last}"),
        holds: fall.iter().all(|&(_, t, a, b)| a < t && b <= a),
        evidence: fall.iter().map(|(c, t, a, b)| format!("case {c}: median {t:.0} → {a:.0} → {b:.0}")).collect::<Vec<_>>().join("; "),
    });

    let mean_iv: Vec<f64> = (1..=4u8)
        .map(|c| mean_over_laps(results, wf, c, 1..=last, |r| f64::from(r.interventions)))
        .collect();
    let final_perf: Vec<f64> = (1..=4u8)
        .map(|c| median_at(&perf, c, last).unwrap_or(f64::NAN))
        .collect();
    out.push(Finding {
        claim: "Cases 2 & 4 (sensor noise) need more interventions than cases 1 & 3".into(),
        holds: mean_iv[1].min(mean_iv[3]) > mean_iv[0].max(mean_iv[2]),
        evidence: format!(
            "mean interventions per interactive lap, cases 1–4: {:.1}, {:.1}, {:.1}, {:.1}",
            mean_iv[0], mean_iv[1], mean_iv[2], mean_iv[3]
        ),
    });
    out.push(Finding {
        claim: "Cases 2 & 4 perform worse (higher eq. 4) than cases 1 & 3".into(),
        holds: final_perf[1].min(final_perf[3]) > final_perf[0].max(final_perf[2]),
        evidence: format!(
            "median performance after lap {last}, cases 1–4: {:.2}, {:.2}, {:.2}, {:.2} (reference = 2)",
            final_perf[0], final_perf[1], final_perf[2], final_perf[3]
        ),
    });

    let rise = |case: u8, sensor: bool| {
        mean_over_laps(results, wf, case, 2..=last, |r| {
            if sensor {
                r.prediction_sensor
            } else {
                r.prediction_action
            }
        }) * f64::from(last.saturating_sub(1))
    };
    let (s1, s2, s4) = (rise(1, true), rise(2, true), rise(4, true));
    let (a1, a3, a4) = (rise(1, false), rise(3, false), rise(4, false));
    out.push(Finding {
        claim: format!("A perturbed map's MQE keeps rising over laps 2–{last} more than the unperturbed one's"),
        holds: s2 > s1 && s4 > s1 && a3 > a1 && a4 > a1,
        evidence: format!(
            "summed positive MQE increments over laps 2–{last} (mean over subjects): sensor map case 1 {s1:.3}, case 2 {s2:.3}, case 4 {s4:.3}; action map case 1 {a1:.3}, case 3 {a3:.3}, case 4 {a4:.3}"
        ),
    });

    let pairs: Vec<(f64, f64)> = results
        .laps
        .iter()
        .filter(|r| r.behavior == wf.name() && r.lap >= 1)
        .filter_map(|r| r.performance.map(|p| (r.prediction(), p)))
        .collect();
    let (x, y): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
    let rho = spearman(&x, &y);
    out.push(Finding {
        claim: "Predicted performance (eq. 3) tracks measured performance (eq. 4)".into(),
        holds: rho.is_some_and(|r| r > 0.3),
        evidence: match rho {
            Some(r) => format!("Spearman ρ = {r:.2} between prediction and performance over {} subject × case × lap points (holds if ρ > 0.3)", pairs.len()),
            None => "too few points".into(),
        },
    });

    let saved: Vec<f64> = table.iter().map(|t| t.examples_saved_pct.median).collect();
    let lost: Vec<f64> = table
        .iter()
        .map(|t| t.performance_lost_pct.median)
        .collect();
    out.push(Finding {
        claim: "The stopping rule saves examples at a small loss of performance".into(),
        holds: !table.is_empty()
            && saved.iter().all(|s| *s > 0.0)
            && lost.iter().all(|l| *l < 25.0),
        evidence: table
            .iter()
            .map(|t| {
                format!(
                    "case {}: saves {:.0} % of examples, loses {:.1} %",
                    t.case, t.examples_saved_pct.median, t.performance_lost_pct.median
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
            + " (medians; holds if every case saves examples and loses under 25 %)",
    });
    out
}
