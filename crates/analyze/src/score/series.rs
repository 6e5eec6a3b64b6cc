//! The MQE series: the rows through the two maps with the exact incremental MQE (eq. 2), every
//! row or at checkpoints, on one thread per map.

use coherence_som::{MqeTracker, SomConfig};

use super::passes::panic_message;
use crate::error::AnalyzeError;

/// The row ranges `[start, end)` after each of which the exact MQE is refreshed: one per row
/// for `every = 1`; otherwise the first row of each episode alone (eq. 3 sums the increments
/// from an episode's first example to its last, so it needs a point there), then `every` rows
/// at a time, never spanning two episodes.
pub fn checkpoints(episode: &[u32], every: usize) -> Vec<(usize, usize)> {
    let k = every.max(1);
    let n = episode.len();
    let mut bounds = Vec::new();
    let mut start = 0;
    while start < n {
        let ep = episode[start];
        let first = start == 0 || episode[start - 1] != ep;
        let len = if first { 1 } else { k };
        let mut end = start + 1;
        while end < n && end - start < len && episode[end] == ep {
            end += 1;
        }
        bounds.push((start, end));
        start = end;
    }
    bounds
}

/// A map trained on its stream, and its MQE after each checkpoint.
pub struct Trained {
    /// The map with every row's BMU.
    pub tracker: MqeTracker,
    /// MQE after each checkpoint.
    pub mqe: Vec<f64>,
}

fn train(
    config: SomConfig,
    rows: &[f64],
    dim: usize,
    bounds: &[(usize, usize)],
    progress: &mut dyn FnMut(usize),
) -> Result<Trained, AnalyzeError> {
    let mut tracker = MqeTracker::new(config, dim)?;
    let n = bounds.last().map_or(0, |b| b.1);
    let mut mqe = Vec::with_capacity(bounds.len());
    for &(s, e) in bounds {
        mqe.push(tracker.train_batch(&rows[s * dim..e * dim])?.mqe);
        if e % 4096 < e - s || e == n {
            progress(e);
        }
    }
    Ok(Trained { tracker, mqe })
}

/// Trains the sensor map on `xs` (reporting progress) and the action map on `xa`, one thread
/// each: they learn independently.
pub fn run(
    sensor: (SomConfig, &[f64], usize),
    action: (SomConfig, &[f64], usize),
    bounds: &[(usize, usize)],
    progress: &mut dyn FnMut(usize),
) -> Result<(Trained, Trained), AnalyzeError> {
    std::thread::scope(|scope| {
        let action_run = scope.spawn(|| train(action.0, action.1, action.2, bounds, &mut |_| {}));
        let sensor_run = train(sensor.0, sensor.1, sensor.2, bounds, progress);
        let action_run = action_run.join().map_err(|p| {
            AnalyzeError::Internal(format!(
                "the action map's thread panicked: {}",
                panic_message(p.as_ref())
            ))
        })?;
        Ok((sensor_run?, action_run?))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_start_every_episode_alone_and_never_span_two() {
        assert_eq!(
            checkpoints(&[0, 0, 0, 0, 0, 1, 1, 1], 3),
            [(0, 1), (1, 4), (4, 5), (5, 6), (6, 8)]
        );
        assert_eq!(checkpoints(&[0, 0, 1], 1), [(0, 1), (1, 2), (2, 3)]);
        // An episode that comes back later starts again.
        assert_eq!(
            checkpoints(&[0, 0, 1, 0], 10),
            [(0, 1), (1, 2), (2, 3), (3, 4)]
        );
        assert!(checkpoints(&[], 5).is_empty());
    }

    #[test]
    fn a_panic_in_the_action_thread_is_an_internal_error_not_a_usage_error() {
        let config = coherence_som::SomParams::with_grid(2, 2)
            .validate()
            .unwrap();
        // An action stream shorter than the checkpoints say: the action thread indexes out
        // of bounds and panics.
        let xs = vec![0.5; 4];
        let xa = vec![0.5; 1];
        let r = run(
            (config.clone(), &xs, 1),
            (config, &xa, 1),
            &[(0, 2), (2, 4)],
            &mut |_| {},
        );
        match r {
            Err(e @ AnalyzeError::Internal(_)) => {
                let m = e.to_string();
                assert!(m.contains("action map's thread panicked"), "{m}");
                assert!(m.contains("a bug"), "{m}");
            }
            Err(e) => panic!("expected an internal error, got {e:?}"),
            Ok(_) => panic!("expected an internal error, got success"),
        }
    }
}
