//! The incoherence score and its evidence, gathered in two passes over the rows so that a data
//! set too large to hold can stream through: [`NodeSums`] in the first, then
//! [`References::residual`] into [`GroupResiduals`] in the second.
//!
//! For every row, the **reference** is what the *other* groups (episodes, or operators)
//! did in the same sensor state: the mean action and mean sensor vector of the other groups'
//! rows whose sensor BMU is the row's, or, if none of them reached that node, of the
//! nearest node (by weight distance) that they reached. The row's **residual** is the
//! distance of its action from the reference action; its **state gap** is the distance of
//! its sensor vector from the reference's mean sensor vector; the state's **variance** σ²
//! in each action dimension is how much the others disagree there (from per-node sums of
//! squares, so it streams), shrunk toward the data set's by [`PRIOR_ROWS`] rows' worth.
//!
//! **The score, from a model.** In action dimension d, take a row's residual r as
//! N(0, σ²_i + v): σ²_i is its state's own disagreement (the ambiguity everyone has there),
//! v the group's *extra* variance, the same in every state and dimension (a shaky hand in
//! scaled units). Per row, log L = −½ log(σ²_i + v) − r²/2(σ²_i + v), so at v = 0 the score
//! is ∂ log L/∂v = ½ w_i (z_i² − 1) with w_i = 1/σ²_i and z_i² = r²/σ²_i, and the Fisher
//! information ½ w_i². Summed over the group's rows and dimensions, the locally most
//! powerful test of v > 0 is U = Σ w_i (z_i² − 1) against I = Σ w_i², and one scoring step
//! from v = 0 estimates the extra variance itself, v̂ = U / I = Σ σ_i⁻⁴ (r² − σ²_i) / Σ σ_i⁻⁴:
//! each row's excess r² − σ²_i, weighted by the inverse of its variance under no extra
//! noise (2σ_i⁴). This is precision weighting: a row in a state the sensors cannot tell
//! apart (every reading 0, where the careful operators turn toward goals nobody can see) has
//! a large σ² and counts little, instead of carrying z² ≈ 1 whatever the noise and pulling
//! every episode toward the same score; a row where the others agree counts much. v̂, unlike
//! U/√I, does not grow with the episode's length, and it estimates the same v whichever
//! states an episode visits, so episodes with different mixes of ambiguous and clear
//! states compare. Robust: each z² counts at most [`Z2_CAP`] (Huber-style clipping of the
//! score's terms), so a few rows far off do not decide.
//!
//! A group's **incoherence** is 1 + v̂ / σ̄², where σ̄² = Σ w / Σ w² over every row and
//! dimension of the data set is the variance a row of typical weight is judged against: 1 =
//! no extra variance, 2 = as much extra variance as the typical state's disagreement, below
//! 1 = closer to the others than they are to each other (it can fall below 0: the others'
//! disagreement includes their own noise, so a careful operator's excess is negative). It is
//! not clipped: v̂ is a difference of variances, and clipping it (or taking √(1 + v̂/σ̄²) with
//! the negative part clipped, as first tried) ties the most careful episodes at 0 and, in
//! the diagnosis, makes each dimension's column of scores bimodal, which inflates the MAD
//! the outlier test needs. Unitless, so it compares across data sets.
//!
//! Tuned on the benchmark's seeds 101–105 only (`coherence bench score --first-seed 101
//! --seeds 5`): the RMS of per-row ratios this replaced had median ρ 0.847, minimum 0.812,
//! beating all three baselines on 4 of 5. v̂ with plain (mean, variance) references and
//! z² capped at 25: median 0.885, min 0.825, 4 of 5; the cap at 9: 0.888 / 0.857, 5 of 5
//! (kept); at 4: 0.880 / 0.849; at 16: 0.882 / 0.836; uncapped 0.822 / 0.812. One v per
//! action dimension (the mean of each dimension's v̂ over its own σ̄²) instead of one for
//! both: 0.779 / 0.457 with the robust references below, no better than pooled (0.774 /
//! 0.448). Robust references across groups — the reference the median of the other groups'
//! means, each weighted by its rows, and the variance the weighted median of their mean
//! squared distances from it, so one careless operator moves neither: 0.774 / 0.448; only
//! the median reference, with the plain variance about it: 0.880 / 0.833 (cap 25) and 0.892
//! / 0.822 (cap 9). A likely reason, not measured: where each operator has few rows in a
//! node the median of their few squared distances is well under their mean (for one row
//! each, about half), which inflates every z² there and lets the cap flatten the
//! differences. Neither is kept.
//! Reported unclipped (above) instead of √ clipped at 0: 0.888 / 0.852, 4 of 5 (seed 104
//! ties the KSG baseline at 0.852), and the diagnosis's decoupled sensors flagged 97 %
//! instead of 96 %.
//! Also tried: each action's change from the episode's previous row as two more action
//! dimensions (white AR(1) innovations give many more independent draws than the smooth
//! noise itself): 0.888 / 0.682, bad share 85 % — the changes' small variances dominate
//! Σ w², and a robot with decoupled sensors acting like the noise-free operator changes its
//! actions as smoothly as it does; not kept.
//!
//! **Support.** A row whose state gap is more than [`SUPPORT_FACTOR`] times the data set's
//! median gap is *unsupported*: the others never visited a state like it, and the nearest
//! state they did visit is no evidence of what should be done there. A group with fewer than
//! [`MIN_SUPPORT`] of its rows supported is reported as unsupported and left out of the
//! ranking, instead of being called coherent (or incoherent) for lack of evidence; its
//! score against the nearest visited states is still reported.

pub use super::reference::{NodeSums, References, RowResidual, Term};

/// A row is supported when its state gap is at most this many times the median gap. Three
/// times the typical distance to the others' states is well outside the cell they share
/// with it (a row inside a shared cell is about one median away), yet it tolerates the
/// coarse cells of a small map; it was fixed before the test data was generated.
pub const SUPPORT_FACTOR: f64 = 3.0;

/// A state's variance is shrunk toward the data set's by this many rows' worth (see
/// [`References::residual`]); fixed before it was measured.
pub const PRIOR_ROWS: f64 = 3.0;

/// Spreads below this (in scaled action units, 1 % of a min–max-scaled action's range) count
/// as this: unanimous others would otherwise make any difference infinitely incoherent.
pub const SPREAD_FLOOR: f64 = 0.01;

/// A row's squared residual counts at most this many variances (3 spreads, squared): a few
/// rows far off (a bump, a mislabelled frame, a state where the others happen to agree)
/// must not decide an episode's score. Chosen on the benchmark's tuning seeds (module docs).
pub const Z2_CAP: f64 = 9.0;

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

/// Per group, the rows, the sum of residuals, the score's sums per action dimension and —
/// for support — every row's state gap.
///
/// The gaps are kept per group as `f32`, each group's reserved at its row count: 4 bytes a
/// row per grouping (episodes, operators), and 4 more for a moment while the median is found,
/// are the analyzer's only per-row memory when streaming. The support decision (a gap
/// against three times the median) does not need more than 7 digits; a finite gap beyond
/// `f32` range is kept as `f32::MAX`, not as infinity (which means "no other group").
#[derive(Debug, Clone)]
pub struct GroupResiduals {
    da: usize,
    rows: Vec<usize>,
    sum: Vec<f64>,
    /// Per group and action dimension, Σ w·(z² − 1) and Σ w² ([`Sums`]).
    score: Vec<Sums>,
    /// Per action dimension, Σ w and Σ w² over every row of every group.
    total: Vec<(f64, f64)>,
    gaps: Option<Vec<Vec<f32>>>,
}

/// One group's sums of one action dimension: Σ w·(min(z², [`Z2_CAP`]) − 1) and Σ w², w = 1/σ².
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sums {
    /// The score statistic's sum.
    pub u: f64,
    /// Its information's.
    pub i: f64,
}

impl GroupResiduals {
    /// Residuals of groups with `rows[g]` rows each, of `da` action dimensions; `support`
    /// keeps each row's gap to decide support.
    pub fn new(rows: &[usize], da: usize, support: bool) -> Self {
        Self {
            da,
            rows: vec![0; rows.len()],
            sum: vec![0.0; rows.len()],
            score: vec![Sums::default(); rows.len() * da],
            total: vec![(0.0, 0.0); da],
            gaps: support.then(|| rows.iter().map(|&n| Vec::with_capacity(n)).collect()),
        }
    }

    /// Adds a row of `group`.
    pub fn add(&mut self, group: u32, row: &RowResidual<'_>) {
        let g = group as usize;
        self.rows[g] += 1;
        self.sum[g] += row.residual;
        for (d, t) in row.terms.iter().enumerate() {
            let w = 1.0 / t.variance;
            let s = &mut self.score[g * self.da + d];
            s.u += w * (t.z2.min(Z2_CAP) - 1.0);
            s.i += w * w;
            self.total[d].0 += w;
            self.total[d].1 += w * w;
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

    /// Per group: rows, incoherence (see the module docs; 0 without any other group) and the
    /// fraction of supported rows (1 when support was not kept).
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
        let typical = typical_variance(&self.total);
        (0..self.rows.len())
            .map(|g| {
                let n = self.rows[g].max(1) as f64;
                let sums = &self.score[g * self.da..(g + 1) * self.da];
                let excess = relative_excess(sums, typical);
                GroupScore {
                    rows: self.rows[g],
                    incoherence: excess.map_or(0.0, |x| 1.0 + x),
                    support: supported[g] as f64 / n,
                }
            })
            .collect()
    }
}

/// The data set's precision-weighted typical variance, Σ w / Σ w² over every row and action
/// dimension (the variance a row of average weight is judged against); none without rows.
pub fn typical_variance(total: &[(f64, f64)]) -> Option<f64> {
    let (w, w2) = total
        .iter()
        .fold((0.0, 0.0), |(a, b), t| (a + t.0, b + t.1));
    (w2 > 0.0).then(|| w / w2)
}

/// A group's excess variance v̂ = Σ U / Σ I over its action dimensions, in units of the
/// data set's `typical` variance; none without any referenced row.
pub fn relative_excess(sums: &[Sums], typical: Option<f64>) -> Option<f64> {
    let (u, i) = sums.iter().fold((0.0, 0.0), |(u, i), s| (u + s.u, i + s.i));
    match typical {
        Some(t) if i > 0.0 => Some(u / i / t),
        _ => None,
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
    use rand::rngs::SmallRng;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;

    fn row(gap: f64, terms: &[Term]) -> RowResidual<'_> {
        RowResidual {
            residual: 0.0,
            gap,
            terms,
        }
    }

    fn summary(r: GroupResiduals) -> Vec<(usize, f64, f64)> {
        r.finish()
            .into_iter()
            .map(|g| (g.rows, g.incoherence, g.support))
            .collect()
    }

    const AS_EXPECTED: [Term; 1] = [Term {
        z2: 1.0,
        variance: 1.0,
    }];

    #[test]
    fn support_counts_gaps_against_three_medians_and_keeps_huge_finite_gaps() {
        let mut r = GroupResiduals::new(&[4, 1], 1, true);
        for (g, gap) in [(0, 1.0), (0, 1.0), (0, 2.0), (0, 4.0), (1, 3.5)] {
            r.add(g, &row(gap, &AS_EXPECTED));
        }
        // Median 2: gaps up to 6 are supported; every residual is as large as the variance
        // there says, so no extra variance: incoherence 1.
        assert_eq!(summary(r), vec![(4, 1.0, 1.0), (1, 1.0, 1.0)]);
        let mut r = GroupResiduals::new(&[1, 2], 1, true);
        for (g, gap) in [(0, 1.0), (1, 1e300), (1, 1e300)] {
            r.add(g, &row(gap, &AS_EXPECTED));
        }
        // Beyond f32 but finite: still in the median (kept as f32::MAX), so all supported;
        // as infinity they would have left the median at 1 and been unsupported.
        assert_eq!(summary(r), vec![(1, 1.0, 1.0), (2, 1.0, 1.0)]);
        // No other group: an infinite gap, unsupported, no part of the median, no score.
        let mut alone = GroupResiduals::new(&[1], 1, true);
        alone.add(0, &row(f64::INFINITY, &[]));
        assert_eq!(summary(alone), vec![(1, 0.0, 0.0)]);
    }

    #[test]
    fn the_score_is_the_precision_weighted_excess_variance_with_capped_terms() {
        let mut r = GroupResiduals::new(&[2, 1], 1, false);
        let (blind, clear) = (1.0, 0.01);
        // Group 0: twice the variance in an ambiguous state, three times in a clear one.
        r.add(
            0,
            &row(
                0.0,
                &[Term {
                    z2: 2.0,
                    variance: blind,
                }],
            ),
        );
        r.add(
            0,
            &row(
                0.0,
                &[Term {
                    z2: 3.0,
                    variance: clear,
                }],
            ),
        );
        // Group 1: a wild row, counted as Z2_CAP.
        r.add(
            1,
            &row(
                0.0,
                &[Term {
                    z2: 1e6,
                    variance: clear,
                }],
            ),
        );
        let (w1, w2) = (1.0 / blind, 1.0 / clear);
        let typical = (w1 + 2.0 * w2) / (w1 * w1 + 2.0 * w2 * w2);
        let v0 = (w1 * (2.0 - 1.0) + w2 * (3.0 - 1.0)) / (w1 * w1 + w2 * w2);
        let v1 = (Z2_CAP - 1.0) / w2;
        let got = r.finish();
        for (g, v) in [(0, v0), (1, v1)] {
            let expected = 1.0 + v / typical;
            assert!(
                (got[g].incoherence - expected).abs() < 1e-12,
                "{got:?} {expected}"
            );
        }
    }

    #[test]
    fn precision_weighting_ranks_small_extra_noise_better_than_the_rms_ratio() {
        // 300 rows, 70 % in an ambiguous state (σ² = 0.08) and 30 % in a clear one
        // (σ² = 0.005); one group with no extra variance, one with v = 0.002. By the variance
        // of each statistic, v̂ orders them rightly about 97 % of the time and the RMS of
        // z about 88 %: over 400 draws v̂ must be right at least 90 % of the time and more
        // often than the RMS (thresholds from that arithmetic, fixed before the run).
        let mut rng = SmallRng::seed_from_u64(17);
        let (mut weighted, mut rms) = (0, 0);
        let draws = 400;
        for _ in 0..draws {
            let mut r = GroupResiduals::new(&[300, 300], 1, false);
            let mut plain = [0.0; 2];
            for (g, v) in [(0u32, 0.0), (1, 0.002)] {
                for k in 0..300 {
                    let variance = if k % 10 < 7 { 0.08 } else { 0.005 };
                    let e: f64 = rng.sample(StandardNormal);
                    let z2 = e * e * (variance + v) / variance;
                    plain[g as usize] += z2.min(Z2_CAP);
                    r.add(g, &row(0.0, &[Term { z2, variance }]));
                }
            }
            let s = r.finish();
            weighted += usize::from(s[1].incoherence > s[0].incoherence);
            rms += usize::from(plain[1] > plain[0]);
        }
        let (weighted, rms) = (weighted as f64 / draws as f64, rms as f64 / draws as f64);
        assert!(weighted >= 0.9 && weighted > rms, "{weighted} vs {rms}");
    }
}
