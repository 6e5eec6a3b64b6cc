//! Performance (eq. 4): `performance = α1·d + α2·t`, smaller is better.
//!
//! `d` is the mean distance from the robot's body to the nearest wall over a lap and `t` the
//! lap time; `α1 = 1/d_ref`, `α2 = 1/t_ref` come from the reference controller, which
//! therefore scores 2. One lap is too noisy to compare laps, so a behaviour is run alone for
//! one lap from each of several fixed start poses and the scores are averaged; a lap not
//! finished within [`EvalSettings::limit_s`] counts as that limit plus
//! [`EvalSettings::penalty_s`].

use coherence_learn::{Action, NoiseCase, NoiseParams};
use coherence_sim::{Arena, SimParams};
use coherence_teach::{solo_run, Behavior, SoloRun};
use serde::{Deserialize, Serialize};

use crate::reference::Reference;

/// How evaluation laps are run and scored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalSettings {
    /// Start poses used (the arena's first `starts`; default 5).
    pub starts: usize,
    /// Time limit of an evaluation lap, s (default 120).
    pub limit_s: f64,
    /// Penalty added to the limit for an unfinished lap, s (default 60).
    pub penalty_s: f64,
    /// Seed of the evaluation runs' sensor noise.
    pub seed: u64,
}

impl Default for EvalSettings {
    fn default() -> Self {
        Self {
            starts: 5,
            limit_s: 120.0,
            penalty_s: 60.0,
            seed: 0,
        }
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
    /// Lap time of a run as scored: its time, or the limit plus the penalty if unfinished.
    pub fn scored_time(run: &SoloRun, limit_s: f64, penalty_s: f64) -> f64 {
        if run.finished {
            run.time_s
        } else {
            limit_s + penalty_s
        }
    }
    /// Mean scored lap time, s.
    pub fn mean_time_s(&self, limit_s: f64, penalty_s: f64) -> f64 {
        self.runs
            .iter()
            .map(|r| Self::scored_time(r, limit_s, penalty_s))
            .sum::<f64>()
            / self.runs.len().max(1) as f64
    }
    /// eq. 4 of each run under `reference`'s weights.
    pub fn performances(&self, reference: &Reference, settings: &EvalSettings) -> Vec<f64> {
        self.runs
            .iter()
            .map(|r| {
                reference.alpha1 * r.mean_wall_distance_mm
                    + reference.alpha2 * Self::scored_time(r, settings.limit_s, settings.penalty_s)
            })
            .collect()
    }
}

/// Runs `policy` alone from the arena's first `settings.starts` start poses.
pub fn evaluate(
    policy: &dyn Fn(&[f64; 8]) -> Action,
    behavior: Behavior,
    arena: &Arena,
    sim: &SimParams,
    case: NoiseCase,
    noise: &NoiseParams,
    settings: &EvalSettings,
) -> Evaluation {
    let runs = arena
        .starts()
        .iter()
        .take(settings.starts.max(1))
        .enumerate()
        .map(|(i, &start)| {
            solo_run(
                policy,
                behavior,
                arena,
                sim,
                start,
                case,
                noise,
                settings.limit_s,
                settings.seed.wrapping_add(i as u64),
            )
        })
        .collect();
    Evaluation { runs }
}
