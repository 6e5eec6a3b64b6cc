//! What the sensors allow: a scorer that sees only the states and actions, as every scorer
//! does, but knows the generator's noise-free behaviour perfectly, computed beside the
//! others in `bench score`.
//!
//! **The reference.** Per seed and task, [`REFERENCE_EPISODES`] episodes of the noise-free
//! operator (the generator's own episode code with noise level 0, lengths as in the set),
//! from a random stream derived from the set's seed ([`reference()`]). Its states and actions
//! are scaled to [0, 1] by their own bounds, and every row of the set by the same bounds.
//!
//! **Each row against it.** A row's [`CEILING_K`] nearest reference rows in the scaled
//! state space (a state that at least that many reference rows share exactly, as the
//! all-zero state of a robot far from every wall, takes all of them: the index order of a
//! tie says nothing) give the clean conditional median action and, per action dimension,
//! the clean conditional variance σ² about it (floored at [`SPREAD_FLOOR`]²). The row's
//! residual r is its action minus that median, in action units (where the generator's
//! noise has one variance in both dimensions).
//!
//! **Three statistics**, each episode's score (higher = noisier):
//! - `robust`: the robust k-NN baseline's rule (the episode's mean distance from the median
//!   over the neighbours' median distance), against the clean reference instead of the other
//!   episodes;
//! - `iid`: the maximum-likelihood noise variance v̂ when r_t ~ N(0, σ²_t + v) independently;
//! - `ar1`: the same when the noise is the generator's, AR(1) of correlation [`AR_RHO`] and
//!   variance v, on top of a clean spread independent from row to row: r ~ N(0, D + vR),
//!   D = diag(σ²), R_ij = ρ^|i−j|, whose exact likelihood the Kalman filter of the noise gives
//!   row by row ([`log_likelihood`]).
//!
//! Both maximise the likelihood over v (a grid in log v, then golden sections; [`noise_variance`]);
//! where its slope at v = 0 is not positive (U ≤ 0), the episode scores the score test's one step
//! from 0, U / I ([`score_sums`]), so the calmest episodes do not tie at 0. The
//! score test alone (the analyzer's own statistic, one step from v = 0 with z² capped at 9) is
//! what was tried first, and it fails here: against the clean behaviour σ² is tiny wherever the
//! sensors see a wall (a careful operator's forward speed is nearly certain), every noisy
//! row there reaches the cap, and the episodes tie; on the tuning seeds 101–105 it gave median
//! ρ 0.722 (`iid`) and 0.534 (`ar1`) where the likelihood gives 0.945 and 0.942. v ≫ σ² is
//! where a local test at v = 0 stops being the best one.
//!
//! `sensor_ceiling` is the best of the three on each seed (a per-seed choice, so slightly
//! optimistic, as a ceiling should be).
//!
//! **What it bounds, and what not.** It is no theorem: it estimates how well a scorer that
//! judges each row against what is done in the row's *current* sensor state — as the
//! analyzer and both k-NN baselines do — ranks the episodes when that state's clean
//! conditional action is known (up to [`CEILING_K`] neighbours among about 27 000 clean
//! rows) instead of estimated from the other, noisy operators. What such a scorer loses
//! below it is lost to what it does not know of the clean behaviour; what the ceiling loses
//! below 1 is lost to what the sensors cannot tell apart (the wandering robot's unseen goal)
//! and to the episodes' finite length. It does not bound a scorer that reads an episode's
//! history to infer what the sensors do not show: such a scorer could do better, and the
//! oracle that sees the noise itself (median 0.984, `scripts/score-oracle.py`) bounds
//! everything. Nor does it bound the bad-operator share: the reference knows only how a
//! careful operator acts. The reference's states are the clean operator's, not the noisy
//! ones': where noise pushes a robot where a careful one never goes, the nearest clean rows
//! are farther away, which costs the ceiling, not the scorers.
//!
// What was tried to close the gap is kept in `ceiling_tried.md` beside this file, so that
// the module stays under 500 lines; it is still part of the module's docs.
#![doc = include_str!("ceiling_tried.md")]

use std::collections::HashMap;

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

use super::baselines::{bounds, nearest, per_row, robust_fit, scale, squared};
use super::generate::{episode, Behaviour, Kind, Size, Truth, AR_RHO};
use super::{episodes_of, judge, Judged};
use crate::input::Table;
use crate::score::incoherence::SPREAD_FLOOR;

/// Noise-free reference episodes per task and seed: 100 against the set's 21 per task puts
/// about 27 000 clean rows under each row's neighbourhood, so that 50 neighbours span a
/// small patch of the state space.
pub const REFERENCE_EPISODES: usize = 100;

/// Reference rows that make a row's clean neighbourhood: enough for a median and a variance
/// that vary little from one draw to the next (fixed before it was run).
pub const CEILING_K: usize = 50;

/// Added to the set's seed to seed its reference: no data-set seed comes near it.
const REFERENCE_STREAM: u64 = 1 << 40;

/// A task's noise-free reference, scaled by its own bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    ds: usize,
    da: usize,
    sensor_bounds: Vec<(f64, f64)>,
    action_bounds: Vec<(f64, f64)>,
    sensors: Vec<f64>,
    actions: Vec<f64>,
}

/// The noise-free reference of task `b` for the set of `seed`, of `episodes` episodes with
/// `size`'s lengths.
pub fn reference(seed: u64, b: Behaviour, episodes: usize, size: Size) -> Reference {
    let task = match b {
        Behaviour::WallFollowing => 0,
        Behaviour::Wandering => 1,
    };
    let mut rng = SmallRng::seed_from_u64(seed.wrapping_add(REFERENCE_STREAM) ^ task);
    let (mut sensors, mut actions) = (Vec::new(), Vec::new());
    for _ in 0..episodes {
        let len = rng.random_range(size.lengths.0..=size.lengths.1);
        let (s, a) = episode(Kind::Graded(0.0), b, len, &mut rng);
        sensors.extend(s);
        actions.extend(a);
    }
    let (ds, da) = (super::generate::SENSOR_ANGLES.len(), 2);
    let (sensor_bounds, action_bounds) = (bounds(&sensors, ds), bounds(&actions, da));
    Reference {
        ds,
        da,
        sensors: scale(&sensors, &sensor_bounds),
        actions: scale(&actions, &action_bounds),
        sensor_bounds,
        action_bounds,
    }
}

/// The clean conditional action at a state: median, its robust spread (as the robust k-NN
/// baseline's), and each dimension's variance about the median.
#[derive(Debug, Clone, Default, PartialEq)]
struct Fit {
    centre: Vec<f64>,
    spread: f64,
    variance: Vec<f64>,
}

impl Reference {
    fn fit(&self, near: &[usize]) -> Fit {
        let da = self.da;
        let (centre, spread) = robust_fit(&self.actions, da, near);
        let variance = (0..da)
            .map(|d| {
                let ss: f64 = near
                    .iter()
                    .map(|&j| (self.actions[j * da + d] - centre[d]).powi(2))
                    .sum();
                (ss / near.len().max(1) as f64).max(SPREAD_FLOOR * SPREAD_FLOOR)
            })
            .collect();
        Fit {
            centre,
            spread,
            variance,
        }
    }

    /// Every state that at least [`CEILING_K`] reference rows share exactly, with the fit
    /// of all of them.
    fn shared_states(&self) -> HashMap<Vec<u64>, Fit> {
        let mut rows: HashMap<Vec<u64>, Vec<usize>> = HashMap::new();
        for (j, s) in self.sensors.chunks_exact(self.ds).enumerate() {
            rows.entry(key(s)).or_default().push(j);
        }
        rows.into_iter()
            .filter(|(_, r)| r.len() >= CEILING_K)
            .map(|(k, r)| (k, self.fit(&r)))
            .collect()
    }
}

fn key(s: &[f64]) -> Vec<u64> {
    s.iter().map(|v| v.to_bits()).collect()
}

/// Each episode's three ceiling statistics (module docs), by episode index of `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct CeilingScores {
    /// The robust k-NN rule against the reference.
    pub robust: Vec<f64>,
    /// v̂ of rows independent given their state.
    pub iid: Vec<f64>,
    /// v̂ of AR(1) noise.
    pub ar1: Vec<f64>,
}

/// The score test's sums U = Σ_ij x_i x_j ρ^|i−j| − Σ w_i and I = Σ_ij w_i w_j ρ^2|i−j| of
/// one run of consecutive rows (x, w), in one forward pass: h_i = Σ_{j<i} ρ^(i−j) x_j
/// obeys h_i = ρ (h_{i−1} + x_{i−1}), so each cross term is added once, doubled.
pub fn score_sums(rows: &[(f64, f64)], rho: f64) -> (f64, f64) {
    let (mut u, mut i) = (0.0, 0.0);
    let (mut h, mut g, mut last) = (0.0, 0.0, (0.0, 0.0));
    for &(x, w) in rows {
        h = rho * (h + last.0);
        g = rho * rho * (g + last.1);
        u += x * x + 2.0 * x * h - w;
        i += w * w + 2.0 * w * g;
        last = (x, w);
    }
    (u, i)
}

/// Scores every episode of `t` (whose rows of an episode are consecutive and in time order)
/// against `reference`.
pub fn ceiling_scores(t: &Table, reference: &Reference) -> CeilingScores {
    let (ds, da) = (reference.ds, reference.da);
    let s = scale(&t.sensors, &reference.sensor_bounds);
    let a = scale(&t.actions, &reference.action_bounds);
    let shared = reference.shared_states();
    let fits = per_row(t.len(), |r| {
        let me = &s[r * ds..(r + 1) * ds];
        match shared.get(&key(me)) {
            Some(f) => f.clone(),
            None => reference.fit(&nearest(&reference.sensors, ds, me, CEILING_K, |_| true)),
        }
    });
    let ne = t.episode_names.len();
    let mut robust = vec![(0.0, 0usize); ne];
    // Per episode and action dimension, its rows' residuals and clean variances in time order.
    let mut runs: Vec<Vec<Vec<(f64, f64)>>> = vec![vec![Vec::new(); da]; ne];
    for (r, fit) in fits.iter().enumerate() {
        let e = t.episode[r] as usize;
        let me = &a[r * da..(r + 1) * da];
        robust[e].0 += squared(me, &fit.centre).sqrt() / fit.spread;
        robust[e].1 += 1;
        // In action units (not scaled), where the noise has one variance in both dimensions.
        for (d, &(lo, hi)) in reference.action_bounds.iter().enumerate() {
            let width = hi - lo;
            let r = (me[d] - fit.centre[d]) * width;
            runs[e][d].push((r, fit.variance[d] * width * width));
        }
    }
    CeilingScores {
        robust: robust.iter().map(|&(s, n)| s / n.max(1) as f64).collect(),
        iid: runs.iter().map(|dims| noise_variance(dims, 0.0)).collect(),
        ar1: runs
            .iter()
            .map(|dims| noise_variance(dims, AR_RHO))
            .collect(),
    }
}

/// The exact log-likelihood of noise variance `v` for runs of residuals (r, σ²): in each run
/// r_t = n_t + c_t, n AR(1) of correlation `rho` and stationary variance `v`, c_t
/// independent N(0, σ²_t); the Kalman filter of n gives each residual's predictive normal.
pub fn log_likelihood(runs: &[Vec<(f64, f64)>], v: f64, rho: f64) -> f64 {
    let mut ll = 0.0;
    for run in runs {
        let (mut m, mut p) = (0.0, v);
        for &(r, var) in run {
            let s = p + var;
            let y = r - m;
            ll -= 0.5 * (s.ln() + y * y / s);
            let gain = p / s;
            m = rho * (m + gain * y);
            p = rho * rho * (1.0 - gain) * p + (1.0 - rho * rho) * v;
        }
    }
    ll
}

/// Smallest and largest noise variance searched, action units² (a noise standard deviation
/// of 0.001 to 3, beyond the action range).
const V_RANGE: (f64, f64) = (1e-6, 9.0);

/// The maximum-likelihood noise variance of the runs ([`log_likelihood`]), or, where the
/// likelihood's slope at v = 0 is not positive (U ≤ 0: no evidence of any noise), the score test's
/// one step from 0, U / I ([`score_sums`]), so that the calmest episodes still rank by how far
/// inside their clean spread they stay instead of tying at 0.
pub fn noise_variance(runs: &[Vec<(f64, f64)>], rho: f64) -> f64 {
    let (u, i) = runs.iter().fold((0.0, 0.0), |(u, i), run| {
        let xw: Vec<(f64, f64)> = run.iter().map(|&(r, var)| (r / var, 1.0 / var)).collect();
        let (du, di) = score_sums(&xw, rho);
        (u + du, i + di)
    });
    if u <= 0.0 {
        return if i > 0.0 { u / i } else { 0.0 };
    }
    // A grid in log v, 8 points a decade, then golden sections between the best point's
    // neighbours: the likelihood of one variance is smooth and, on a grid this fine,
    // unimodal around its best point.
    let ll = |lv: f64| log_likelihood(runs, lv.exp(), rho);
    let (lo, hi) = (V_RANGE.0.ln(), V_RANGE.1.ln());
    let step = std::f64::consts::LN_10 / 8.0;
    let points = ((hi - lo) / step).ceil() as usize;
    let grid: Vec<f64> = (0..=points).map(|k| lo + step * k as f64).collect();
    let best = (0..grid.len())
        .max_by(|&a, &b| ll(grid[a]).total_cmp(&ll(grid[b])).then(b.cmp(&a)))
        .unwrap_or(0);
    let (mut a, mut b) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(grid.len() - 1)],
    );
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..40 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        if ll(c) >= ll(d) {
            b = d;
        } else {
            a = c;
        }
    }
    ((a + b) / 2.0).exp()
}

/// The ceiling's statistics, in the order they are reported.
pub const STATISTICS: [&str; 3] = ["ceiling_robust", "ceiling_iid", "ceiling_ar1"];

/// The ceiling on one seed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ceiling {
    /// Each statistic judged as the scorers are, in [`STATISTICS`] order.
    pub statistics: Vec<Judged>,
    /// The best of their Spearmans.
    pub sensor_ceiling: f64,
}

/// The ceiling on the set `table` of `seed` made with `size`: each task's episodes against
/// that task's reference.
pub fn ceiling(seed: u64, size: Size, table: &Table, truth: &[Truth]) -> Ceiling {
    let mut all = vec![vec![f64::NAN; truth.len()]; STATISTICS.len()];
    for task in [Behaviour::WallFollowing, Behaviour::Wandering] {
        let (t, kept) = episodes_of(table, |e| truth[e].behaviour == task);
        if kept.is_empty() {
            continue;
        }
        let c = ceiling_scores(&t, &reference(seed, task, REFERENCE_EPISODES, size));
        for (k, s) in [c.robust, c.iid, c.ar1].iter().enumerate() {
            for (i, &e) in kept.iter().enumerate() {
                all[k][e] = s[i];
            }
        }
    }
    let statistics: Vec<Judged> = STATISTICS
        .iter()
        .zip(&all)
        .map(|(&name, s)| judge(name, s, truth))
        .collect();
    Ceiling {
        sensor_ceiling: statistics
            .iter()
            .map(|j| j.spearman)
            .fold(f64::NEG_INFINITY, f64::max),
        statistics,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    proptest::proptest! {
        #[test]
        fn the_forward_sums_are_the_double_sums(
            rows in proptest::collection::vec((-5.0f64..5.0, 0.1f64..10.0), 0..40),
            rho in 0.0f64..1.0,
        ) {
            let (u, i) = score_sums(&rows, rho);
            let (mut bu, mut bi) = (0.0, 0.0);
            for (p, &(xp, wp)) in rows.iter().enumerate() {
                bu -= wp;
                for (q, &(xq, wq)) in rows.iter().enumerate() {
                    let lag = p.abs_diff(q) as i32;
                    bu += xp * xq * rho.powi(lag);
                    bi += wp * wq * rho.powi(2 * lag);
                }
            }
            proptest::prop_assert!((u - bu).abs() < 1e-9 * (1.0 + bu.abs()), "{u} {bu}");
            proptest::prop_assert!((i - bi).abs() < 1e-9 * (1.0 + bi.abs()), "{i} {bi}");
        }
    }

    #[test]
    fn a_sets_ceiling_is_the_best_of_its_statistics_and_reproducible() {
        let size = Size {
            episodes_per_operator: 2,
            lengths: (60, 120),
        };
        let (t, truth) = super::super::generate::generate(3, size);
        let c = ceiling(3, size, &t, &truth);
        assert_eq!(c.statistics.len(), STATISTICS.len());
        let best = c
            .statistics
            .iter()
            .map(|j| j.spearman)
            .fold(f64::MIN, f64::max);
        assert!(best.is_finite() && c.sensor_ceiling == best, "{c:?}");
        assert_eq!(c, ceiling(3, size, &t, &truth));
        // Another set's seed draws another reference.
        let other = reference(4, Behaviour::Wandering, 2, size);
        assert_ne!(reference(3, Behaviour::Wandering, 2, size), other);
    }

    #[test]
    fn without_correlation_the_filter_gives_the_independent_likelihood() {
        let runs = vec![vec![(0.3, 0.02), (-0.1, 0.05)], vec![(0.2, 0.01)]];
        let v = 0.04;
        let direct: f64 = runs
            .iter()
            .flatten()
            .map(|&(r, var): &(f64, f64)| -0.5 * ((var + v).ln() + r * r / (var + v)))
            .sum();
        assert!((log_likelihood(&runs, v, 0.0) - direct).abs() < 1e-12);
    }

    #[test]
    fn the_likelihood_finds_smooth_noise_under_white_spread() {
        // 20 000 rows of white spread σ² = 0.02 and AR(1) noise of variance 0.01: the
        // estimate within 10 % of it (its standard error is about 3 %); without the noise,
        // an estimate under a tenth of it.
        let mut rng = SmallRng::seed_from_u64(4);
        let gauss = |rng: &mut SmallRng| -> f64 { rng.sample(rand_distr::StandardNormal) };
        let (mut noisy, mut clean) = (Vec::new(), Vec::new());
        let mut n = 0.1 * gauss(&mut rng);
        for _ in 0..20_000 {
            n = AR_RHO * n + (1.0 - AR_RHO * AR_RHO).sqrt() * 0.1 * gauss(&mut rng);
            let c = 0.02f64.sqrt() * gauss(&mut rng);
            noisy.push((n + c, 0.02));
            clean.push((c, 0.02));
        }
        let v = noise_variance(&[noisy], AR_RHO);
        assert!((v - 0.01).abs() < 0.001, "{v}");
        let none = noise_variance(&[clean], AR_RHO);
        assert!(none < 0.001, "{none}");
    }

    #[test]
    fn without_correlation_the_ar1_test_is_the_independent_one() {
        let rows = [(1.0, 2.0), (-0.5, 1.0), (2.0, 4.0)];
        let (u, i) = score_sums(&rows, 0.0);
        assert_eq!(u, 1.0 - 2.0 + 0.25 - 1.0 + 4.0 - 4.0);
        assert_eq!(i, 4.0 + 1.0 + 16.0);
    }

    #[test]
    fn noisy_episodes_score_above_clean_ones_against_the_clean_reference() {
        // Three clean wall-following episodes and three with the largest noise (0.32, v =
        // 0.1), 300 rows each. Smooth noise of ρ 0.9 gives about 300 · 0.1 / 1.9 ≈ 16
        // independent draws an episode, so a noisy episode's variance estimate is within a
        // factor 3 of v with near certainty, far above what a clean episode's imperfect
        // neighbourhoods leave (σ of a few 0.01): every statistic must put each noisy
        // episode above each clean one.
        let size = Size {
            episodes_per_operator: 2,
            lengths: (300, 300),
        };
        let reference = reference(7, Behaviour::WallFollowing, 20, size);
        let mut rng = SmallRng::seed_from_u64(8);
        let mut t = Table {
            sensor_names: (1..=8).map(|i| format!("s{i}")).collect(),
            action_names: vec!["forward".into(), "turn".into()],
            ..Table::default()
        };
        let levels = [0.0, 0.32, 0.0, 0.32, 0.0, 0.32];
        for (e, level) in levels.into_iter().enumerate() {
            let (s, a) = episode(Kind::Graded(level), Behaviour::WallFollowing, 300, &mut rng);
            t.sensors.extend(s);
            t.actions.extend(a);
            t.episode_names.push(format!("ep{e}"));
            for k in 0..300 {
                t.episode.push(e as u32);
                t.source_row.push(e * 300 + k + 1);
            }
        }
        let c = ceiling_scores(&t, &reference);
        for scores in [&c.robust, &c.iid, &c.ar1] {
            let of = |noisy: bool| {
                let picked = levels.iter().zip(scores.iter());
                picked
                    .filter(move |(l, _)| (**l > 0.0) == noisy)
                    .map(|(_, s)| *s)
            };
            let loudest_clean = of(false).fold(f64::NEG_INFINITY, f64::max);
            let quietest_noisy = of(true).fold(f64::INFINITY, f64::min);
            assert!(loudest_clean < quietest_noisy, "{scores:?}");
        }
    }
}
