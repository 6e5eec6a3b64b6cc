//! A full disk (a 64 KiB tmpfs): each command that writes an output folder exits with one
//! clear line and leaves nothing half-written, and a live session whose recording fills the
//! disk says so once and goes on unrecorded, its recording readable up to where it stopped.
//!
//! Mounting needs root (as on the CI machine); elsewhere the test says it was skipped.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use crate::common::{run_in, run_ok, scratch};
use crate::serve::serve;

/// A small tmpfs, unmounted when dropped.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(at: PathBuf) -> Option<Self> {
        std::fs::create_dir_all(&at).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
            .arg(&at)
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then_some(Self(at))
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn on_a_full_disk_commands_fail_cleanly_and_a_live_session_goes_on_unrecorded() {
    let dir = scratch("full-disk");
    let Some(disk) = SmallDisk::mount(dir.join("small")) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI is set but a tmpfs cannot be mounted: the full-disk test would be skipped"
        );
        println!("skipped: cannot mount a tmpfs here (needs root)");
        return;
    };
    let full = disk.0.clone();
    run_ok(&dir, &["teach", "--laps", "2", "--out", "sess"]);
    let fixture =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../analyze/tests/fixtures/lerobot-v3");
    let fixture = fixture.to_str().expect("utf-8 path");
    let out_in = |name: &str| full.join(name).to_str().expect("utf-8 path").to_string();
    let commands: [Vec<String>; 3] = [
        ["study", "--quick", "--out"]
            .map(String::from)
            .into_iter()
            .chain([out_in("study")])
            .collect(),
        ["analyze", fixture, "--out"]
            .map(String::from)
            .into_iter()
            .chain([out_in("analyzed")])
            .collect(),
        ["export", "sess", "--out"]
            .map(String::from)
            .into_iter()
            .chain([out_in("exported")])
            .collect(),
    ];
    for args in &commands {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = run_in(&dir, &args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{}: {err}", args[0]);
        let last = err.trim_end().lines().last().unwrap_or_default();
        assert!(
            last.starts_with("error: ") && last.contains("No space left on device"),
            "{}: {err}",
            args[0]
        );
        assert!(!err.contains("panicked"), "{err}");
        // The folder named is the one asked for, not its hidden staging folder.
        assert!(
            last.contains(args[args.len() - 1]) && !last.contains(".partial"),
            "{}: {last}",
            args[0]
        );
        assert!(
            entries(&full).is_empty(),
            "{}: left {:?}",
            args[0],
            entries(&full)
        );
    }

    // A live session records into the full disk until it is full.
    let runtime = crate::common::runtime();
    let record = full.join("recordings");
    let (said, ticks_after) = runtime.block_on(async {
        let served = serve(&dir, &record);
        let url = served.ws_url();
        let (mut ws, _) = tokio_tungstenite::connect_async(url.as_str())
            .await
            .expect("tab");
        let text = |t: &str| Message::Text(t.to_string().into());
        ws.send(text(r#"{"type":"start","mode":"interactive"}"#))
            .await
            .expect("start");
        let (mut said, mut ticks_after) = (Vec::new(), 0);
        let deadline = Instant::now() + Duration::from_secs(90);
        while Instant::now() < deadline && ticks_after < 20 {
            ws.send(text(r#"{"type":"stick","forward":1.0,"turn":-0.3}"#))
                .await
                .expect("stick");
            let Ok(Some(Ok(Message::Text(m)))) =
                tokio::time::timeout(Duration::from_secs(5), ws.next()).await
            else {
                continue;
            };
            if m.as_str().starts_with(r#"{"type":"error""#) {
                said.push(m.as_str().to_string());
            } else if m.as_str().starts_with(r#"{"type":"tick""#) && !said.is_empty() {
                ticks_after += 1;
            }
        }
        drop(served);
        (said, ticks_after)
    });
    assert_eq!(said.len(), 1, "one message about the recording: {said:?}");
    assert!(
        said[0].contains("not recorded") && said[0].contains("No space left"),
        "{}",
        said[0]
    );
    assert!(
        ticks_after >= 20,
        "the session went on: {ticks_after} ticks after the message"
    );
    let session = std::fs::read_dir(&record)
        .expect("record dir")
        .find_map(|e| e.ok().map(|e| e.path()))
        .expect("a session folder");
    let bytes = std::fs::read(session.join("session.mcap")).expect("the recording");
    let rec = coherence_record::read_recording(&bytes).expect("what was written reads back");
    assert!(!rec.ticks.is_empty(), "ticks before the disk filled");
}
