//! Small statistics: quantiles, median and interquartile range, Spearman's rank correlation
//! (and its partial form), the exact two-sided sign test and a seeded bootstrap interval.

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};

use coherence_learn::stats::quantile_sorted;
pub use coherence_learn::stats::spearman;

/// The `q`-quantile (0..=1) of `values` by linear interpolation between order statistics;
/// `None` when empty. NaNs are ignored.
pub fn quantile(values: &[f64], q: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(quantile_sorted(&v, q))
}

/// Median, first and third quartile.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Median.
    pub median: f64,
    /// First quartile.
    pub q1: f64,
    /// Third quartile.
    pub q3: f64,
    /// Values summarised.
    pub n: usize,
}

/// Median and quartiles of `values` (`None` when empty).
pub fn summary(values: &[f64]) -> Option<Summary> {
    Some(Summary {
        median: quantile(values, 0.5)?,
        q1: quantile(values, 0.25)?,
        q3: quantile(values, 0.75)?,
        n: values.iter().filter(|x| !x.is_nan()).count(),
    })
}

/// Spearman's ρ of `x` and `y` with `z` partialled out:
/// `(ρxy − ρxz·ρyz) / √((1 − ρxz²)(1 − ρyz²))`; `None` when any ρ is undefined or `z`
/// explains `x` or `y` entirely.
pub fn partial_spearman(x: &[f64], y: &[f64], z: &[f64]) -> Option<f64> {
    let (xy, xz, yz) = (spearman(x, y)?, spearman(x, z)?, spearman(y, z)?);
    let d = ((1.0 - xz * xz) * (1.0 - yz * yz)).sqrt();
    (d > 1e-12).then(|| (xy - xz * yz) / d)
}

/// Exact two-sided sign test of `diffs` against a median of 0 (zeros dropped): the
/// probability under a fair coin of a split at least as uneven. `None` without non-zero
/// differences.
pub fn sign_test(diffs: &[f64]) -> Option<f64> {
    let pos = diffs.iter().filter(|d| **d > 0.0).count();
    let n = diffs.iter().filter(|d| **d != 0.0 && !d.is_nan()).count();
    if n == 0 {
        return None;
    }
    let k = pos.min(n - pos);
    // P(X ≤ k) for X ~ Binomial(n, 1/2), in logs: 0.5^n underflows to 0 past n = 1074, which
    // would make every split "significant". ln C(n, i+1) = ln C(n, i) + ln((n−i)/(i+1)).
    let ln_half_n = n as f64 * 0.5f64.ln();
    let mut ln_c = 0.0;
    let mut ln_terms = Vec::with_capacity(k + 1);
    for i in 0..=k {
        ln_terms.push(ln_c + ln_half_n);
        ln_c += ((n - i) as f64 / (i + 1) as f64).ln();
    }
    let top = ln_terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = top.exp() * ln_terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    Some((2.0 * tail).min(1.0))
}

/// A 95 % percentile bootstrap interval of the median of `values` (`reps` resamples drawn
/// with `seed`); `None` when empty.
pub fn bootstrap_median_ci(values: &[f64], reps: usize, seed: u64) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut sample = vec![0.0; values.len()];
    let medians: Vec<f64> = (0..reps.max(1))
        .filter_map(|_| {
            for v in sample.iter_mut() {
                *v = values[rng.random_range(0..values.len())];
            }
            quantile(&sample, 0.5)
        })
        .collect();
    Some((quantile(&medians, 0.025)?, quantile(&medians, 0.975)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_test_of_an_even_split_stays_insignificant_past_the_underflow() {
        // 0.5^2000 underflows to 0; an even split must still give p = 1.
        let diffs: Vec<f64> = (0..2000)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let p = sign_test(&diffs).unwrap_or(0.0);
        assert!(p > 0.9, "{p}");
        let lopsided: Vec<f64> = (0..2000)
            .map(|i| if i % 3 == 0 { -1.0 } else { 1.0 })
            .collect();
        assert!(sign_test(&lopsided).unwrap_or(1.0) < 1e-6);
    }

    #[test]
    fn sign_test_matches_the_binomial() {
        // 10 of 10 positive: 2 · 2^−10.
        assert!((sign_test(&[1.0; 10]).unwrap() - 2.0 / 1024.0).abs() < 1e-12);
        // 5 of 10: p = 1.
        let half: Vec<f64> = (0..10).map(|i| if i < 5 { 1.0 } else { -1.0 }).collect();
        assert_eq!(sign_test(&half), Some(1.0));
        assert_eq!(sign_test(&[0.0, 0.0]), None);
    }

    #[test]
    fn bootstrap_interval_brackets_the_median_and_partial_removes_a_common_cause() {
        let v: Vec<f64> = (0..31).map(f64::from).collect();
        let (lo, hi) = bootstrap_median_ci(&v, 500, 1).unwrap();
        assert!(lo < 15.0 && hi > 15.0 && lo > 5.0 && hi < 25.0, "{lo} {hi}");
        // x and y both follow z, with independent wiggles: ρxy is high, the partial is not.
        let z: Vec<f64> = (0..40).map(f64::from).collect();
        let x: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(i, v)| v + [3.0, -3.0][i % 2])
            .collect();
        let y: Vec<f64> = z
            .iter()
            .enumerate()
            .map(|(i, v)| v + [2.0, 2.0, -2.0, -2.0][i % 4])
            .collect();
        assert!(spearman(&x, &y).unwrap() > 0.9);
        assert!(partial_spearman(&x, &y, &z).unwrap().abs() < 0.5);
    }

    #[test]
    fn quartiles_of_one_to_five() {
        let s = summary(&[5.0, 1.0, 3.0, 2.0, 4.0]).unwrap();
        assert_eq!((s.q1, s.median, s.q3, s.n), (2.0, 3.0, 4.0, 5));
        assert_eq!(summary(&[]), None);
    }

    #[test]
    fn spearman_is_one_for_monotone_and_minus_one_for_reversed() {
        let x = [1.0, 2.0, 3.0, 4.0];
        assert!((spearman(&x, &[10.0, 20.0, 25.0, 100.0]).unwrap() - 1.0).abs() < 1e-12);
        assert!((spearman(&x, &[4.0, 3.0, 2.0, 1.0]).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(spearman(&x, &[1.0; 4]), None);
    }
}
