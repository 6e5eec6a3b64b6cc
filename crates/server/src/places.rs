//! Where each of a session's examples was given, for the regions overlay: the regions name
//! their members by the learner's example index, and one tick may teach several examples
//! (a takeover under `--takeover backfill` also teaches the robot's own last ticks before it).

use std::collections::VecDeque;

/// Positions (mm) by example index, and the last ticks' positions a takeover may teach.
#[derive(Debug, Default)]
pub(crate) struct Places {
    at: Vec<[f64; 2]>,
    recent: VecDeque<[f64; 2]>,
}

/// Ticks remembered: more than any backfill teaches (`coherence_learn::BACKFILL_TICKS`).
const RECENT: usize = 16;

impl Places {
    /// A tick at `pose` after which the learner holds `examples` examples. The examples it
    /// added besides its own are the ticks just before it (the robot drove them until the
    /// takeover), oldest first, so they are placed where those ticks were.
    pub(crate) fn tick(&mut self, pose: [f64; 2], examples: usize) {
        let added = examples.saturating_sub(self.at.len());
        for i in (0..added).rev() {
            // The i-th tick back; one older than those remembered (a backfill longer than
            // `RECENT`) is placed at the oldest remembered, or here, so indices stay in step.
            let back = self.recent.len().checked_sub(i);
            let place = match back {
                Some(j) if i > 0 => self.recent[j],
                _ if i > 0 => self.recent.front().copied().unwrap_or(pose),
                _ => pose,
            };
            self.at.push(place);
        }
        if self.recent.len() == RECENT {
            self.recent.pop_front();
        }
        self.recent.push_back(pose);
    }

    /// Where example `k` was given, if known.
    pub(crate) fn get(&self, k: usize) -> Option<[f64; 2]> {
        self.at.get(k).copied()
    }

    /// Forgets every example (a new session).
    pub(crate) fn clear(&mut self) {
        self.at.clear();
        self.recent.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn examples_a_takeover_adds_are_placed_at_the_ticks_before_it() {
        let mut p = Places::default();
        p.tick([0.0, 0.0], 1); // held: its own example
        p.tick([1.0, 0.0], 1); // the robot drives
        p.tick([2.0, 0.0], 1);
        p.tick([3.0, 0.0], 4); // a takeover teaches the two ticks before it, then its own
        let at: Vec<_> = (0..5).map(|k| p.get(k)).collect();
        assert_eq!(
            at,
            [
                Some([0.0, 0.0]),
                Some([1.0, 0.0]),
                Some([2.0, 0.0]),
                Some([3.0, 0.0]),
                None
            ]
        );
        // More examples than ticks remembered: every index is still placed, the last here.
        p.tick([9.0, 0.0], 4 + 2 * RECENT);
        assert_eq!(p.get(4 + 2 * RECENT - 1), Some([9.0, 0.0]));
        assert_eq!(p.get(4 + 2 * RECENT), None);
        p.clear();
        assert_eq!(p.get(0), None);
    }
}
