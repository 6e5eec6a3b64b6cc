//! The clients of a load test (`coherence bench serve`): WebSocket clients that teach as
//! people would (interactive learning, the stick held two seconds of every four, sent at
//! 20 Hz; a session of some minutes, then a new tab) and what they saw. The server's own process is started and measured by the caller,
//! so that its CPU and memory are its own.

use std::time::{Duration, Instant};

use coherence_learn::stats::quantile_sorted;
use futures_util::{SinkExt, StreamExt};
use serde::Serialize;
use tokio_tungstenite::tungstenite::Message;

use crate::protocol::{ClientMsg, StartMode};
use crate::ConfigError;

/// What one client saw.
#[derive(Default)]
struct ClientReport {
    intervals_ms: Vec<f64>,
    received: u64,
    sent: u64,
    errors: u64,
    sessions: usize,
    failed: Option<String>,
}

/// Tick intervals as the clients saw them, ms (nominal 100: p50/p99 is the tick latency).
#[derive(Debug, Clone, Serialize)]
pub struct TickIntervals {
    /// The server's tick period.
    pub nominal: f64,
    /// Median.
    pub p50: f64,
    /// 99th percentile.
    pub p99: f64,
    /// Longest.
    pub max: f64,
    /// Intervals measured.
    pub count: usize,
}

/// Messages per second, both ways.
#[derive(Debug, Clone, Serialize)]
pub struct MessageRates {
    /// Server to clients.
    pub to_clients: f64,
    /// Clients to server.
    pub from_clients: f64,
}

/// What all the clients saw together.
#[derive(Debug, Clone, Serialize)]
pub struct LoadReport {
    /// Clients, each one tab at a time.
    pub clients: usize,
    /// Wall seconds from the first connection to the last client's end.
    pub seconds: f64,
    /// Tick intervals.
    pub tick_interval_ms: TickIntervals,
    /// Message rates.
    pub messages_per_s: MessageRates,
    /// `error` messages the server sent.
    pub error_messages: u64,
    /// Sessions the clients started (a new one on a new socket every session length).
    pub sessions: usize,
    /// Sessions that ended early or never started (target 0).
    pub dropped_or_failed_sessions: usize,
    /// The first few reasons.
    pub failures: Vec<String>,
}

/// The text of a client message.
fn text(msg: &ClientMsg) -> Message {
    // The message types are plain data: serialising them cannot fail.
    Message::Text(serde_json::to_string(msg).unwrap_or_default().into())
}

/// One client: sessions of `session_seconds` (the first one shorter by `first`, so that
/// tabs come and go at different times) one after the other, each on a new socket, until
/// `seconds` have passed or one fails.
async fn client(
    url: String,
    seconds: f64,
    session_seconds: f64,
    phase: f64,
    first: f64,
) -> ClientReport {
    let mut rep = ClientReport::default();
    let start = Instant::now();
    let end = start + Duration::from_secs_f64(seconds);
    let mut length = session_seconds * first;
    while Instant::now() < end && rep.failed.is_none() {
        let until = end.min(Instant::now() + Duration::from_secs_f64(length));
        if let Err(why) = session(&url, until, start, phase, &mut rep).await {
            rep.failed = Some(why);
        }
        rep.sessions += 1;
        length = session_seconds;
    }
    rep
}

/// One session on its own socket until `until`: interactive learning, the stick held two
/// seconds of every four (sent at 20 Hz), ticks timed as they arrive.
async fn session(
    url: &str,
    until: Instant,
    start: Instant,
    phase: f64,
    rep: &mut ClientReport,
) -> Result<(), String> {
    let (ws, _) = tokio_tungstenite::connect_async(url)
        .await
        .map_err(|e| format!("connect: {e}"))?;
    let (mut tx, mut rx) = ws.split();
    let begin = ClientMsg::Start {
        mode: StartMode::Interactive,
    };
    tx.send(text(&begin))
        .await
        .map_err(|_| "send failed".to_string())?;
    rep.sent += 1;
    let mut send_tick = tokio::time::interval(Duration::from_millis(50));
    let mut last_tick: Option<Instant> = None;
    let mut released_sent = false;
    while Instant::now() < until {
        tokio::select! {
            _ = send_tick.tick() => {
                let t = start.elapsed().as_secs_f64() + phase;
                let holding = t % 4.0 < 2.0;
                if holding || !released_sent {
                    let (forward, turn) = if holding { (0.8, 0.4 * (t * 1.3).sin()) } else { (0.0, 0.0) };
                    tx.send(text(&ClientMsg::Stick { forward, turn }))
                        .await
                        .map_err(|_| "send failed".to_string())?;
                    rep.sent += 1;
                    released_sent = !holding;
                }
                if holding { released_sent = false; }
            }
            msg = rx.next() => match msg {
                Some(Ok(Message::Text(text))) => {
                    rep.received += 1;
                    // The tag leads every server message: matching it spares the clients,
                    // which share the machine with the server, a full parse of each tick.
                    let text = text.as_str();
                    if text.starts_with(r#"{"type":"tick""#) {
                        let now = Instant::now();
                        if let Some(prev) = last_tick {
                            rep.intervals_ms.push(now.duration_since(prev).as_secs_f64() * 1e3);
                        }
                        last_tick = Some(now);
                    } else if text.starts_with(r#"{"type":"error""#) {
                        rep.errors += 1;
                    } else if text.starts_with(r#"{"type":"bye""#) {
                        return Err(format!("ended by the server: {text}"));
                    }
                }
                Some(Ok(_)) => {}
                Some(Err(e)) => return Err(format!("socket: {e}")),
                None => return Err("closed by the server".into()),
            }
        }
    }
    let _ = tx.send(Message::Close(None)).await;
    Ok(())
}

/// How hard a load test pushes, as asked for (`coherence bench serve`'s flags of the same
/// names); [`LoadParams::validate`] checks it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadParams {
    /// Clients, each one tab at a time.
    pub clients: usize,
    /// How long they teach, s.
    pub seconds: f64,
    /// Length of each client's sessions, s.
    pub session_seconds: f64,
}

/// A checked [`LoadParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadTest(LoadParams);

impl LoadParams {
    /// At least one client, for more than 0 and at most an hour, in sessions of a finite
    /// positive length.
    pub fn validate(self) -> Result<LoadTest, ConfigError> {
        let fail = |field, value: f64, expected: &str| ConfigError {
            field,
            value: value.to_string(),
            expected: expected.to_string(),
        };
        if self.clients == 0 {
            return Err(fail("clients", 0.0, "at least 1 client"));
        }
        if !(self.seconds > 0.0 && self.seconds <= 3600.0) {
            return Err(fail(
                "seconds",
                self.seconds,
                "more than 0 and at most 3600",
            ));
        }
        if !(self.session_seconds > 0.0 && self.session_seconds.is_finite()) {
            return Err(fail("session_seconds", self.session_seconds, "more than 0"));
        }
        Ok(LoadTest(self))
    }
}

/// Runs the clients of `test` against the WebSocket at `url` (`ws://HOST:PORT/ws`) for its
/// seconds, each teaching sessions of its session length one after another, their phases
/// spread over the four-second stick cycle and their first sessions over half a session.
pub fn run_clients(url: &str, test: &LoadTest) -> std::io::Result<LoadReport> {
    let LoadParams {
        clients,
        seconds,
        session_seconds,
    } = test.0;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    let t0 = Instant::now();
    let reports = runtime.block_on(async {
        let tasks: Vec<_> = (0..clients)
            .map(|i| {
                let spread = i as f64 / clients as f64;
                tokio::spawn(client(
                    url.to_string(),
                    seconds,
                    session_seconds,
                    4.0 * spread,
                    0.5 + 0.5 * spread,
                ))
            })
            .collect();
        let mut out = Vec::new();
        for t in tasks {
            out.push(t.await.unwrap_or_else(|e| ClientReport {
                failed: Some(format!("client task: {e}")),
                ..ClientReport::default()
            }));
        }
        out
    });
    let wall = t0.elapsed().as_secs_f64();
    let mut intervals: Vec<f64> = reports
        .iter()
        .flat_map(|r| r.intervals_ms.iter().copied())
        .collect();
    intervals.sort_by(f64::total_cmp);
    let failed: Vec<String> = reports.iter().filter_map(|r| r.failed.clone()).collect();
    Ok(LoadReport {
        clients,
        seconds: wall,
        tick_interval_ms: TickIntervals {
            // `coherence bench serve` runs the server at its default tick.
            nominal: crate::ServerParams::new(0, Default::default())
                .tick
                .as_secs_f64()
                * 1e3,
            p50: quantile_sorted(&intervals, 0.5),
            p99: quantile_sorted(&intervals, 0.99),
            max: intervals.last().copied().unwrap_or(f64::NAN),
            count: intervals.len(),
        },
        messages_per_s: MessageRates {
            to_clients: reports.iter().map(|r| r.received).sum::<u64>() as f64 / wall,
            from_clients: reports.iter().map(|r| r.sent).sum::<u64>() as f64 / wall,
        },
        error_messages: reports.iter().map(|r| r.errors).sum(),
        sessions: reports.iter().map(|r| r.sessions).sum(),
        dropped_or_failed_sessions: failed.len(),
        failures: failed.into_iter().take(5).collect(),
    })
}
