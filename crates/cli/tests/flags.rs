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

/// `ANALYZE` at the start of a case's command line stands for an analysis of `d.csv`.
const ANALYZE: &str = "analyze d.csv --sensor-cols s1 --action-cols a1 --episode-col episode";

/// Each case, a line: the command line, then after `=>` a phrase of what the flag expects.
/// The flag and its value are the command line's last two words, and the error starts with
/// them.
const CASES: &str = "
    ANALYZE --map 300x300 => at most 65536 nodes
    ANALYZE --map 0x5 => WIDTHxHEIGHT
    ANALYZE --mqe-every 0 => at least 1
    ANALYZE --stability-seeds 101 => at most 100
    analyze missing.csv --map 1x0 => WIDTHxHEIGHT
    teach --laps 0 => 1 to 1000
    teach --laps 5000 => 1 to 1000
    study --subjects 0 => 1 to 10000
    study --quick --laps 1 => 2 to 100
    study --shard 2/2 => 0 ≤ K < N
    evolve --population 2 => 4 to 10000
    evolve --generations 0 => 1 to 10000
    bench mqe --map 1000x1000 => at most 65536
    bench mqe --n 0 => positive
    bench analyze --rows 0 => at least 1
    bench analyze --mqe-every 0 => at least 1
    bench serve --clients 0 => at least 1
    bench serve --seconds 0 => more than 0
    bench serve --session-seconds 0 => more than 0
";

#[test]
fn flag_values_the_libraries_refuse_are_usage_errors_naming_the_flag() {
    let cases: Vec<&str> = CASES
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    assert_eq!(cases.len(), 19, "{CASES}");
    for (i, case) in cases.iter().enumerate() {
        let (line, needle) = case.split_once(" => ").expect("a case holds =>");
        let line = line.replacen("ANALYZE", ANALYZE, 1);
        let args: Vec<&str> = line.split_whitespace().collect();
        let flag = args[args.len() - 2..].join(" ");
        refused(&format!("case{i}"), &args, &flag, needle);
    }
}
