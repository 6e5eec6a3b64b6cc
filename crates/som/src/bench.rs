//! Speed of the exact incremental MQE against the naive recomputation, for
//! `coherence bench mqe`.
//!
//! One incremental run grows to the largest N; at each checkpoint N it reports the mean time
//! per example over the last examples before N, then times a few naive steps (train, then
//! recompute every BMU) starting from exactly the same map and examples. Both costs are
//! therefore measured in the same run, on the same state, and the ratio is the speed-up.

use std::time::Instant;

use rand::rngs::SmallRng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

use crate::config::SomConfig;
use crate::error::SomError;
use crate::naive::NaiveMqe;
use crate::tracker::MqeTracker;

/// One checkpoint of the benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct MqeBenchRow {
    /// Examples seen at the checkpoint.
    pub n: usize,
    /// Mean µs per example of the incremental tracker over the window before `n`.
    pub incremental_us_per_example: f64,
    /// Mean µs per example of the naive recomputation at `n`.
    pub naive_us_per_example: f64,
    /// naive ÷ incremental.
    pub speedup: f64,
    /// Largest relative difference between the two MQEs over the naive steps.
    pub max_relative_difference: f64,
    /// Tracker memory beyond the data, bytes per example.
    pub bytes_per_example: f64,
}

/// A stream like IR readings along a path: a 2-D family of points bent through `dim`
/// dimensions, with a little noise, all in [0, 1].
pub fn sensor_like_stream(dim: usize, len: usize, seed: u64) -> Vec<f64> {
    let mut rng = SmallRng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(dim * len);
    for _ in 0..len {
        let (s, t) = (rng.random::<f64>(), rng.random::<f64>());
        for i in 0..dim {
            let v = 0.5
                + 0.35
                    * (2.5 * s + 1.7 * i as f64).sin()
                    * (1.0 + 0.5 * (3.0 * t + i as f64).cos())
                    / 1.5;
            out.push((v + 0.02 * (rng.random::<f64>() - 0.5)).clamp(0.0, 1.0));
        }
    }
    out
}

/// Runs the benchmark at the given checkpoints (ascending).
pub fn run(
    config: SomConfig,
    dim: usize,
    checkpoints: &[usize],
    seed: u64,
) -> Result<Vec<MqeBenchRow>, SomError> {
    let last = checkpoints.iter().copied().max().unwrap_or(0);
    let data = sensor_like_stream(dim, last + 64, seed);
    let row = |k: usize| &data[k * dim..(k + 1) * dim];
    let mut tracker = MqeTracker::new(config, dim)?;
    let mut rows = Vec::new();
    let mut done = 0;
    for &n in checkpoints {
        let window = (n / 10).clamp(1, 2000).min(n - done.min(n));
        while done < n - window {
            tracker.train_one(row(done))?;
            done += 1;
        }
        let t = Instant::now();
        while done < n {
            tracker.train_one(row(done))?;
            done += 1;
        }
        let inc_us = t.elapsed().as_secs_f64() * 1e6 / window.max(1) as f64;
        // The naive reference continues from the very same state.
        let mut naive = NaiveMqe::from_state(tracker.som().clone(), data[..n * dim].to_vec());
        let mut mirror = tracker.clone();
        let reps = (20_000 / n).clamp(2, 50);
        let mut max_rel: f64 = 0.0;
        let t = Instant::now();
        let mut naive_mqe = Vec::with_capacity(reps);
        for r in 0..reps {
            naive_mqe.push(naive.train_one(row(n + r))?.mqe);
        }
        let naive_us = t.elapsed().as_secs_f64() * 1e6 / reps as f64;
        for (r, b) in naive_mqe.iter().enumerate() {
            let a = mirror.train_one(row(n + r))?.mqe;
            max_rel = max_rel.max((a - b).abs() / b.abs().max(1e-300));
        }
        rows.push(MqeBenchRow {
            n,
            incremental_us_per_example: inc_us,
            naive_us_per_example: naive_us,
            speedup: naive_us / inc_us,
            max_relative_difference: max_rel,
            bytes_per_example: tracker.memory_bytes() as f64 / n as f64,
        });
    }
    Ok(rows)
}
