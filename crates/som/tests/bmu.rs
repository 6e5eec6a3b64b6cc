//! The best-matching-unit search takes roots only where they matter, yet answers exactly as
//! comparing every node's distance would, ties included.

use coherence_som::{distance, Som, SomParams};
use proptest::prelude::*;

/// A map with the given weights (from a small pool of values, so nodes and distances tie).
fn map(width: usize, height: usize, dim: usize, weights: &[f64]) -> Som {
    let json = serde_json::json!({
        "params": SomParams::with_grid(width, height),
        "dim": dim,
        "steps": 0,
        "weights": weights.chunks_exact(dim).collect::<Vec<_>>(),
    });
    match Som::from_json(&json.to_string()) {
        Ok(m) => m,
        Err(e) => panic!("test map: {e}"),
    }
}

/// The definition: every node's distance, the first smallest wins; likewise the second.
fn reference(som: &Som, x: &[f64]) -> ((usize, f64), (usize, f64)) {
    let mut best = (0, f64::INFINITY);
    let mut second = (usize::MAX, f64::INFINITY);
    for i in 0..som.nodes() {
        let d = distance(som.node(i), x);
        if d < best.1 {
            second = best;
            best = (i, d);
        } else if d < second.1 {
            second = (i, d);
        }
    }
    (best, second)
}

fn pooled() -> impl Strategy<Value = f64> {
    prop_oneof![
        (0u8..5).prop_map(|k| f64::from(k) * 0.25),
        (0.0f64..1.0),
        (0u8..3).prop_map(|k| 0.1 + f64::from(k) * 1e-17),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn bmu_and_best_two_equal_the_definition(
        // Small maps, and maps of more than one chunk of 64 nodes, so that ties fall
        // within a chunk and across two.
        (width, height, dim) in prop_oneof![
            (1usize..5, 1usize..5, 1usize..5),
            (8usize..13, 6usize..13, 1usize..4),
        ],
        seed in prop::collection::vec(pooled(), 100),
        points in prop::collection::vec(prop::collection::vec(pooled(), 4), 1..20),
    ) {
        let nodes = width * height;
        let weights: Vec<f64> = (0..nodes * dim).map(|k| seed[k % seed.len()]).collect();
        let som = map(width, height, dim, &weights);
        for p in &points {
            let x = &p[..dim];
            let want = reference(&som, x);
            prop_assert_eq!(som.bmu(x), want.0);
            prop_assert_eq!(som.best_two(x), want);
        }
    }
}
