//! Session records: same seed, same bytes; CSV shapes.

use coherence_learn::NoiseCase;
use coherence_teach::{preset, record, run_session, Behavior, SessionConfig, SyntheticTeacher};

fn csvs(seed: u64, behavior: Behavior) -> [Vec<u8>; 3] {
    let mut config = SessionConfig::new(behavior, NoiseCase::Case4, seed);
    config.laps = 2;
    let mut teacher = SyntheticTeacher::new(behavior, preset::NOVICE);
    let s = run_session(&config, &mut teacher, &mut |_, _| {}).unwrap();
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    record::write_examples(&s, &mut a).unwrap();
    record::write_mqe(&s, &mut b).unwrap();
    record::write_laps(&s, &mut c).unwrap();
    [a, b, c]
}

#[test]
fn same_seed_gives_identical_records() {
    for behavior in [Behavior::WallFollowing, Behavior::Wandering] {
        assert_eq!(csvs(5, behavior), csvs(5, behavior));
        assert_ne!(csvs(5, behavior)[0], csvs(6, behavior)[0]);
    }
}

#[test]
fn records_have_their_documented_columns() {
    let [examples, mqe, laps] = csvs(3, Behavior::Wandering);
    let head = |b: &[u8]| {
        String::from_utf8_lossy(b)
            .lines()
            .next()
            .unwrap_or_default()
            .to_string()
    };
    assert_eq!(
        head(&examples),
        coherence_record::columns::EXAMPLES.join(",")
    );
    assert_eq!(head(&mqe), "p,lap,mqe_sensor,mqe_action");
    assert_eq!(
        head(&laps),
        "lap,interventions,examples,prediction_sensor,prediction_action,lap_time_s,mean_wall_distance_mm,collisions,finished"
    );
    let rows = String::from_utf8_lossy(&laps).lines().count();
    assert_eq!(
        rows, 4,
        "header + teleoperation period + 2 interactive periods"
    );
    // Wandering periods are 600 ticks each.
    assert_eq!(
        String::from_utf8_lossy(&examples).lines().count(),
        1 + 3 * 600
    );
}

#[test]
fn session_json_names_the_settings_and_who_taught() {
    let dir = std::env::temp_dir().join(format!("coherence-teach-about-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut config = SessionConfig::new(Behavior::Wandering, NoiseCase::Case3, 9);
    config.feed_teleop = true;
    let read = || -> serde_json::Value {
        serde_json::from_slice(&std::fs::read(dir.join("session.json")).unwrap()).unwrap()
    };
    record::write_session_json(
        &dir,
        &config,
        record::TaughtBy::Synthetic { expertise: 0.5 },
    )
    .unwrap();
    let v = read();
    assert_eq!(v["behavior"], "wandering");
    assert_eq!(v["case"], 3);
    assert_eq!(v["seed"], 9);
    assert_eq!(v["laps"], 10);
    assert_eq!(v["feed_teleop"], true);
    assert_eq!(v["arena"], "paper");
    assert_eq!(v["source"], "coherence teach");
    assert_eq!(v["expertise"], 0.5);
    assert!(v.get("teacher").is_none());
    record::write_session_json(&dir, &config, record::TaughtBy::Person { name: "ada" }).unwrap();
    let v = read();
    assert_eq!(
        (v["source"].as_str(), v["teacher"].as_str()),
        (Some("coherence serve"), Some("ada"))
    );
    assert!(v.get("expertise").is_none());
    let _ = std::fs::remove_dir_all(&dir);
}
