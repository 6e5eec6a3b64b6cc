//! A session's settings, checked once before any work starts.

use coherence_learn::{Learner, LearnerConfig, NoiseCase, NoiseParams};
use coherence_sim::{Arena, Pose, SimConfig, SimParams};

use crate::behavior::Behavior;
use crate::error::TeachError;

/// Everything a session needs.
#[derive(Debug, Clone)]
pub struct SessionConfig {
    /// What is taught.
    pub behavior: Behavior,
    /// Noise case of Table I.
    pub case: NoiseCase,
    /// Noise parameters.
    pub noise: NoiseParams,
    /// Interactive periods after the teleoperation lap (default 10).
    pub laps: u32,
    /// Whether the teleoperation lap's examples are learned too (default false).
    pub feed_teleop: bool,
    /// The arena.
    pub arena: Arena,
    /// Index of the start pose in the arena.
    pub start: usize,
    /// Simulator parameters.
    pub sim: SimParams,
    /// Learner parameters.
    pub learner: LearnerConfig,
    /// Wall following: a lap not finished in this many seconds ends unfinished (default 180,
    /// three times an expert's lap, so that slow teachers' laps are rarely cut short).
    pub lap_time_limit_s: f64,
    /// Seed of every random draw in the session.
    pub seed: u64,
    /// A change of noise case part-way through (default none): the positive control of
    /// eq. 3, where coherence is changed on purpose at a known lap.
    pub case_switch: Option<CaseSwitch>,
    /// Interactive periods of this many examples instead of laps (default none: laps). A
    /// period then ends at its `n`-th example, or unfinished at
    /// [`Self::lap_time_limit_s`] when the teacher gives fewer; laps no longer end periods.
    /// The teleoperation lap stays a lap.
    pub period_examples: Option<u32>,
}

/// From period `lap` on, the session runs in `case` instead of [`SessionConfig::case`], with
/// the same noise parameters and generators (so the periods before it are exactly those of
/// the session without the switch).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CaseSwitch {
    /// First period in the new case (≥ 1: the teleoperation lap is never switched).
    pub lap: u32,
    /// The case from then on.
    pub case: NoiseCase,
}

impl SessionConfig {
    /// The noise case period `lap` runs in.
    pub fn case_at(&self, lap: u32) -> NoiseCase {
        match self.case_switch {
            Some(s) if lap >= s.lap => s.case,
            _ => self.case,
        }
    }
}

/// Most interactive periods a session may have: ten times the paper's protocol is already
/// hours of teaching; more is a typing slip.
pub const MAX_LAPS: u32 = 1000;

impl SessionConfig {
    /// Checks every setting a session runs with (the learner's maps and association, the
    /// noise, the periods, the tick, the start pose), naming the first one out of range.
    /// [`crate::SessionRun::new`] calls it; callers that turn flags or files into a configuration
    /// call it to refuse a bad one before any work starts.
    pub fn validate(&self) -> Result<(), TeachError> {
        let bad = |field, value: String, expected: &str| TeachError::Config {
            field,
            value,
            expected: expected.to_string(),
        };
        if !(1..=MAX_LAPS).contains(&self.laps) {
            return Err(bad(
                "laps",
                self.laps.to_string(),
                &format!("1 to {MAX_LAPS} interactive laps"),
            ));
        }
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.lap_time_limit_s) {
            return Err(bad(
                "lap_time_limit_s",
                self.lap_time_limit_s.to_string(),
                "a positive number of seconds",
            ));
        }
        self.sim_config()?;
        if self.start_pose().is_none() {
            return Err(TeachError::NoStart {
                index: self.start,
                count: self.arena.starts().len(),
            });
        }
        if self.period_examples == Some(0) {
            return Err(bad(
                "period_examples",
                "0".into(),
                "at least 1 example per period",
            ));
        }
        if let Some(s) = self.case_switch {
            if !(1..=self.laps).contains(&s.lap) {
                return Err(bad(
                    "case_switch.lap",
                    s.lap.to_string(),
                    &format!("an interactive period, 1 to {}", self.laps),
                ));
            }
        }
        if self.feed_teleop && !self.learner.relevance.is_off() {
            // The weights are set from the teleoperation lap's readings before the first
            // example; a learner fed that lap has its first example at its first tick.
            return Err(bad(
                "learner.relevance",
                format!("{} with feed_teleop", self.learner.relevance.name()),
                "relevance off when the teleoperation lap is learned (its readings set the weights)",
            ));
        }
        self.noise.validate()?;
        Learner::new(&self.learner)?;
        Ok(())
    }

    /// The simulator parameters, checked into the form the robot takes.
    pub(crate) fn sim_config(&self) -> Result<SimConfig, TeachError> {
        self.sim.validate().map_err(|e| TeachError::Config {
            field: e.field,
            value: e.value,
            expected: e.expected.to_string(),
        })
    }

    pub(crate) fn start_pose(&self) -> Option<Pose> {
        self.arena.starts().get(self.start).copied()
    }

    /// The defaults for `behavior` and `case` on the `paper` arena.
    pub fn new(behavior: Behavior, case: NoiseCase, seed: u64) -> Self {
        Self {
            behavior,
            case,
            noise: NoiseParams::default(),
            laps: 10,
            feed_teleop: false,
            arena: Arena::builtin("paper")
                .unwrap_or_else(|| unreachable!("the built-in arenas pass their own checks")),
            start: 0,
            sim: SimParams::default(),
            learner: LearnerConfig::default(),
            lap_time_limit_s: 180.0,
            seed,
            case_switch: None,
            period_examples: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SessionRun;

    #[test]
    fn validate_names_the_setting_out_of_range() {
        let ok = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 1);
        assert!(ok.validate().is_ok());
        let field_of = |c: &SessionConfig| match c.validate() {
            Err(TeachError::Config { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let mut c = ok.clone();
        c.laps = 0;
        assert_eq!(field_of(&c), "laps");
        c.laps = MAX_LAPS + 1;
        assert_eq!(field_of(&c), "laps");
        let mut c = ok.clone();
        c.lap_time_limit_s = f64::NAN;
        assert_eq!(field_of(&c), "lap_time_limit_s");
        let mut c = ok.clone();
        c.sim.dt_s = 0.0;
        assert_eq!(field_of(&c), "sim.dt_s");
        let mut c = ok.clone();
        c.case_switch = Some(CaseSwitch {
            lap: 11,
            case: NoiseCase::Case2,
        });
        assert_eq!(field_of(&c), "case_switch.lap");
        let mut p = ok.clone();
        p.period_examples = Some(0);
        assert_eq!(field_of(&p), "period_examples");
        c.case_switch = Some(CaseSwitch {
            lap: 5,
            case: NoiseCase::Case2,
        });
        assert!(c.validate().is_ok());
        assert_eq!(
            (c.case_at(4), c.case_at(5), c.case_at(10)),
            (NoiseCase::Case1, NoiseCase::Case2, NoiseCase::Case2)
        );
        let mut c = ok.clone();
        c.feed_teleop = true;
        c.learner.relevance = coherence_learn::Relevance::Smoothness;
        assert_eq!(field_of(&c), "learner.relevance");
        let mut c = ok.clone();
        c.start = 99;
        assert!(matches!(
            c.validate(),
            Err(TeachError::NoStart { index: 99, .. })
        ));
        let mut c = ok.clone();
        c.noise.action_mean = f64::INFINITY;
        assert!(matches!(c.validate(), Err(TeachError::Learn(_))));
        let mut c = ok;
        c.learner.sensor_map.width = 0;
        assert!(matches!(c.validate(), Err(TeachError::Learn(_))));
        assert!(SessionRun::new(&c).is_err(), "SessionRun::new validates");
    }
}
