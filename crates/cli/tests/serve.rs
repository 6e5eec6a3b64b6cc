//! `coherence serve` end to end: the real binary on a free loopback port, the page in
//! headless Chromium driven over the DevTools protocol by keyboard, scripted gamepad and
//! on-screen stick; then the recording read back (our reader, the `mcap` crate's summary,
//! the official Python reader when `COHERENCE_MCAP_PYTHON` names a Python that has it),
//! `coherence replay` and `coherence analyze` on it, and SIGTERM finishing cleanly.
//!
//! With `COHERENCE_SCREENSHOTS=DIR` it also saves the page while teaching, at desktop and
//! phone width (`scripts/screenshots.sh`).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use crate::cdp::Browser;
use crate::common::{other_side, run_ok, run_script, scratch, Scratch};

pub(crate) struct Served {
    pub(crate) child: Child,
    pub(crate) url: String,
}

impl Served {
    /// The WebSocket a tab of the page connects to.
    pub(crate) fn ws_url(&self) -> String {
        let base = self.url.replace("http://", "ws://");
        format!("{}/ws", base.trim_end_matches('/'))
    }
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub(crate) fn serve(dir: &Path, record: &Path) -> Served {
    serve_with(dir, record, &[])
}

/// [`serve`] with more flags (a learner's: `--memory odometry`, …).
pub(crate) fn serve_with(dir: &Path, record: &Path, flags: &[&str]) -> Served {
    let mut child = Command::new(env!("CARGO_BIN_EXE_coherence"))
        .args(["serve", "--port", "0", "--record-dir"])
        .arg(record)
        .args(flags)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("coherence serve starts");
    let stdout = child.stdout.take().expect("piped stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let line = rx
        .recv_timeout(Duration::from_secs(30))
        .expect("serve prints its URL");
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://127.0.0.1:"))
        .unwrap_or_else(|| panic!("no loopback URL in {line:?}"))
        .to_string();
    // The rest of stdout (the shutdown line) is read after SIGTERM.
    std::thread::spawn(move || rx.into_iter().for_each(|l| println!("serve: {l}")));
    Served { child, url }
}

async fn hold_key(b: &mut Browser, keys: &[(&str, u32)], ms: u64) {
    for &(code, kc) in keys {
        b.key(code, kc, true).await;
    }
    tokio::time::sleep(Duration::from_millis(ms)).await;
    for &(code, kc) in keys {
        b.key(code, kc, false).await;
    }
}

async fn num(b: &mut Browser, expr: &str) -> f64 {
    b.eval(expr).await.as_f64().unwrap_or(f64::NAN)
}

pub(crate) fn the_session(record: &Path) -> PathBuf {
    let dirs: Vec<PathBuf> = std::fs::read_dir(record)
        .expect("record dir")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    assert_eq!(dirs.len(), 1, "one session folder: {dirs:?}");
    dirs[0].clone()
}

/// The server started in a scratch folder `name` (recording into its `recordings`), and a
/// browser on its page once the page has its session.
pub(crate) async fn page(name: &str) -> (Scratch, Served, Browser) {
    page_with(name, &[]).await
}

/// [`page`] of a server started with more `flags` ([`serve_with`]).
pub(crate) async fn page_with(name: &str, flags: &[&str]) -> (Scratch, Served, Browser) {
    let dir = scratch(name);
    let served = serve_with(&dir, &dir.join("recordings"), flags);
    let mut b = Browser::open(&served.url, 1280, 900).await;
    assert!(
        b.wait_until("window.coherence && window.coherence.mode === 'ready'", 20)
            .await,
        "the page connects and gets its session"
    );
    (dir, served, b)
}

#[test]
fn a_person_teaches_in_the_browser_and_the_session_is_recorded() {
    crate::common::runtime().block_on(teach_in_the_browser());
}

async fn teach_in_the_browser() {
    let (dir, served, mut b) = page("serve").await;
    let record = dir.join("recordings");

    // Interactive learning from the button, then drive with held keys: forward and right.
    b.click("b-interactive").await;
    assert!(b.wait_until("window.coherence.mode === 'running'", 5).await);
    hold_key(&mut b, &[("ArrowUp", 38), ("ArrowRight", 39)], 2500).await;
    hold_key(&mut b, &[("KeyW", 87)], 1000).await;
    let by_keys = num(&mut b, "window.coherence.teacherTicks").await;
    assert!(
        by_keys >= 20.0,
        "held keys drove for ≥ 2 s of ticks: {by_keys}"
    );
    // Released: control goes back to the robot.
    assert!(
        b.wait_until(
            "document.getElementById('control').textContent === 'the robot drives'",
            5
        )
        .await,
        "releasing the keys hands control back"
    );
    let robot_before = num(
        &mut b,
        "window.coherence.ticks - window.coherence.teacherTicks",
    )
    .await;
    tokio::time::sleep(Duration::from_millis(800)).await;
    let robot_after = num(
        &mut b,
        "window.coherence.ticks - window.coherence.teacherTicks",
    )
    .await;
    assert!(
        robot_after > robot_before + 3.0,
        "the robot drives itself after release"
    );

    // A gamepad (scripted: headless Chromium has none), pushed forward and left.
    b.eval(
        "navigator.getGamepads = () => [{ id: 'scripted', index: 0, connected: true, \
         mapping: 'standard', timestamp: performance.now(), axes: [-0.4, -0.9, 0, 0], buttons: [] }]; true",
    )
    .await;
    tokio::time::sleep(Duration::from_millis(1500)).await;
    b.eval("navigator.getGamepads = () => []; true").await;
    let by_pad = num(&mut b, "window.coherence.teacherTicks").await - by_keys;
    assert!(by_pad >= 8.0, "the gamepad drove: {by_pad} ticks");

    // The on-screen stick, dragged up and right with the mouse, then let go.
    let (x, y) = b.centre("stick").await;
    b.mouse("mousePressed", x, y).await;
    b.mouse("mouseMoved", x + 20.0, y - 45.0).await;
    tokio::time::sleep(Duration::from_millis(1500)).await;
    b.mouse("mouseReleased", x + 20.0, y - 45.0).await;
    let sources = b
        .eval("[...window.coherence.sources].sort().join(',')")
        .await;
    assert_eq!(sources, "gamepad,keyboard,stick", "all three inputs drove");
    let by_stick = num(&mut b, "window.coherence.teacherTicks").await - by_keys - by_pad;
    assert!(
        by_stick >= 8.0,
        "the on-screen stick drove: {by_stick} ticks"
    );
    if let Some(shots) = std::env::var_os("COHERENCE_SCREENSHOTS") {
        screenshots(&mut b, Path::new(&shots)).await;
    }

    // Examples were learned and the MQE chart has their points.
    tokio::time::sleep(Duration::from_millis(400)).await;
    let examples = num(&mut b, "window.coherence.examples").await;
    let points = num(
        &mut b,
        "Number(document.getElementById('mqe').dataset.points)",
    )
    .await;
    assert!(examples >= 40.0, "examples learned: {examples}");
    assert_eq!(points, examples, "one MQE point per example on the chart");
    assert_eq!(b.eval("window.coherence.errors.length").await, 0);

    // Let it drive alone: a solo lap with its path and eq. 4.
    b.click("b-solo").await;
    assert!(b.wait_until("window.coherence.solo !== null", 20).await);
    let perf = b.eval("window.coherence.solo.performance").await;
    assert!(
        perf.as_f64().is_some_and(|p| p > 0.0),
        "eq. 4 shown: {perf}"
    );

    // Closing the tab ends the session and finishes its recording.
    b.close_tab().await;
    let session = {
        let mut found = None;
        for _ in 0..100 {
            if record.exists() && std::fs::read_dir(&record).map(|r| r.count()).unwrap_or(0) > 0 {
                let s = the_session(&record);
                // session.json is there from the first tick; it loses its status when the
                // recording is finished.
                let about = std::fs::read_to_string(s.join("session.json")).unwrap_or_default();
                if !about.is_empty() && !about.contains(r#""status""#) {
                    found = Some(s);
                    break;
                }
            }
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        found.expect("the closed tab's recording is finished")
    };
    drop(b);
    check_recording(&dir, &session, examples as usize);

    // SIGTERM: a graceful stop.
    let mut served = served;
    assert!(stop_with(&mut served, "-TERM").success());
}

fn check_recording(dir: &Path, session: &Path, examples: usize) {
    for f in [
        "examples.csv",
        "mqe.csv",
        "laps.csv",
        "session.json",
        "session.mcap",
    ] {
        assert!(session.join(f).exists(), "{f} in {}", session.display());
    }
    let mqe_rows = std::fs::read_to_string(session.join("mqe.csv"))
        .expect("mqe.csv")
        .lines()
        .count()
        - 1;
    assert_eq!(mqe_rows, examples, "mqe.csv has one row per example");
    let mcap_path = session.join("session.mcap");
    let bytes = std::fs::read(&mcap_path).expect("session.mcap");
    // The mcap crate's own summary: channels, schemas and counts.
    let summary = mcap::Summary::read(&bytes)
        .expect("summary readable")
        .expect("a summary section");
    let mut topics: Vec<(String, String, String)> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().expect("every channel has a schema");
            (
                c.topic.clone(),
                c.message_encoding.clone(),
                schema.encoding.clone(),
            )
        })
        .collect();
    topics.sort();
    let want: Vec<(String, String, String)> = [
        "/control",
        "/foxglove/rays",
        "/foxglove/scene",
        "/foxglove/solo_path",
        "/foxglove/tf",
        "/ir",
        "/laps",
        "/mqe",
        "/pose",
        "/stick",
    ]
    .iter()
    .map(|t| (t.to_string(), "json".into(), "jsonschema".into()))
    .collect();
    assert_eq!(topics, want);
    let stats = summary.stats.as_ref().expect("statistics");
    assert!(stats.message_count > 0 && !summary.chunk_indexes.is_empty());
    let rec = coherence_teach::mcap_record::read_recording(&bytes).expect("recording");
    assert_eq!(rec.mqe.len(), examples);
    if let Some(python) = other_side(
        "COHERENCE_MCAP_PYTHON",
        "the official Python MCAP reader check",
    ) {
        let what = "official Python MCAP reader";
        println!(
            "{}",
            run_script(Command::new(python), "check_mcap.py", &mcap_path, what)
        );
    }
    let replayed = run_ok(dir, &["replay", mcap_path.to_str().expect("utf-8 path")]);
    let text = String::from_utf8_lossy(&replayed.stdout);
    assert!(text.starts_with("lap  interventions  examples"), "{text}");
    assert!(text.contains("MQE as recorded: yes"), "{text}");
    run_ok(
        dir,
        &[
            "analyze",
            session.to_str().expect("utf-8 path"),
            "--out",
            "analyzed",
        ],
    );
    assert!(dir.join("analyzed/summary.json").exists());
    // The MCAP file alone analyses the same as its folder.
    run_ok(
        dir,
        &[
            "analyze",
            mcap_path.to_str().expect("utf-8 path"),
            "--out",
            "analyzed-mcap",
        ],
    );
    // The same scores, whichever way in.
    let summary = |d: &str| -> serde_json::Value {
        let text = std::fs::read_to_string(dir.join(d).join("summary.json")).expect("summary.json");
        serde_json::from_str(&text).expect("summary JSON")
    };
    let (a, b) = (summary("analyzed"), summary("analyzed-mcap"));
    for key in [
        "rows",
        "episodes",
        "mqe_sensor",
        "mqe_action",
        "overall_incoherence",
    ] {
        assert!(!a[key].is_null(), "{key} in summary.json");
        assert_eq!(a[key], b[key], "{key}");
    }
}

/// For the screenshots: a scripted person on the (scripted) gamepad who follows the wall on
/// the right by eye from the sensor bars, taking over only when the robot strays (front
/// blocked, wall lost, too close or too far) and letting go once it is back.
const AUTOPILOT: &str = r#"
(() => {
  let holding = 0, axes = [0, 0];
  window.__autopilot = setInterval(() => {
    const t = window.coherence.lastTick;
    if (!t) return;
    const s = t.sensors, front = Math.max(s[2], s[3]), right = Math.max(s[4], s[5]);
    const err = (right - 350) / 350;
    const wrong = front > 250 || right < 40 || Math.abs(err) > 0.6;
    if (wrong && holding === 0) holding = 12;
    if (holding > 0) {
      holding--;
      let fwd = 0.9, turn = Math.max(-0.6, Math.min(0.6, 0.9 * err));
      if (front > 250) { fwd = 0.15; turn = 0.9; }
      else if (right < 40) { fwd = 0.7; turn = -0.45; }
      axes = [-turn, -fwd];
    } else axes = [0, 0];
  }, 50);
  navigator.getGamepads = () => [{ id: 'autopilot', index: 0, connected: true,
    mapping: 'standard', timestamp: performance.now(), axes: axes.concat([0, 0]), buttons: [] }];
  return true;
})()
"#;

async fn screenshots(b: &mut Browser, out: &Path) {
    std::fs::create_dir_all(out).expect("screenshot folder");
    // Teach long enough for laps, eq. 3 bars and (with luck) the stopping rule's banner.
    b.eval(AUTOPILOT).await;
    b.wait_until(
        "window.coherence.stop !== null || (window.coherence.lastLap && window.coherence.lastLap.lap >= 5)",
        420,
    )
    .await;
    b.eval("clearInterval(window.__autopilot); navigator.getGamepads = () => []; true")
        .await;
    let shot = b.screenshot().await;
    std::fs::write(out.join("serve-desktop.png"), shot).expect("write screenshot");
    b.resize(390, 844, true).await;
    tokio::time::sleep(Duration::from_millis(600)).await;
    let shot = b.screenshot().await;
    std::fs::write(out.join("serve-phone.png"), shot).expect("write screenshot");
    b.resize(1280, 900, false).await;
    // Hold the stick and drive off, turning gently left, away from the wall on the right,
    // until the robot is blind while taught: the page's live advice then shows.
    b.eval(
        "navigator.getGamepads = () => [{ id: 'away', index: 0, connected: true, \
         mapping: 'standard', timestamp: performance.now(), axes: [-0.1, -0.8, 0, 0], \
         buttons: [] }]; true",
    )
    .await;
    b.wait_until("window.coherence.blindAdvice === true", 90)
        .await;
    let shot = b.screenshot().await;
    std::fs::write(out.join("serve-blind.png"), shot).expect("write screenshot");
    b.eval("navigator.getGamepads = () => []; true").await;
}

fn stop_with(served: &mut Served, signal: &str) -> std::process::ExitStatus {
    let status = Command::new("kill")
        .args([signal, &served.child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
    for _ in 0..100 {
        if let Some(s) = served.child.try_wait().expect("wait") {
            return s;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("serve did not stop on {signal}");
}

#[test]
fn sigint_mid_session_finishes_the_recording() {
    use futures_util::{SinkExt, StreamExt};
    use tokio_tungstenite::tungstenite::Message;
    let dir = scratch("serve-sigint");
    let record = dir.join("recordings");
    let mut served = serve(&dir, &record);
    let ws_url = served.ws_url();
    let runtime = crate::common::runtime();
    let mut ws = runtime.block_on(async {
        let (mut ws, _) = tokio_tungstenite::connect_async(ws_url.as_str())
            .await
            .expect("socket");
        let start = r#"{"type":"start","mode":"interactive"}"#;
        ws.send(Message::Text(start.into())).await.expect("send");
        let mut ticks = 0;
        while ticks < 15 {
            let stick = r#"{"type":"stick","forward":0.7,"turn":0.1}"#;
            ws.send(Message::Text(stick.into())).await.expect("send");
            if let Some(Ok(Message::Text(t))) = ws.next().await {
                if t.as_str().starts_with(r#"{"type":"tick""#) {
                    ticks += 1;
                }
            }
        }
        ws
    });
    // The session is still open when the server is interrupted.
    assert!(stop_with(&mut served, "-INT").success());
    let session = the_session(&record);
    for f in ["examples.csv", "mqe.csv", "laps.csv", "session.json"] {
        assert!(session.join(f).exists(), "{f} written at shutdown");
    }
    let bytes = std::fs::read(session.join("session.mcap")).expect("session.mcap");
    let rec = coherence_teach::mcap_record::read_recording(&bytes).expect("recording");
    assert!(rec.complete, "the MCAP summary was written");
    assert!(rec.ticks.len() >= 15);
    runtime.block_on(async {
        let bye = loop {
            match ws.next().await {
                Some(Ok(Message::Text(t))) if t.as_str().contains(r#""type":"bye""#) => {
                    break Some(t)
                }
                Some(Ok(_)) => continue,
                _ => break None,
            }
        };
        assert!(bye.is_some_and(|t| t.as_str().contains("shutting down")));
    });
}

#[test]
fn serve_flags_out_of_range_are_refused_naming_the_flag() {
    let dir = scratch("serve-flags");
    for (args, expected) in [
        (
            &["--max-sessions", "0"][..],
            "--max-sessions 0: expected 1 to 1000",
        ),
        (
            &["--idle-timeout", "0"],
            "--idle-timeout 0 s: expected more than 0 s",
        ),
        (&["--header-timeout", "301"], "--header-timeout 301 s"),
        (
            &["--max-sessions", "300", "--max-connections", "256"],
            "--max-connections 256: expected 301 to 10000",
        ),
    ] {
        let out = crate::common::run_in(&dir, &[&["serve", "--port", "0"][..], args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(expected), "{args:?}: {err}");
        // Refused before anything was made or bound.
        assert!(!dir.join("recordings").exists(), "{args:?}");
    }
}
