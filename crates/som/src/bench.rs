//! Speed of the exact incremental MQE against the naive recomputation, for
//! `coherence bench mqe`.
//!
//! One incremental run grows to the largest N. At each checkpoint N the tracker's state
//! `window` examples before N is kept; that window (the examples up to N) is then trained
//! from the kept state once to warm caches and branch predictors, then `repeats` more times,
//! each repeat timed on its own. The naive reference (train, then recompute every BMU) starts
//! from exactly the state at N, and is likewise warmed up and repeated. Both costs are
//! measured in the same run, on the same state; [`json`] and [`markdown`] reduce the repeats
//! to their minimum and median and divide them for the speed-up.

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
    /// Examples timed per repeat of the incremental tracker (the last ones before `n`).
    pub window: usize,
    /// µs per example of the incremental tracker over the window, one per timed repeat.
    pub incremental_us: Vec<f64>,
    /// Naive steps timed per repeat (from the state at `n`).
    pub naive_steps: usize,
    /// µs per example of the naive recomputation at `n`, one per timed repeat.
    pub naive_us: Vec<f64>,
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

/// Examples timed per repeat before checkpoint `n`: half of them, at most 2 000, so that even
/// at N = 1 000 each repeat times hundreds of examples whose cost is still near N's.
fn window(n: usize) -> usize {
    (n / 2).clamp(1, 2000)
}

/// Runs `body` once untimed, then `repeats` times timed; µs per item of `items` each.
fn timed<T>(
    repeats: usize,
    items: usize,
    mut body: impl FnMut() -> Result<T, SomError>,
) -> Result<(Vec<f64>, T), SomError> {
    let mut last = body()?;
    let mut us = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let t = Instant::now();
        last = body()?;
        us.push(t.elapsed().as_secs_f64() * 1e6 / items.max(1) as f64);
    }
    Ok((us, last))
}

/// Runs the benchmark at the given checkpoints (ascending), timing each `repeats` times
/// after one warm-up.
pub fn run(
    config: SomConfig,
    dim: usize,
    checkpoints: &[usize],
    seed: u64,
    repeats: usize,
) -> Result<Vec<MqeBenchRow>, SomError> {
    let last = checkpoints.iter().copied().max().unwrap_or(0);
    let naive_steps = |n: usize| (20_000 / n.max(1)).clamp(2, 50);
    let data = sensor_like_stream(dim, last + 64, seed);
    let row = |k: usize| &data[k * dim..(k + 1) * dim];
    let mut tracker = MqeTracker::new(config, dim)?;
    let mut rows = Vec::new();
    let mut done = 0;
    for &n in checkpoints {
        let w = window(n).min(n - done.min(n));
        while done < n - w {
            tracker.train_one(row(done))?;
            done += 1;
        }
        let start = tracker.clone();
        let (incremental_us, at_n) = timed(repeats, w, || {
            let mut t = start.clone();
            for k in done..n {
                t.train_one(row(k))?;
            }
            Ok(t)
        })?;
        drop(start);
        tracker = at_n;
        done = n;
        // The naive reference continues from the very same state.
        let reps = naive_steps(n);
        let naive = NaiveMqe::from_state(tracker.som().clone(), data[..n * dim].to_vec());
        let (naive_us, naive_mqe) = timed(repeats, reps, || {
            let mut m = naive.clone();
            (0..reps)
                .map(|r| m.train_one(row(n + r)).map(|s| s.mqe))
                .collect::<Result<Vec<f64>, SomError>>()
        })?;
        drop(naive);
        let mut mirror = tracker.clone();
        let mut max_rel: f64 = 0.0;
        for (r, b) in naive_mqe.iter().enumerate() {
            let a = mirror.train_one(row(n + r))?.mqe;
            max_rel = max_rel.max((a - b).abs() / b.abs().max(1e-300));
        }
        rows.push(MqeBenchRow {
            n,
            window: w,
            incremental_us,
            naive_steps: reps,
            naive_us,
            max_relative_difference: max_rel,
            bytes_per_example: tracker.memory_bytes() as f64 / n as f64,
        });
    }
    Ok(rows)
}

/// The minimum and the median (the mean of the middle two for an even count) of some
/// timings; NaN for none.
fn min_median(samples: &[f64]) -> (f64, f64) {
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    let median = match v.len() {
        0 => f64::NAN,
        len if len % 2 == 1 => v[mid],
        _ => 0.5 * (v[mid - 1] + v[mid]),
    };
    (v.first().copied().unwrap_or(f64::NAN), median)
}

/// The rows as JSON: µs per example as min/median, and the speed-ups of the medians and of
/// the minima.
pub fn json(rows: &[MqeBenchRow]) -> serde_json::Value {
    rows.iter()
        .map(|r| {
            let (inc_min, inc_median) = min_median(&r.incremental_us);
            let (naive_min, naive_median) = min_median(&r.naive_us);
            serde_json::json!({
                "n": r.n,
                "incremental_us_per_example": { "min": inc_min, "median": inc_median },
                "incremental_examples_per_repeat": r.window,
                "naive_us_per_example": { "min": naive_min, "median": naive_median },
                "naive_steps_per_repeat": r.naive_steps,
                "repeats": r.incremental_us.len(),
                "speedup_of_medians": naive_median / inc_median,
                "speedup_of_minima": naive_min / inc_min,
                "max_relative_difference": r.max_relative_difference,
                "bytes_per_example": r.bytes_per_example,
            })
        })
        .collect()
}

/// The rows as a Markdown table (the caller heads it with the command, date and machine).
pub fn markdown(rows: &[MqeBenchRow]) -> String {
    let repeats = rows.first().map_or(0, |r| r.incremental_us.len());
    let mut out = format!(
        "Median (min) over {repeats} repeats after a warm-up; incremental and naive from the same state in the same run.\n\n"
    );
    out.push_str(
        "| N | incremental µs/example | naive µs/example | speed-up | memory beyond the data |\n",
    );
    out.push_str("|---|---|---|---|---|\n");
    for r in rows {
        let (inc_min, inc_median) = min_median(&r.incremental_us);
        let (naive_min, naive_median) = min_median(&r.naive_us);
        out.push_str(&format!(
            "| {} | {:.2} ({:.2}) | {:.0} ({:.0}) | {:.0}× | {:.0} B/example |\n",
            r.n,
            inc_median,
            inc_min,
            naive_median,
            naive_min,
            naive_median / inc_median,
            r.bytes_per_example
        ));
    }
    let worst = rows
        .iter()
        .map(|r| r.max_relative_difference)
        .fold(0.0, f64::max);
    out.push_str(&format!(
        "\nLargest relative MQE difference from naive: {worst:.1e}.\n"
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_and_median_of_odd_and_even_counts() {
        assert_eq!(min_median(&[5.0, 1.0, 3.0]), (1.0, 3.0));
        assert_eq!(min_median(&[4.0, 1.0, 3.0, 2.0]), (1.0, 2.5));
        assert!(min_median(&[]).1.is_nan());
    }

    #[test]
    fn the_table_has_a_row_per_checkpoint_with_the_speed_up() {
        let row = |n| MqeBenchRow {
            n,
            window: n / 2,
            incremental_us: vec![2.0, 1.0, 3.0],
            naive_steps: 2,
            naive_us: vec![300.0, 100.0, 200.0],
            max_relative_difference: 1e-15,
            bytes_per_example: 40.0,
        };
        let md = markdown(&[row(1000), row(10000)]);
        assert!(md.contains("| 1000 | 2.00 (1.00) | 200 (100) | 100× | 40 B/example |"));
        assert!(md.contains("| 10000 |"));
        let j = json(&[row(1000)]);
        assert_eq!(j[0]["speedup_of_minima"], 100.0);
        assert_eq!(j[0]["incremental_us_per_example"]["median"], 2.0);
    }
}
