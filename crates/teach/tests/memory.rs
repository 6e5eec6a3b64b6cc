//! A learner with a memory in a session: the memory runs over every tick whoever drives, the
//! ticks record the readings and commands, and a replay rebuilds the percepts and relearns it
//! exactly.

use coherence_learn::{Memory, NoiseCase};
use coherence_teach::{
    preset, replay, run_session, Behavior, SessionConfig, SyntheticTeacher, TeacherKind,
    TeacherParams,
};

#[test]
fn a_replay_rebuilds_the_memory_from_the_recorded_readings() {
    // Odometry too: from the readings and the commands the ticks record.
    for (memory, teacher) in [
        (Memory::robot(), TeacherKind::Band),
        (Memory::Odometry, TeacherKind::BySight),
    ] {
        let mut config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 7);
        config.laps = 1;
        config.learner.memory = memory;
        let mut teacher = SyntheticTeacher::of_kind(
            teacher,
            Behavior::WallFollowing,
            preset::INTERMEDIATE,
            TeacherParams::default(),
        );
        let s = run_session(&config, &mut teacher, &mut |_, _| {}).unwrap();
        let replayed = replay(&s.config, s.ticks.clone(), &s.laps).unwrap();
        assert_eq!(replayed.monitor.points(), s.monitor.points(), "{memory:?}");
        // The memory mattered: the same ticks learned without it give other MQEs, so the
        // replay above could not pass by ignoring it.
        let mut plain = s.config.clone();
        plain.learner.memory = Memory::Off;
        let without = replay(&plain, s.ticks.clone(), &s.laps).unwrap();
        assert_ne!(without.monitor.points(), s.monitor.points(), "{memory:?}");
    }
}
