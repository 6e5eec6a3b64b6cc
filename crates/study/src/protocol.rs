//! The paper's protocol over synthetic subjects.
//!
//! Subject `i` has an expertise drawn once from U(`expertise_low`, `expertise_high`) with the
//! study seed (default U(0.2, 1.0): from novice to expert), and teaches every case of Table I
//! with it, one session per behaviour and case (one teleoperation lap, then `laps` interactive
//! laps). After each interactive lap of wall following, the learner as it stands — the one
//! batch learning from the examples of laps 1..k would build — runs alone from the evaluation
//! starts and is scored with eq. 4. Wandering has no agreed performance metric (the paper says
//! so of its Fig. 10); its laps carry the interventions and predictions only.
//!
//! Jobs (subject × behaviour × case) run in parallel; results are sorted, so the output does
//! not depend on scheduling. `shard = (k, n)` runs the subjects with `i % n == k` only; the
//! shards' raw tables concatenate into the full study ([`crate::merge`]).

use coherence_learn::{Learner, LearnerConfig, NoiseCase, NoiseParams};
use coherence_sim::{Arena, SimParams};
use coherence_teach::{run_session_with, Behavior, SessionConfig, SyntheticTeacher, TeacherParams};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;
use crate::performance::{evaluate, EvalSettings};
use crate::reference::Reference;
use crate::stats;

/// Everything a study needs.
#[derive(Debug, Clone)]
pub struct StudyConfig {
    /// Behaviours studied.
    pub behaviors: Vec<Behavior>,
    /// Synthetic subjects.
    pub subjects: usize,
    /// Seed of the whole study.
    pub seed: u64,
    /// Interactive laps per session.
    pub laps: u32,
    /// Lower end of the expertise distribution.
    pub expertise_low: f64,
    /// Upper end of the expertise distribution.
    pub expertise_high: f64,
    /// How evaluation laps are run.
    pub eval: EvalSettings,
    /// The reference controller of eq. 4.
    pub reference: Reference,
    /// The arena.
    pub arena: Arena,
    /// Run only subjects `i` with `i % n == k`.
    pub shard: Option<(usize, usize)>,
    /// The learner of every session.
    pub learner: LearnerConfig,
    /// The traits of every synthetic teacher.
    pub teacher: TeacherParams,
}

impl StudyConfig {
    /// The full study: 30 subjects, both behaviours, 10 laps, 5 evaluation starts.
    pub fn full(reference: Reference, seed: u64) -> Self {
        Self {
            behaviors: vec![Behavior::WallFollowing, Behavior::Wandering],
            subjects: 30,
            seed,
            laps: 10,
            expertise_low: 0.2,
            expertise_high: 1.0,
            eval: EvalSettings {
                seed,
                ..EvalSettings::default()
            },
            reference,
            arena: Arena::builtin("paper")
                .unwrap_or_else(|| unreachable!("built-in arenas pass their checks")),
            shard: None,
            learner: LearnerConfig::default(),
            teacher: TeacherParams::default(),
        }
    }
    /// A small study that finishes in seconds: 3 subjects, 4 laps, 2 evaluation starts.
    pub fn quick(reference: Reference, seed: u64) -> Self {
        let mut c = Self::full(reference, seed);
        c.subjects = 3;
        c.laps = 4;
        c.eval.starts = 2;
        c
    }
    /// Expertise of every subject (all of them, whatever the shard).
    pub fn expertise(&self) -> Vec<f64> {
        let mut rng = SmallRng::seed_from_u64(self.seed ^ 0x005E_ED0F_5EB1_EC75);
        (0..self.subjects)
            .map(|_| rng.random_range(self.expertise_low..=self.expertise_high))
            .collect()
    }
    /// The subject whose sessions the single-session figures (7, 8, 10) show: the one with
    /// the median expertise.
    pub fn figure_subject(&self) -> usize {
        let e = self.expertise();
        let mut order: Vec<usize> = (0..e.len()).collect();
        order.sort_by(|&a, &b| e[a].total_cmp(&e[b]).then(a.cmp(&b)));
        order
            .get(order.len().saturating_sub(1) / 2)
            .copied()
            .unwrap_or(0)
    }
    fn session_seed(&self, subject: usize, behavior: Behavior, case: NoiseCase) -> u64 {
        let b = match behavior {
            Behavior::WallFollowing => 0,
            Behavior::Wandering => 1,
        };
        self.seed
            .wrapping_mul(1_000_003)
            .wrapping_add(subject as u64 * 10_007 + b * 101 + u64::from(case.number()))
    }
}

/// One lap of one session: a row of `sessions.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LapRow {
    /// Behaviour name.
    pub behavior: String,
    /// Subject index.
    pub subject: usize,
    /// Subject's expertise.
    pub expertise: f64,
    /// Case 1–4.
    pub case: u8,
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
    /// The learner after this lap against the teacher's examples of the next lap: mean
    /// absolute difference per wheel, Khepera units (held-out prediction of the teacher).
    pub next_lap_action_error: Option<f64>,
}

impl LapRow {
    /// Both maps' prediction.
    pub fn prediction(&self) -> f64 {
        self.prediction_sensor + self.prediction_action
    }
}

/// The MQE after one example of the figure subject: a row of `mqe.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MqeRow {
    /// Behaviour name.
    pub behavior: String,
    /// Subject.
    pub subject: usize,
    /// Case.
    pub case: u8,
    /// Example index from 1.
    pub p: usize,
    /// Lap.
    pub lap: u32,
    /// Sensor-map MQE.
    pub mqe_sensor: f64,
    /// Action-map MQE.
    pub mqe_action: f64,
}

/// A point of a path drawn in the figures: a row of `paths.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathRow {
    /// Behaviour name.
    pub behavior: String,
    /// Case.
    pub case: u8,
    /// `teacher` (the teleoperation lap) or `learned` (the learned behaviour alone after the
    /// last lap, from the first start).
    pub kind: String,
    /// x, mm.
    pub x: f64,
    /// y, mm.
    pub y: f64,
}

/// The raw results of a study or shard.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StudyResults {
    /// Every lap of every session.
    pub laps: Vec<LapRow>,
    /// MQE series of the figure subject.
    pub mqe: Vec<MqeRow>,
    /// Paths of the figure subject.
    pub paths: Vec<PathRow>,
}

impl StudyResults {
    /// Puts the rows in their canonical order (behaviour, subject, case, lap / example), so a
    /// study and the merge of its shards write the same tables. Paths keep their order.
    pub fn sort(&mut self) {
        self.laps.sort_by(|a, b| {
            (&a.behavior, a.subject, a.case, a.lap).cmp(&(&b.behavior, b.subject, b.case, b.lap))
        });
        self.mqe
            .sort_by(|a, b| (&a.behavior, a.case, a.p).cmp(&(&b.behavior, b.case, b.p)));
    }
}

struct Job {
    subject: usize,
    behavior: Behavior,
    case: NoiseCase,
}

/// Runs the study (or its shard); `job_done()` is called after each session.
pub fn run(config: &StudyConfig, job_done: &(dyn Fn() + Sync)) -> Result<StudyResults, StudyError> {
    let expertise = config.expertise();
    let figure = config.figure_subject();
    let jobs: Vec<Job> = (0..config.subjects)
        .filter(|i| config.shard.is_none_or(|(k, n)| i % n == k))
        .flat_map(|subject| {
            config.behaviors.iter().flat_map(move |&behavior| {
                NoiseCase::ALL.into_iter().map(move |case| Job {
                    subject,
                    behavior,
                    case,
                })
            })
        })
        .collect();
    // Longest sessions first — sensor noise and low expertise make many examples — so that no
    // long session is left running alone at the end.
    let mut jobs = jobs;
    jobs.sort_by(|a, b| {
        let cost = |j: &Job| {
            (
                j.behavior == Behavior::WallFollowing,
                j.case.sensor_noise(),
                -expertise[j.subject],
            )
        };
        cost(b)
            .partial_cmp(&cost(a))
            .unwrap_or(std::cmp::Ordering::Equal)
            .then((a.subject, a.case).cmp(&(b.subject, b.case)))
    });
    let parts: Vec<Result<StudyResults, StudyError>> = jobs
        .par_iter()
        .map(|job| {
            let r = run_job(config, job, expertise[job.subject], job.subject == figure);
            job_done();
            r
        })
        .collect();
    let mut out = StudyResults::default();
    for p in parts {
        let p = p?;
        out.laps.extend(p.laps);
        out.mqe.extend(p.mqe);
        out.paths.extend(p.paths);
    }
    out.sort();
    Ok(out)
}

fn run_job(
    config: &StudyConfig,
    job: &Job,
    expertise: f64,
    figure: bool,
) -> Result<StudyResults, StudyError> {
    let mut sc = SessionConfig::new(
        job.behavior,
        job.case,
        config.session_seed(job.subject, job.behavior, job.case),
    );
    sc.laps = config.laps;
    sc.arena = config.arena.clone();
    sc.learner = config.learner.clone();
    let sim = SimParams::default();
    let noise = NoiseParams::default();
    let mut teacher = SyntheticTeacher::with_params(job.behavior, expertise, config.teacher);
    let mut perf: Vec<Option<(f64, f64, u32)>> = vec![None; config.laps as usize + 1];
    let mut last_learner: Option<Learner> = None;
    let mut learners: Vec<Option<Learner>> = vec![None; config.laps as usize + 1];
    let session = run_session_with(&sc, &mut teacher, &mut |_, _| {}, &mut |lap, learner| {
        if lap == 0 {
            return;
        }
        if lap < config.laps {
            learners[lap as usize] = Some(learner.clone());
        }
        if job.behavior == Behavior::WallFollowing {
            let policy = |r: &[f64; 8]| learner.act(r);
            let e = evaluate(
                &policy,
                job.behavior,
                &config.arena,
                &sim,
                job.case,
                &noise,
                &config.eval,
            );
            let scores = e.performances(&config.reference, &config.eval);
            let mean = scores.iter().sum::<f64>() / scores.len().max(1) as f64;
            let sd = (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>()
                / scores.len().max(1) as f64)
                .sqrt();
            perf[lap as usize] = Some((
                mean,
                sd,
                e.runs.iter().filter(|r| r.finished).count() as u32,
            ));
        }
        if figure && lap == config.laps {
            last_learner = Some(learner.clone());
        }
    })?;
    let mut out = StudyResults::default();
    for rec in &session.laps {
        let p = perf.get(rec.lap as usize).copied().flatten();
        let next_lap_action_error = learners
            .get(rec.lap as usize)
            .and_then(Option::as_ref)
            .and_then(|l| next_lap_error(l, &session.ticks, rec.lap + 1));
        out.laps.push(LapRow {
            behavior: job.behavior.name().to_string(),
            subject: job.subject,
            expertise,
            case: job.case.number(),
            lap: rec.lap,
            interventions: rec.interventions,
            examples: rec.examples,
            prediction_sensor: rec.prediction_sensor,
            prediction_action: rec.prediction_action,
            lap_time_s: rec.lap_time_s,
            mean_wall_distance_mm: rec.mean_wall_distance_mm,
            collisions: rec.collisions,
            finished: rec.finished,
            performance: p.map(|x| x.0),
            performance_sd: p.map(|x| x.1),
            solo_finished: p.map(|x| x.2),
            next_lap_action_error,
        });
    }
    if figure {
        let name = job.behavior.name().to_string();
        for pt in session.monitor.points() {
            out.mqe.push(MqeRow {
                behavior: name.clone(),
                subject: job.subject,
                case: job.case.number(),
                p: pt.p,
                lap: pt.lap,
                mqe_sensor: pt.mqe_sensor,
                mqe_action: pt.mqe_action,
            });
        }
        let row = |kind: &str, x: f64, y: f64| PathRow {
            behavior: name.clone(),
            case: job.case.number(),
            kind: kind.to_string(),
            x,
            y,
        };
        out.paths.extend(
            session
                .ticks
                .iter()
                .filter(|t| t.lap == 0)
                .map(|t| row("teacher", t.pose.x, t.pose.y)),
        );
        if let Some(l) = &last_learner {
            let start = config.arena.starts()[0];
            let run = coherence_teach::solo_run(
                &|r| l.act(r),
                job.behavior,
                &config.arena,
                &sim,
                start,
                job.case,
                &noise,
                config.eval.limit_s,
                config.eval.seed,
            );
            out.paths
                .extend(run.path.iter().map(|&(x, y)| row("learned", x, y)));
        }
    }
    Ok(out)
}

/// Mean absolute per-wheel difference between what `learner` would do and what the teacher
/// did, over the examples of lap `lap` (`None` without examples).
fn next_lap_error(
    learner: &Learner,
    ticks: &[coherence_teach::TickRecord],
    lap: u32,
) -> Option<f64> {
    let (sum, n) = ticks
        .iter()
        .filter(|t| t.lap == lap && t.under_control)
        .fold((0.0, 0usize), |(sum, n), t| {
            let a = learner.act(&t.sensors);
            let e = ((a.left - t.action.left).abs() + (a.right - t.action.right).abs()) / 2.0;
            (sum + e, n + 1)
        });
    (n > 0).then(|| sum / n as f64)
}

/// Median over subjects of `value(row)` for each lap, per case: `[(case, [(lap, summary)])]`.
pub fn per_lap<F: Fn(&LapRow) -> Option<f64>>(
    results: &StudyResults,
    behavior: Behavior,
    value: F,
) -> Vec<(u8, Vec<(u32, stats::Summary)>)> {
    let name = behavior.name();
    let max_lap = results
        .laps
        .iter()
        .filter(|r| r.behavior == name)
        .map(|r| r.lap)
        .max()
        .unwrap_or(0);
    (1..=4u8)
        .map(|case| {
            let laps = (0..=max_lap)
                .filter_map(|lap| {
                    let v: Vec<f64> = results
                        .laps
                        .iter()
                        .filter(|r| r.behavior == name && r.case == case && r.lap == lap)
                        .filter_map(&value)
                        .collect();
                    stats::summary(&v).map(|s| (lap, s))
                })
                .collect();
            (case, laps)
        })
        .collect()
}
