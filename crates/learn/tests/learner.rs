//! The association stays exact, batch equals online, bad examples are rejected.

use coherence_learn::{regions, Action, Example, LearnError, Learner, LearnerConfig};
use proptest::prelude::*;

fn example(seed: u64, k: u64) -> Example {
    let mut s = seed.wrapping_add(k).wrapping_mul(0x9E3779B97F4A7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut sensors = [0.0; 8];
    for v in &mut sensors {
        *v = (next() * 1023.0 * next()).floor();
    }
    Example {
        sensors,
        action: Action {
            left: next() * 40.0 - 20.0,
            right: next() * 40.0 - 20.0,
        },
    }
}

fn small() -> LearnerConfig {
    let mut c = LearnerConfig::default();
    c.sensor_map.width = 4;
    c.sensor_map.height = 4;
    c.action_map.width = 3;
    c.action_map.height = 3;
    c
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// After every example the association equals the co-occurrence recounted from scratch.
    #[test]
    fn association_equals_a_recount(seed in any::<u64>(), len in 1u64..120) {
        let mut l = Learner::new(&small()).unwrap();
        for k in 0..len {
            l.learn(&example(seed, k)).unwrap();
            let (us, ua) = (l.sensor_map().som().nodes(), l.action_map().som().nodes());
            let mut recount = vec![0u32; us * ua];
            for e in 0..l.len() {
                recount[l.sensor_map().bmu_of(e) * ua + l.action_map().bmu_of(e)] += 1;
            }
            for s in 0..us {
                for a in 0..ua {
                    prop_assert_eq!(l.association(s, a), recount[s * ua + a]);
                }
            }
        }
    }
}

#[test]
fn batch_equals_online() {
    let examples: Vec<Example> = (0..300).map(|k| example(9, k)).collect();
    let batch = Learner::batch(&LearnerConfig::default(), &examples).unwrap();
    let mut online = Learner::new(&LearnerConfig::default()).unwrap();
    for e in &examples {
        online.learn(e).unwrap();
    }
    assert_eq!(
        batch.sensor_map().mqe().to_bits(),
        online.sensor_map().mqe().to_bits()
    );
    assert_eq!(batch.sensor_map().bmus(), online.sensor_map().bmus());
    for k in 0..20 {
        let probe = example(77, k).sensors;
        assert_eq!(batch.act(&probe), online.act(&probe));
    }
}

#[test]
fn nan_sensor_or_action_is_rejected_and_nothing_is_learned() {
    let mut l = Learner::new(&LearnerConfig::default()).unwrap();
    let mut e = example(1, 1);
    e.sensors[4] = f64::NAN;
    assert!(matches!(
        l.learn(&e),
        Err(LearnError::Sensor { sensor: 5, .. })
    ));
    let mut e = example(1, 2);
    e.action.right = f64::INFINITY;
    assert!(matches!(
        l.learn(&e),
        Err(LearnError::Action { field: "right", .. })
    ));
    assert!(l.is_empty());
}

#[test]
fn a_node_without_examples_falls_back_to_the_nearest_with_some() {
    let mut l = Learner::new(&small()).unwrap();
    let e = Example {
        sensors: [1000.0; 8],
        action: Action {
            left: 15.0,
            right: -15.0,
        },
    };
    l.learn(&e).unwrap();
    // Far from the one example: the BMU has no examples, yet the robot does what it was shown.
    let a = l.act(&[0.0; 8]);
    assert!(a.left > 5.0 && a.right < -5.0, "{a:?}");
}

#[test]
fn inconsistent_teaching_shows_as_a_wide_region() {
    let mut l = Learner::new(&small()).unwrap();
    let s = [500.0; 8];
    for k in 0..40 {
        let action = if k % 2 == 0 {
            Action {
                left: 15.0,
                right: -15.0,
            }
        } else {
            Action {
                left: -15.0,
                right: 15.0,
            }
        };
        l.learn(&Example { sensors: s, action }).unwrap();
        l.learn(&Example {
            sensors: [0.0; 8],
            action: Action {
                left: 8.0,
                right: 8.0,
            },
        })
        .unwrap();
    }
    let r = regions(&l);
    assert!(r[0].spread > 15.0, "{:?}", r[0]);
    assert!(r.last().map_or(1.0, |x| x.spread) < 1.0);
    assert_eq!(r.iter().map(|x| x.examples).sum::<usize>(), 80);
}

/// The radius and learning-rate floors leave the maps free to adapt late: after 1500
/// examples of familiar situations (a lap's worth several times over), a situation first met
/// then gets a node of its own and its action within one lap's worth of corrections (60).
#[test]
fn a_situation_first_met_late_is_learned_from_a_few_corrections() {
    use coherence_learn::Association;
    let near_right = [0.0, 0.0, 0.0, 200.0, 500.0, 800.0, 0.0, 0.0];
    let wall_ahead = [0.0, 300.0, 900.0, 900.0, 300.0, 0.0, 0.0, 0.0];
    let turn_left = Action {
        left: -5.0,
        right: 15.0,
    };
    for association in [Association::default(), Association::Vote] {
        let config = LearnerConfig {
            association,
            ..LearnerConfig::default()
        };
        let mut l = Learner::new(&config).expect("default config is valid");
        for k in 0..1500u32 {
            let mut s = near_right;
            s[5] += f64::from(k % 7) * 10.0;
            let e = Example {
                sensors: s,
                action: Action {
                    left: 16.0,
                    right: 13.0,
                },
            };
            l.learn(&e).expect("finite example");
        }
        for _ in 0..60 {
            l.learn(&Example {
                sensors: wall_ahead,
                action: turn_left,
            })
            .expect("finite example");
        }
        let a = l.act(&wall_ahead);
        assert!(
            (a.left - turn_left.left).abs() < 3.0 && (a.right - turn_left.right).abs() < 3.0,
            "{association:?}: late situation gets {a:?}"
        );
        let b = l.act(&near_right);
        assert!(
            b.left > b.right,
            "{association:?}: the old habit survives: {b:?}"
        );
    }
}

/// Later corrections overturn an earlier habit with the default association, not with the
/// plain vote: the reason the default was chosen.
#[test]
fn recent_corrections_overturn_an_earlier_habit() {
    use coherence_learn::Association;
    let s = [0.0, 0.0, 0.0, 200.0, 500.0, 800.0, 0.0, 0.0];
    let (habit, fix) = (
        Action {
            left: 18.0,
            right: 18.0,
        },
        Action {
            left: 8.0,
            right: 18.0,
        },
    );
    let acts = |association| {
        let config = LearnerConfig {
            association,
            ..LearnerConfig::default()
        };
        let mut l = Learner::new(&config).expect("default config is valid");
        for _ in 0..200 {
            l.learn(&Example {
                sensors: s,
                action: habit,
            })
            .expect("finite example");
        }
        for _ in 0..40 {
            l.learn(&Example {
                sensors: s,
                action: fix,
            })
            .expect("finite example");
        }
        l.act(&s)
    };
    let recent = acts(Association::default());
    assert!(recent.left < 12.0, "the correction should win: {recent:?}");
    let vote = acts(Association::Vote);
    assert!(vote.left > 14.0, "the vote keeps the habit: {vote:?}");
}
