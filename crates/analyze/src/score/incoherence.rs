//! The incoherence score and its evidence, gathered in two passes over the rows so that a data
//! set too large to hold can stream through: [`NodeSums`] in the first, then
//! [`References::residual`] into [`GroupResiduals`] in the second.
//!
//! For every row, the **reference** is what the *other* groups (episodes, or operators)
//! did in the same sensor state: the mean action and mean sensor vector of the other groups'
//! rows whose sensor BMU is the row's, or, if none of them reached that node, of the
//! nearest node (by weight distance) that they reached. The row's **residual** is the
//! distance of its action from the reference action; its **state gap** is the distance of
//! its sensor vector from the reference's mean sensor vector; the state's **spread** in each
//! action dimension is how much the others disagree there (their standard deviation, from
//! per-node sums of squares, so it streams), shrunk toward the data set's by [`PRIOR_ROWS`].
//!
//! **The score.** A row's ratio is its residual measured in each action dimension's spread
//! (floored at [`SPREAD_FLOOR`]), RMS over the dimensions, capped at [`RATIO_CAP`]; a
//! group's incoherence is the RMS of its rows' ratios. About 1: it disagrees with the others
//! as much as they disagree among themselves; above: more. A state the sensors cannot tell
//! apart from others (every reading 0 far from a wall) gets many different turns from
//! everyone, so its turn spread is large and a row there is not held against its episode for
//! its turn, unlike a residual over the data set's global spread — but the operators there
//! still agree on going ahead, and a shaky forward is judged against that agreement.
//! Tuned on the benchmark's seeds 101–105 only (`coherence bench score --first-seed 101
//! --seeds 5`), median Spearman of one spread for the whole action: the plain RMS 0.80;
//! weighting rows by 1/spread² 0.62, by 1/spread⁴ 0.55, by spread² 0.77; cap 2.5 / 5 / 10:
//! 0.82 / 0.80 / 0.78 (5 kept, fixed before those runs); a 15×15 map 0.84 but worse on seed
//! 104; with the shrinkage 0.81, 0.91, 0.74, 0.85, 0.91 (median 0.85, beats all three
//! baselines on 3 of 5). A spread per action dimension: 0.85, 0.91, 0.83, 0.84, 0.92 (3 of
//! 5); with episodes judged against other operators' rows ([`super::scoring`]) 0.85, 0.87,
//! 0.81, 0.83, 0.91, bad-operator episodes above the graded median 98 % instead of 85 %,
//! beating all three on 4 of 5: kept.
//!
//! **Support.** A row whose state gap is more than [`SUPPORT_FACTOR`] times the data set's
//! median gap is *unsupported*: the others never visited a state like it, and the nearest
//! state they did visit is no evidence of what should be done there. A group with fewer than
//! [`MIN_SUPPORT`] of its rows supported is reported as unsupported and left out of the
//! ranking, instead of being called coherent (or incoherent) for lack of evidence; its
//! score against the nearest visited states is still reported.

pub use super::reference::{NodeSums, References, RowResidual};

/// A row is supported when its state gap is at most this many times the median gap. Three
/// times the typical distance to the others' states is well outside the cell they share
/// with it (a row inside a shared cell is about one median away), yet it tolerates the
/// coarse cells of a small map; it was fixed before the test data was generated.
pub const SUPPORT_FACTOR: f64 = 3.0;

/// Spreads below this (in scaled action units, 1 % of a min–max-scaled action's range) count
/// as this: unanimous others would otherwise make any difference infinitely incoherent.
pub const SPREAD_FLOOR: f64 = 0.01;

/// A state's spread is shrunk toward the data set's by this many rows' worth (see
/// [`References::residual`]); fixed before it was measured.
pub const PRIOR_ROWS: f64 = 3.0;

/// A row's residual counts at most this many spreads: a few rows far off (a bump, a
/// mislabelled frame) must not decide an episode's score.
pub const RATIO_CAP: f64 = 5.0;

/// A group needs at least this fraction of supported rows to be ranked: a majority of its
/// rows must have evidence from others.
pub const MIN_SUPPORT: f64 = 0.5;

/// One group's score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroupScore {
    /// Rows.
    pub rows: usize,
    /// The incoherence (see the module docs).
    pub incoherence: f64,
    /// Fraction of its rows in states the others visited.
    pub support: f64,
}

/// Per group, the rows, the sum of residuals, the sum of the score's terms and — for
/// support — every row's state gap.
///
/// The gaps are kept per group as `f32`, each group's reserved at its row count: 4 bytes a
/// row per grouping (episodes, operators), and 4 more for a moment while the median is found,
/// are the analyzer's only per-row memory when streaming. The support decision (a gap
/// against three times the median) does not need more than 7 digits; a finite gap beyond
/// `f32` range is kept as `f32::MAX`, not as infinity (which means "no other group").
#[derive(Debug, Clone)]
pub struct GroupResiduals {
    rows: Vec<usize>,
    sum: Vec<f64>,
    /// Σ of the rows' [`term`]s, and the rows with a reference.
    terms: Vec<(f64, f64)>,
    gaps: Option<Vec<Vec<f32>>>,
}

/// A row's term: its residual in units of the others' spread there (floored at
/// [`SPREAD_FLOOR`]), capped at [`RATIO_CAP`], squared.
pub fn term(row: &RowResidual) -> f64 {
    let z = row.ratio.min(RATIO_CAP);
    z * z
}

impl GroupResiduals {
    /// Residuals of groups with `rows[g]` rows each; `support` keeps each row's gap to
    /// decide support.
    pub fn new(rows: &[usize], support: bool) -> Self {
        Self {
            rows: vec![0; rows.len()],
            sum: vec![0.0; rows.len()],
            terms: vec![(0.0, 0.0); rows.len()],
            gaps: support.then(|| rows.iter().map(|&n| Vec::with_capacity(n)).collect()),
        }
    }

    /// Adds a row of `group`.
    pub fn add(&mut self, group: u32, row: RowResidual) {
        let g = group as usize;
        self.rows[g] += 1;
        self.sum[g] += row.residual;
        if !row.ratio.is_nan() {
            self.terms[g].0 += term(&row);
            self.terms[g].1 += 1.0;
        }
        if let Some(gaps) = self.gaps.as_mut() {
            let gap = row.gap;
            let narrow = gap as f32;
            gaps[g].push(if gap.is_finite() && narrow.is_infinite() {
                f32::MAX
            } else {
                narrow
            });
        }
    }

    /// Sum of all rows' residuals, and their number.
    pub fn total(&self) -> (f64, usize) {
        (self.sum.iter().sum(), self.rows.iter().sum())
    }

    /// Per group: rows, incoherence (the RMS of its rows' capped ratios, 0 without any
    /// other group) and the fraction of supported rows (1 when support was not kept).
    pub fn finish(self) -> Vec<GroupScore> {
        let supported: Vec<usize> = match &self.gaps {
            None => self.rows.clone(),
            Some(gaps) => {
                let mut finite: Vec<f32> = gaps
                    .iter()
                    .flatten()
                    .copied()
                    .filter(|g| g.is_finite())
                    .collect();
                let median = if finite.is_empty() {
                    0.0
                } else {
                    let mid = finite.len() / 2;
                    f64::from(*finite.select_nth_unstable_by(mid, f32::total_cmp).1)
                };
                drop(finite);
                let limit = SUPPORT_FACTOR * median;
                gaps.iter()
                    .map(|g| g.iter().filter(|&&gap| f64::from(gap) <= limit).count())
                    .collect()
            }
        };
        (0..self.rows.len())
            .map(|g| {
                let n = self.rows[g].max(1) as f64;
                let (sum, referenced) = self.terms[g];
                GroupScore {
                    rows: self.rows[g],
                    incoherence: if referenced > 0.0 {
                        (sum / referenced).sqrt()
                    } else {
                        0.0
                    },
                    support: supported[g] as f64 / n,
                }
            })
            .collect()
    }
}

/// The data set's spread of actions: mean distance from the mean action (1 if none), from
/// the sum of those distances over `rows` rows.
pub fn spread_of(sum: f64, rows: usize) -> f64 {
    let spread = sum / rows.max(1) as f64;
    if spread > 0.0 {
        spread
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(residual: f64, spread: f64, gap: f64) -> RowResidual {
        RowResidual {
            residual,
            ratio: residual / spread,
            gap,
        }
    }

    fn summary(r: GroupResiduals) -> Vec<(usize, f64, f64)> {
        r.finish()
            .into_iter()
            .map(|g| (g.rows, g.incoherence, g.support))
            .collect()
    }

    #[test]
    fn support_counts_gaps_against_three_medians_and_keeps_huge_finite_gaps() {
        let mut r = GroupResiduals::new(&[4, 1], true);
        for (g, gap) in [(0, 1.0), (0, 1.0), (0, 2.0), (0, 4.0), (1, 3.5)] {
            r.add(g, row(2.0, 2.0, gap));
        }
        // Median 2: gaps up to 6 are supported; every residual is one spread.
        assert_eq!(summary(r), vec![(4, 1.0, 1.0), (1, 1.0, 1.0)]);
        let mut r = GroupResiduals::new(&[1, 2], true);
        for (g, gap) in [(0, 1.0), (1, 1e300), (1, 1e300)] {
            r.add(g, row(0.0, 1.0, gap));
        }
        // Beyond f32 but finite: still in the median (kept as f32::MAX), so all supported;
        // as infinity they would have left the median at 1 and been unsupported.
        assert_eq!(summary(r), vec![(1, 0.0, 1.0), (2, 0.0, 1.0)]);
        // No other group: an infinite gap, unsupported, no part of the median, no score.
        let mut alone = GroupResiduals::new(&[1], true);
        alone.add(0, row(0.0, f64::NAN, f64::INFINITY));
        assert_eq!(summary(alone), vec![(1, 0.0, 0.0)]);
    }

    #[test]
    fn the_score_is_the_rms_of_capped_ratios_to_the_states_own_spread() {
        let mut r = GroupResiduals::new(&[3], false);
        // 1 spread, 2 spreads, and a wild row counted as RATIO_CAP spreads.
        r.add(0, row(0.3, 0.3, 0.0));
        r.add(0, row(0.2, 0.1, 0.0));
        r.add(0, row(100.0, 0.1, 0.0));
        let expected = ((1.0 + 4.0 + RATIO_CAP * RATIO_CAP) / 3.0_f64).sqrt();
        let got = r.finish()[0].incoherence;
        assert!((got - expected).abs() < 1e-12, "{got} vs {expected}");
    }
}
