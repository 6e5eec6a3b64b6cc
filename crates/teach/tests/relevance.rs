//! A relevance-weighted learner in a session: its weights come from the teleoperation lap's
//! readings as the learner saw them, and a replay of the recorded ticks relearns it exactly.

use coherence_learn::{NoiseCase, Relevance};
use coherence_teach::{preset, replay, run_session, Behavior, SessionConfig, SyntheticTeacher};

fn session(case: NoiseCase) -> coherence_teach::Session {
    let mut config = SessionConfig::new(Behavior::WallFollowing, case, 5);
    config.laps = 1;
    config.learner.relevance = Relevance::Smoothness;
    let mut teacher = SyntheticTeacher::new(Behavior::WallFollowing, preset::INTERMEDIATE);
    run_session(&config, &mut teacher, &mut |_, _| {}).unwrap()
}

#[test]
fn case_2_noise_is_weighted_out_and_the_replay_relearns_it() {
    let s = session(NoiseCase::Case2);
    let w = s.learner.sensor_weights();
    // i.i.d. U(0, 1024) over a lap of several hundred ticks: |r₁| within a few 1/√n.
    for i in 3..6 {
        assert!(w[i] < 0.15, "noise sensor {}: {w:?}", i + 1);
    }
    // The right-hand sensor the case leaves clean sees the wall being followed.
    assert!(w[6] > 0.5, "sensor 7: {w:?}");
    let replayed = replay(&s.config, s.ticks.clone(), &s.laps).unwrap();
    assert_eq!(replayed.learner.sensor_weights(), w);
    assert_eq!(replayed.monitor.points(), s.monitor.points());
}

#[test]
fn clean_sensors_keep_most_of_their_weight() {
    let w = session(NoiseCase::Case1).learner.sensor_weights();
    for i in 3..7 {
        assert!(w[i] > 0.5, "sensor {}: {w:?}", i + 1);
    }
}
