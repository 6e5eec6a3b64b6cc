//! What is written reads back as written: recordings, their settings, `session.json`.

use std::io::Cursor;

use coherence_learn::{LearnerConfig, MqePoint, NoiseParams};
use coherence_record::{
    read_recording, LapRecord, RecordError, RecordWriter, SessionDir, SessionInfo, SessionJson,
    TaughtBy, TickRow,
};

fn info() -> SessionInfo {
    SessionInfo {
        behavior: "wall-following".into(),
        case: 2,
        arena: "paper".into(),
        teacher: "ada".into(),
        seed: 7,
        laps: 3,
        feed_teleop: true,
        tick_s: 0.1,
        learner: LearnerConfig::default(),
        noise: NoiseParams::default(),
    }
}

fn tick(tick: u64) -> TickRow {
    TickRow {
        tick,
        lap: (tick / 3) as u32,
        x_mm: 0.1 * tick as f64,
        y_mm: -1.0 / 3.0,
        heading_rad: std::f64::consts::PI,
        sensors: [tick as f64 / 7.0; 8],
        left: 20.0,
        right: -3.25,
        under_control: tick % 2 == 0,
        correcting: tick % 4 == 0,
        collided: tick == 5,
        clearance_mm: 12.5,
    }
}

#[test]
fn a_recording_reads_back_as_written() {
    let mut w = RecordWriter::new(Cursor::new(Vec::new()), &info(), 0).unwrap();
    let ticks: Vec<TickRow> = (0..7).map(tick).collect();
    let point = MqePoint {
        p: 1,
        lap: 0,
        mqe_sensor: 0.25,
        mqe_action: 1e-17,
    };
    let lap = LapRecord {
        lap: 0,
        examples: 2,
        finished: true,
        ..LapRecord::default()
    };
    for t in &ticks {
        w.write_tick(t, (0.5, -0.5)).unwrap();
    }
    w.write(0, &point).unwrap();
    w.write(2, &lap).unwrap();
    let bytes = w.finish().unwrap().into_inner();
    let rec = read_recording(&bytes).unwrap();
    assert!(rec.complete);
    assert_eq!(rec.ticks, ticks);
    assert_eq!(rec.mqe, vec![point]);
    assert_eq!(rec.laps, vec![lap]);
    assert_eq!(rec.session().unwrap(), info());
}

#[test]
fn recordings_that_call_the_tick_dt_s_still_read() {
    let mut meta = info().to_metadata();
    let tick = meta.remove("tick_s").unwrap();
    meta.insert("dt_s".into(), tick);
    assert_eq!(SessionInfo::from_metadata(&meta).unwrap(), info());
    meta.insert("dt_s".into(), "0".into());
    let e = SessionInfo::from_metadata(&meta).unwrap_err().to_string();
    assert!(e.contains("tick_s"), "{e}");
}

#[test]
fn bad_settings_name_their_key() {
    for (key, value) in [
        ("case", "5"),
        ("seed", "-1"),
        ("laps", "x"),
        ("learner", "{"),
    ] {
        let mut meta = info().to_metadata();
        meta.insert(key.into(), value.into());
        match SessionInfo::from_metadata(&meta) {
            Err(RecordError::Field { field, .. }) => assert_eq!(field, key),
            other => panic!("{key}: {other:?}"),
        }
    }
}

fn scratch(name: &str) -> SessionDir {
    let dir = std::env::temp_dir().join(format!("coherence-record-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    SessionDir::new(dir)
}

#[test]
fn session_json_reads_back_and_a_broken_one_is_an_error_naming_it() {
    let dir = scratch("about");
    assert_eq!(SessionJson::read(&dir).unwrap(), None, "absent");
    let about = info().about();
    about.write(&dir).unwrap();
    let back = SessionJson::read(&dir).unwrap().unwrap();
    assert_eq!(back, about);
    assert_eq!(back.teacher.as_deref(), Some("ada"));
    assert_eq!(back.source.as_deref(), Some("coherence serve"));
    let synthetic = SessionJson::default().taught_by(TaughtBy::Synthetic { expertise: 0.5 });
    assert_eq!(synthetic.expertise, Some(0.5));
    for broken in ["{", r#"{"case": "two"}"#, r#"{"tick_s": -1}"#] {
        std::fs::write(dir.about(), broken).unwrap();
        let e = SessionJson::read(&dir).unwrap_err().to_string();
        assert!(e.contains("session.json"), "{broken}: {e}");
    }
    // A session.json that cannot be read (here: a folder in its place) is not "absent".
    std::fs::remove_file(dir.about()).unwrap();
    std::fs::create_dir(dir.about()).unwrap();
    let e = SessionJson::read(&dir).unwrap_err().to_string();
    assert!(
        e.contains("session.json") && e.contains("cannot read"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(dir.path());
}
