//! Tabs come and go: a thousand WebSocket sessions opened and closed one after another
//! (every 50th drives long enough to be recorded) leave `coherence serve` holding as many
//! file descriptors as it did after the first.

use std::path::Path;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

use crate::common::scratch;
use crate::serve::serve;

fn open_fds(pid: u32) -> usize {
    std::fs::read_dir(format!("/proc/{pid}/fd")).map_or(0, |d| d.count())
}

/// One tab: waits for its session, drives `ticks` ticks, closes.
async fn tab(url: &str, ticks: usize) {
    let (mut ws, _) = tokio_tungstenite::connect_async(url)
        .await
        .expect("tab connects");
    let text = |t: &str| Message::Text(t.to_string().into());
    let mut seen = 0;
    let mut started = false;
    while let Ok(Some(Ok(m))) = tokio::time::timeout(Duration::from_secs(10), ws.next()).await {
        let Message::Text(m) = m else { continue };
        if m.as_str().starts_with(r#"{"type":"hello""#) {
            if ticks == 0 {
                break;
            }
            if !started {
                started = true;
                ws.send(text(r#"{"type":"start","mode":"interactive"}"#))
                    .await
                    .expect("start");
            }
        }
        if m.as_str().starts_with(r#"{"type":"tick""#) {
            seen += 1;
            if seen >= ticks {
                break;
            }
            ws.send(text(r#"{"type":"stick","forward":0.8,"turn":-0.2}"#))
                .await
                .expect("stick");
        }
    }
    let _ = ws.close(None).await;
}

#[test]
fn a_thousand_tabs_opened_and_closed_leave_the_descriptor_count_where_it_started() {
    if !Path::new("/proc/self/fd").exists() {
        println!("skipped: no /proc to count descriptors in");
        return;
    }
    let dir = scratch("tabs");
    let served = serve(&dir, &dir.join("recordings"));
    let pid = served.child.id();
    let url = served.ws_url();
    let runtime = crate::common::runtime();
    // The first tab's session (and a recording) set up what the server keeps for good.
    runtime.block_on(tab(&url, 12));
    let settle = |limit: usize| {
        let deadline = Instant::now() + Duration::from_secs(10);
        while open_fds(pid) > limit && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(50));
        }
        open_fds(pid)
    };
    // Measured once the first recording is finished (its session.json loses its status).
    let first_done = Instant::now() + Duration::from_secs(10);
    while Instant::now() < first_done {
        let about = std::fs::read_dir(dir.join("recordings"))
            .ok()
            .and_then(|mut d| d.next())
            .and_then(|e| e.ok())
            .and_then(|e| std::fs::read_to_string(e.path().join("session.json")).ok())
            .unwrap_or_default();
        if !about.is_empty() && !about.contains(r#""status""#) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let start = open_fds(pid);
    runtime.block_on(async {
        for i in 1..1000 {
            tab(&url, if i % 50 == 0 { 12 } else { 0 }).await;
        }
    });
    let end = settle(start);
    assert!(
        end <= start,
        "{start} descriptors after the first tab, {end} after 1000"
    );
    let recorded = std::fs::read_dir(dir.join("recordings")).map_or(0, |d| d.count());
    assert_eq!(recorded, 20, "every driven tab was recorded");
    println!("descriptors: {start} after the first tab, {end} after 1000 tabs");
}
