//! How a sensor node picks the action node it acts with ([`Association`]), and the medoid
//! of a node's recent commands (or of the examples nearest the percept, [`crate::nearest`]).
//!
//! Why a medoid (issue 19, item 2): where a teacher's commands in one sensor node contradict
//! each other (a by-sight teacher, blind, turning a corner one time and driving straight the
//! next), their mean is a command nobody gave, and the robot executes it. The plurality vote
//! picks a command that was given, but over a coarse grid of action nodes and, without
//! recency, lets early habits outvote later corrections. The medoid of the recent commands —
//! the given command with the least summed distance (per wheel, absolute) to the others — is
//! a given command, follows the majority of a split window, equals the median for commands
//! on one line, and keeps the recent mean's window, so a correction still overturns a habit.

use serde::{Deserialize, Serialize};

use crate::learner::Action;

/// How a sensor node picks its action node.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Association {
    /// The action node nearest the mean action of the sensor node's `window` most recent
    /// examples.
    RecentMean {
        /// Examples averaged (default 25: 2.5 s of teaching in one situation).
        window: usize,
    },
    /// The action node most often co-occurring with the sensor node (plurality vote over
    /// all examples).
    Vote,
    /// The plurality vote with each example weighted by `2^(−age / half_life)`, its age
    /// counted in examples given since.
    RecentVote {
        /// Half-life of an example's vote, in examples.
        half_life: f64,
    },
    /// The action node nearest the medoid of the sensor node's `window` most recent
    /// examples' actions (see [`crate::association`]): a command that was given, the one
    /// nearest the others.
    RecentMedoid {
        /// Examples considered (25, as for the recent mean).
        window: usize,
    },
    /// The action node nearest the medoid of the actions of the `k` examples nearest the
    /// percept in the sensor map's input space ([`crate::nearest`]): the recent medoid's
    /// rule on the examples taught where the robot is, not the node's most recent.
    NearestMedoid {
        /// Examples considered (5 on the command line: the 25 of the recent medoid reached
        /// past the few examples taught where examples are sparse, `nearest.md`).
        k: usize,
    },
}

impl Default for Association {
    fn default() -> Self {
        Association::RecentMean { window: 25 }
    }
}

impl Association {
    /// Every name the command line takes, the default first.
    pub const NAMES: [&'static str; 5] = [
        "recent-mean",
        "recent-vote",
        "vote",
        "recent-medoid",
        "nearest-medoid",
    ];

    /// The association called `name` on the command line (one of [`Association::NAMES`]),
    /// with the constants its latest measurements were taken with ([`crate::Learner`]'s docs;
    /// for the nearest medoid, [`crate::nearest`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "recent-mean" => Some(Association::default()),
            "recent-vote" => Some(Association::RecentVote { half_life: 200.0 }),
            "vote" => Some(Association::Vote),
            "recent-medoid" => Some(Association::RecentMedoid { window: 25 }),
            "nearest-medoid" => Some(Association::NearestMedoid { k: 5 }),
            _ => None,
        }
    }

    /// Its name on the command line, or `None` for one with other constants (from a
    /// settings file).
    pub fn name(self) -> Option<&'static str> {
        Self::NAMES
            .into_iter()
            .find(|n| Self::from_name(n) == Some(self))
    }

    /// Whether this is the default association (files that record it leave it out then).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// The medoid of `actions`: the one with the least summed absolute per-wheel difference to
/// all of them; of equal ones the first (callers list the most recent first, so it wins).
/// The default (standing still) for none.
pub(crate) fn medoid(actions: Vec<Action>) -> Action {
    let cost = |a: &Action| -> f64 {
        actions
            .iter()
            .map(|b| (a.left - b.left).abs() + (a.right - b.right).abs())
            .sum()
    };
    actions
        .iter()
        .map(|a| (cost(a), *a))
        .fold(None, |best: Option<(f64, Action)>, (c, a)| match best {
            Some((bc, _)) if bc <= c => best,
            _ => Some((c, a)),
        })
        .map_or_else(Action::default, |(_, a)| a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_an_association_and_the_first_is_the_default() {
        for n in Association::NAMES {
            assert!(Association::from_name(n).is_some(), "{n}");
        }
        assert_eq!(
            Association::from_name(Association::NAMES[0]),
            Some(Association::default())
        );
        assert_eq!(Association::from_name("mean"), None);
        for n in Association::NAMES {
            assert_eq!(
                Association::from_name(n).and_then(Association::name),
                Some(n)
            );
        }
        assert!(Association::default().is_default() && !Association::Vote.is_default());
    }
    use proptest::prelude::*;

    fn act(left: f64, right: f64) -> Action {
        Action { left, right }
    }

    #[test]
    fn the_medoid_follows_the_majority_of_contradictory_commands() {
        let turn = act(12.0, 2.0);
        let straight = act(8.0, 8.0);
        let split = vec![turn, straight, turn, straight, turn];
        assert_eq!(medoid(split), turn);
        assert_eq!(
            medoid(vec![straight, turn]),
            straight,
            "a tie: the first (most recent)"
        );
        assert_eq!(medoid(Vec::new()), Action::default());
    }

    proptest! {
        /// The medoid is one of the commands, and none is nearer the others.
        #[test]
        fn the_medoid_is_a_given_command_nearest_the_others(
            xs in prop::collection::vec((-20.0..20.0f64, -20.0..20.0f64), 1..30),
        ) {
            let actions: Vec<Action> = xs.iter().map(|&(l, r)| act(l, r)).collect();
            let m = medoid(actions.clone());
            prop_assert!(actions.contains(&m));
            let cost = |a: &Action| -> f64 {
                actions.iter().map(|b| (a.left - b.left).abs() + (a.right - b.right).abs()).sum()
            };
            for a in &actions {
                prop_assert!(cost(&m) <= cost(a) + 1e-9);
            }
        }
    }
}
