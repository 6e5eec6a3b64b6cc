//! Where each of a session's examples was given, for the regions overlay: the regions name
//! their members by the learner's example index, and one tick may teach several examples
//! (a takeover under `--takeover backfill` also teaches the robot's own last ticks before it).

use coherence_teach::TickRecord;

/// Positions (mm) by example index.
#[derive(Debug, Default)]
pub(crate) struct Places {
    at: Vec<[f64; 2]>,
}

fn place(t: &TickRecord) -> [f64; 2] {
    [t.pose.x, t.pose.y]
}

impl Places {
    /// After the last of `ticks`, the learner holds `examples` examples. The examples that
    /// tick added besides its own were taught at the ticks just before it (the robot drove
    /// them until the takeover), oldest first, so each is placed where its tick was.
    pub(crate) fn tick(&mut self, ticks: &[TickRecord], examples: usize) {
        let added = examples.saturating_sub(self.at.len());
        let from = ticks.len().saturating_sub(added);
        self.at.extend(ticks[from..].iter().map(place));
        // Never more examples than ticks; were there, indices would still stay in step.
        if let Some(last) = ticks.last() {
            self.at.resize(self.at.len().max(examples), place(last));
        }
    }

    /// Where example `k` was given, if known.
    pub(crate) fn get(&self, k: usize) -> Option<[f64; 2]> {
        self.at.get(k).copied()
    }

    /// Forgets every example (a new session).
    pub(crate) fn clear(&mut self) {
        self.at.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64) -> TickRecord {
        TickRecord::from_row(&coherence_record::TickRow {
            x_mm: x,
            ..coherence_record::TickRow::default()
        })
    }

    #[test]
    fn examples_a_takeover_adds_are_placed_at_the_ticks_before_it() {
        let mut p = Places::default();
        let ticks: Vec<TickRecord> = (0..4).map(|x| at(f64::from(x))).collect();
        p.tick(&ticks[..1], 1); // held: its own example
        p.tick(&ticks[..2], 1); // the robot drives
        p.tick(&ticks[..3], 1);
        p.tick(&ticks[..4], 4); // a takeover teaches the two ticks before it, then its own
        let got: Vec<_> = (0..5).map(|k| p.get(k)).collect();
        let want: Vec<_> = [0.0, 1.0, 2.0, 3.0]
            .map(|x| Some([x, 0.0]))
            .into_iter()
            .chain([None])
            .collect();
        assert_eq!(got, want);
        // More examples than ticks: every index is still placed, the last at the last tick.
        p.tick(&ticks, 9);
        assert_eq!((p.get(8), p.get(9)), (Some([3.0, 0.0]), None));
        p.clear();
        assert_eq!(p.get(0), None);
    }
}
