//! Evaluation laps: a controller run alone and scored by eq. 4.
//!
//! `d` is the mean distance from the robot's body to the nearest wall over a lap and `t` the
//! lap time; `α1 = 1/d_ref`, `α2 = 1/t_ref` come from the reference controller, which
//! therefore scores 2. One lap is too noisy to compare laps, so a behaviour is run alone for
//! one lap from each of several fixed start poses and the scores are averaged (their spread
//! is reported too).
//!
//! A lap not finished within [`EvalSettings::limit_s`] is scored by its progress: its time is
//! extrapolated from the fraction of the lap completed (`limit / fraction`), capped at
//! [`EvalSettings::cap_factor`] times the limit. A flat penalty would make eq. 4 measure
//! only whether a lap finished; the extrapolation keeps the robot that got 90 % round apart
//! from the one that went nowhere, and the cap keeps one start that went nowhere from
//! swamping the mean over starts.
//!
//! A run scored at the cap is *censored* in the statistical sense: its true score is only
//! known to be at least the cap's, so it measures "failed", not how well it drove. A lap whose
//! runs are mostly censored ([`Evaluation::censored`]) has a mean that is mostly the cap
//! itself, and comparing such laps with one another ranks noise (in the default study's
//! case 2 the spread of its laps within a session equals one lap's standard error).

use coherence_learn::{Noise, Policy};
use coherence_sim::{Arena, Pose, SimConfig};
use coherence_teach::{Behavior, Driver, Solo, SoloRun, SyntheticTeacher};
use serde::{Deserialize, Serialize};

use crate::error::EvalError;
use crate::reference::Reference;

/// How evaluation laps are run and scored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalSettings {
    /// Start poses used (the arena's first `starts`; default 5).
    pub starts: usize,
    /// Time limit of an evaluation lap, s (default 120).
    pub limit_s: f64,
    /// An unfinished lap's extrapolated time is capped at this many times the limit (default
    /// 2: a robot that does not make half a lap in the limit is not following the wall at
    /// all, and how badly it fails says nothing more about its driving).
    pub cap_factor: f64,
    /// Seed of the evaluation runs' sensor noise (and, for a teacher driving them alone, of its
    /// decisions and action noise).
    pub seed: u64,
}

impl Default for EvalSettings {
    fn default() -> Self {
        Self {
            starts: 5,
            limit_s: 120.0,
            cap_factor: 2.0,
            seed: 0,
        }
    }
}

impl EvalSettings {
    /// Checks the settings (an arena with fewer start poses than `starts` uses them all).
    pub fn validate(&self) -> Result<(), EvalError> {
        if self.starts == 0 {
            return Err(EvalError::config(
                "eval.starts",
                self.starts,
                "at least 1 start pose",
            ));
        }
        if !(self.limit_s.is_finite() && self.limit_s > 0.0) {
            return Err(EvalError::config(
                "eval.limit_s",
                self.limit_s,
                "a positive number of seconds",
            ));
        }
        if !(self.cap_factor.is_finite() && self.cap_factor >= 1.0) {
            return Err(EvalError::config(
                "eval.cap_factor",
                self.cap_factor,
                "a finite number ≥ 1 (times the limit)",
            ));
        }
        Ok(())
    }

    /// An evaluation lap's setup: `behavior` in `arena` through `noise`, within the limit.
    pub fn solo<'a>(
        &self,
        behavior: Behavior,
        arena: &'a Arena,
        sim: &'a SimConfig,
        noise: &'a Noise,
    ) -> Solo<'a> {
        Solo {
            behavior,
            arena,
            sim,
            noise,
            limit_s: self.limit_s,
        }
    }

    /// Lap time of a run as scored: its time, or if unfinished its time extrapolated from
    /// its progress, capped at `cap_factor · limit_s`.
    pub fn scored_time(&self, run: &SoloRun) -> f64 {
        let cap = self.cap_factor * self.limit_s;
        if run.finished {
            run.time_s
        } else if run.progress * cap > run.time_s {
            run.time_s / run.progress
        } else {
            cap
        }
    }

    /// Whether `run`'s scored time is the cap: unfinished with less than `1 / cap_factor`
    /// of the lap done in the limit, so its score is a bound, not a measurement.
    pub fn capped(&self, run: &SoloRun) -> bool {
        !run.finished && run.progress * self.cap_factor * self.limit_s <= run.time_s
    }
}

/// The evaluation laps of one behaviour.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// One run per start pose.
    pub runs: Vec<SoloRun>,
}

impl Evaluation {
    /// Mean body-to-wall distance over the runs, mm.
    pub fn mean_distance_mm(&self) -> f64 {
        self.runs
            .iter()
            .map(|r| r.mean_wall_distance_mm)
            .sum::<f64>()
            / self.runs.len().max(1) as f64
    }
    /// Mean scored lap time, s.
    pub fn mean_time_s(&self, settings: &EvalSettings) -> f64 {
        self.runs
            .iter()
            .map(|r| settings.scored_time(r))
            .sum::<f64>()
            / self.runs.len().max(1) as f64
    }
    /// Share of the runs that finished their lap, in [0, 1].
    pub fn finish_share(&self) -> f64 {
        self.runs.iter().filter(|r| r.finished).count() as f64 / self.runs.len().max(1) as f64
    }
    /// Mean fraction of the lap done over the runs, in [0, 1] (a finished run counts 1).
    pub fn mean_progress(&self) -> f64 {
        self.runs
            .iter()
            .map(|r| {
                if r.finished {
                    1.0
                } else {
                    r.progress.clamp(0.0, 1.0)
                }
            })
            .sum::<f64>()
            / self.runs.len().max(1) as f64
    }
    /// Runs whose score is censored at the cap ([`EvalSettings::capped`]).
    pub fn capped_runs(&self, settings: &EvalSettings) -> usize {
        self.runs.iter().filter(|r| settings.capped(r)).count()
    }
    /// Whether the evaluation is censored: more than half of its runs are scored at the cap,
    /// so the median run and most of the mean are the cap rather than a measurement. Fixed
    /// before any study was judged by it; a lap with a few failed starts still ranks below a
    /// good lap as it should, one that mostly failed only says "failed".
    pub fn censored(&self, settings: &EvalSettings) -> bool {
        2 * self.capped_runs(settings) > self.runs.len()
    }
    /// eq. 4 of each run under `reference`'s weights.
    pub fn performances(&self, reference: &Reference, settings: &EvalSettings) -> Vec<f64> {
        self.runs
            .iter()
            .map(|r| {
                reference
                    .weights
                    .score(r.mean_wall_distance_mm, settings.scored_time(r))
            })
            .collect()
    }
}

/// What drives the evaluation laps.
#[derive(Clone, Copy)]
pub enum Driven<'a> {
    /// A learned behaviour, or a controller of the readings ([`Driver::Learned`]).
    Learned(&'a dyn Policy),
    /// A synthetic teacher at the stick with no learner ([`Driver::Teacher`]), each start
    /// from the teacher as it is now, so that its score sits beside its learner's on equal
    /// terms.
    Teacher(&'a SyntheticTeacher),
}

/// Runs `driven` alone from the arena's first `settings.starts` start poses.
pub fn evaluate(
    driven: Driven<'_>,
    behavior: Behavior,
    arena: &Arena,
    sim: &SimConfig,
    noise: &Noise,
    settings: &EvalSettings,
) -> Evaluation {
    let solo = settings.solo(behavior, arena, sim, noise);
    from_each_start(arena, settings, |start, seed| match driven {
        Driven::Learned(policy) => solo.run(Driver::Learned(policy), start, seed),
        Driven::Teacher(teacher) => solo.run(Driver::Teacher(&mut teacher.clone()), start, seed),
    })
}

/// One run from each of the arena's first `settings.starts` start poses, the `i`-th seeded
/// `settings.seed + i`.
fn from_each_start(
    arena: &Arena,
    settings: &EvalSettings,
    run: impl Fn(Pose, u64) -> SoloRun,
) -> Evaluation {
    let runs = arena
        .starts()
        .iter()
        .take(settings.starts.max(1))
        .enumerate()
        .map(|(i, &start)| run(start, settings.seed.wrapping_add(i as u64)))
        .collect();
    Evaluation { runs }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(finished: bool, progress: f64, time_s: f64) -> SoloRun {
        SoloRun {
            finished,
            progress,
            time_s,
            mean_wall_distance_mm: 20.0,
            collisions: 0,
            travelled_mm: 0.0,
            path: Vec::new(),
            clearances: Vec::new(),
        }
    }

    #[test]
    fn unfinished_laps_are_scored_by_progress_up_to_the_cap() {
        let s = EvalSettings::default();
        assert_eq!(s.scored_time(&run(true, 1.0, 30.0)), 30.0);
        // 80 % of the lap in the 120 s limit: 150 s.
        assert!((s.scored_time(&run(false, 0.8, 120.0)) - 150.0).abs() < 1e-9);
        // 10 % (or going backwards, progress 0): the cap, 240 s.
        assert_eq!(s.scored_time(&run(false, 0.1, 120.0)), 240.0);
        assert_eq!(s.scored_time(&run(false, 0.0, 120.0)), 240.0);
        // Exactly at the cap's progress (half a lap in the limit) is censored; just past it,
        // or finished, is not.
        assert!(s.capped(&run(false, 0.5, 120.0)));
        assert!(!s.capped(&run(false, 0.51, 120.0)));
        assert!(!s.capped(&run(true, 1.0, 30.0)));
    }

    #[test]
    fn an_evaluation_is_censored_when_most_of_its_runs_are_capped() {
        let s = EvalSettings::default();
        let e = |runs: Vec<SoloRun>| Evaluation { runs };
        let good = || run(true, 1.0, 60.0);
        let failed = || run(false, 0.1, 120.0);
        let two_of_five = e(vec![failed(), failed(), good(), good(), good()]);
        assert!(!two_of_five.censored(&s));
        assert_eq!(two_of_five.capped_runs(&s), 2);
        assert!((two_of_five.finish_share() - 0.6).abs() < 1e-12);
        assert!((two_of_five.mean_progress() - 0.64).abs() < 1e-12);
        let three_of_five = e(vec![failed(), failed(), failed(), good(), good()]);
        assert!(three_of_five.censored(&s));
    }
}
