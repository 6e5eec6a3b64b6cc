//! The study's configuration, the subjects' expertise and every session's seed.

use coherence_learn::{LearnerConfig, NoiseCase};
use coherence_sim::Arena;
use coherence_teach::{Behavior, TeacherParams};
use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

use crate::performance::EvalSettings;
use crate::reference::Reference;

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
