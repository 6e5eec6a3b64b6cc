//! Flag values the libraries refuse (ranges, finiteness, products) are usage errors: status 2,
//! one line naming the flag and what it expects, no panic, nothing written.

use crate::common::{run_in, scratch};

/// Runs `args` in a fresh folder and checks the refusal: status 2, one line of stderr that
/// starts with `error: FLAG` and holds `needle`, and no output folder.
fn refused(name: &str, args: &[&str], flag: &str, needle: &str) {
    let dir = scratch(&format!("flags-{name}"));
    std::fs::write(dir.join("d.csv"), "episode,s1,a1\n0,1,2\n0,2,3\n").expect("data");
    let out = run_in(&dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        err.starts_with(&format!("error: {flag}")),
        "{args:?} should name {flag}: {err}"
    );
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(
        err.lines().count() == 1 && !err.contains("panicked"),
        "{err}"
    );
    let written: Vec<_> = std::fs::read_dir(&dir)
        .expect("folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n != "d.csv")
        .collect();
    assert!(written.is_empty(), "{args:?} wrote {written:?}");
}

const ANALYZE: [&str; 8] = [
    "analyze",
    "d.csv",
    "--sensor-cols",
    "s1",
    "--action-cols",
    "a1",
    "--episode-col",
    "episode",
];

fn analyze_with<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = ANALYZE.to_vec();
    args.extend_from_slice(extra);
    args
}

#[test]
fn analyze_flags_are_checked_by_the_analyzer_config() {
    refused(
        "map-product",
        &analyze_with(&["--map", "300x300"]),
        "--map 300x300",
        "at most 65536 nodes",
    );
    refused(
        "map-syntax",
        &analyze_with(&["--map", "0x5"]),
        "--map 0x5",
        "WIDTHxHEIGHT",
    );
    refused(
        "mqe-every",
        &analyze_with(&["--mqe-every", "0"]),
        "--mqe-every 0",
        "at least 1",
    );
    refused(
        "stability",
        &analyze_with(&["--stability-seeds", "1000"]),
        "--stability-seeds 1000",
        "at most 100",
    );
    // A flag is refused before any input is read.
    refused(
        "before-input",
        &["analyze", "missing.csv", "--map", "1x0"],
        "--map 1x0",
        "WIDTHxHEIGHT",
    );
}

#[test]
fn teach_study_and_evolve_flags_are_checked_by_their_configs() {
    refused(
        "teach-laps",
        &["teach", "--laps", "0"],
        "--laps 0",
        "1 to 1000",
    );
    refused(
        "teach-laps-big",
        &["teach", "--laps", "5000"],
        "--laps 5000",
        "1 to 1000",
    );
    refused(
        "study-subjects",
        &["study", "--subjects", "0"],
        "--subjects 0",
        "1 to 10000",
    );
    refused(
        "study-laps",
        &["study", "--quick", "--laps", "1"],
        "--laps 1",
        "2 to 100",
    );
    refused(
        "study-shard",
        &["study", "--shard", "2/2"],
        "--shard 2/2",
        "0 ≤ K < N",
    );
    refused(
        "evolve-population",
        &["evolve", "--population", "2"],
        "--population 2",
        "4 to 10000",
    );
    refused(
        "evolve-generations",
        &["evolve", "--generations", "0"],
        "--generations 0",
        "1 to 10000",
    );
}

#[test]
fn bench_flags_are_checked_before_any_work() {
    refused(
        "bench-mqe-map",
        &["bench", "mqe", "--map", "1000x1000"],
        "--map 1000x1000",
        "at most 65536",
    );
    refused(
        "bench-mqe-n",
        &["bench", "mqe", "--n", "0"],
        "--n 0",
        "positive",
    );
    refused(
        "bench-analyze-rows",
        &["bench", "analyze", "--rows", "0"],
        "--rows 0",
        "at least 1",
    );
    refused(
        "bench-analyze-every",
        &["bench", "analyze", "--mqe-every", "0"],
        "--mqe-every 0",
        "at least 1",
    );
}
