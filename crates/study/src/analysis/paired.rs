//! Paired differences per subject — median, bootstrap interval, sign test — and the
//! per-subject means they are taken between.

use std::ops::RangeInclusive;

use coherence_learn::NoiseCase;
use coherence_teach::Behavior;
use serde::Serialize;

use crate::protocol::{LapRow, StudyResults};
use crate::stats;

/// Two-sided level of every test, fixed before any run: the conventional 5 %.
pub const ALPHA: f64 = 0.05;
/// Bootstrap resamples for intervals (enough for stable 2.5/97.5 % quantiles).
const BOOT_REPS: usize = 2000;
/// Bootstrap seed: fixed, so a report is reproducible.
pub(crate) const BOOT_SEED: u64 = 0x0B00_7571;

/// Paired differences summarised: median, bootstrap 95 % interval, sign test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Paired {
    /// Pairs.
    pub n: usize,
    /// Median difference.
    pub median: f64,
    /// 95 % bootstrap interval of the median.
    pub ci: (f64, f64),
    /// Two-sided sign-test p.
    pub p: f64,
}

impl Paired {
    /// Summarises `diffs` (`None` when empty).
    pub fn of(diffs: &[f64]) -> Option<Self> {
        Some(Self {
            n: diffs.len(),
            median: stats::quantile(diffs, 0.5)?,
            ci: stats::bootstrap_median_ci(diffs, BOOT_REPS, BOOT_SEED)?,
            p: stats::sign_test(diffs).unwrap_or(1.0),
        })
    }
    /// Whether the differences are positive: median > 0 and the sign test rejects at [`ALPHA`].
    pub fn positive(&self) -> bool {
        self.median > 0.0 && self.p < ALPHA
    }
    /// Whether they are negative.
    pub fn negative(&self) -> bool {
        self.median < 0.0 && self.p < ALPHA
    }
    pub(crate) fn text(&self, digits: usize) -> String {
        format!(
            "median {:+.d$} (95 % CI {:+.d$} to {:+.d$}), sign test p = {:.3}, n = {}",
            self.median,
            self.ci.0,
            self.ci.1,
            self.p,
            self.n,
            d = digits
        )
    }
}

/// Whether `p` exists and is positive.
pub(crate) fn positive(p: &Option<Paired>) -> bool {
    p.is_some_and(|p| p.positive())
}

pub(crate) fn paired_text(p: Option<Paired>, digits: usize) -> String {
    p.map_or_else(|| "no pairs".to_string(), |p| p.text(digits))
}

/// Per subject: the mean of `f` over the wall-following rows of `case` with laps in `laps`.
pub(crate) fn per_subject(
    results: &StudyResults,
    case: NoiseCase,
    laps: RangeInclusive<u32>,
    f: &dyn Fn(&LapRow) -> Option<f64>,
) -> Vec<(usize, f64)> {
    let wf = Behavior::WallFollowing;
    results
        .subjects(wf)
        .into_iter()
        .filter_map(|s| {
            let v: Vec<f64> = results
                .session(wf, s, case, 0..)
                .into_iter()
                .filter(|r| laps.contains(&r.lap))
                .filter_map(f)
                .collect();
            (!v.is_empty()).then(|| (s, v.iter().sum::<f64>() / v.len() as f64))
        })
        .collect()
}

/// Differences per subject between two per-subject means (subjects in both).
pub(crate) fn diffs(a: &[(usize, f64)], b: &[(usize, f64)]) -> Vec<f64> {
    a.iter()
        .filter_map(|(s, va)| b.iter().find(|(t, _)| t == s).map(|(_, vb)| va - vb))
        .collect()
}

/// Paired differences per subject: mean of `a`'s cases minus mean of `b`'s.
pub(crate) fn case_diffs(
    results: &StudyResults,
    a: &[NoiseCase],
    b: &[NoiseCase],
    laps: RangeInclusive<u32>,
    f: &dyn Fn(&LapRow) -> Option<f64>,
) -> Vec<f64> {
    let of = |cases: &[NoiseCase]| {
        let cols: Vec<Vec<(usize, f64)>> = cases
            .iter()
            .map(|&c| per_subject(results, c, laps.clone(), f))
            .collect();
        results
            .subjects(Behavior::WallFollowing)
            .into_iter()
            .filter_map(|s| {
                let v: Vec<f64> = cols
                    .iter()
                    .filter_map(|col| col.iter().find(|(x, _)| *x == s).map(|(_, v)| *v))
                    .collect();
                (v.len() == cases.len()).then(|| (s, v.iter().sum::<f64>() / v.len() as f64))
            })
            .collect::<Vec<_>>()
    };
    diffs(&of(a), &of(b))
}
