//! A learner held still while it drives alone: each sensor node's command worked out once.
//!
//! While a learner drives a solo lap nothing is learned, so the command of a sensor node
//! (with the default association, a mean over its 25 most recent examples and a search of
//! the action map) is the same at every tick that node acts; [`Frozen`] computes it once per
//! node with examples. The node that acts is the nearest node with examples (the BMU when
//! it has some, else the nearest that has: the same node, ties to the lower index either
//! way), so only those nodes are searched ([`coherence_som::Subset`]), with the distances the
//! learner compares, bit for bit: [`Frozen`] acts exactly as [`Learner::act_percept`] does (tested).
//! (Searching only the nodes near the last acting node, by the triangle inequality or by
//! bounds carried from tick to tick, was tried: readings jump too far between ticks, and
//! either cost more instructions than the vectorised search of every node.)

use coherence_som::Subset;

use crate::association::Association;
use crate::learner::{Action, Learner};
use crate::memory::Memory;
use crate::percept::{Percept, Policy};

/// A learner's policy with every sensor node's command computed up front.
#[derive(Debug, Clone)]
pub struct Frozen<'a> {
    learner: &'a Learner,
    /// The sensor nodes that have examples, in index order: only they act.
    taught: Subset,
    /// The command of each of them.
    commands: Vec<Action>,
}

impl Learner {
    /// This learner as a policy that cannot learn and acts faster: [`Learner::act_percept`]'s
    /// commands, each sensor node's computed once here (none under
    /// [`Association::NearestMedoid`], which acts on the examples nearest the percept, not on
    /// a node: it acts as the learner does, no faster).
    pub fn frozen(&self) -> Frozen<'_> {
        let som = self.sensor_map().som();
        let mut has = vec![false; som.nodes()];
        for &s in self.sensor_map().bmus() {
            has[s as usize] = true;
        }
        let taught: Vec<usize> = (0..som.nodes()).filter(|&s| has[s]).collect();
        Frozen {
            learner: self,
            commands: match self.association {
                Association::NearestMedoid { .. } => Vec::new(),
                _ => taught.iter().map(|&s| self.node_action(s)).collect(),
            },
            taught: som.subset(&taught),
        }
    }
}

impl Policy for Frozen<'_> {
    fn act(&self, percept: &Percept) -> Action {
        if self.taught.is_empty() || !percept.is_finite() {
            return Action::default();
        }
        // Acting on the nearest examples, not on a node: nothing to work out per node.
        if let Association::NearestMedoid { .. } = self.learner.association {
            return self.learner.act_percept(percept);
        }
        let x = self.learner.input(percept);
        self.commands[self.taught.bmu(self.learner.at(&x)).0]
    }
    fn memory(&self) -> Memory {
        Policy::memory(self.learner)
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::SmallRng;
    use rand::{RngExt, SeedableRng};

    use crate::{Action, Association, Learner, LearnerConfig, Memory, Percept, Policy};

    /// Random percepts and a slow walk of readings, under every association, with and
    /// without odometry, at several stages of learning.
    #[test]
    fn a_frozen_learner_acts_as_the_learner_does() {
        let associations = [
            Association::default(),
            Association::Vote,
            Association::RecentVote { half_life: 10.0 },
            Association::RecentMedoid { window: 25 },
            Association::NearestMedoid { k: 25 },
        ];
        for (association, memory) in associations
            .into_iter()
            .flat_map(|a| [(a, Memory::Off), (a, Memory::Odometry)])
        {
            let mut rng = SmallRng::seed_from_u64(7);
            let mut next = || rng.random::<f64>();
            let config = LearnerConfig {
                association,
                memory,
                ..LearnerConfig::default()
            };
            let odometry = memory == Memory::Odometry;
            let percept = |next: &mut dyn FnMut() -> f64, readings: [f64; 8]| Percept {
                readings,
                odometry: std::array::from_fn(|_| if odometry { 2.0 * next() - 1.0 } else { 0.0 }),
            };
            let mut learner = Learner::new(&config).expect("default config is valid");
            let zero = Percept::from([0.0; 8]);
            assert_eq!(Policy::act(&learner.frozen(), &zero), Action::default());
            for k in 0..300 {
                let sensors: [f64; 8] = std::array::from_fn(|_| 1023.0 * next().powi(3));
                let action = Action {
                    left: 20.0 * (sensors[4] / 1023.0) - (k % 7) as f64,
                    right: 10.0 - 20.0 * (sensors[1] / 1023.0),
                };
                let p = percept(&mut next, sensors);
                learner.learn_percept(&p, action).expect("finite example");
                if k % 50 != 0 && k != 1 {
                    continue;
                }
                let frozen = learner.frozen();
                let mut walk = [500.0; 8];
                for _ in 0..300 {
                    let readings = std::array::from_fn(|_| 1023.0 * next());
                    let x = percept(&mut next, readings);
                    let acts = learner.act_percept(&x);
                    assert_eq!(Policy::act(&frozen, &x), acts, "{association:?} {memory:?}");
                    for w in &mut walk {
                        *w = (*w + 60.0 * (next() - 0.5)).clamp(0.0, 1023.0);
                    }
                    let w = percept(&mut next, walk);
                    assert_eq!(Policy::act(&frozen, &w), learner.act_percept(&w));
                }
                let nan = Percept::from([f64::NAN; 8]);
                assert_eq!(Policy::act(&frozen, &nan), Action::default());
                let lost = Percept {
                    odometry: [f64::NAN, 0.0, 0.0],
                    ..Percept::from([500.0; 8])
                };
                assert_eq!(Policy::act(&frozen, &lost), Action::default());
                assert_eq!(learner.act_percept(&lost), Action::default());
                assert_eq!(frozen.memory(), learner.memory());
            }
        }
    }
}
