//! The raw results: one row per lap, per example of the figure subject, per path point.

use coherence_learn::NoiseCase;
use coherence_teach::Behavior;
use serde::{Deserialize, Serialize};

use crate::stats;

/// The `case` columns hold the case's number 1–4, as the paper numbers them.
pub(crate) mod case_number {
    use coherence_learn::NoiseCase;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(case: &NoiseCase, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(case.number())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<NoiseCase, D::Error> {
        let n = u8::deserialize(d)?;
        NoiseCase::from_number(n)
            .ok_or_else(|| D::Error::custom(format!("case {n}: expected 1 to 4")))
    }
}

/// One lap of one session: a row of `sessions.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LapRow {
    /// Behaviour.
    pub behavior: Behavior,
    /// Subject index.
    pub subject: usize,
    /// Subject's expertise.
    pub expertise: f64,
    /// Whether the subject gets better with practice ([`crate::StudyConfig::practice`]).
    pub practising: bool,
    /// Case.
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    /// Lap (0 = teleoperation).
    pub lap: u32,
    /// Interventions in the lap.
    pub interventions: u32,
    /// Examples given in the lap.
    pub examples: u32,
    /// eq. 3, sensor map.
    pub prediction_sensor: f64,
    /// eq. 3, action map.
    pub prediction_action: f64,
    /// Lap duration while teaching, s.
    pub lap_time_s: f64,
    /// Mean body-to-wall distance while teaching, mm.
    pub mean_wall_distance_mm: f64,
    /// Wall contacts while teaching.
    pub collisions: u32,
    /// Whether the teaching lap was completed in time.
    pub finished: bool,
    /// eq. 4 after this lap, mean over evaluation starts (wall following, laps ≥ 1).
    pub performance: Option<f64>,
    /// Standard deviation of eq. 4 over the evaluation starts.
    pub performance_sd: Option<f64>,
    /// Evaluation laps finished.
    pub solo_finished: Option<u32>,
    /// Share of the evaluation laps finished, in [0, 1].
    pub solo_finish_share: Option<f64>,
    /// Mean fraction of the lap the evaluation runs completed, in [0, 1].
    pub solo_progress: Option<f64>,
    /// Evaluation runs scored at eq. 4's cap (censored runs: their score is a bound).
    pub solo_capped: Option<u32>,
    /// Whether this lap's eq. 4 is censored: more than half of its evaluation runs are scored
    /// at the cap ([`coherence_eval::Evaluation::censored`]).
    pub censored: Option<bool>,
    /// The learner after this lap against the teacher's examples of the next lap: mean
    /// absolute difference per wheel, Khepera units (held-out prediction of the teacher).
    pub next_lap_action_error: Option<f64>,
}

impl LapRow {
    /// Both maps' prediction.
    pub fn prediction(&self) -> f64 {
        self.prediction_sensor + self.prediction_action
    }

    /// Both maps' prediction per example of the lap (0 without examples). Eq. 3 sums one
    /// increment of eq. 2 per example, so it grows with the examples a lap has; divided by
    /// them it says how incoherent the lap's teaching was, not how much of it there was.
    pub fn prediction_per_example(&self) -> f64 {
        if self.examples == 0 {
            0.0
        } else {
            self.prediction() / f64::from(self.examples)
        }
    }

    /// Whether the lap's eq. 4 is censored (laps without an evaluation are not).
    pub fn is_censored(&self) -> bool {
        self.censored == Some(true)
    }
}

/// The held-out test of one lap and its baseline: a row of `heldout.csv` (`study --heldout`).
/// Both are scored on the teacher's examples of lap `lap + 1`, as mean absolute per-wheel
/// differences in Khepera units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeldoutRow {
    /// Behaviour.
    pub behavior: Behavior,
    /// Subject index.
    pub subject: usize,
    /// Case.
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    /// The lap whose learner is tested (≥ 1).
    pub lap: u32,
    /// Examples of lap `lap + 1` it is tested on.
    pub examples: u32,
    /// The learner after lap `lap` (`next_lap_action_error` of `sessions.csv`).
    pub learner_error: f64,
    /// Predicting the mean action of every example of laps 1..=`lap`: a learner that ignores
    /// the sensors.
    pub mean_action_error: f64,
}

/// A subject's teacher driving alone from the evaluation starts, with no learner
/// (`coherence_eval::Driven::Teacher`), scored by eq. 4 as its learner is: a row of
/// `teacher.csv` (`study --heldout`, wall following).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeacherRow {
    /// Behaviour.
    pub behavior: Behavior,
    /// Subject index.
    pub subject: usize,
    /// Case (action noise corrupts the teacher's commands in cases 3 and 4).
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    /// eq. 4, mean over the evaluation starts.
    pub performance: f64,
    /// Standard deviation of eq. 4 over the evaluation starts.
    pub performance_sd: f64,
    /// Share of the evaluation laps finished, in [0, 1].
    pub solo_finish_share: f64,
}

/// The MQE of both maps after example `p` (from 1) of the figure subject's session, in
/// lap `lap`: a row of `mqe.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct MqeRow {
    pub behavior: Behavior,
    pub subject: usize,
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    pub p: usize,
    pub lap: u32,
    pub mqe_sensor: f64,
    pub mqe_action: f64,
}

/// A point (mm) of a path drawn in the figures: a row of `paths.csv`. `kind` is `teacher`
/// (the teleoperation lap) or `learned` (the learned behaviour alone after the last lap,
/// from the first start).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct PathRow {
    pub behavior: Behavior,
    #[serde(with = "case_number")]
    pub case: NoiseCase,
    pub kind: String,
    pub x: f64,
    pub y: f64,
}

/// The raw results of a study or shard.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyResults {
    /// Every lap of every session.
    pub laps: Vec<LapRow>,
    /// Every lap of the positive control's sessions (`control.csv`): `case` is the case the
    /// session starts in; it switches to the other of cases 1 and 2 at the study's
    /// `control_switch_lap`.
    pub control: Vec<LapRow>,
    /// MQE series of the figure subject.
    pub mqe: Vec<MqeRow>,
    /// Paths of the figure subject.
    pub paths: Vec<PathRow>,
    /// The held-out test beside its baseline, per lap (`study --heldout` only).
    pub heldout: Vec<HeldoutRow>,
    /// Each wall-following subject's teacher driving alone (`study --heldout` only).
    pub teacher: Vec<TeacherRow>,
}

impl StudyResults {
    /// The rows of `parts` together, in canonical order ([`StudyResults::sort`]), as a whole
    /// run gives them: the jobs of one study, or the shards a merge reads.
    pub fn combined(parts: impl IntoIterator<Item = StudyResults>) -> Self {
        let mut all = StudyResults::default();
        for p in parts {
            all.laps.extend(p.laps);
            all.control.extend(p.control);
            all.mqe.extend(p.mqe);
            all.paths.extend(p.paths);
            all.heldout.extend(p.heldout);
            all.teacher.extend(p.teacher);
        }
        all.sort();
        all
    }

    /// Puts the rows in their canonical order (behaviour, subject, case, lap / example), so a
    /// study and the merge of its shards write the same tables. Paths keep their order.
    pub fn sort(&mut self) {
        // By name, as the tables have always been ordered, whatever the enums' order.
        let order = |a: &LapRow, b: &LapRow| {
            (a.behavior.name(), a.subject, a.case, a.lap).cmp(&(
                b.behavior.name(),
                b.subject,
                b.case,
                b.lap,
            ))
        };
        self.laps.sort_by(order);
        self.control.sort_by(order);
        self.heldout.sort_by(|a, b| {
            (a.behavior.name(), a.subject, a.case, a.lap).cmp(&(
                b.behavior.name(),
                b.subject,
                b.case,
                b.lap,
            ))
        });
        self.teacher.sort_by(|a, b| {
            (a.behavior.name(), a.subject, a.case).cmp(&(b.behavior.name(), b.subject, b.case))
        });
        self.mqe.sort_by(|a, b| {
            (a.behavior.name(), a.case, a.p).cmp(&(b.behavior.name(), b.case, b.p))
        });
    }
}

/// The one place that groups the lap rows into sessions.
impl StudyResults {
    /// The subjects that taught `behavior`, ascending.
    pub fn subjects(&self, behavior: Behavior) -> Vec<usize> {
        let mut s: Vec<usize> = self
            .laps
            .iter()
            .filter(|r| r.behavior == behavior)
            .map(|r| r.subject)
            .collect();
        s.sort_unstable();
        s.dedup();
        s
    }

    /// One session's rows with laps in `laps`, by lap.
    pub fn session(
        &self,
        behavior: Behavior,
        subject: usize,
        case: NoiseCase,
        laps: std::ops::RangeFrom<u32>,
    ) -> Vec<&LapRow> {
        let mut rows: Vec<&LapRow> = self
            .laps
            .iter()
            .filter(|r| {
                r.behavior == behavior
                    && r.subject == subject
                    && r.case == case
                    && laps.contains(&r.lap)
            })
            .collect();
        rows.sort_by_key(|r| r.lap);
        rows
    }

    /// The interactive laps (1..L) of every session of `behavior`, by subject and case;
    /// sessions without rows are left out.
    pub fn sessions(&self, behavior: Behavior) -> Vec<Vec<&LapRow>> {
        self.subjects(behavior)
            .into_iter()
            .flat_map(|s| NoiseCase::ALL.map(|c| self.session(behavior, s, c, 1..)))
            .filter(|rows| !rows.is_empty())
            .collect()
    }

    /// The last lap of any `behavior` session (1 when there is none).
    pub fn last_lap(&self, behavior: Behavior) -> u32 {
        self.laps
            .iter()
            .filter(|r| r.behavior == behavior)
            .map(|r| r.lap)
            .max()
            .unwrap_or(1)
    }
}

/// Median over subjects of `value(row)` for each lap, per case: `[(case, [(lap, summary)])]`.
pub fn per_lap<F: Fn(&LapRow) -> Option<f64>>(
    results: &StudyResults,
    behavior: Behavior,
    value: F,
) -> Vec<(NoiseCase, Vec<(u32, stats::Summary)>)> {
    let max_lap = results
        .laps
        .iter()
        .filter(|r| r.behavior == behavior)
        .map(|r| r.lap)
        .max()
        .unwrap_or(0);
    NoiseCase::ALL
        .into_iter()
        .map(|case| {
            let laps = (0..=max_lap)
                .filter_map(|lap| {
                    let v: Vec<f64> = results
                        .laps
                        .iter()
                        .filter(|r| r.behavior == behavior && r.case == case && r.lap == lap)
                        .filter_map(&value)
                        .collect();
                    stats::summary(&v).map(|s| (lap, s))
                })
                .collect();
            (case, laps)
        })
        .collect()
}
