//! The scores the analyzer must beat, computed on the raw rows (no maps), each per episode
//! with higher = less coherent:
//!
//! - [`knn_mean`]: leave-one-episode-out k-NN — each row's action against the mean action of
//!   the 10 nearest rows of *other* episodes (Euclidean, min–max-scaled states); the episode's
//!   mean residual.
//! - [`knn_robust`]: the same with the per-dimension median action of the 20 nearest rows,
//!   each row's residual divided by how much those neighbours disagree among themselves (their
//!   median distance from that median action); the episode's mean ratio.
//! - [`ksg_mi`]: DemInf-style (Hejna et al. 2025, "Robot Data Curation with Mutual Information
//!   Estimators"): each row's term of the Kraskov–Stögbauer–Grassberger estimate (their
//!   estimator 1, k = [`KSG_K`]) of the mutual information between the min–max-scaled states
//!   and actions; an episode's score is minus its rows' mean term (a demonstration that adds
//!   little mutual information is a poor one). DemInf embeds images with a VAE first; these
//!   states are low-dimensional, so the estimate runs on them directly.
//!
//! All are exact brute-force searches, split over threads by rows (each row's result depends
//! on nothing but the data, so the thread count never changes a bit).

use crate::input::Table;
use crate::score::rank::median;

/// Neighbours of the k-NN mean baseline.
pub const KNN_MEAN_K: usize = 10;
/// Neighbours of the robust k-NN baseline.
pub const KNN_ROBUST_K: usize = 20;
/// Neighbours of the KSG estimate (Kraskov et al. recommend 2–4 for small, larger for smoother
/// estimates; DemInf uses the estimator's usual small k).
pub const KSG_K: usize = 5;

/// Each column's smallest and largest value.
pub fn bounds(values: &[f64], dim: usize) -> Vec<(f64, f64)> {
    let mut b = vec![(f64::INFINITY, f64::NEG_INFINITY); dim];
    for row in values.chunks_exact(dim) {
        for (c, v) in b.iter_mut().zip(row) {
            *c = (c.0.min(*v), c.1.max(*v));
        }
    }
    b
}

/// Rows mapped by `bounds` onto [0, 1] per column (a constant column becomes 0; values
/// outside the bounds fall outside [0, 1]).
pub fn scale(values: &[f64], bounds: &[(f64, f64)]) -> Vec<f64> {
    let mut out = values.to_vec();
    for row in out.chunks_exact_mut(bounds.len()) {
        for (v, &(lo, hi)) in row.iter_mut().zip(bounds) {
            let w = hi - lo;
            *v = if w > 0.0 { (*v - lo) / w } else { 0.0 };
        }
    }
    out
}

/// Rows scaled to [0, 1] per column (a constant column becomes 0).
pub fn minmax(values: &[f64], dim: usize) -> Vec<f64> {
    scale(values, &bounds(values, dim))
}

/// `f(row)` for every row, split over the machine's threads in fixed blocks.
pub(crate) fn per_row<T: Send + Default + Clone>(
    n: usize,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let block = n.div_ceil(threads.max(1)).max(1);
    let mut out = vec![T::default(); n];
    std::thread::scope(|scope| {
        for (b, part) in out.chunks_mut(block).enumerate() {
            let f = &f;
            scope.spawn(move || {
                for (i, o) in part.iter_mut().enumerate() {
                    *o = f(b * block + i);
                }
            });
        }
    });
    out
}

pub(crate) fn squared(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The `k` rows of `x` nearest `me` (squared Euclidean distance, ties by index) among the
/// rows `keep` accepts, nearest first.
pub(crate) fn nearest(
    x: &[f64],
    dim: usize,
    me: &[f64],
    k: usize,
    keep: impl Fn(usize) -> bool,
) -> Vec<usize> {
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
    for (j, row) in x.chunks_exact(dim).enumerate() {
        if !keep(j) {
            continue;
        }
        let d = squared(me, row);
        if best.len() == k && d >= best[k - 1].0 {
            continue;
        }
        let at = best.partition_point(|&(e, _)| e <= d);
        best.insert(at, (d, j));
        best.truncate(k);
    }
    best.into_iter().map(|(_, j)| j).collect()
}

/// Per episode, the mean of the rows' values.
pub(crate) fn episode_means(t: &Table, row_values: &[f64]) -> Vec<f64> {
    let ne = t.episode_names.len();
    let (mut sum, mut n) = (vec![0.0; ne], vec![0usize; ne]);
    for (&e, &v) in t.episode.iter().zip(row_values) {
        sum[e as usize] += v;
        n[e as usize] += 1;
    }
    sum.iter()
        .zip(&n)
        .map(|(s, &n)| s / n.max(1) as f64)
        .collect()
}

/// Leave-one-episode-out k-NN, mean action of the [`KNN_MEAN_K`] nearest rows.
pub fn knn_mean(t: &Table) -> Vec<f64> {
    let (ds, da) = (t.sensor_dim(), t.action_dim());
    let (s, a) = (minmax(&t.sensors, ds), minmax(&t.actions, da));
    let residual = per_row(t.len(), |i| {
        let near = nearest(&s, ds, &s[i * ds..(i + 1) * ds], KNN_MEAN_K, |j| {
            t.episode[j] != t.episode[i]
        });
        let mean: Vec<f64> = (0..da)
            .map(|c| near.iter().map(|&j| a[j * da + c]).sum::<f64>() / near.len().max(1) as f64)
            .collect();
        squared(&a[i * da..(i + 1) * da], &mean).sqrt()
    });
    episode_means(t, &residual)
}

/// Leave-one-episode-out k-NN, median action of the [`KNN_ROBUST_K`] nearest rows, each
/// residual over the neighbours' own disagreement.
pub fn knn_robust(t: &Table) -> Vec<f64> {
    let (ds, da) = (t.sensor_dim(), t.action_dim());
    let (s, a) = (minmax(&t.sensors, ds), minmax(&t.actions, da));
    let ratio = per_row(t.len(), |i| {
        let near = nearest(&s, ds, &s[i * ds..(i + 1) * ds], KNN_ROBUST_K, |j| {
            t.episode[j] != t.episode[i]
        });
        let (centre, spread) = robust_fit(&a, da, &near);
        squared(&a[i * da..(i + 1) * da], &centre).sqrt() / spread
    });
    episode_means(t, &ratio)
}

/// The per-dimension median of the actions `near` (rows of row-major `a`), and those
/// actions' median distance from it, floored at 1 % of the action range so that unanimous
/// neighbours do not divide by 0.
pub(crate) fn robust_fit(a: &[f64], da: usize, near: &[usize]) -> (Vec<f64>, f64) {
    let centre: Vec<f64> = (0..da)
        .map(|c| median(&mut near.iter().map(|&j| a[j * da + c]).collect::<Vec<f64>>()))
        .collect();
    let mut spread: Vec<f64> = near
        .iter()
        .map(|&j| squared(&a[j * da..(j + 1) * da], &centre).sqrt())
        .collect();
    let spread = median(&mut spread).max(0.01);
    (centre, spread)
}

/// The digamma function ψ(x) for x ≥ 1 (recurrence up to 10, then the asymptotic series,
/// whose first dropped term is below 1/(240·10⁸)).
pub fn digamma(mut x: f64) -> f64 {
    let mut r = 0.0;
    while x < 10.0 {
        r -= 1.0 / x;
        x += 1.0;
    }
    let f = 1.0 / (x * x);
    r + x.ln() - 0.5 / x - f * (1.0 / 12.0 - f * (1.0 / 120.0 - f * (1.0 / 252.0)))
}

fn chebyshev(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Each row's KSG term ψ(k) + ψ(N) − ψ(n_s + 1) − ψ(n_a + 1), with max-norm distances.
pub fn ksg_terms(s: &[f64], ds: usize, a: &[f64], da: usize, k: usize) -> Vec<f64> {
    let n = s.len() / ds.max(1);
    let base = digamma(k as f64) + digamma(n as f64);
    per_row(n, |i| {
        let (si, ai) = (&s[i * ds..(i + 1) * ds], &a[i * da..(i + 1) * da]);
        let mut kth: Vec<f64> = Vec::with_capacity(k + 1);
        for j in (0..n).filter(|&j| j != i) {
            let d = chebyshev(si, &s[j * ds..(j + 1) * ds])
                .max(chebyshev(ai, &a[j * da..(j + 1) * da]));
            if kth.len() == k && d >= kth[k - 1] {
                continue;
            }
            let at = kth.partition_point(|&e| e <= d);
            kth.insert(at, d);
            kth.truncate(k);
        }
        let eps = kth.last().copied().unwrap_or(0.0);
        let (mut ns, mut na) = (0usize, 0usize);
        for j in (0..n).filter(|&j| j != i) {
            ns += usize::from(chebyshev(si, &s[j * ds..(j + 1) * ds]) < eps);
            na += usize::from(chebyshev(ai, &a[j * da..(j + 1) * da]) < eps);
        }
        base - digamma(ns as f64 + 1.0) - digamma(na as f64 + 1.0)
    })
}

/// DemInf-style: minus each episode's mean KSG term.
pub fn ksg_mi(t: &Table) -> Vec<f64> {
    let (ds, da) = (t.sensor_dim(), t.action_dim());
    let (s, a) = (minmax(&t.sensors, ds), minmax(&t.actions, da));
    let terms = ksg_terms(&s, ds, &a, da, KSG_K);
    episode_means(t, &terms).into_iter().map(|m| -m).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::SmallRng;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn digamma_matches_known_values() {
        // ψ(1) = −γ, ψ(2) = 1 − γ, ψ(10) from tables.
        let gamma = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + gamma).abs() < 1e-10);
        assert!((digamma(2.0) - (1.0 - gamma)).abs() < 1e-10);
        assert!((digamma(10.0) - 2.251_752_589_066_721).abs() < 1e-10);
    }

    #[test]
    fn nearest_skips_excluded_rows_and_sorts() {
        let x = [0.0, 0.1, 0.5, 0.2, 0.9];
        assert_eq!(nearest(&x, 1, &x[..1], 2, |j| j != 0), vec![1, 3]);
        assert_eq!(nearest(&x, 1, &[0.0], 2, |j| j > 1), vec![3, 2]);
    }

    #[test]
    fn ksg_finds_dependence_and_its_absence() {
        // y = x gives a large estimate; y independent of x about 0 (KSG is nearly unbiased).
        let n = 400;
        let x: Vec<f64> = (0..n).map(|i| ((i * 37) % n) as f64 / n as f64).collect();
        let mut rng = SmallRng::seed_from_u64(3);
        let y_indep: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..1.0)).collect();
        let mean = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
        let dependent = mean(ksg_terms(&x, 1, &x, 1, 4));
        let independent = mean(ksg_terms(&x, 1, &y_indep, 1, 4));
        assert!(dependent > 2.0, "{dependent}");
        assert!(independent.abs() < 0.3, "{independent}");
    }

    proptest::proptest! {
        #[test]
        fn ksg_is_symmetric_in_states_and_actions(
            pairs in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 8..60)
        ) {
            let (x, y): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
            let xy = ksg_terms(&x, 1, &y, 1, 3);
            let yx = ksg_terms(&y, 1, &x, 1, 3);
            for (a, b) in xy.iter().zip(&yx) {
                proptest::prop_assert!((a - b).abs() < 1e-9);
            }
        }

        #[test]
        fn the_median_splits_the_values(v in proptest::collection::vec(-1e6f64..1e6, 1..50)) {
            let m = median(&mut v.clone());
            let below = v.iter().filter(|&&x| x < m).count();
            let above = v.iter().filter(|&&x| x > m).count();
            proptest::prop_assert!(below <= v.len() / 2 && above <= v.len() / 2);
        }
    }
}
