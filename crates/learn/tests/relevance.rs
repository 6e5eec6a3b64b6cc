//! The relevance option: weights set from observed readings at the first example, and no
//! change at all to the paper's learner.

use coherence_learn::{Action, Example, Learner, LearnerConfig, Relevance};

/// Case-2-like ticks: sensors 1–3 and 7–8 follow a wall passing by, 4–6 are white noise.
fn tick(t: u64) -> [f64; 8] {
    let wall = 400.0 + 300.0 * (t as f64 / 25.0).sin();
    let mut s = t.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut noise = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 1024.0
    };
    [
        wall,
        wall * 0.5,
        wall * 0.2,
        noise(),
        noise(),
        noise(),
        wall * 0.8,
        0.3 * wall,
    ]
}

fn example(t: u64) -> Example {
    Example {
        sensors: tick(t),
        action: Action {
            left: 5.0 + tick(t)[0] / 100.0,
            right: 5.0,
        },
    }
}

fn smooth() -> LearnerConfig {
    LearnerConfig {
        relevance: Relevance::Smoothness,
        ..LearnerConfig::default()
    }
}

#[test]
fn observed_noise_is_weighted_out_at_the_first_example() {
    let mut l = Learner::new(&smooth()).unwrap();
    for t in 0..800 {
        l.observe(&tick(t));
    }
    assert_eq!(l.sensor_weights(), [1.0; 8], "open until the first example");
    l.learn(&example(800)).unwrap();
    let w = l.sensor_weights();
    for i in [0, 1, 2, 6, 7] {
        assert!(w[i] > 0.99, "smooth sensor {}: {w:?}", i + 1);
    }
    for i in 3..6 {
        assert!(w[i] < 0.15, "noise sensor {}: {w:?}", i + 1);
    }
    for t in 0..800 {
        l.observe(&[1000.0 * (t % 2) as f64; 8]);
    }
    l.learn(&example(801)).unwrap();
    assert_eq!(l.sensor_weights(), w, "frozen once learning started");
}

#[test]
fn the_paper_learner_ignores_observed_readings_to_the_bit() {
    let mut plain = Learner::new(&LearnerConfig::default()).unwrap();
    let mut observing = Learner::new(&LearnerConfig::default()).unwrap();
    for t in 0..300 {
        observing.observe(&tick(t));
    }
    for t in 300..700 {
        let a = plain.learn(&example(t)).unwrap();
        let b = observing.learn(&example(t)).unwrap();
        assert_eq!(a.mqe_sensor.to_bits(), b.mqe_sensor.to_bits());
        assert_eq!(a.sensor_bmu, b.sensor_bmu);
    }
    assert_eq!(observing.sensor_weights(), [1.0; 8]);
    assert_eq!(plain.act(&tick(5)), observing.act(&tick(5)));
}

#[test]
fn weighted_noise_no_longer_splits_the_sensor_map() {
    // The same examples, the wall's distance alone deciding the action: with the noise
    // weighted out, examples of one wall distance share a node far more often.
    let run = |config: &LearnerConfig| {
        let mut l = Learner::new(config).unwrap();
        for t in 0..800 {
            l.observe(&tick(t));
        }
        for t in 800..1600 {
            l.learn(&example(t)).unwrap();
        }
        let probes: Vec<u64> = (2000..2200).collect();
        probes
            .iter()
            .map(|&t| (l.act(&tick(t)).left - example(t).action.left).abs())
            .sum::<f64>()
            / probes.len() as f64
    };
    let (plain, weighted) = (run(&LearnerConfig::default()), run(&smooth()));
    assert!(
        weighted < 0.5 * plain,
        "error {weighted} with relevance, {plain} without"
    );
}
