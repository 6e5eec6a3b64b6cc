//! The paper's findings, each judged by a test across subjects (paired where the data are),
//! one function per claim.

use std::ops::RangeInclusive;

use coherence_learn::NoiseCase;
use coherence_teach::Behavior;
use serde::Serialize;

use super::paired::{
    case_diffs, diffs, paired_text, per_subject, positive, Paired, ALPHA, BOOT_SEED,
};
use crate::protocol::{per_lap, LapRow, StudyResults};
use crate::stats::{self, spearman, Summary};
use crate::stopping::{self, Strategy, StrategyOutcome};

use NoiseCase::{Case1, Case2, Case3, Case4};

/// A "small" loss of performance for the stopping rule, %: the paper calls its case-1 loss
/// of 9.18 % satisfactory, so 10 % is the most a rule may lose to count as saving cheaply.
pub const SMALL_LOSS_PCT: f64 = 10.0;
/// Median-curve agreement of eq. 3 with eq. 4 ("closely mirrors", §V): Spearman ρ ≥ 0.5, the
/// conventional floor of a strong rank correlation.
pub const CURVE_RHO: f64 = 0.5;

/// A `claim` of the paper checked against the study: whether it `holds`, the `evidence`
/// it rests on (statistic, spread, test) and its `reading` in plain words.
#[derive(Debug, Clone, Serialize)]
#[allow(missing_docs)]
pub struct Finding {
    pub claim: String,
    pub holds: bool,
    pub evidence: String,
    pub reading: String,
}

fn interventions(r: &LapRow) -> Option<f64> {
    Some(f64::from(r.interventions))
}

fn performance(r: &LapRow) -> Option<f64> {
    r.performance
}

/// The paper's findings, in the order of the report.
pub fn findings(results: &StudyResults) -> Vec<Finding> {
    let last = results.last_lap(Behavior::WallFollowing);
    let (rho, partial) = within_session_rho(results);
    let mut out = interventions_fall(results, last).to_vec();
    out.push(noise_needs_more_interventions(results, last));
    out.push(noise_performs_worse(results, last));
    out.push(perturbed_mqe_keeps_rising(results, last));
    out.push(eq3_ranks_laps(&rho, last));
    out.push(eq3_knows_more_than_examples(&partial));
    out.push(median_curves_mirror(results, last));
    out.extend(stopping_rule(results));
    out
}

/// Interventions fall from the teleoperation lap to lap 1 and from laps 1–2 to the last two
/// laps: in case 1, and in every case.
fn interventions_fall(results: &StudyResults, last: u32) -> [Finding; 2] {
    let fall = |case: NoiseCase| {
        let d = |a: RangeInclusive<u32>, b: RangeInclusive<u32>| {
            Paired::of(&diffs(
                &per_subject(results, case, a, &interventions),
                &per_subject(results, case, b, &interventions),
            ))
        };
        (d(0..=0, 1..=1), d(1..=2, last - 1..=last))
    };
    let falls: Vec<(NoiseCase, Option<Paired>, Option<Paired>)> = NoiseCase::ALL
        .into_iter()
        .map(|c| {
            let (a, b) = fall(c);
            (c, a, b)
        })
        .collect();
    let evidence = falls
        .iter()
        .map(|(c, a, b)| {
            format!(
                "case {}: teleoperation − lap 1 {}; laps 1–2 − laps {}–{last} {}",
                c.number(),
                paired_text(*a, 1),
                last - 1,
                paired_text(*b, 1)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let case1 = positive(&falls[0].1) && positive(&falls[0].2);
    let every = falls.iter().all(|(_, a, b)| positive(a) && positive(b));
    [
        Finding {
            claim: format!("Case 1: interventions fall once learning starts (teleoperation lap → lap 1) and fall further by lap {last}"),
            holds: case1,
            evidence,
            reading: if case1 {
                "The teacher steps in less once the robot drives itself, and less again as it learns.".into()
            } else {
                "The teacher does not step in measurably less as the robot learns.".into()
            },
        },
        Finding {
            claim: "The same fall in every case (paper: \"in each case\")".into(),
            holds: every,
            evidence: "per case as above (paired per subject, holds where both differences are positive by the sign test)".into(),
            reading: if every { "Even with noise, the teacher steps in less over time.".into() } else { "In at least one noisy case the teacher does not step in less over time.".into() },
        },
    ]
}

/// Cases 2 and 4 need more interventions per interactive lap than cases 1 and 3.
fn noise_needs_more_interventions(results: &StudyResults, last: u32) -> Finding {
    let more_iv = Paired::of(&case_diffs(
        results,
        &[Case2, Case4],
        &[Case1, Case3],
        1..=last,
        &interventions,
    ));
    Finding {
        claim: "Cases 2 & 4 (sensor noise) need more interventions than cases 1 & 3".into(),
        holds: positive(&more_iv),
        evidence: format!("per subject, mean interventions per interactive lap of cases 2 & 4 − of cases 1 & 3: {}", paired_text(more_iv, 2)),
        reading: if positive(&more_iv) {
            "With the critical sensors replaced by noise, the same teacher has to step in more often.".into()
        } else {
            "Sensor noise does not make the same teacher step in measurably more often.".into()
        },
    }
}

/// Cases 2 and 4 score worse on eq. 4 over the last laps than cases 1 and 3.
fn noise_performs_worse(results: &StudyResults, last: u32) -> Finding {
    let span = last.saturating_sub(2).max(1)..=last;
    let worse = Paired::of(&case_diffs(
        results,
        &[Case2, Case4],
        &[Case1, Case3],
        span.clone(),
        &performance,
    ));
    Finding {
        claim: "Cases 2 & 4 perform worse (higher eq. 4) than cases 1 & 3".into(),
        holds: positive(&worse),
        evidence: format!(
            "per subject, eq. 4 over laps {}–{} of cases 2 & 4 − of cases 1 & 3: {}",
            span.start(),
            span.end(),
            paired_text(worse, 2)
        ),
        reading:
            "A robot taught through noisy sensors drives worse than one taught through clean ones."
                .into(),
    }
}

/// A perturbed map's eq. 3 stays above the clean map's over laps 2..L.
fn perturbed_mqe_keeps_rising(results: &StudyResults, last: u32) -> Finding {
    let rise = |a: NoiseCase, b: NoiseCase, sensor: bool| {
        let f = move |r: &LapRow| {
            Some(if sensor {
                r.prediction_sensor
            } else {
                r.prediction_action
            })
        };
        Paired::of(&case_diffs(results, &[a], &[b], 2..=last, &f))
    };
    let rises = [
        ("sensor map, case 2 − case 1", rise(Case2, Case1, true)),
        ("sensor map, case 4 − case 1", rise(Case4, Case1, true)),
        ("action map, case 3 − case 1", rise(Case3, Case1, false)),
        ("action map, case 4 − case 1", rise(Case4, Case1, false)),
    ];
    let all = rises.iter().all(|(_, p)| positive(p));
    Finding {
        claim: format!(
            "A perturbed map's MQE keeps rising over laps 2–{last} more than the unperturbed one's"
        ),
        holds: all,
        evidence: rises
            .iter()
            .map(|(n, p)| format!("{n}: {}", paired_text(*p, 4)))
            .collect::<Vec<_>>()
            .join("; ")
            + " (per subject, mean eq. 3 per lap)",
        reading: if all {
            "Noise in what a map sees keeps its quantization error growing: the robot can tell its teaching is incoherent.".into()
        } else {
            "Noise does not keep every perturbed map's error growing more than the clean one's."
                .into()
        },
    }
}

/// Eq. 3 against eq. 4 within each session: Spearman ρ over laps, and the partial ρ with
/// examples per lap held fixed.
pub fn within_session_rho(results: &StudyResults) -> (Vec<f64>, Vec<f64>) {
    let (mut rho, mut partial) = (Vec::new(), Vec::new());
    for rows in stopping::sessions(results) {
        let x: Vec<f64> = rows.iter().map(|r| r.prediction()).collect();
        let y: Vec<f64> = rows.iter().filter_map(|r| r.performance).collect();
        let z: Vec<f64> = rows.iter().map(|r| f64::from(r.examples)).collect();
        if let Some(r) = spearman(&x, &y) {
            rho.push(r);
        }
        if let Some(r) = stats::partial_spearman(&x, &y, &z) {
            partial.push(r);
        }
    }
    (rho, partial)
}

fn dist_text(v: &[f64]) -> String {
    stats::summary(v).map_or_else(
        || "no sessions".into(),
        |s| {
            format!(
                "median {:+.2} [IQR {:+.2}, {:+.2}] over {} sessions",
                s.median, s.q1, s.q3, s.n
            )
        },
    )
}

/// Whether the within-session correlations `v` are positive: median > 0 and the sign test
/// rejects at [`ALPHA`]; with the test's p.
fn positive_rho(v: &[f64]) -> (bool, f64) {
    let p = stats::sign_test(v).unwrap_or(1.0);
    let median = stats::quantile(v, 0.5).unwrap_or(f64::NAN);
    (median > 0.0 && p < ALPHA, p)
}

/// Within a session, laps with a higher eq. 3 perform worse.
fn eq3_ranks_laps(rho: &[f64], last: u32) -> Finding {
    let (within, rho_p) = positive_rho(rho);
    Finding {
        claim: "Within a session, laps with a higher prediction (eq. 3) perform worse (eq. 4)".into(),
        holds: within,
        evidence: format!("Spearman ρ(prediction, performance) over laps 1–{last}: {}; sign test of ρ > 0 p = {rho_p:.3}", dist_text(rho)),
        reading: if within { "Over one teacher's laps, eq. 3 ranks the laps roughly as their measured performance does.".into() } else { "Over one teacher's laps, eq. 3 does not rank the laps as their measured performance does: it cannot tell a teacher when their robot got better.".into() },
    }
}

/// With the examples per lap held fixed, eq. 3 still tracks eq. 4.
fn eq3_knows_more_than_examples(partial: &[f64]) -> Finding {
    let (beyond, pp) = positive_rho(partial);
    Finding {
        claim: "Eq. 3 knows more than the number of examples in the lap".into(),
        holds: beyond,
        evidence: format!("partial Spearman ρ(prediction, performance | examples) within sessions: {}; sign test p = {pp:.3}", dist_text(partial)),
        reading: if beyond { "Holding the intervention rate fixed, eq. 3 still tracks performance.".into() } else { "Once the number of examples in a lap is held fixed, eq. 3 says nothing more about performance: it mostly counts how much the teacher taught.".into() },
    }
}

fn median_at(table: &[(NoiseCase, Vec<(u32, Summary)>)], case: NoiseCase, lap: u32) -> Option<f64> {
    table
        .iter()
        .find(|(c, _)| *c == case)?
        .1
        .iter()
        .find(|(l, _)| *l == lap)
        .map(|(_, s)| s.median)
}

/// The median eq. 3 curve over laps (Fig. 9) rises and falls with the median eq. 4 curve
/// (Fig. 6), case by case.
fn median_curves_mirror(results: &StudyResults, last: u32) -> Finding {
    let pred = per_lap(results, Behavior::WallFollowing, |r| Some(r.prediction()));
    let pf = per_lap(results, Behavior::WallFollowing, performance);
    let curves: Vec<(NoiseCase, Option<f64>)> = NoiseCase::ALL
        .into_iter()
        .map(|c| {
            let (x, y): (Vec<f64>, Vec<f64>) = (1..=last)
                .filter_map(|l| Some((median_at(&pred, c, l)?, median_at(&pf, c, l)?)))
                .unzip();
            (c, spearman(&x, &y))
        })
        .collect();
    Finding {
        claim: "Median prediction per lap (Fig. 9) mirrors median performance per lap (Fig. 6)".into(),
        holds: curves.iter().all(|(_, r)| r.is_some_and(|r| r >= CURVE_RHO)),
        evidence: curves.iter().map(|(c, r)| format!("case {}: ρ = {}", c.number(), r.map_or("n/a".into(), |r| format!("{r:+.2}")))).collect::<Vec<_>>().join("; ") + &format!(" (holds if ρ ≥ {CURVE_RHO} in every case)"),
        reading: "Whether the average eq. 3 curve rises and falls with the average performance curve, case by case (a trend shared by both over laps is enough for this; the within-session test above is the stricter one).".into(),
    }
}

/// Whether strategy `a` does better than `b` over the same sessions: it saves more with no
/// significantly larger loss, or loses less with no significantly smaller saving.
fn beats(a: &StrategyOutcome, b: &StrategyOutcome) -> (bool, String) {
    let d = |x: &[f64], y: &[f64]| -> Vec<f64> { x.iter().zip(y).map(|(p, q)| p - q).collect() };
    let saved = Paired::of(&d(&a.saved_pct, &b.saved_pct));
    let lost = Paired::of(&d(&a.lost_pct, &b.lost_pct));
    let (Some(s), Some(l)) = (saved, lost) else {
        return (false, "no sessions".into());
    };
    let better = (s.positive() && !l.positive()) || (l.negative() && !s.negative());
    (
        better,
        format!(
            "vs {}: saved {} pts; lost {} pts",
            b.strategy,
            s.text(1),
            l.text(1)
        ),
    )
}

/// The stopping rule saves examples cheaply, and the paper's rule and ours each beat stops
/// that ignore eq. 3.
fn stopping_rule(results: &StudyResults) -> Vec<Finding> {
    let strategies = stopping::compare(results, BOOT_SEED);
    let by = |n: Strategy| strategies.iter().find(|s| s.strategy == n);
    let (Some(rule), Some(ours)) = (by(Strategy::PaperRule), by(Strategy::SettledCoherence)) else {
        return Vec::new();
    };
    let cheap = rule.median_saved() > 0.0 && rule.median_lost() < SMALL_LOSS_PCT;
    let mut out = vec![Finding {
        claim: "The stopping rule saves examples at a small loss of performance".into(),
        holds: cheap,
        evidence: format!("paying for the lap it looks ahead to: median {:.0} % of examples saved, median {:.1} % performance lost (holds if it saves and loses under {SMALL_LOSS_PCT} %)", rule.median_saved(), rule.median_lost()),
        reading: "Stopping where the rule says costs little performance.".into(),
    }];
    let baselines = [
        Strategy::FixedLap2,
        Strategy::FixedLap3,
        Strategy::Random,
        Strategy::Shuffled,
    ];
    for (who, s) in [("paper rule", rule), ("settled coherence (ours)", ours)] {
        let results: Vec<(Strategy, bool, String)> = baselines
            .iter()
            .filter_map(|&b| {
                by(b).map(|o| {
                    let (won, text) = beats(s, o);
                    (b, won, text)
                })
            })
            .collect();
        // Random and shuffled stops ignore eq. 3; the fixed laps are reported beside them.
        let informative = results
            .iter()
            .filter(|(b, _, _)| matches!(b, Strategy::Random | Strategy::Shuffled))
            .all(|(_, won, _)| *won);
        let list = |want: bool| {
            let v: Vec<&str> = results
                .iter()
                .filter(|(_, won, _)| *won == want)
                .map(|(b, _, _)| b.name())
                .collect();
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        };
        out.push(Finding {
            claim: format!("The {who} does better than stopping at random or on shuffled laps"),
            holds: informative,
            evidence: results.iter().map(|(_, _, t)| t.clone()).collect::<Vec<_>>().join("; ")
                + " (better: saves more with no significantly larger loss, or loses less with no significantly smaller saving)",
            reading: format!(
                "The {who} beats: {}; it does not beat: {}.{}",
                list(true),
                list(false),
                if informative { " It uses information in eq. 3 that a stop ignoring it lacks." } else { " Where it does not beat a stop that ignores eq. 3, eq. 3 is not what makes it save." }
            ),
        });
    }
    out
}
