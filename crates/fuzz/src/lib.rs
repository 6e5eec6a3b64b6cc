//! Structure-aware fuzzing on stable Rust: proptest generators that build inputs the way a
//! careless user or a broken file would (mostly well-formed, with one part wrong), run against
//! the real parsers, which must answer every input with a value or an error, never a panic.
//!
//! Coverage-guided fuzzers (cargo-fuzz, libFuzzer) need nightly; these targets run as ordinary
//! tests instead. In CI each target runs a fixed number of cases from a fixed seed, so a
//! failure reproduces; `scripts/fuzz.sh SECONDS` sets `COHERENCE_FUZZ_SECONDS` and each target
//! then runs for that long from a seed taken from the clock, printing how many inputs it ran.
//! Every crash found becomes a named regression test beside the target; `COHERENCE_FUZZ_SEED`
//! (hex, as printed) replays a timed run.
//!
//! ```
//! use proptest::prelude::*;
//! let runs = coherence_fuzz::explore("even squares", (0u32..1000).prop_map(|x| 2 * x), |x| {
//!     prop_assert_eq!((x * x) % 2, 0);
//!     Ok(())
//! });
//! assert!(runs > 0);
//! ```
#![deny(missing_docs)]

use std::time::{Duration, Instant};

use proptest::strategy::Strategy;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

/// Cases each target runs in an ordinary test run: enough to cover every branch of the
/// generators several times, few enough that all targets together take seconds.
pub const CI_CASES: u32 = 2_000;

/// Runs `check` on inputs from `strategy`: [`CI_CASES`] from a fixed seed, or for
/// `COHERENCE_FUZZ_SECONDS` seconds from a clock seed when that is set. Panics with the
/// smallest failing input proptest finds; returns the number of inputs run.
pub fn explore<S, F>(name: &str, strategy: S, check: F) -> u64
where
    S: Strategy,
    S::Value: std::fmt::Debug,
    F: Fn(S::Value) -> Result<(), TestCaseError>,
{
    let budget = std::env::var("COHERENCE_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0);
    // COHERENCE_FUZZ_SEED replays a failure that a timed run reported.
    let fixed = std::env::var("COHERENCE_FUZZ_SEED")
        .ok()
        .and_then(|s| u64::from_str_radix(s.trim_start_matches("0x"), 16).ok());
    let seed = match (fixed, budget) {
        (Some(s), _) => s,
        (None, Some(_)) => clock_seed(),
        (None, None) => 0x00C0_FFEE,
    };
    let batch = match budget {
        Some(_) => 10_000,
        None => CI_CASES,
    };
    let config = Config {
        cases: batch,
        failure_persistence: None,
        ..Config::default()
    };
    let start = Instant::now();
    let deadline = budget.map(|s| start + Duration::from_secs_f64(s));
    let mut runs = 0u64;
    // A runner counts its successes across calls, so each batch gets a new one with the next
    // seed.
    for round in 0u64.. {
        let mut seed_bytes = [0u8; 32];
        seed_bytes[..8].copy_from_slice(&seed.to_le_bytes());
        seed_bytes[8..16].copy_from_slice(&round.to_le_bytes());
        let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes);
        let mut runner = TestRunner::new_with_rng(config.clone(), rng);
        if let Err(e) = runner.run(&strategy, &check) {
            panic!("fuzz target {name} (seed {seed:#x}, round {round}) failed: {e}");
        }
        runs += u64::from(batch);
        match deadline {
            Some(d) if Instant::now() < d => continue,
            _ => break,
        }
    }
    eprintln!(
        "fuzz {name}: {runs} inputs, 0 failures, {:.1} s (seed {seed:#x})",
        start.elapsed().as_secs_f64()
    );
    runs
}

fn clock_seed() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(1)
}

/// `n` inputs from `strategy`, from a fixed seed: for checking that a generator makes the
/// inputs a target needs (a fuzzer whose inputs are all rejected tests only the first check).
pub fn sample<S: Strategy>(strategy: &S, n: usize) -> Vec<S::Value> {
    use proptest::strategy::ValueTree;
    let mut runner = TestRunner::deterministic();
    (0..n)
        .filter_map(|_| strategy.new_tree(&mut runner).ok().map(|t| t.current()))
        .collect()
}
