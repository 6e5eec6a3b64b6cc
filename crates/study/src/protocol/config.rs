//! The study's configuration, the subjects' expertise and every session's seed.

use coherence_eval::{EvalSettings, Reference};
use coherence_learn::{LearnerConfig, NoiseCase};
use coherence_sim::Arena;
use coherence_teach::{Behavior, PracticeLaw, TeacherKind, TeacherParams};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

use crate::error::StudyError;

/// Most subjects a study may have: 10 000 subjects × 2 behaviours × 4 cases is already a day
/// on 2 cores.
pub const MAX_SUBJECTS: usize = 10_000;

/// Fewest interactive laps a study may run: the stopping rule decides at a lap `j > 1` by
/// comparing it with lap `j + 1`.
pub const MIN_LAPS: u32 = 2;

/// Most interactive laps a study may run (ten times the paper's).
pub const MAX_LAPS: u32 = 100;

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
    /// The positive control of eq. 3 (wall following): every subject also teaches a case-1
    /// session that switches to case 2 at this lap, and a case-2 session that switches to
    /// case 1 (`None`: no control). Each is its plain session's twin up to the switch.
    pub control_switch_lap: Option<u32>,
    /// Interactive periods of this many examples instead of laps (`None`: laps, as the
    /// paper); see [`StudyConfig::learning_curve`].
    pub period_examples: Option<u32>,
    /// Teachers who change: with a law, every odd-numbered subject gets better lap after lap
    /// by the power law of practice ([`coherence_teach::practice`]); the others stay as they
    /// were, so the population mixes both (`None`: every teacher is stationary, the paper's
    /// synthetic population).
    pub practice: Option<PracticeLaw>,
    /// Which kind of teacher every subject is (default band; by-sight drives a line seen
    /// on the map, as people at the teaching page do).
    pub teacher_kind: TeacherKind,
    /// Also keep the held-out test's baseline ([`crate::protocol::HeldoutRow`],
    /// `heldout.csv`): predicting the mean action taught so far; and for wall following each
    /// subject's teacher driving alone, scored by eq. 4 ([`crate::protocol::TeacherRow`],
    /// `teacher.csv`) (default false).
    pub heldout: bool,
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
            // Half-way through the paper's ten laps: four laps before it to settle, five after
            // it to see whether and when each measure moves.
            control_switch_lap: Some(5),
            period_examples: None,
            practice: None,
            teacher_kind: TeacherKind::Band,
            heldout: false,
        }
    }

    /// Whether `subject` practises.
    pub fn practises(&self, subject: usize) -> bool {
        self.practice.is_some() && subject % 2 == 1
    }

    /// `study --profile learning-curve`: a setting where learning takes many periods, so that
    /// eq. 3 has a learning curve to follow. Wall following, all four cases, 30 subjects, and
    /// the learner evaluated with eq. 4 after every 20 examples instead of every lap, for 12
    /// periods (240 examples).
    ///
    /// Why (decided from the default study's case-1 laps, before any eq. 3 result of this
    /// setting was seen): in the paper's protocol lap 1 already holds a median 192 examples,
    /// and the learner after it scores 2.32 against 2.16 after lap 10 (7 %): the learning is
    /// over within lap 1, so there is nothing for eq. 3 to rank over laps. The sensor map has
    /// 100 nodes; after 20 examples most have none of their own, so the first periods'
    /// learner cannot yet follow the wall, and 12 periods reach past where lap 1 ends, onto the
    /// plateau. Periods of equal examples also remove what eq. 3 counts by construction — it
    /// sums one increment of eq. 2 per example — so a period's eq. 3 and its eq. 3 per
    /// example rank alike. A harder arena was the other option; it would change the reference
    /// of eq. 4 and the teachers' task at once, and one setting changing one thing is the
    /// fairer test. No positive control here: it is the default study's.
    pub fn learning_curve(reference: Reference, seed: u64) -> Self {
        let mut c = Self::full(reference, seed);
        c.behaviors = vec![Behavior::WallFollowing];
        c.laps = 12;
        c.period_examples = Some(20);
        c.control_switch_lap = None;
        c
    }
    /// A small study that finishes in seconds: 3 subjects, 4 laps, 2 evaluation starts.
    pub fn quick(reference: Reference, seed: u64) -> Self {
        let mut c = Self::full(reference, seed);
        c.subjects = 3;
        c.laps = 4;
        c.eval.starts = 2;
        c.control_switch_lap = None;
        c
    }
    /// Sessions this run (or shard) teaches: its subjects × behaviours × the four cases.
    pub fn sessions(&self) -> usize {
        let subjects = (0..self.subjects)
            .filter(|i| self.shard.is_none_or(|(k, n)| i % n == k))
            .count();
        subjects * (self.behaviors.len() * NoiseCase::ALL.len() + self.control_arms().len())
    }

    /// The positive control's sessions per subject: (starting case, case after the switch,
    /// switch lap); none without a control or without wall following.
    pub fn control_arms(&self) -> Vec<(NoiseCase, NoiseCase, u32)> {
        match self.control_switch_lap {
            Some(lap) if self.behaviors.contains(&Behavior::WallFollowing) => vec![
                (NoiseCase::Case1, NoiseCase::Case2, lap),
                (NoiseCase::Case2, NoiseCase::Case1, lap),
            ],
            _ => Vec::new(),
        }
    }

    /// Checks every setting, naming the first one out of range. [`crate::run`] calls it;
    /// callers that turn flags into a configuration call it before any work starts.
    pub fn validate(&self) -> Result<(), StudyError> {
        if self.behaviors.is_empty() {
            return Err(StudyError::config(
                "behaviors",
                "none",
                "at least one behaviour",
            ));
        }
        if (1..self.behaviors.len()).any(|i| self.behaviors[..i].contains(&self.behaviors[i])) {
            return Err(StudyError::config(
                "behaviors",
                format!("{:?}", self.behaviors),
                "each behaviour once",
            ));
        }
        if !(1..=MAX_SUBJECTS).contains(&self.subjects) {
            return Err(StudyError::config(
                "subjects",
                self.subjects,
                &format!("1 to {MAX_SUBJECTS} subjects"),
            ));
        }
        if !(MIN_LAPS..=MAX_LAPS).contains(&self.laps) {
            return Err(StudyError::config(
                "laps",
                self.laps,
                &format!("{MIN_LAPS} to {MAX_LAPS} interactive laps (the stopping rule compares a lap with the next)"),
            ));
        }
        let unit = |v: f64| (0.0..=1.0).contains(&v);
        if !(unit(self.expertise_low)
            && unit(self.expertise_high)
            && self.expertise_low <= self.expertise_high)
        {
            return Err(StudyError::config(
                "expertise",
                format!("{}..{}", self.expertise_low, self.expertise_high),
                "a range low..high within [0, 1]",
            ));
        }
        if let Some(lap) = self.control_switch_lap {
            if !(2..=self.laps).contains(&lap) {
                return Err(StudyError::config(
                    "control_switch_lap",
                    lap,
                    &format!(
                        "a lap from 2 to {} (at least one lap before the switch)",
                        self.laps
                    ),
                ));
            }
        }
        if let Some((k, n)) = self.shard {
            if k >= n {
                return Err(StudyError::config(
                    "shard",
                    format!("{k}/{n}"),
                    "K/N with 0 ≤ K < N",
                ));
            }
        }
        self.eval.validate()?;
        coherence_learn::Learner::new(&self.learner).map_err(coherence_teach::TeachError::from)?;
        Ok(())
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
    pub(crate) fn session_seed(&self, subject: usize, behavior: Behavior, case: NoiseCase) -> u64 {
        let b = match behavior {
            Behavior::WallFollowing => 0,
            Behavior::Wandering => 1,
        };
        self.seed
            .wrapping_mul(1_000_003)
            .wrapping_add(subject as u64 * 10_007 + b * 101 + u64::from(case.number()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(c: &StudyConfig) -> &'static str {
        match c.validate() {
            Err(StudyError::Config { field, .. }) => field,
            Err(StudyError::Eval(coherence_eval::EvalError::Config { field, .. })) => field,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn validate_names_the_setting_out_of_range() {
        let reference = Reference::builtin().unwrap();
        let ok = StudyConfig::quick(reference, 1);
        assert!(ok.validate().is_ok());
        let with = |f: &dyn Fn(&mut StudyConfig)| {
            let mut c = ok.clone();
            f(&mut c);
            field_of(&c)
        };
        assert_eq!(with(&|c| c.subjects = 0), "subjects");
        assert_eq!(with(&|c| c.subjects = MAX_SUBJECTS + 1), "subjects");
        assert_eq!(with(&|c| c.laps = 1), "laps");
        assert_eq!(with(&|c| c.behaviors.clear()), "behaviors");
        assert_eq!(
            with(&|c| c.behaviors = vec![Behavior::Wandering, Behavior::Wandering]),
            "behaviors"
        );
        assert_eq!(with(&|c| c.shard = Some((2, 2))), "shard");
        assert_eq!(
            with(&|c| c.control_switch_lap = Some(c.laps + 1)),
            "control_switch_lap"
        );
        assert_eq!(
            with(&|c| c.control_switch_lap = Some(1)),
            "control_switch_lap"
        );
        assert_eq!(with(&|c| c.expertise_low = f64::NAN), "expertise");
        assert_eq!(with(&|c| c.expertise_high = 0.1), "expertise");
        assert_eq!(with(&|c| c.eval.limit_s = -1.0), "eval.limit_s");
        assert_eq!(
            with(&|c| c.eval.cap_factor = f64::INFINITY),
            "eval.cap_factor"
        );
        assert_eq!(with(&|c| c.eval.starts = 0), "eval.starts");
        let mut c = ok;
        c.learner.action_map.height = 0;
        assert!(matches!(c.validate(), Err(StudyError::Teach(_))));
    }
}
