//! `coherence teach` as a user runs it.

use crate::common::{is_png, other_side, run_in, run_ok, run_script, scratch, words};

#[test]
fn teach_writes_its_records_identically_for_the_same_seed() {
    let dir = scratch("teach");
    let args = |out: &'static str| {
        [
            "teach",
            "--case",
            "2",
            "--expertise",
            "novice",
            "--laps",
            "2",
            "--seed",
            "9",
            "--out",
            out,
        ]
    };
    run_ok(&dir, &args("a"));
    run_ok(&dir, &args("b"));
    for f in ["examples.csv", "mqe.csv", "laps.csv", "session.mcap"] {
        let x = std::fs::read(dir.join("a").join(f)).unwrap_or_default();
        assert!(!x.is_empty(), "{f} empty");
        assert_eq!(
            x,
            std::fs::read(dir.join("b").join(f)).unwrap_or_default(),
            "{f} differs between runs"
        );
    }
    assert!(is_png(&dir.join("a/path.png")));
    let laps = std::fs::read_to_string(dir.join("a/laps.csv")).unwrap_or_default();
    assert_eq!(laps.lines().count(), 4);
    let examples = std::fs::read_to_string(dir.join("a/examples.csv")).unwrap_or_default();
    assert!(examples.starts_with("tick,lap,x_mm,y_mm,heading_rad,s1,"));
}

#[test]
fn wandering_sessions_run_too() {
    let dir = scratch("teach-wander");
    run_ok(&dir, &words("teach --behavior wandering --laps 1 --out w"));
    assert!(dir.join("w/mqe.csv").exists());
}

#[test]
fn out_of_range_flags_are_rejected_by_clap() {
    let dir = scratch("teach-flags");
    for (flag, value, needle) in [
        ("--case", "5", "5"),
        ("--expertise", "2", "expertise"),
        ("--laps", "0", "0"),
        ("--behavior", "dancing", "dancing"),
    ] {
        let out = run_in(&dir, &["teach", flag, value]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flag} {value} should be a usage error"
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle) && !err.contains("panicked"), "{err}");
    }
    assert!(
        !dir.join("teach-out").exists(),
        "nothing written on bad flags"
    );
}

#[test]
fn teach_records_what_foxglove_draws() {
    let dir = scratch("teach-foxglove");
    run_ok(&dir, &words("teach --teacher by-sight --laps 1 --out f"));
    let mcap = dir.join("f/session.mcap");
    let bytes = std::fs::read(&mcap).unwrap_or_default();
    let rec = coherence_teach::mcap_record::read_recording(&bytes).expect("a recording");
    let examples = std::fs::read_to_string(dir.join("f/examples.csv")).unwrap_or_default();
    assert_eq!(rec.ticks.len() + 1, examples.lines().count());
    let Some(modules) = other_side(
        "COHERENCE_FOXGLOVE_NODE_MODULES",
        "the @mcap/core + @foxglove/schemas check (a node_modules with @mcap/core, \
         @mcap/nodejs, @foxglove/schemas and ajv)",
    ) else {
        return;
    };
    let mut node = std::process::Command::new("node");
    node.env("NODE_PATH", modules);
    let what = "@mcap/core + @foxglove/schemas";
    println!("{}", run_script(node, "check_foxglove.cjs", &mcap, what));
}

#[test]
fn a_replay_relearns_an_odometry_learner_from_its_recording() {
    // The recording holds readings and commands per tick and the learner's settings: the
    // odometry is rebuilt from them, so the relearned MQE is the recorded one to the bit
    // (without the odometry the sensor map would not even have the recorded dimensions).
    let dir = scratch("teach-odometry");
    let args = [
        "--teacher",
        "by-sight",
        "--memory",
        "odometry",
        "--laps",
        "1",
    ];
    run_ok(&dir, &[&["teach"], &args[..], &["--out", "odo"]].concat());
    let replayed = run_ok(&dir, &["replay", "odo/session.mcap"]);
    let text = String::from_utf8_lossy(&replayed.stdout);
    assert!(text.contains("MQE as recorded: yes"), "{text}");
}
