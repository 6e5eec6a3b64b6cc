//! Running the study's sessions in parallel, each evaluated lap by lap with eq. 4.

use coherence_eval::{evaluate, Driven, Evaluation};
use coherence_learn::{Learner, Noise, NoiseCase, Policy};
use coherence_sim::SimConfig;
use coherence_teach::{
    run_session_with, Behavior, CaseSwitch, SessionConfig, SyntheticTeacher, TeachError,
};
use rayon::prelude::*;

use super::capture;
use super::{HeldoutRow, LapRow, StudyConfig, StudyResults, TeacherRow};
use crate::error::StudyError;

struct Job {
    subject: usize,
    behavior: Behavior,
    case: NoiseCase,
    /// The positive control's switch: its rows go to [`StudyResults::control`].
    switch: Option<CaseSwitch>,
}

/// Runs the study (or its shard); `job_done()` is called after each session.
pub fn run(config: &StudyConfig, job_done: &(dyn Fn() + Sync)) -> Result<StudyResults, StudyError> {
    config.validate()?;
    let expertise = config.expertise();
    let figure = config.figure_subject();
    let jobs: Vec<Job> = (0..config.subjects)
        .filter(|i| config.shard.is_none_or(|(k, n)| i % n == k))
        .flat_map(|subject| {
            config
                .behaviors
                .iter()
                .flat_map(move |&behavior| {
                    NoiseCase::ALL.into_iter().map(move |case| Job {
                        subject,
                        behavior,
                        case,
                        switch: None,
                    })
                })
                .chain(
                    config
                        .control_arms()
                        .into_iter()
                        .map(move |(case, to, lap)| Job {
                            subject,
                            behavior: Behavior::WallFollowing,
                            case,
                            switch: Some(CaseSwitch { lap, case: to }),
                        }),
                )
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
            .then((a.subject, a.case, a.switch.is_some()).cmp(&(
                b.subject,
                b.case,
                b.switch.is_some(),
            )))
    });
    let parts: Vec<Result<StudyResults, StudyError>> = jobs
        .par_iter()
        .map(|job| {
            let figure = job.subject == figure && job.switch.is_none();
            let r = run_job(config, job, expertise[job.subject], figure);
            job_done();
            r
        })
        .collect();
    Ok(StudyResults::combined(
        parts.into_iter().collect::<Result<Vec<_>, _>>()?,
    ))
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
    sc.case_switch = job.switch;
    sc.period_examples = config.period_examples;
    let sim = SimConfig::default();
    let noise = Noise::new(sc.case, sc.noise.clone()).map_err(TeachError::from)?;
    // The noise each lap ran in: evaluation laps drive through what the learner saw.
    let switched = match job.switch {
        Some(s) => Some((
            s.lap,
            Noise::new(s.case, sc.noise.clone()).map_err(TeachError::from)?,
        )),
        None => None,
    };
    let noise_at = |lap: u32| match &switched {
        Some((from, n)) if lap >= *from => n,
        _ => &noise,
    };
    let practising = config.practises(job.subject);
    let mut teacher =
        SyntheticTeacher::of_kind(config.teacher_kind, job.behavior, expertise, config.teacher);
    if let Some(law) = config.practice.filter(|_| practising) {
        teacher = teacher.practising(law);
    }
    // The teacher alone, as it is before the session (a practising teacher's first trial),
    // through the same starts and noise as its learner's evaluations.
    let alone = (config.heldout && job.switch.is_none() && job.behavior == Behavior::WallFollowing)
        .then(|| {
            let e = evaluate(
                Driven::Teacher(&teacher),
                job.behavior,
                &config.arena,
                &sim,
                &noise,
                &config.eval,
            );
            LapEval::of(&e, config)
        });
    let mut perf: Vec<Option<LapEval>> = vec![None; config.laps as usize + 1];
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
            let e = evaluate(
                Driven::Learned(&learner.frozen()),
                job.behavior,
                &config.arena,
                &sim,
                noise_at(lap),
                &config.eval,
            );
            perf[lap as usize] = Some(LapEval::of(&e, config));
        }
        if figure && lap == config.laps {
            last_learner = Some(learner.clone());
        }
    })?;
    let mut out = StudyResults::default();
    if let Some(a) = alone {
        out.teacher.push(TeacherRow {
            behavior: job.behavior,
            subject: job.subject,
            case: job.case,
            performance: a.mean,
            performance_sd: a.sd,
            solo_finish_share: a.finish_share,
        });
    }
    // What the learner saw at every tick (its memory runs over the whole session).
    let percepts = sc
        .learner
        .memory
        .percepts(session.ticks.iter().map(|t| (&t.sensors, t.action)));
    for rec in &session.laps {
        let p = perf.get(rec.lap as usize).copied().flatten();
        let next_lap_action_error = learners
            .get(rec.lap as usize)
            .and_then(Option::as_ref)
            .and_then(|l| next_lap_error(l, &session.ticks, &percepts, rec.lap + 1));
        let baseline = (config.heldout && job.switch.is_none())
            .then(|| mean_action_error(&session.ticks, rec.lap))
            .flatten();
        if let (Some((examples, mean_action_error)), Some(learner_error)) =
            (baseline, next_lap_action_error)
        {
            out.heldout.push(HeldoutRow {
                behavior: job.behavior,
                subject: job.subject,
                case: job.case,
                lap: rec.lap,
                examples,
                learner_error,
                mean_action_error,
            });
        }
        let rows = if job.switch.is_some() {
            &mut out.control
        } else {
            &mut out.laps
        };
        rows.push(LapRow {
            behavior: job.behavior,
            subject: job.subject,
            expertise,
            practising,
            case: job.case,
            lap: rec.lap,
            interventions: rec.interventions,
            examples: rec.examples,
            prediction_sensor: rec.prediction_sensor,
            prediction_action: rec.prediction_action,
            lap_time_s: rec.lap_time_s,
            mean_wall_distance_mm: rec.mean_wall_distance_mm,
            collisions: rec.collisions,
            finished: rec.finished,
            performance: p.map(|x| x.mean),
            performance_sd: p.map(|x| x.sd),
            solo_finished: p.map(|x| x.finished),
            solo_finish_share: p.map(|x| x.finish_share),
            solo_progress: p.map(|x| x.progress),
            solo_capped: p.map(|x| x.capped),
            censored: p.map(|x| x.censored),
            next_lap_action_error,
        });
    }
    if figure {
        capture::figure_rows(
            config,
            job.subject,
            job.behavior,
            &noise,
            &session,
            last_learner.as_ref(),
            &mut out,
        );
    }
    Ok(out)
}

/// What one lap's evaluation gave: eq. 4's mean and spread over the starts, and how much of
/// it is censored.
#[derive(Debug, Clone, Copy)]
struct LapEval {
    mean: f64,
    sd: f64,
    finished: u32,
    finish_share: f64,
    progress: f64,
    capped: u32,
    censored: bool,
}

impl LapEval {
    fn of(e: &Evaluation, config: &StudyConfig) -> Self {
        let scores = e.performances(&config.reference, &config.eval);
        let mean = scores.iter().sum::<f64>() / scores.len().max(1) as f64;
        let sd = (scores.iter().map(|s| (s - mean).powi(2)).sum::<f64>()
            / scores.len().max(1) as f64)
            .sqrt();
        Self {
            mean,
            sd,
            finished: e.runs.iter().filter(|r| r.finished).count() as u32,
            finish_share: e.finish_share(),
            progress: e.mean_progress(),
            capped: e.capped_runs(&config.eval) as u32,
            censored: e.censored(&config.eval),
        }
    }
}

/// The baseline of the held-out test: predicting the mean action of every example of laps
/// 1..=`lap` for each example of lap `lap + 1` (same metric as [`next_lap_error`]), with the
/// number of those examples; `None` when either lap has none.
fn mean_action_error(ticks: &[coherence_teach::TickRecord], lap: u32) -> Option<(u32, f64)> {
    let examples = |laps: std::ops::RangeInclusive<u32>| {
        ticks
            .iter()
            .filter(move |t| t.under_control && laps.contains(&t.lap))
    };
    let (l, r, n) = examples(1..=lap).fold((0.0, 0.0, 0usize), |(l, r, n), t| {
        (l + t.action.left, r + t.action.right, n + 1)
    });
    if n == 0 {
        return None;
    }
    let mean = (l / n as f64, r / n as f64);
    let (sum, m) = examples(lap + 1..=lap + 1).fold((0.0, 0u32), |(sum, m), t| {
        let e = ((mean.0 - t.action.left).abs() + (mean.1 - t.action.right).abs()) / 2.0;
        (sum + e, m + 1)
    });
    (m > 0).then(|| (m, sum / f64::from(m)))
}

/// Mean absolute per-wheel difference between what `learner` would do and what the teacher
/// did, over the examples of lap `lap` (`None` without examples); `percepts` are what the
/// learner saw at each tick.
fn next_lap_error(
    learner: &Learner,
    ticks: &[coherence_teach::TickRecord],
    percepts: &[coherence_learn::Percept],
    lap: u32,
) -> Option<f64> {
    let learner = learner.frozen();
    let (sum, n) = ticks
        .iter()
        .zip(percepts)
        .filter(|(t, _)| t.lap == lap && t.under_control)
        .fold((0.0, 0usize), |(sum, n), (t, percept)| {
            let a = learner.act(percept);
            let e = ((a.left - t.action.left).abs() + (a.right - t.action.right).abs()) / 2.0;
            (sum + e, n + 1)
        });
    (n > 0).then(|| sum / n as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use coherence_learn::Action;
    use coherence_sim::Pose;
    use coherence_teach::TickRecord;

    fn tick(lap: u32, under_control: bool, left: f64, right: f64) -> TickRecord {
        TickRecord {
            tick: 0,
            lap,
            pose: Pose::new(0.0, 0.0, 0.0),
            sensors: [0.0; 8],
            action: Action { left, right },
            under_control,
            correcting: under_control,
            collided: false,
            clearance_mm: 0.0,
        }
    }

    #[test]
    fn the_mean_action_baseline_uses_laps_1_to_k_and_scores_lap_k_plus_1() {
        let ticks = [
            tick(0, true, 100.0, 100.0), // teleoperation: not taught
            tick(1, true, 2.0, 4.0),
            tick(1, false, 50.0, 50.0), // the robot's own action: not an example
            tick(2, true, 6.0, 8.0),
            tick(3, true, 4.0, 10.0),
            tick(3, true, 4.0, 2.0),
        ];
        // Lap 1's mean (2, 4) against lap 2's (6, 8): (4 + 4) / 2.
        assert_eq!(mean_action_error(&ticks, 1), Some((1, 4.0)));
        // Laps 1–2's mean (4, 6) against lap 3: (0 + 4) / 2 and (0 + 4) / 2.
        assert_eq!(mean_action_error(&ticks, 2), Some((2, 2.0)));
        assert_eq!(mean_action_error(&ticks, 3), None, "no lap 4");
    }
}
