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
    /// The numbers it rests on: statistic, spread, test.
    pub evidence: String,
    /// What it means, in plain words.
    pub reading: String,
}

/// Two-sided level of every test, fixed before any run: the conventional 5 %.
pub const ALPHA: f64 = 0.05;
/// Bootstrap resamples for intervals (enough for stable 2.5/97.5 % quantiles).
const BOOT_REPS: usize = 2000;
/// Bootstrap seed: fixed, so a report is reproducible.
const BOOT_SEED: u64 = 0x0B00_7571;
/// A "small" loss of performance for the stopping rule, %: the paper calls its case-1 loss
/// of 9.18 % satisfactory, so 10 % is the most a rule may lose to count as saving cheaply.
pub const SMALL_LOSS_PCT: f64 = 10.0;
/// Median-curve agreement of eq. 3 with eq. 4 ("closely mirrors", §V): Spearman ρ ≥ 0.5, the
/// conventional floor of a strong rank correlation.
pub const CURVE_RHO: f64 = 0.5;

/// Paired differences summarised: median, bootstrap 95 % interval, sign test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// Pairs.
    pub n: usize,
    /// Median difference.
    pub median: f64,
    /// 95 % bootstrap interval of the median.
    pub ci: (f64, f64),
    /// Two-sided sign-test p.
    pub p: f64,
}

impl Paired {
    /// Summarises `diffs` (`None` when empty).
    pub fn of(diffs: &[f64]) -> Option<Self> {
        Some(Self {
            n: diffs.len(),
            median: stats::quantile(diffs, 0.5)?,
            ci: stats::bootstrap_median_ci(diffs, BOOT_REPS, BOOT_SEED)?,
            p: stats::sign_test(diffs).unwrap_or(1.0),
        })
    }
    /// Whether the differences are positive: median > 0 and the sign test rejects at [`ALPHA`].
    pub fn positive(&self) -> bool {
        self.median > 0.0 && self.p < ALPHA
    }
    /// Whether they are negative.
    pub fn negative(&self) -> bool {
        self.median < 0.0 && self.p < ALPHA
    }
    fn text(&self, digits: usize) -> String {
        format!(
            "median {:+.d$} (95 % CI {:+.d$} to {:+.d$}), sign test p = {:.3}, n = {}",
            self.median,
            self.ci.0,
            self.ci.1,
            self.p,
            self.n,
            d = digits
        )
    }
}

fn paired_text(p: Option<Paired>, digits: usize) -> String {
    p.map_or_else(|| "no pairs".to_string(), |p| p.text(digits))
}

/// Per subject: the mean of `f` over the rows of `case` with laps in `laps`.
fn per_subject(
    results: &StudyResults,
    case: u8,
    laps: std::ops::RangeInclusive<u32>,
    f: &dyn Fn(&LapRow) -> Option<f64>,
) -> Vec<(usize, f64)> {
    subjects(results, Behavior::WallFollowing)
        .into_iter()
        .filter_map(|s| {
            let v: Vec<f64> = session_rows(results, Behavior::WallFollowing, s, case)
                .into_iter()
                .chain(
                    results
                        .laps
                        .iter()
                        .filter(|r| r.behavior == Behavior::WallFollowing.name())
                        .filter(|r| r.subject == s && r.case == case && r.lap == 0),
                )
                .filter(|r| laps.contains(&r.lap))
                .filter_map(f)
                .collect();
            (!v.is_empty()).then(|| (s, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

/// Paired differences per subject: mean of `a`'s cases minus mean of `b`'s.
fn case_diffs(
    results: &StudyResults,
    a: &[u8],
    b: &[u8],
    laps: std::ops::RangeInclusive<u32>,
    f: &dyn Fn(&LapRow) -> Option<f64>,
) -> Vec<f64> {
    let of = |cases: &[u8]| {
        let cols: Vec<Vec<(usize, f64)>> = cases
            .iter()
            .map(|&c| per_subject(results, c, laps.clone(), f))
            .collect();
        subjects(results, Behavior::WallFollowing)
            .into_iter()
            .filter_map(|s| {
                let v: Vec<f64> = cols
                    .iter()
                    .filter_map(|col| col.iter().find(|(x, _)| *x == s).map(|(_, v)| *v))
                    .collect();
                (v.len() == cases.len()).then(|| (s, v.iter().sum::<f64>() / v.len() as f64))
            })
            .collect::<Vec<_>>()
    };
    let (xa, xb) = (of(a), of(b));
    xa.iter()
        .filter_map(|(s, va)| xb.iter().find(|(t, _)| t == s).map(|(_, vb)| va - vb))
        .collect()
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

fn last_lap(results: &StudyResults) -> u32 {
    results
        .laps
        .iter()
        .filter(|r| r.behavior == Behavior::WallFollowing.name())
        .map(|r| r.lap)
        .max()
        .unwrap_or(1)
}

/// Eq. 3 against eq. 4 within each session: Spearman ρ over laps, and the partial ρ with
/// examples per lap held fixed.
pub fn within_session_rho(results: &StudyResults) -> (Vec<f64>, Vec<f64>) {
    let (mut rho, mut partial) = (Vec::new(), Vec::new());
    for rows in crate::stopping::sessions(results) {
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

/// Whether strategy `a` does better than `b` over the same sessions: it saves more with no
/// significantly larger loss, or loses less with no significantly smaller saving.
fn beats(
    a: &crate::stopping::StrategyOutcome,
    b: &crate::stopping::StrategyOutcome,
) -> (bool, String) {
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

/// The paper's findings, each judged by a test across subjects (paired where the data are).
pub fn findings(results: &StudyResults) -> Vec<Finding> {
    let last = last_lap(results);
    let iv = |r: &LapRow| Some(f64::from(r.interventions));
    let perf = |r: &LapRow| r.performance;
    let mut out = Vec::new();

    // Interventions fall: teleoperation lap → lap 1, and laps 1–2 → the last two laps.
    let fall = |case: u8| {
        let d = |a: std::ops::RangeInclusive<u32>, b: std::ops::RangeInclusive<u32>| {
            let (x, y) = (
                per_subject(results, case, a, &iv),
                per_subject(results, case, b, &iv),
            );
            let v: Vec<f64> = x
                .iter()
                .filter_map(|(s, vx)| y.iter().find(|(t, _)| t == s).map(|(_, vy)| vx - vy))
                .collect();
            Paired::of(&v)
        };
        (d(0..=0, 1..=1), d(1..=2, last - 1..=last))
    };
    let falls: Vec<(u8, Option<Paired>, Option<Paired>)> = (1..=4u8)
        .map(|c| {
            let (a, b) = fall(c);
            (c, a, b)
        })
        .collect();
    let ok = |p: &Option<Paired>| p.is_some_and(|p| p.positive());
    let evidence = falls
        .iter()
        .map(|(c, a, b)| {
            format!(
                "case {c}: teleoperation − lap 1 {}; laps 1–2 − laps {}–{last} {}",
                paired_text(*a, 1),
                last - 1,
                paired_text(*b, 1)
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let case1 = ok(&falls[0].1) && ok(&falls[0].2);
    out.push(Finding {
        claim: format!("Case 1: interventions fall once learning starts (teleoperation lap → lap 1) and fall further by lap {last}"),
        holds: case1,
        evidence: evidence.clone(),
        reading: if case1 {
            "The teacher steps in less once the robot drives itself, and less again as it learns.".into()
        } else {
            "The teacher does not step in measurably less as the robot learns.".into()
        },
    });
    let every = falls.iter().all(|(_, a, b)| ok(a) && ok(b));
    out.push(Finding {
        claim: "The same fall in every case (paper: \"in each case\")".into(),
        holds: every,
        evidence: "per case as above (paired per subject, holds where both differences are positive by the sign test)".into(),
        reading: if every { "Even with noise, the teacher steps in less over time.".into() } else { "In at least one noisy case the teacher does not step in less over time.".into() },
    });

    let more_iv = Paired::of(&case_diffs(results, &[2, 4], &[1, 3], 1..=last, &iv));
    out.push(Finding {
        claim: "Cases 2 & 4 (sensor noise) need more interventions than cases 1 & 3".into(),
        holds: more_iv.is_some_and(|p| p.positive()),
        evidence: format!("per subject, mean interventions per interactive lap of cases 2 & 4 − of cases 1 & 3: {}", paired_text(more_iv, 2)),
        reading: if more_iv.is_some_and(|p| p.positive()) {
            "With the critical sensors replaced by noise, the same teacher has to step in more often.".into()
        } else {
            "Sensor noise does not make the same teacher step in measurably more often.".into()
        },
    });
    let span = last.saturating_sub(2).max(1)..=last;
    let worse = Paired::of(&case_diffs(results, &[2, 4], &[1, 3], span.clone(), &perf));
    out.push(Finding {
        claim: "Cases 2 & 4 perform worse (higher eq. 4) than cases 1 & 3".into(),
        holds: worse.is_some_and(|p| p.positive()),
        evidence: format!(
            "per subject, eq. 4 over laps {}–{} of cases 2 & 4 − of cases 1 & 3: {}",
            span.start(),
            span.end(),
            paired_text(worse, 2)
        ),
        reading:
            "A robot taught through noisy sensors drives worse than one taught through clean ones."
                .into(),
    });

    let rise = |a: u8, b: u8, sensor: bool| {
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
        ("sensor map, case 2 − case 1", rise(2, 1, true)),
        ("sensor map, case 4 − case 1", rise(4, 1, true)),
        ("action map, case 3 − case 1", rise(3, 1, false)),
        ("action map, case 4 − case 1", rise(4, 1, false)),
    ];
    out.push(Finding {
        claim: format!("A perturbed map's MQE keeps rising over laps 2–{last} more than the unperturbed one's"),
        holds: rises.iter().all(|(_, p)| ok(p)),
        evidence: rises.iter().map(|(n, p)| format!("{n}: {}", paired_text(*p, 4))).collect::<Vec<_>>().join("; ") + " (per subject, mean eq. 3 per lap)",
        reading: if rises.iter().all(|(_, p)| ok(p)) {
            "Noise in what a map sees keeps its quantization error growing: the robot can tell its teaching is incoherent.".into()
        } else {
            "Noise does not keep every perturbed map's error growing more than the clean one's.".into()
        },
    });

    let (rho, partial) = within_session_rho(results);
    let rho_p = stats::sign_test(&rho).unwrap_or(1.0);
    let rho_med = stats::quantile(&rho, 0.5).unwrap_or(f64::NAN);
    let within = rho_med > 0.0 && rho_p < ALPHA;
    out.push(Finding {
        claim: "Within a session, laps with a higher prediction (eq. 3) perform worse (eq. 4)".into(),
        holds: within,
        evidence: format!("Spearman ρ(prediction, performance) over laps 1–{last}: {}; sign test of ρ > 0 p = {rho_p:.3}", dist_text(&rho)),
        reading: if within { "Over one teacher's laps, eq. 3 ranks the laps roughly as their measured performance does.".into() } else { "Over one teacher's laps, eq. 3 does not rank the laps as their measured performance does: it cannot tell a teacher when their robot got better.".into() },
    });
    let pp = stats::sign_test(&partial).unwrap_or(1.0);
    let pm = stats::quantile(&partial, 0.5).unwrap_or(f64::NAN);
    let beyond = pm > 0.0 && pp < ALPHA;
    out.push(Finding {
        claim: "Eq. 3 knows more than the number of examples in the lap".into(),
        holds: beyond,
        evidence: format!("partial Spearman ρ(prediction, performance | examples) within sessions: {}; sign test p = {pp:.3}", dist_text(&partial)),
        reading: if beyond { "Holding the intervention rate fixed, eq. 3 still tracks performance.".into() } else { "Once the number of examples in a lap is held fixed, eq. 3 says nothing more about performance: it mostly counts how much the teacher taught.".into() },
    });
    let curves: Vec<(u8, Option<f64>)> = {
        let pred = per_lap(results, Behavior::WallFollowing, |r| Some(r.prediction()));
        let pf = per_lap(results, Behavior::WallFollowing, perf);
        (1..=4u8)
            .map(|c| {
                let (x, y): (Vec<f64>, Vec<f64>) = (1..=last)
                    .filter_map(|l| Some((median_at(&pred, c, l)?, median_at(&pf, c, l)?)))
                    .unzip();
                (c, spearman(&x, &y))
            })
            .collect()
    };
    out.push(Finding {
        claim: "Median prediction per lap (Fig. 9) mirrors median performance per lap (Fig. 6)".into(),
        holds: curves.iter().all(|(_, r)| r.is_some_and(|r| r >= CURVE_RHO)),
        evidence: curves.iter().map(|(c, r)| format!("case {c}: ρ = {}", r.map_or("n/a".into(), |r| format!("{r:+.2}")))).collect::<Vec<_>>().join("; ") + &format!(" (holds if ρ ≥ {CURVE_RHO} in every case)"),
        reading: "Whether the average eq. 3 curve rises and falls with the average performance curve, case by case (a trend shared by both over laps is enough for this; the within-session test above is the stricter one).".into(),
    });

    let strategies = crate::stopping::compare(results, BOOT_SEED);
    let by = |n: &str| strategies.iter().find(|s| s.strategy == n);
    if let (Some(rule), Some(ours)) = (by("paper rule"), by("settled coherence")) {
        let cheap = rule.median_saved() > 0.0 && rule.median_lost() < SMALL_LOSS_PCT;
        out.push(Finding {
            claim: "The stopping rule saves examples at a small loss of performance".into(),
            holds: cheap,
            evidence: format!("paying for the lap it looks ahead to: median {:.0} % of examples saved, median {:.1} % performance lost (holds if it saves and loses under {SMALL_LOSS_PCT} %)", rule.median_saved(), rule.median_lost()),
            reading: "Stopping where the rule says costs little performance.".into(),
        });
        for (who, s) in [("paper rule", rule), ("settled coherence (ours)", ours)] {
            let results: Vec<(bool, String)> = ["fixed lap 2", "fixed lap 3", "random", "shuffled"]
                .iter()
                .filter_map(|b| by(b).map(|b| beats(s, b)))
                .collect();
            let informative = results.iter().skip(2).all(|(b, _)| *b);
            let names = ["fixed lap 2", "fixed lap 3", "random", "shuffled"];
            let pick = |want: bool| -> Vec<&str> {
                names
                    .iter()
                    .zip(&results)
                    .filter(|(_, (b, _))| *b == want)
                    .map(|(n, _)| *n)
                    .collect()
            };
            let (won, lost) = (pick(true), pick(false));
            let list = |v: &[&str]| {
                if v.is_empty() {
                    "none".to_string()
                } else {
                    v.join(", ")
                }
            };
            out.push(Finding {
                claim: format!("The {who} does better than stopping at random or on shuffled laps"),
                holds: informative,
                evidence: results.iter().map(|(_, t)| t.clone()).collect::<Vec<_>>().join("; ")
                    + " (better: saves more with no significantly larger loss, or loses less with no significantly smaller saving)",
                reading: format!(
                    "The {who} beats: {}; it does not beat: {}.{}",
                    list(&won),
                    list(&lost),
                    if informative { " It uses information in eq. 3 that a stop ignoring it lacks." } else { " Where it does not beat a stop that ignores eq. 3, eq. 3 is not what makes it save." }
                ),
            });
        }
    }
    out
}
