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
//! the one nearest the others, snapped to an action node), but takes the examples nearest the
//! percept instead of the most recent in its node: first the 25 nearest, the recent medoid's
//! window (the measurements below), then the 5 nearest (the second protocol in `nearest.md`,
//! measured at the end).
//!
//! Measured with k = 25 (nothing tuned): `coherence study --behavior wall-following [--teacher by-sight]
//! --subjects 30 --seed S --heldout [--memory odometry] [--association A]`, case 1; eq. 4 of
//! the learner after lap 10, median \[IQR\] over 30 subjects, with the paired median change
//! per subject against the default learner and its sign-test p (`coherence compare`);
//! stick: the teacher's share of lap 10's ticks (median); held-out: next-lap error over laps
//! 1–9 (median). "odo" is `--memory odometry`.
//!
//! | seed | by-sight: odo + recent-medoid | odo + nearest-medoid | nearest-medoid alone |
//! |---|---|---|---|
//! | 1 (tuning) | 3.70 \[2.60, 5.58\] (−3.42, p = 0.043), 39 %, 3.56 | 4.06 \[2.76, 6.21\] (−2.19, p = 0.043), 37 %, 3.74 | 7.16 \[3.08, 10.21\] (−0.11, p = 0.59), 38 %, 4.60 |
//! | 2 | 3.96 \[2.68, 7.67\] (−1.41, p = 0.043), 33 %, 3.59 | 2.82 \[2.41, 4.38\] (−3.08, p = 0.005), 31 %, 3.55 | 5.99 \[2.66, 9.64\] (−0.50, p = 0.36), 35 %, 3.47 |
//! | 3 | 3.57 \[2.68, 8.15\] (−1.93, p = 0.20), 33 %, 3.69 | 4.74 \[2.79, 8.26\] (−0.17, p = 0.36), 34 %, 3.40 | 7.44 \[2.86, 10.12\] (+0.02, p = 0.86), 34 %, 3.12 |
//!
//! The default learner, by-sight: 9.01, 6.65 and 8.76 (stick 38 %, 29 %, 34 %). Against odo +
//! recent-medoid, odo + nearest-medoid changes +0.00 (p = 1.0), −0.26 (p = 0.099) and −0.09
//! (p = 0.59); pooled over the 90 subjects 52 better and 38 worse (sign test p = 0.17,
//! median −0.11): no difference. Without odometry the nearest medoid is no better than the
//! default on any seed (7.16, 5.99, 7.44).
//!
//! | seed | band: default | odo + recent-medoid | odo + nearest-medoid |
//! |---|---|---|---|
//! | 1 | 2.16 \[1.96, 2.65\], 40 %, 3.91 | 2.36 \[1.99, 2.92\] (−0.00, p = 1.0), 49 %, 4.12 | 2.18 \[1.87, 2.68\] (−0.09, p = 0.001), 56 % (+11, p < 0.001), 3.57 (−0.25, p = 0.001) |
//! | 2 | 2.17 \[2.07, 2.27\], 40 %, 3.79 | 2.23 \[1.95, 2.72\] (+0.02, p = 0.86), 44 %, 4.02 | 2.04 \[1.85, 2.26\] (−0.09, p < 0.001), 45 % (+8, p = 0.099), 3.69 (−0.15, p = 0.005) |
//! | 3 | 2.14 \[2.00, 2.48\], 39 %, 3.85 | 2.24 \[1.96, 2.82\] (−0.04, p = 0.59), 48 %, 3.95 | 2.02 \[1.85, 2.29\] (−0.13, p < 0.001), 48 % (+12, p = 0.043), 3.63 (−0.19, p = 0.016) |
//!
//! **The bar is not met**, so no default changes: by-sight eq. 4 is 2.82 and 4.74 on seeds 2
//! and 3 (bar ≤ 2.6). The teacher's stick share stays within the bar's 50 % for by-sight
//! teachers (31–37 %). Band teachers keep eq. 4 ≤ 2.3 (2.02–2.18, better than the default on
//! every seed, p ≤ 0.001, and so is their held-out error), but their teacher holds the stick
//! longer (45–56 % against 39–40 %). With odo + recent-medoid band teachers reach 2.36 on
//! seed 1, over the bar's 2.3. The search of every example costs time: the seed-1 by-sight
//! study ran 163 s against 47 s with the recent medoid (same machine, under load).
//!
//! Why it still fails, measured on seed 1 as in the diagnosis: 34 of the 150 evaluation laps
//! fail (31 with the recent medoid), and 23 of them stop at the notch's east side, as before
//! (16 of 31). Subject 22, the diagnosed one, improves (9.97 → 4.80). The reading (not
//! tested): the by-sight teacher turns at that corner while it is still in view, by the map;
//! the robot reaches it in states no example shows (at y = 520 the teacher has turned to
//! −145°, the robot to −108°), since the teacher takes over before the robot's own mistake
//! and then teaches along its own line. No association acts on examples never given there.
//!
//! **The 5 nearest** (the second protocol in `nearest.md`, 2026-12-25), with `--memory
//! odometry --takeover backfill` as well, `--heldout`, seeds 1 / 2 / 3, case 1, against the same
//! study with the 25 nearest (paired per subject, `coherence compare`):
//!
//! | | by-sight, 25 nearest | by-sight, 5 nearest | band, 25 nearest | band, 5 nearest |
//! |---|---|---|---|---|
//! | eq. 4 after lap 10 | 3.25 / 2.89 / 3.05 | 2.95 / 2.90 / 2.88 (+0.15, +0.16, +0.10; p = 0.36, 0.59, 0.59) | 2.22 / 2.13 / 2.15 | 2.08 / 2.16 / 2.14 (+0.03, +0.04, +0.00; p = 0.36, 0.36, 0.86) |
//! | learners that finished every lap | 22 / 22 / 23 of 30 | 23 / 24 / 23 | 29 / 29 / 29 | 30 / 27 / 28 |
//! | stick share of lap 10 | 32 / 23 / 33 % | 37 / 23 / 30 % | 35 / 33 / 34 % | 39 / 36 / 34 % |
//! | held-out error | 3.25 / 2.94 / 2.88 | 3.19 / 3.80 / 2.97 (+0.33, +0.27, +0.31; p = 0.043, 0.005, 0.001) | 3.62 / 3.47 / 3.50 | 3.98 / 3.93 / 3.55 (p ≤ 0.001) |
//!
//! Pooled over the 90 by-sight subjects the 5 nearest are better for 38 and worse for 52 (sign
//! test p = 0.17, median +0.15); split at expertise 0.6 after the fact, better for the experts
//! (25 of 44, median −0.14, p = 0.45) and worse for the others (13 of 46, +0.23, p = 0.005):
//! a careful teacher's few examples at a corner now decide, and so does a careless one's noise.
//! **The study's bar is not met** (by-sight 2.88–2.95 against ≤ 2.6). In the browser
//! (`crates/cli/tests/by_sight.rs`, whose scripted person drives like an expert), the robot
//! taught five laps now finishes alone in each of eight runs (it looped unfinished at 11.43
//! with the 25 nearest), at eq. 4 2.51–3.46 depending on how much of lap 6 it learned before it
//! was let go (3.09 and 2.97 when let go at lap 5's end, the test's protocol now), so issue
//! 19's ≤ 2.8 there is met in two of eight runs, not robustly. The option keeps the 5 nearest
//! for the finish, with the costs above; the decision to keep them was taken after these
//! measurements (`nearest.md`).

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
            sensor_map: coherence_som::SomParams::with_grid(1, 1).with_seed(1),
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
