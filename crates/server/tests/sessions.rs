//! Sessions over real WebSockets on 127.0.0.1: bad input is answered and the session goes
//! on, the limits hold, and every way a session ends finishes its recording.

use std::path::{Path, PathBuf};
use std::time::Duration;

use coherence_server::{serve, ServerParams, SOLO_EVERY};
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio_tungstenite::tungstenite::Message;

type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

pub(crate) struct Server {
    pub(crate) url: String,
    stop: Option<oneshot::Sender<()>>,
    done: tokio::task::JoinHandle<std::io::Result<coherence_server::Served>>,
    dir: PathBuf,
}

pub(crate) fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("coherence-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

pub(crate) async fn start(name: &str, tune: impl FnOnce(&mut ServerParams)) -> Server {
    let dir = temp_dir(name);
    let mut params = ServerParams::new(0, dir.clone());
    tune(&mut params);
    let config = params.validate().expect("valid test settings");
    let listener = TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("ws://{}/ws", listener.local_addr().unwrap());
    let (tx, rx) = oneshot::channel();
    let done = tokio::spawn(serve(listener, config, async {
        let _ = rx.await;
    }));
    Server {
        url,
        stop: Some(tx),
        done,
        dir,
    }
}

impl Server {
    pub(crate) async fn stop(self) -> PathBuf {
        self.stop_counting().await.0
    }

    /// Stops the server; its folder and what it says it served.
    pub(crate) async fn stop_counting(mut self) -> (PathBuf, coherence_server::Served) {
        if let Some(tx) = self.stop.take() {
            let _ = tx.send(());
        }
        let served = tokio::time::timeout(Duration::from_secs(15), self.done)
            .await
            .expect("shutdown in time")
            .unwrap()
            .unwrap();
        (self.dir, served)
    }
}

pub(crate) async fn connect(url: &str) -> Socket {
    tokio_tungstenite::connect_async(url).await.unwrap().0
}

pub(crate) async fn send(ws: &mut Socket, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

/// The next message of `kind`, skipping others; None if the socket closes or 5 s pass.
pub(crate) async fn next_of(ws: &mut Socket, kind: &str) -> Option<Value> {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(5);
    loop {
        let msg = tokio::time::timeout_at(deadline, ws.next())
            .await
            .ok()??
            .ok()?;
        if let Message::Text(t) = msg {
            let v: Value = serde_json::from_str(t.as_str()).unwrap();
            if v["type"] == kind {
                return Some(v);
            }
        }
    }
}

fn sessions_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// Whether the recording in `session` is finished: its tables are there and its
/// `session.json` no longer says it is being recorded.
fn is_finished(session: &Path) -> bool {
    let about = std::fs::read_to_string(session.join("session.json")).unwrap_or_default();
    session.join("examples.csv").exists() && !about.is_empty() && !about.contains(r#""status""#)
}

/// Waits until the recording in `session` is finished: its `session.json` no longer says
/// it is being recorded (the tables exist from the first tick).
async fn wait_finished(session: &Path) -> bool {
    for _ in 0..100 {
        if is_finished(session) {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    false
}

pub(crate) async fn drive(ws: &mut Socket, ticks: usize) {
    send(ws, json!({"type": "start", "mode": "interactive"})).await;
    for _ in 0..ticks {
        send(ws, json!({"type": "stick", "forward": 0.8, "turn": -0.2})).await;
        next_of(ws, "tick").await.expect("a tick");
    }
    send(ws, json!({"type": "stick", "forward": 0.0, "turn": 0.0})).await;
}

#[tokio::test]
async fn bad_input_is_answered_and_the_session_goes_on() {
    let server = start("bad-input", |_| {}).await;
    let mut ws = connect(&server.url).await;
    assert!(next_of(&mut ws, "hello").await.is_some());
    let cases: [(Message, &str); 5] = [
        (Message::Text("{oops".into()), "malformed JSON"),
        (
            Message::Text(r#"{"type":"teleport"}"#.into()),
            "not a message",
        ),
        (
            Message::Text(r#"{"type":"stick","forward":"fast","turn":0}"#.into()),
            "not a message",
        ),
        (
            Message::Text("x".repeat(10_000).into()),
            "at most 4096 bytes",
        ),
        (Message::Binary(vec![1, 2, 3].into()), "binary"),
    ];
    for (msg, expected) in cases {
        ws.send(msg).await.unwrap();
        let err = next_of(&mut ws, "error").await.expect("an error message");
        let text = err["message"].as_str().unwrap();
        assert!(text.contains(expected), "{text:?} should say {expected:?}");
        assert_eq!(err["fatal"], false);
    }
    // A flood: far more than the burst in one go.
    for _ in 0..400 {
        send(&mut ws, json!({"type": "pause"})).await;
    }
    let err = next_of(&mut ws, "error")
        .await
        .expect("a rate-limit notice");
    assert!(err["message"]
        .as_str()
        .unwrap()
        .contains("too many messages"));
    // The session still runs once the bucket refills.
    tokio::time::sleep(Duration::from_millis(1500)).await;
    drive(&mut ws, 10).await;
    drop(ws);
    let dir = server.stop().await;
    let sessions = sessions_in(&dir);
    assert_eq!(sessions.len(), 1, "{sessions:?}");
    assert!(is_finished(&sessions[0]));
}

#[tokio::test]
async fn closing_the_tab_finishes_the_recording() {
    let server = start("close", |_| {}).await;
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    drive(&mut ws, 15).await;
    ws.close(None).await.unwrap();
    drop(ws);
    let dir = &server.dir;
    let mut found = None;
    for _ in 0..50 {
        if let Some(s) = sessions_in(dir).first() {
            found = Some(s.clone());
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let session = found.expect("a session folder");
    assert!(wait_finished(&session).await, "the recording finished");
    let bytes = std::fs::read(session.join("session.mcap")).unwrap();
    let rec = coherence_teach::mcap_record::read_recording(&bytes).unwrap();
    assert!(rec.complete, "summary and footer written");
    assert!(rec.ticks.len() >= 15);
    assert!(rec.ticks.iter().filter(|t| t.under_control).count() >= 10);
    assert_eq!(
        rec.mqe.len(),
        rec.ticks
            .iter()
            .filter(|t| t.under_control && t.lap > 0)
            .count()
    );
    server.stop().await;
}

#[tokio::test]
async fn too_many_sessions_are_refused_clearly() {
    let server = start("full", |c| c.max_sessions = 2).await;
    let mut a = connect(&server.url).await;
    let mut b = connect(&server.url).await;
    next_of(&mut a, "hello").await.unwrap();
    next_of(&mut b, "hello").await.unwrap();
    let mut c = connect(&server.url).await;
    let err = next_of(&mut c, "error").await.expect("a refusal");
    assert_eq!(err["fatal"], true);
    assert!(err["message"]
        .as_str()
        .unwrap()
        .contains("the server is full"));
    drop(a);
    // Once a slot is free, a new tab gets a session.
    let mut hello = None;
    for _ in 0..30 {
        let mut d = connect(&server.url).await;
        if let Some(h) = next_of(&mut d, "hello").await {
            hello = Some(h);
            break;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(hello.is_some());
    drop(b);
    server.stop().await;
}

#[tokio::test]
async fn idle_sessions_end_and_shutdown_finishes_recordings() {
    let server = start("idle", |c| c.idle_timeout = Duration::from_secs(1)).await;
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    drive(&mut ws, 5).await;
    let bye = next_of(&mut ws, "bye")
        .await
        .expect("the idle session ends");
    assert!(bye["reason"].as_str().unwrap().contains("no input"));
    // A second session is still running when the server stops: shutdown finishes it.
    let mut ws2 = connect(&server.url).await;
    next_of(&mut ws2, "hello").await.unwrap();
    drive(&mut ws2, 5).await;
    let stopping = tokio::spawn(server.stop());
    let bye = next_of(&mut ws2, "bye")
        .await
        .expect("told of the shutdown");
    assert!(bye["reason"].as_str().unwrap().contains("shutting down"));
    let dir = stopping.await.unwrap();
    let sessions = sessions_in(&dir);
    assert_eq!(sessions.len(), 2, "{sessions:?}");
    for s in sessions {
        assert!(is_finished(&s), "{}", s.display());
        let bytes = std::fs::read(s.join("session.mcap")).unwrap();
        assert!(
            coherence_teach::mcap_record::read_recording(&bytes)
                .unwrap()
                .complete
        );
    }
}

#[tokio::test]
async fn a_session_ends_at_its_limit_even_while_driven() {
    let server = start("limit", |c| c.session_limit = Duration::from_secs(2)).await;
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    let started = std::time::Instant::now();
    send(&mut ws, json!({"type": "start", "mode": "interactive"})).await;
    // Driven all along, so only the limit can end it (the idle timeout is 10 minutes);
    // 100 rounds of at most 100 ms bound the wait.
    let mut bye = None;
    for _ in 0..100 {
        send(
            &mut ws,
            json!({"type": "stick", "forward": 0.8, "turn": -0.2}),
        )
        .await;
        match tokio::time::timeout(Duration::from_millis(100), ws.next()).await {
            Ok(Some(Ok(Message::Text(t)))) => {
                let v: Value = serde_json::from_str(t.as_str()).unwrap();
                if v["type"] == "bye" {
                    bye = Some(v);
                    break;
                }
            }
            Ok(None | Some(Err(_))) => break,
            Ok(Some(Ok(_))) | Err(_) => {}
        }
    }
    let bye = bye.expect("the session ends with a bye");
    assert!(started.elapsed() >= Duration::from_millis(1900));
    assert!(
        bye["reason"].as_str().unwrap().contains("2 s limit"),
        "{bye}"
    );
    let dir = server.stop().await;
    let sessions = sessions_in(&dir);
    assert_eq!(sessions.len(), 1, "{sessions:?}");
    assert!(is_finished(&sessions[0]), "{}", sessions[0].display());
}

#[tokio::test]
async fn cross_origin_sockets_are_refused() {
    let server = start("origin", |_| {}).await;
    let mut req = tokio_tungstenite::tungstenite::client::IntoClientRequest::into_client_request(
        server.url.as_str(),
    )
    .unwrap();
    req.headers_mut()
        .insert("origin", "http://evil.example".parse().unwrap());
    let refused = tokio_tungstenite::connect_async(req).await;
    assert!(refused.is_err(), "a page of another site gets no session");
    server.stop().await;
}

#[tokio::test]
async fn a_rebound_name_is_refused_on_loopback() {
    // DNS rebinding: a site points its own name at 127.0.0.1, so its page's Origin and the
    // Host header agree; on loopback only loopback names are served.
    let server = start("rebinding", |_| {}).await;
    let mut req = tokio_tungstenite::tungstenite::client::IntoClientRequest::into_client_request(
        server.url.as_str(),
    )
    .unwrap();
    let port = server
        .url
        .rsplit(':')
        .next()
        .unwrap_or("")
        .split('/')
        .next()
        .unwrap_or("");
    let host = format!("evil.example:{port}");
    req.headers_mut().insert("host", host.parse().unwrap());
    req.headers_mut()
        .insert("origin", format!("http://{host}").parse().unwrap());
    let refused = tokio_tungstenite::connect_async(req).await;
    assert!(refused.is_err(), "a rebound name gets no session");
    server.stop().await;
}

/// A client whose socket takes at most about 4 KiB unread: a tab that stops reading fills
/// it, and the server's buffers behind it, within a second.
async fn connect_small(url: &str) -> Socket {
    let addr: std::net::SocketAddr = url
        .trim_start_matches("ws://")
        .trim_end_matches("/ws")
        .parse()
        .unwrap();
    let socket = tokio::net::TcpSocket::new_v4().unwrap();
    socket.set_recv_buffer_size(4096).unwrap();
    let stream = socket.connect(addr).await.unwrap();
    let plain = tokio_tungstenite::MaybeTlsStream::Plain(stream);
    tokio_tungstenite::client_async(url, plain).await.unwrap().0
}

/// The next text message as JSON, and its length; fails the test with `what` if none comes
/// by `deadline`.
async fn next_json(ws: &mut Socket, deadline: tokio::time::Instant, what: &str) -> (Value, usize) {
    loop {
        let msg = tokio::time::timeout_at(deadline, ws.next())
            .await
            .expect(what)
            .unwrap()
            .unwrap();
        if let Message::Text(t) = msg {
            return (serde_json::from_str(t.as_str()).unwrap(), t.len());
        }
    }
}

/// Every message until the socket ends or 10 s pass, with the close frame's reason if one
/// came; (messages, bytes, close reason).
async fn read_to_end(ws: &mut Socket) -> (Vec<Value>, usize, Option<String>) {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    let (mut got, mut bytes) = (Vec::new(), 0);
    while let Ok(Some(Ok(msg))) = tokio::time::timeout_at(deadline, ws.next()).await {
        match msg {
            Message::Text(t) => {
                bytes += t.len();
                got.push(serde_json::from_str(t.as_str()).unwrap());
            }
            Message::Close(frame) => return (got, bytes, frame.map(|f| f.reason.to_string())),
            _ => {}
        }
    }
    (got, bytes, None)
}

#[tokio::test]
async fn a_tab_that_stops_reading_loses_ticks_not_events_and_others_tick_on_time() {
    const TICK: Duration = Duration::from_millis(10);
    let server = start("stalled", |p| {
        // Fast ticks and small buffers so that a stalled tab fills them within a second;
        // a high rate limit so that a flood can outrun the queue.
        p.tick = TICK;
        p.send_timeout = Duration::from_secs(4);
        p.send_buffer_bytes = 4096;
        p.rate_per_s = 2000.0;
        p.burst = 2000.0;
    })
    .await;
    // A tab that keeps reading, timed throughout.
    let mut healthy = connect(&server.url).await;
    next_of(&mut healthy, "hello").await.unwrap();
    send(
        &mut healthy,
        json!({"type": "start", "mode": "interactive"}),
    )
    .await;
    let (stop_timing, mut stopped) = oneshot::channel::<()>();
    let timing = tokio::spawn(async move {
        let mut ticks = Vec::new();
        loop {
            tokio::select! {
                _ = &mut stopped => break,
                msg = healthy.next() => match msg {
                    Some(Ok(Message::Text(t))) if t.as_str().starts_with(r#"{"type":"tick""#) => {
                        let v: Value = serde_json::from_str(t.as_str()).unwrap();
                        ticks.push((tokio::time::Instant::now(), v["tick"].as_u64().unwrap()));
                    }
                    Some(Ok(_)) => {}
                    _ => break,
                },
            }
        }
        ticks
    });

    let mut slow = connect_small(&server.url).await;
    next_of(&mut slow, "hello").await.unwrap();
    send(&mut slow, json!({"type": "start", "mode": "interactive"})).await;
    assert!(next_of(&mut slow, "tick").await.is_some());
    // Phase 1: it stops reading; once the buffers are full, ticks give way. A pause and a
    // resume meanwhile are events: both must arrive, in order, when it reads again.
    tokio::time::sleep(Duration::from_millis(1800)).await;
    send(&mut slow, json!({"type": "pause"})).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    send(&mut slow, json!({"type": "resume"})).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut states = Vec::new();
    let mut ticks = Vec::new();
    let mut drained = 0;
    let mut paused_at = u64::MAX;
    let deadline = tokio::time::Instant::now() + Duration::from_secs(5);
    // Up to the first tick after the resume: the ticks dropped lie before it.
    while states.len() < 2 || ticks.last() <= Some(&paused_at) {
        let (v, len) = next_json(&mut slow, deadline, "the stalled tab is still served").await;
        drained += len;
        match v["type"].as_str() {
            Some("tick") => ticks.push(v["tick"].as_u64().unwrap()),
            Some("state") => {
                states.push(v["mode"].as_str().unwrap().to_string());
                paused_at = ticks.last().copied().unwrap_or(0);
            }
            _ => {}
        }
    }
    assert_eq!(states, ["paused", "running"], "no event lost");
    let gaps = ticks.windows(2).filter(|w| w[1] > w[0] + 1).count();
    assert!(gaps >= 1, "ticks were dropped, not queued: {ticks:?}");
    // What waited for the tab: the kernel's buffers (about 8 KiB each way as configured)
    // and at most OUTBOX messages of under 1 KiB.
    assert!(drained < 128 << 10, "{drained} bytes were waiting");

    // Phase 2: it stops reading again and floods the server with requests whose answers
    // may not be dropped; once they fill the queue the tab is disconnected, told why.
    for i in 0..1500 {
        let kind = if i % 2 == 0 { "pause" } else { "resume" };
        send(&mut slow, json!({ "type": kind })).await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (_, _, reason) = read_to_end(&mut slow).await;
    let reason = reason.expect("a close frame");
    assert!(reason.contains("fell behind"), "{reason}");

    // The other tab ticked on time all along: a stalled tab that held up the runtime or
    // the session threads would leave a gap of the 4 s send timeout.
    let _ = stop_timing.send(());
    let timed = timing.await.unwrap();
    assert!(timed.len() > 50, "{} ticks", timed.len());
    let span = timed.last().unwrap().0 - timed[0].0;
    let max_gap = timed.windows(2).map(|w| w[1].0 - w[0].0).max().unwrap();
    assert!(max_gap < Duration::from_secs(1), "a {max_gap:?} gap");
    let advanced = timed.last().unwrap().1 - timed[0].1;
    assert!(
        advanced as f64 >= 0.5 * span.as_secs_f64() / TICK.as_secs_f64(),
        "{advanced} ticks in {span:?}"
    );
    let (_, served) = server.stop_counting().await;
    assert!(served.dropped_ticks > 0, "{served:?}");
    assert!(served.dropped_messages > 0, "{served:?}");
    assert_eq!(served.sessions_behind, 1, "{served:?}");
}

#[tokio::test]
async fn solo_laps_are_throttled() {
    let server = start("solo", |_| {}).await;
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    drive(&mut ws, 10).await;
    // Two at once: the first runs, the second is refused and says why.
    send(&mut ws, json!({"type": "solo"})).await;
    send(&mut ws, json!({"type": "solo"})).await;
    let first = next_of(&mut ws, "solo").await.expect("a solo lap");
    assert!(first["path"].as_array().is_some_and(|p| !p.is_empty()));
    let refused = next_of(&mut ws, "error").await.expect("a refusal");
    let text = refused["message"].as_str().unwrap();
    assert!(text.contains("solo lap refused"), "{text}");
    assert!(text.contains("at most one every 2 s"), "{text}");
    // Once the interval has passed, another one runs.
    tokio::time::sleep(SOLO_EVERY).await;
    send(&mut ws, json!({"type": "solo"})).await;
    assert!(next_of(&mut ws, "solo").await.is_some());
    drop(ws);
    server.stop().await;
}

#[tokio::test]
async fn an_unwritable_record_dir_is_reported_once_and_the_session_goes_on() {
    let server = start("unwritable", |p| {
        // The record dir is a file: no session folder can be made in it.
        std::fs::create_dir_all(&p.record_dir).unwrap();
        let file = p.record_dir.join("not-a-folder");
        std::fs::write(&file, b"x").unwrap();
        p.record_dir = file;
    })
    .await;
    let mut ws = connect(&server.url).await;
    next_of(&mut ws, "hello").await.unwrap();
    send(&mut ws, json!({"type": "start", "mode": "interactive"})).await;
    let (mut ticks, mut errors) = (0, Vec::new());
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    while ticks < 30 {
        send(
            &mut ws,
            json!({"type": "stick", "forward": 0.8, "turn": -0.2}),
        )
        .await;
        let (v, _) = next_json(&mut ws, deadline, "the session goes on").await;
        match v["type"].as_str() {
            Some("tick") => ticks += 1,
            Some("error") => errors.push(v["message"].as_str().unwrap().to_string()),
            _ => {}
        }
    }
    assert_eq!(errors.len(), 1, "{errors:?}");
    assert!(
        errors[0].contains("cannot record this session"),
        "{}",
        errors[0]
    );
    assert!(errors[0].contains("not recorded"), "{}", errors[0]);
    drop(ws);
    server.stop().await;
}
