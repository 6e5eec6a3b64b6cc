//! Sessions over real WebSockets on 127.0.0.1: bad input is answered and the session goes
//! on, the limits hold, and every way a session ends finishes its recording.

use std::path::{Path, PathBuf};
use std::time::Duration;

use coherence_server::{serve, ServerParams};
use futures_util::{SinkExt, StreamExt};
use serde_json::{json, Value};
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio_tungstenite::tungstenite::Message;

type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

struct Server {
    url: String,
    stop: Option<oneshot::Sender<()>>,
    done: tokio::task::JoinHandle<std::io::Result<coherence_server::Served>>,
    dir: PathBuf,
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("coherence-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

async fn start(name: &str, tune: impl FnOnce(&mut ServerParams)) -> Server {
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
    async fn stop(self) -> PathBuf {
        self.stop_counting().await.0
    }

    /// Stops the server; its folder and what it says it served.
    async fn stop_counting(mut self) -> (PathBuf, coherence_server::Served) {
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

async fn connect(url: &str) -> Socket {
    tokio_tungstenite::connect_async(url).await.unwrap().0
}

async fn send(ws: &mut Socket, v: Value) {
    ws.send(Message::Text(v.to_string().into())).await.unwrap();
}

/// The next message of `kind`, skipping others; None if the socket closes or 5 s pass.
async fn next_of(ws: &mut Socket, kind: &str) -> Option<Value> {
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

async fn wait_for(path: &Path) -> bool {
    for _ in 0..100 {
        if path.exists() {
            return true;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    false
}

async fn drive(ws: &mut Socket, ticks: usize) {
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
    assert!(sessions[0].join("examples.csv").exists());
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
    assert!(
        wait_for(&session.join("laps.csv")).await,
        "CSV files written"
    );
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
        assert!(s.join("examples.csv").exists(), "{}", s.display());
        let bytes = std::fs::read(s.join("session.mcap")).unwrap();
        assert!(
            coherence_teach::mcap_record::read_recording(&bytes)
                .unwrap()
                .complete
        );
    }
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
