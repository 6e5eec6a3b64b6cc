//! MCAP replay input: a real recording of a short session (written by the server's recorder
//! through the same `SessionRun` the server steps), then bytes flipped, ranges cut out or
//! repeated, or the file cut off. `read_recording` returns a recording or an error, never a
//! panic; a recording it accepts replays through the learner to a result or an error.

use std::io::Cursor;
use std::sync::OnceLock;

use coherence_learn::NoiseCase;
use coherence_teach::mcap_record::{config_from_info, read_recording, session_info, McapRecorder};
use coherence_teach::{
    preset, replay, Behavior, SessionConfig, SessionRun, SyntheticTeacher, Teacher,
};
use proptest::prelude::*;

/// One lap of a synthetic teacher, recorded once for all cases.
fn recording() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let mut config = SessionConfig::new(Behavior::WallFollowing, NoiseCase::Case4, 3);
        config.laps = 1;
        let mut teacher = SyntheticTeacher::new(Behavior::WallFollowing, preset::NOVICE);
        let mut run = SessionRun::new(&config).expect("the default session is valid");
        let info = session_info(&config, "fuzz");
        let mut rec =
            McapRecorder::new(Cursor::new(Vec::new()), &info, 0).expect("a recorder in memory");
        // A few hundred ticks are enough to hold every record kind and several chunks.
        for _ in 0..300 {
            if run.done() {
                break;
            }
            let stick = run.decide(&mut teacher);
            let step = run
                .step_marked(stick, teacher.correcting())
                .expect("a session step");
            rec.tick(&step, stick).expect("recording a tick");
        }
        rec.finish().expect("finishing the recording").into_inner()
    })
}

#[derive(Debug, Clone)]
enum Damage {
    Flip(usize, u8),
    CutOut(usize, usize),
    Repeat(usize, usize),
    Truncate(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(p, v)| Damage::Flip(p, v)),
        1 => (any::<usize>(), 1usize..64).prop_map(|(p, n)| Damage::CutOut(p, n)),
        1 => (any::<usize>(), 1usize..64).prop_map(|(p, n)| Damage::Repeat(p, n)),
        1 => any::<usize>().prop_map(Damage::Truncate),
    ]
}

fn damaged(damages: &[Damage]) -> Vec<u8> {
    let mut b = recording().to_vec();
    for d in damages {
        let n = b.len().max(1);
        match *d {
            Damage::Flip(p, v) => {
                if let Some(x) = b.get_mut(p % n) {
                    *x = v;
                }
            }
            Damage::CutOut(p, len) => {
                let at = p % n;
                let end = (at + len).min(b.len());
                b.drain(at..end);
            }
            Damage::Repeat(p, len) => {
                let at = p % n;
                let end = (at + len).min(b.len());
                let copy = b[at..end].to_vec();
                b.splice(at..at, copy);
            }
            Damage::Truncate(p) => b.truncate(p % n),
        }
    }
    b
}

#[test]
fn mcap_replay_input_never_panics() {
    coherence_fuzz::explore("mcap", prop::collection::vec(damage(), 1..4), |damages| {
        let bytes = damaged(&damages);
        if let Ok(rec) = read_recording(&bytes) {
            if let Ok(config) = config_from_info(&rec.info) {
                let _ = replay(&config, rec.ticks, &rec.laps);
            }
        }
        Ok(())
    });
}

#[test]
fn the_undamaged_recording_reads_and_replays() {
    let rec = read_recording(recording()).expect("the recording reads back");
    assert!(rec.complete && rec.ticks.len() == 300);
    let config = config_from_info(&rec.info).expect("its settings read back");
    assert!(replay(&config, rec.ticks, &rec.laps).is_ok());
}

/// Found by this target: one byte set to 14 made the `mcap` crate's linear reader subtract
/// past zero and panic. `read_recording` now reports such a file as damaged.
#[test]
fn regression_one_flipped_byte_made_the_mcap_reader_panic() {
    let bytes = damaged(&[Damage::Flip(6658849374130597979, 14)]);
    assert!(std::panic::catch_unwind(|| read_recording(&bytes).map(|_| ())).is_ok());
}
