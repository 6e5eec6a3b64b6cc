//! What the learner is taught at a takeover ([`Takeover`]): by default the ticks the teacher
//! holds, as in the paper; with [`Takeover::Backfill`] also the robot's own last percepts
//! before it, each taught the teacher's first corrective command ([`Backlog`] keeps them).
//! Protocol and diagnosis in `takeover.md` next to this file, written before it was measured.
//!
//! Why (issue 19, item 2): a by-sight teacher's robot, driving alone, reaches states no
//! example shows — the tail of its solo laps' distance to the nearest taught example is
//! twice the teacher's own lap's, three times where a failed lap stops progressing — while a
//! band teacher's robot stays as near the examples as the teacher's lap does. The teacher
//! takes over when the robot goes wrong and then teaches along its own line, so the states
//! the robot drove itself into are never taught. A teacher reacts to what the robot did
//! about a reaction time before taking over: those ticks are the robot's own states that
//! made the teacher unhappy, and the first corrective command is the answer to them. It
//! asks for no command the teacher did not give, so it serves a person at the page too.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::percept::Percept;

/// Ticks before a takeover taught its first corrective command: 0.5 s, the slowest reaction
/// in the study's population (a novice's 0.45 s, rounded up to a tick), so whatever a
/// teacher reacted to lies inside it.
pub const BACKFILL_TICKS: usize = 5;

/// What a takeover teaches besides the ticks the teacher holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Takeover {
    /// Nothing: the paper's learner.
    #[default]
    Off,
    /// The robot's own percepts of the last `ticks` ticks it drove before the takeover, each
    /// taught the takeover's first command, oldest first.
    Backfill {
        /// Ticks taught ([`BACKFILL_TICKS`] on the command line).
        ticks: usize,
    },
}

impl Takeover {
    /// Every name the command line takes, the default first.
    pub const NAMES: [&'static str; 2] = ["off", "backfill"];

    /// The option called `name` on the command line (one of [`Takeover::NAMES`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "off" => Some(Takeover::Off),
            "backfill" => Some(Takeover::Backfill {
                ticks: BACKFILL_TICKS,
            }),
            _ => None,
        }
    }

    /// Whether this is the paper's learner (files that record it leave it out then).
    pub fn is_off(&self) -> bool {
        *self == Takeover::Off
    }

    fn ticks(self) -> usize {
        match self {
            Takeover::Off => 0,
            Takeover::Backfill { ticks } => ticks,
        }
    }
}

/// The robot's own last percepts, kept for the next takeover; one per session (or replay),
/// fed every tick that may be taught, in order.
#[derive(Debug, Clone)]
pub struct Backlog {
    keep: usize,
    own: VecDeque<Percept>,
    held: bool,
}

impl Backlog {
    /// An empty backlog for `takeover` (one that keeps nothing for [`Takeover::Off`]).
    pub fn new(takeover: Takeover) -> Self {
        Self {
            keep: takeover.ticks(),
            own: VecDeque::new(),
            held: false,
        }
    }

    /// One tick perceived as `percept`, the teacher holding the stick or not, `taught` if
    /// the session learns this tick's examples (a tick that is not — in a session, the
    /// teleoperation lap's — cannot be taught later either: it empties the backlog). At the
    /// first held tick after ticks the robot drove, those ticks' percepts (oldest first), to
    /// be taught that tick's command before its own example; otherwise none.
    pub fn tick(&mut self, percept: &Percept, held: bool, taught: bool) -> Vec<Percept> {
        if !taught {
            self.own.clear();
            self.held = false;
            return Vec::new();
        }
        let taken = if held && !self.held {
            self.own.drain(..).collect()
        } else {
            Vec::new()
        };
        if !held && self.keep > 0 {
            if self.own.len() == self.keep {
                self.own.pop_front();
            }
            self.own.push_back(*percept);
        }
        self.held = held;
        taken
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(v: f64) -> Percept {
        [v; 8].into()
    }

    #[test]
    fn a_takeover_hands_back_the_last_ticks_driven_oldest_first_once() {
        let mut b = Backlog::new(Takeover::Backfill { ticks: 3 });
        for v in 0..5 {
            assert!(b.tick(&at(f64::from(v)), false, true).is_empty());
        }
        let taken = b.tick(&at(9.0), true, true);
        assert_eq!(taken, vec![at(2.0), at(3.0), at(4.0)]);
        // Held on: nothing more, and the held ticks are not the robot's own.
        assert!(b.tick(&at(9.0), true, true).is_empty());
        assert!(b.tick(&at(7.0), false, true).is_empty());
        assert_eq!(b.tick(&at(9.0), true, true), vec![at(7.0)]);
    }

    #[test]
    fn off_keeps_nothing_and_an_untaught_tick_empties_the_backlog() {
        for name in Takeover::NAMES {
            assert_eq!(
                Takeover::from_name(name).map(|t| t.is_off()),
                Some(name == "off")
            );
        }
        assert_eq!(Takeover::from_name("always"), None);
        let mut off = Backlog::new(Takeover::Off);
        off.tick(&at(1.0), false, true);
        assert!(off.tick(&at(2.0), true, true).is_empty());
        let mut b = Backlog::new(Takeover::from_name("backfill").unwrap_or_default());
        b.tick(&at(1.0), false, true);
        assert!(b.tick(&at(2.0), false, false).is_empty());
        assert!(b.tick(&at(3.0), true, true).is_empty());
        // Held while untaught, then held while taught: no takeover, nothing handed back.
        b.tick(&at(4.0), false, true);
        b.tick(&at(5.0), true, false);
        assert!(b.tick(&at(6.0), true, true).is_empty());
    }
}
