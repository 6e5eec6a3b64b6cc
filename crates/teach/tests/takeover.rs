//! A learner that teaches the robot's own ticks before a takeover: the session learns more
//! examples than the teacher held ticks, every extra one at a takeover with its command, and
//! a replay of the recorded ticks, or of the session's MCAP recording, relearns it exactly.

use std::io::Cursor;

use coherence_learn::{Memory, NoiseCase, Takeover};
use coherence_teach::mcap_record::{config_from_info, read_recording, session_info, McapRecorder};
use coherence_teach::{
    preset, replay, run_session, Behavior, Session, SessionConfig, SessionRun, SyntheticTeacher,
    Teacher, TeacherKind, TeacherParams,
};

fn config(takeover: Takeover) -> SessionConfig {
    let mut config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case1, 7);
    config.laps = 2;
    config.learner.memory = Memory::Odometry;
    config.learner.takeover = takeover;
    config
}

fn teacher() -> SyntheticTeacher {
    SyntheticTeacher::of_kind(
        TeacherKind::BySight,
        Behavior::WallFollowing,
        preset::INTERMEDIATE,
        TeacherParams::default(),
    )
}

fn session(takeover: Takeover) -> Session {
    run_session(&config(takeover), &mut teacher(), &mut |_, _| {}).unwrap()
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
    // One MQE point per tick held, after its examples, as a recording holds them.
    assert_eq!(s.monitor.points().len(), held);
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
    // What `teach` prints counts the ticks held as the files do, and names the extra apart.
    let said = coherence_teach::record::summary(&s);
    let expected = format!("{held} examples (and {extra} of the robot's own ticks before");
    assert!(said.starts_with(&expected), "{said}");
    let plain = coherence_teach::record::summary(&without);
    assert!(plain.starts_with(&format!("{held} examples, ")), "{plain}");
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

#[test]
fn a_recording_of_it_replays_to_the_same_mqe() {
    let config = config(Takeover::Backfill { ticks: 3 });
    let mut teacher = teacher();
    let mut run = SessionRun::new(&config).unwrap();
    let mut rec = McapRecorder::new(
        Cursor::new(Vec::new()),
        &session_info(&config, "synthetic"),
        0,
    )
    .unwrap();
    while !run.done() {
        let stick = run.decide(&mut teacher);
        let step = run.step_marked(stick, teacher.correcting()).unwrap();
        rec.tick(&step, stick).unwrap();
    }
    let session = run.finish();
    let read = read_recording(&rec.finish().unwrap().into_inner()).unwrap();
    assert_eq!(read.mqe, session.monitor.points());
    let recorded = config_from_info(&read.info).unwrap();
    assert_eq!(recorded.learner.takeover, config.learner.takeover);
    let replayed = replay(&recorded, read.ticks, &read.laps).unwrap();
    assert_eq!(replayed.monitor.points(), session.monitor.points());
    assert_eq!(replayed.learner.len(), session.learner.len());
}
