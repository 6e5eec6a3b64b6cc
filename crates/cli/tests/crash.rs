//! A teaching session survives its server being killed (SIGKILL, as a crash, an OOM kill or
//! a power cut would): the recording reads in our reader and the official Python one up to
//! its last second, the CSV tables hold every tick to then, `session.json` says the session
//! never finished, and `coherence recover` makes the recording whole.

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use crate::common::{other_side, run_ok, run_script, scratch};
use crate::serve::{serve, the_session};

/// Data rows of the CSV file at `path` (0 while it does not exist).
fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().count().saturating_sub(1))
}

/// Drives one tab with a held stick until `examples.csv` of its session holds `ticks` rows,
/// then kills the server while the stick is still held. Returns the session folder.
async fn drive_until_killed(dir: &Path, record: &Path, ticks: usize) -> std::path::PathBuf {
    let mut served = serve(dir, record);
    let url = served.ws_url();
    let (ws, _) = tokio_tungstenite::connect_async(url.as_str())
        .await
        .expect("the tab connects");
    let (mut tx, mut rx) = ws.split();
    // The server's messages are drained so that it never waits on this tab.
    tokio::spawn(async move { while rx.next().await.is_some() {} });
    let send = |text: &str| Message::Text(text.to_string().into());
    tx.send(send(r#"{"type":"start","mode":"interactive"}"#))
        .await
        .expect("start");
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut examples = None;
    while Instant::now() < deadline {
        // A keyboard teacher: forward with a slight turn, resent at 20 Hz.
        let stick = r#"{"type":"stick","forward":1.0,"turn":-0.3}"#;
        tx.send(send(stick)).await.expect("stick");
        tokio::time::sleep(Duration::from_millis(50)).await;
        if examples.is_none() {
            examples = std::fs::read_dir(record)
                .ok()
                .and_then(|mut d| d.next())
                .and_then(|e| e.ok())
                .map(|e| e.path().join("examples.csv"));
        }
        if examples.as_deref().is_some_and(|p| rows(p) >= ticks) {
            break;
        }
    }
    served.child.kill().expect("SIGKILL");
    let _ = served.child.wait();
    assert!(
        examples.as_deref().is_some_and(|p| rows(p) >= ticks),
        "the session's examples.csv reached {ticks} rows within 60 s"
    );
    the_session(record)
}

#[test]
fn a_killed_server_leaves_a_recording_that_reads_and_recovers() {
    let dir = scratch("crash");
    let record = dir.join("recordings");
    let runtime = crate::common::runtime();
    // 70 ticks flushed: 7 s of driving at 10 Hz.
    let session = runtime.block_on(drive_until_killed(&dir, &record, 70));
    let mcap = session.join("session.mcap");
    let bytes = std::fs::read(&mcap).expect("the recording exists");
    let rec = coherence_record::read_recording(&bytes).expect("the cut recording reads");
    assert!(!rec.complete, "SIGKILL leaves no summary");
    assert!(rec.ticks.len() >= 70, "{} ticks read back", rec.ticks.len());
    let about = std::fs::read_to_string(session.join("session.json")).expect("session.json");
    assert!(about.contains(r#""status": "recording""#), "{about}");
    assert!(rows(&session.join("examples.csv")) >= 70);
    assert!(
        rows(&session.join("mqe.csv")) > 0,
        "the held stick taught examples"
    );

    if let Some(python) = other_side("COHERENCE_MCAP_PYTHON", "the official Python reader check") {
        let what = "official Python MCAP readers on the cut file";
        let text = run_script(Command::new(python), "check_cut_mcap.py", &mcap, what);
        let got: serde_json::Value = serde_json::from_str(&text).expect("the script's JSON");
        assert!(got["pose_seconds"].as_f64() >= Some(5.0), "{got}");
        assert_eq!(got["messages"], got["streamed_messages"], "{got}");
        println!("official readers on the cut recording: {got}");
    }

    let mcap_arg = mcap.to_str().expect("utf-8 path");
    let replayed = run_ok(&dir, &["replay", mcap_arg]);
    let text = String::from_utf8_lossy(&replayed.stdout);
    assert!(text.contains("it was cut off"), "{text}");
    // The folder as the crash left it analyses too, and says what it is.
    let folder = session.to_str().expect("utf-8 path");
    let analyzed = run_ok(&dir, &["analyze", folder, "--out", "analyzed-folder"]);
    let said = String::from_utf8_lossy(&analyzed.stderr);
    assert!(said.contains("still being recorded"), "{said}");
    let analyzed = run_ok(&dir, &["analyze", mcap_arg, "--out", "analyzed-cut"]);
    let said = String::from_utf8_lossy(&analyzed.stderr);
    assert!(said.contains("the recording was cut off"), "{said}");
    let summary = std::fs::read_to_string(dir.join("analyzed-cut/summary.json")).expect("summary");
    assert!(summary.contains("input_notes"), "{summary}");
    let recovered = run_ok(&dir, &["recover", mcap_arg, "--out", "recovered"]);
    let text = String::from_utf8_lossy(&recovered.stdout);
    assert!(text.contains("cut off before its summary"), "{text}");
    let whole = std::fs::read(dir.join("recovered/session.mcap")).expect("recovered file");
    assert!(mcap::Summary::read(&whole).expect("summary").is_some());
    let back = coherence_record::read_recording(&whole).expect("reads");
    assert!(back.complete);
    assert_eq!(back.ticks, rec.ticks);
    let about = std::fs::read_to_string(dir.join("recovered/session.json")).expect("json");
    assert!(about.contains(r#""status": "recovered""#), "{about}");
    let analyzed = run_ok(&dir, &["analyze", "recovered", "--out", "analyzed"]);
    let said = String::from_utf8_lossy(&analyzed.stderr);
    assert!(said.contains("rebuilt by `coherence recover`"), "{said}");
    assert!(dir.join("analyzed/summary.json").exists());
}
