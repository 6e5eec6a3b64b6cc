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
//! The session's MQE is one point per tick held, taken after that tick's examples, so a
//! recording (one point per tick) replays to it exactly.
//!
//! Measured with the nearest medoid of 25 (its value then; now 5, `nearest.md`), the protocol's
//! one variant, 10 ticks, tried on seed 1 only and worse there:
//! `coherence study --behavior wall-following [--teacher by-sight] --subjects 30 --seed S
//! --heldout --memory odometry --association nearest-medoid [--takeover backfill]`, release
//! build, case 1; eq. 4 of the learner after lap 10, median \[IQR\] over 30 subjects, with the
//! paired median change per subject against the same learner without the option and its
//! sign-test p (`coherence compare BASE OTHER`); stick: the teacher's share of lap 10's ticks
//! (median, paired change in points); held-out: next-lap error over laps 1–9 (median).
//!
//! | seed | by-sight: odo + nearest-medoid | + `--takeover backfill` (5 ticks) | 10 ticks |
//! |---|---|---|---|
//! | 1 (tuning) | 4.06 \[2.76, 6.21\], 37 %, 3.74 | 3.25 \[2.72, 5.00\] (−0.60, p = 0.20), 32 % (−6.7, p = 0.016), 3.25 (−0.08, p = 0.59) | 5.86 \[4.05, 10.32\] (+1.89, p = 0.86), 39 % (−0.5, p = 1.0), 3.96 (+0.43, p = 0.099) |
//! | 2 | 2.82 \[2.41, 4.38\], 31 %, 3.55 | 2.89 \[2.58, 4.48\] (−0.02, p = 1.0), 23 % (−8.8, p = 0.005), 2.94 (−0.10, p = 0.86) | — |
//! | 3 | 4.74 \[2.79, 8.26\], 34 %, 3.40 | 3.05 \[2.67, 4.28\] (−0.92, p = 0.043), 33 % (−3.8, p = 0.20), 2.88 (−0.08, p = 0.59) | — |
//!
//! | seed | band: odo + nearest-medoid | + `--takeover backfill` |
//! |---|---|---|
//! | 1 | 2.18 \[1.87, 2.68\], 56 %, 3.57 | 2.22 \[1.97, 2.41\] (+0.04, p = 0.36), 35 % (−17.9, p < 0.001), 3.62 (−0.08, p = 0.36) |
//! | 2 | 2.04 \[1.85, 2.26\], 45 %, 3.69 | 2.13 \[2.00, 2.36\] (+0.13, p = 0.001), 33 % (−16.0, p = 0.005), 3.47 (−0.14, p = 0.20) |
//! | 3 | 2.02 \[1.85, 2.29\], 48 %, 3.63 | 2.15 \[2.02, 2.37\] (+0.10, p = 0.001), 34 % (−16.0, p < 0.001), 3.50 (−0.11, p = 0.59) |
//!
//! **The bar is not met**, so no default changes: by-sight eq. 4 is 3.25, 2.89 and 3.05 on
//! seeds 1–3 (bar ≤ 2.6 on every seed). The rest of it holds: the by-sight teacher's stick
//! share of lap 10 is 23–33 % (≤ 50 %), band teachers' eq. 4 2.13–2.22 (≤ 2.3). Pooled over
//! the 90 by-sight subjects of seeds 1–3 the option is better for 55 and worse for 35 (sign
//! test p = 0.045, median change −0.19), and the share of evaluation laps finished rises from
//! 76 % to 84 % (mean over subjects); it is the best by-sight learner measured on seeds 1 and
//! 3, not on seed 2. For band teachers it costs a little eq. 4 (66 of 90 worse, p < 0.001,
//! median +0.08) and saves the teacher a third of the stick time (56/45/48 % → 35/33/34 %).
//! Ten ticks are worse than none on seed 1 (the reading, not tested: they reach back past
//! what the teacher reacted to, to states the first corrective command does not answer).
//!
//! Why it still fails, measured on seed 1 as in the diagnosis (`takeover.md`; the same
//! throw-away program, its own sensor-noise seeds): 26 of the 150 evaluation laps fail
//! against 42 without the option, and the laps that finish now stay as near the taught
//! examples as the teacher's own lap (p90 of the distance to the nearest example 0.065
//! against 0.066; 0.131 without the option): the state shift is gone from them. The failed
//! laps keep it where they stop progressing (p90 0.259, 18 % of ticks further than 0.1, against
//! 0.187 and 20 %). The reading (not tested): those states lie beyond the five ticks before
//! any takeover — the teacher took over earlier, on its own line, so the robot never drove
//! into them while taught, and no label of a person's own takeovers reaches them.
//!
//! The studies above ran with one MQE point per example; a point per tick held (as now)
//! changes eq. 3's predictions only: the band seed-1 study re-run after the change gives the
//! same eq. 4, stick and held-out columns, value for value.
//!
//! An upper bound, exploratory (seed 1 only; protocol in `takeover.md`, the patch not
//! committed because it needs a command a person does not give): DAgger-style labels, the
//! synthetic teacher's wanted command learned at *every* tick of an interactive lap the robot
//! drives, on the same odo + nearest-medoid learner, give by-sight eq. 4 2.77 \[2.48, 3.46\]
//! (−0.70 against the base, p = 0.099; stick 30 %, −9.1, p = 0.001; held-out 3.47) and band
//! 2.32 \[1.98, 2.57\] (+0.09, p = 0.20; stick 33 %, −25.0, p < 0.001; held-out 3.82). So
//! even labels of every state the robot reaches alone leave seed 1's by-sight median over
//! 2.6, and cost band teachers their ≤ 2.3: the state shift is part of the gap, not all of it.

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
        // Held while untaught, then held while taught: the untaught tick emptied the backlog,
        // so the takeover hands nothing back.
        b.tick(&at(4.0), false, true);
        b.tick(&at(5.0), true, false);
        assert!(b.tick(&at(6.0), true, true).is_empty());
    }
}
