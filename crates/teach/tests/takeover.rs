//! A learner that teaches the robot's own ticks before a takeover: the session learns more
//! examples than the teacher held ticks, every extra one at a takeover with its command, and
//! a replay of the recorded ticks relearns it exactly.

use coherence_learn::{Memory, NoiseCase, Takeover};
use coherence_teach::{
    preset, replay, run_session, Behavior, Session, SessionConfig, SyntheticTeacher, TeacherKind,
    TeacherParams,
};

fn session(takeover: Takeover) -> Session {
    let mut config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 7);
    config.laps = 2;
    config.learner.memory = Memory::Odometry;
    config.learner.takeover = takeover;
    let mut teacher = SyntheticTeacher::of_kind(
        TeacherKind::BySight,
        Behavior::WallFollowing,
        preset::INTERMEDIATE,
        TeacherParams::default(),
    );
    run_session(&config, &mut teacher, &mut |_, _| {}).unwrap()
}

#[test]
fn a_takeover_teaches_the_ticks_before_it_and_a_replay_relearns_them() {
    let ticks = 3;
    let s = session(Takeover::Backfill { ticks });
    let held = s
        .ticks
        .iter()
        .filter(|t| t.lap > 0 && t.under_control)
        .count();
    // A takeover: a held tick of an interactive lap after a tick the robot drove itself.
    let takeovers: Vec<usize> = (1..s.ticks.len())
        .filter(|&i| {
            let (t, prev) = (&s.ticks[i], &s.ticks[i - 1]);
            t.lap > 0 && t.under_control && !prev.under_control && prev.lap > 0
        })
        .collect();
    assert!(takeovers.len() > 3, "{} takeovers", takeovers.len());
    // Each takes the robot's own ticks before it, at most `ticks` and none of them held.
    let extra: usize = takeovers
        .iter()
        .map(|&i| {
            (1..=ticks)
                .take_while(|&k| k <= i && !s.ticks[i - k].under_control && s.ticks[i - k].lap > 0)
                .count()
        })
        .sum();
    assert!(extra > 0);
    assert_eq!(s.learner.len(), held + extra);
    assert_eq!(s.monitor.points().len(), held + extra);
    // The stick's share is the ticks held: the laps count those, not the extra examples.
    let counted: u32 = s
        .laps
        .iter()
        .filter(|l| l.lap > 0)
        .map(|l| l.examples)
        .sum();
    assert_eq!(counted as usize, held);
    let replayed = replay(&s.config, s.ticks.clone(), &s.laps).unwrap();
    assert_eq!(replayed.monitor.points(), s.monitor.points());
    // The option mattered to the replay: without it the same ticks relearn fewer examples.
    let mut plain = s.config.clone();
    plain.learner.takeover = Takeover::Off;
    let without = replay(&plain, s.ticks.clone(), &s.laps).unwrap();
    assert_eq!(without.learner.len(), held);
}

#[test]
fn off_teaches_the_ticks_held_only() {
    let s = session(Takeover::Off);
    let held = s
        .ticks
        .iter()
        .filter(|t| t.lap > 0 && t.under_control)
        .count();
    assert_eq!(s.learner.len(), held);
}
