//! The incremental MQE equals the naive recomputation after every example.

use coherence_som::{Kernel, MqeTracker, NaiveMqe, Schedule, SomParams, Topology};
use proptest::prelude::*;

#[derive(Debug, Clone)]
enum Data {
    Uniform,
    /// Draws from a small pool, so points repeat exactly.
    Duplicates(usize),
    /// The same point every time.
    Constant,
    /// A thin curve in the space, like sensor readings along a path.
    Curve,
}

fn stream(kind: &Data, dim: usize, len: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407)
        | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let pool: Vec<Vec<f64>> = (0..8).map(|_| (0..dim).map(|_| next()).collect()).collect();
    (0..len)
        .map(|_| match kind {
            Data::Uniform => (0..dim).map(|_| next()).collect(),
            Data::Duplicates(p) => pool[(next() * *p as f64) as usize % pool.len()].clone(),
            Data::Constant => vec![0.25; dim],
            Data::Curve => {
                let t = next();
                (0..dim)
                    .map(|i| 0.5 + 0.4 * (3.0 * t + i as f64).sin() + 0.01 * next())
                    .collect()
            }
        })
        .collect()
}

fn schedule() -> impl Strategy<Value = Schedule> {
    prop_oneof![
        (0.05f64..=1.0).prop_map(|value| Schedule::Constant { value }),
        (0.1f64..=1.0, 0.001f64..0.1, 1.0f64..100.0).prop_map(|(start, end, half_life)| {
            Schedule::Harmonic {
                start,
                end,
                half_life,
            }
        }),
    ]
}

fn radius() -> impl Strategy<Value = Schedule> {
    prop_oneof![
        (0.3f64..3.0).prop_map(|value| Schedule::Constant { value }),
        (0.5f64..4.0, 0.2f64..1.0, 1.0f64..100.0).prop_map(|(start, end, half_life)| {
            Schedule::Harmonic {
                start,
                end,
                half_life,
            }
        }),
    ]
}

fn params() -> impl Strategy<Value = SomParams> {
    (
        1usize..7,
        1usize..7,
        prop_oneof![Just(Topology::Rectangular), Just(Topology::Hexagonal)],
        schedule(),
        radius(),
        prop_oneof![
            (0.5f64..3.0).prop_map(|truncate| Kernel::Gaussian { truncate }),
            Just(Kernel::Bubble)
        ],
        prop_oneof![Just(0.0), 0.0f64..0.2],
        any::<u64>(),
    )
        .prop_map(
            |(width, height, topology, learning_rate, radius, kernel, init_spread, seed)| {
                SomParams {
                    width,
                    height,
                    topology,
                    learning_rate,
                    radius,
                    kernel,
                    init_spread,
                    seed,
                }
            },
        )
}

fn data_kind() -> impl Strategy<Value = Data> {
    prop_oneof![
        Just(Data::Uniform),
        (1usize..8).prop_map(Data::Duplicates),
        Just(Data::Constant),
        Just(Data::Curve)
    ]
}

fn check_equal(
    p: SomParams,
    kind: Data,
    dim: usize,
    len: usize,
    seed: u64,
) -> Result<(), TestCaseError> {
    let config = p
        .validate()
        .map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut fast =
        MqeTracker::new(config.clone(), dim).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut slow = NaiveMqe::new(config, dim).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let rows = stream(&kind, dim, len, seed);
    for (p_ix, x) in rows.iter().enumerate() {
        let a = fast
            .train_one(x)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        let b = slow
            .train_one(x)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(a.bmu, b.bmu, "new example's BMU at p = {}", p_ix);
        prop_assert_eq!(fast.bmus(), slow.bmus(), "BMUs differ at p = {}", p_ix);
        let rel = (a.mqe - b.mqe).abs() / b.mqe.abs().max(1e-300);
        prop_assert!(
            rel <= 1e-9 || (a.mqe - b.mqe).abs() < 1e-15,
            "MQE {} vs naive {} at p = {}",
            a.mqe,
            b.mqe,
            p_ix
        );
    }
    // Examples travel between the nodes' member lists; each must still be found by its index.
    for (k, x) in rows.iter().enumerate() {
        prop_assert_eq!(fast.example(k), &x[..], "example {} lost its values", k);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn incremental_equals_naive_after_every_example(p in params(), kind in data_kind(), dim in 1usize..10, len in 1usize..160, seed in any::<u64>()) {
        check_equal(p, kind, dim, len, seed)?;
    }
}

#[test]
fn long_curve_stream_on_the_default_map() {
    // The default 10×10 map long enough for the schedules to reach their floors.
    check_equal(SomParams::default(), Data::Curve, 8, 3000, 7).unwrap();
}

#[test]
fn bmu_changes_are_reported() {
    let config = SomParams::with_grid(3, 3).validate().unwrap();
    let mut t = MqeTracker::new(config, 2).unwrap();
    let mut before = Vec::new();
    let mut seen_change = false;
    for k in 0..300 {
        let x = [((k * 7) % 13) as f64 / 13.0, ((k * 3) % 11) as f64 / 11.0];
        before.clear();
        before.extend_from_slice(t.bmus());
        t.train_one(&x).unwrap();
        for c in t.changes() {
            assert_eq!(before[c.example] as usize, c.from);
            assert_eq!(t.bmu_of(c.example), c.to);
            seen_change = true;
        }
        let unchanged = (0..before.len()).filter(|&i| !t.changes().iter().any(|c| c.example == i));
        for i in unchanged {
            assert_eq!(before[i], t.bmus()[i]);
        }
    }
    assert!(seen_change);
}

#[test]
fn mqe_grows_while_examples_are_novel_and_levels_off() {
    let config = SomParams::default().validate().unwrap();
    let mut t = MqeTracker::new(config, 2).unwrap();
    let mut mqe = Vec::new();
    for k in 0..2000 {
        let x = [
            ((k * 37) % 101) as f64 / 101.0,
            ((k * 53) % 97) as f64 / 97.0,
        ];
        mqe.push(t.train_one(&x).unwrap().mqe);
    }
    let early = mqe[199] - mqe[0];
    let late = mqe[1999] - mqe[1799];
    assert!(
        early > 0.0 && late < early,
        "early rise {early}, late rise {late}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Batches of any size end in the same state as the naive recomputation after the batch.
    #[test]
    fn batches_equal_naive_at_every_checkpoint(p in params(), kind in data_kind(), dim in 1usize..9, len in 1usize..200, batch in 1usize..40, seed in any::<u64>()) {
        let config = p.validate().map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut fast = MqeTracker::new(config.clone(), dim).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut slow = NaiveMqe::new(config, dim).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let rows: Vec<f64> = stream(&kind, dim, len, seed).concat();
        for chunk in rows.chunks(batch * dim) {
            let a = fast.train_batch(chunk).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let mut b = None;
            for x in chunk.chunks(dim) {
                b = Some(slow.train_one(x).map_err(|e| TestCaseError::fail(e.to_string()))?);
            }
            let b = b.unwrap_or(a);
            prop_assert_eq!(a.bmu, b.bmu);
            prop_assert_eq!(fast.bmus(), slow.bmus());
            let rel = (a.mqe - b.mqe).abs() / b.mqe.abs().max(1e-300);
            prop_assert!(rel <= 1e-9 || (a.mqe - b.mqe).abs() < 1e-15, "MQE {} vs naive {}", a.mqe, b.mqe);
        }
        for (k, x) in rows.chunks(dim).enumerate() {
            prop_assert_eq!(fast.example(k), x);
        }
    }
}
