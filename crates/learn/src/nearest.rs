//! Acting on the examples nearest the percept ([`crate::Association::NearestMedoid`]), an
//! option of the learner's association; protocol and diagnosis in `nearest.md` next to this
//! file, written before it was measured.
//!
//! Why (issue 19, item 2): a by-sight teacher's command depends on where the robot is on the
//! map, and a sensor node pools places whose commands differ — its cell is large where
//! examples are sparse. The recent medoid then acts on the node's most recent examples,
//! which may have been taught far from the percept: seed 1's by-sight robots loop at the
//! notch's east corner, sighted, in a node whose recent examples come from the top wall where
//! the teacher steers the other way. The R² of the teacher's turn is 0.14–0.17 from the
//! node's command against 0.21–0.27 from the medoid of the 25 examples nearest in the sensor
//! map's input space. So the option keeps the recent medoid's rule (a command that was given,
//! the one nearest the others, snapped to an action node) and its 25 examples, but takes the
//! 25 nearest the percept instead of the 25 most recent in its node.

use coherence_som::distance;

use crate::association::medoid;
use crate::learner::{Action, Learner};

/// The medoid of the actions of the `k` examples nearest `x` in the sensor map's input
/// space (all of them if fewer; of equal distance the more recent first). The default
/// (standing still) before any example.
pub(crate) fn medoid_near(learner: &Learner, x: &[f64], k: usize) -> Action {
    let map = learner.sensor_map();
    let mut near: Vec<(f64, usize)> = (0..map.len())
        .map(|i| (distance(map.example(i), x), i))
        .collect();
    let order = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1));
    let k = k.max(1);
    if near.len() > k {
        near.select_nth_unstable_by(k - 1, order);
        near.truncate(k);
    }
    // The medoid keeps the first of equal ones: the nearest, then the most recent.
    near.sort_unstable_by(order);
    medoid(
        near.into_iter()
            .map(|(_, i)| learner.action_of(i))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use crate::{Action, Association, Example, Learner, LearnerConfig};

    fn act(left: f64, right: f64) -> Action {
        Action { left, right }
    }

    /// Two places the sensor map cannot keep apart on a 1×1 map: the recent medoid acts on
    /// the node's most recent examples, the nearest medoid on those taught where it is.
    #[test]
    fn the_nearest_examples_decide_not_the_most_recent_of_the_node() {
        let config = |association| LearnerConfig {
            sensor_map: coherence_som::SomParams {
                seed: 1,
                ..coherence_som::SomParams::with_grid(1, 1)
            },
            association,
            ..LearnerConfig::default()
        };
        let corner = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 200.0, 0.0];
        let wall = [0.0, 0.0, 0.0, 0.0, 300.0, 600.0, 300.0, 0.0];
        let (right, left) = (act(20.0, 8.0), act(12.0, 20.0));
        let mut examples = vec![
            Example {
                sensors: corner,
                action: right,
            };
            10
        ];
        examples.extend(vec![
            Example {
                sensors: wall,
                action: left,
            };
            30
        ]);
        let recent =
            Learner::batch(&config(Association::RecentMedoid { window: 25 }), &examples).unwrap();
        let nearest =
            Learner::batch(&config(Association::NearestMedoid { k: 5 }), &examples).unwrap();
        let (r, n) = (recent.act(&corner), nearest.act(&corner));
        assert!(
            r.right > r.left,
            "the node's recent examples turn left: {r:?}"
        );
        assert!(n.left > n.right, "the corner's examples turn right: {n:?}");
        let w = nearest.act(&wall);
        assert!(w.right > w.left, "{w:?}");
    }

    /// With one example both medoids take it: the same action node, wherever the percept.
    #[test]
    fn with_fewer_examples_than_k_it_takes_them_all_and_none_stands_still() {
        let config = |association| LearnerConfig {
            association,
            ..LearnerConfig::default()
        };
        let nearest = config(Association::NearestMedoid { k: 25 });
        let none = Learner::new(&nearest).unwrap();
        assert_eq!(none.act(&[0.0; 8]), Action::default());
        let one = [Example {
            sensors: [100.0; 8],
            action: act(20.0, 20.0),
        }];
        let l = Learner::batch(&nearest, &one).unwrap();
        let recent =
            Learner::batch(&config(Association::RecentMedoid { window: 25 }), &one).unwrap();
        for x in [[0.0; 8], [100.0; 8], [900.0; 8]] {
            assert_eq!(l.act(&x), recent.act(&x));
        }
    }
}
