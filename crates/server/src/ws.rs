//! The WebSocket side of a session: client messages checked against the limits and parsed,
//! then handed to the session thread; the session's reports sent back as JSON.
//!
//! Generic over the socket's sink and stream, so a test can drive it over plain channels.
//! Refused input never ends the session: a message that is too large, not JSON, not a known
//! message, binary, or over the rate limit gets an `error` message back and is dropped.

use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::Message;
use futures_util::{Sink, SinkExt, Stream, StreamExt};
use tokio::sync::watch;

use crate::limits::RateLimit;
use crate::live::{self, Shared};
use crate::protocol::{self, ServerMsg};

/// At most one "too many messages" notice a second, whatever the flood.
const NOTICE_EVERY: Duration = Duration::from_secs(1);

async fn send<S>(sink: &mut S, msg: &ServerMsg) -> bool
where
    S: Sink<Message> + Unpin,
{
    match serde_json::to_string(msg) {
        Ok(text) => sink.send(Message::Text(text.into())).await.is_ok(),
        Err(_) => true,
    }
}

fn refuse(message: String) -> ServerMsg {
    ServerMsg::Error {
        message,
        fatal: false,
    }
}

/// Runs one tab's session until the tab goes, falls idle, or the server shuts down.
pub async fn session<S, R, E>(
    mut sink: S,
    mut stream: R,
    shared: Arc<Shared>,
    mut shutdown: watch::Receiver<bool>,
) where
    S: Sink<Message> + Unpin,
    R: Stream<Item = Result<Message, E>> + Unpin,
{
    let admitted = shared.admit().and_then(|()| {
        live::spawn(Arc::clone(&shared)).map_err(|e| format!("cannot start a session: {e}"))
    });
    let handle = match admitted {
        Ok(h) => h,
        Err(message) => {
            send(
                &mut sink,
                &ServerMsg::Error {
                    message,
                    fatal: true,
                },
            )
            .await;
            let _ = sink.send(Message::Close(None)).await;
            return;
        }
    };
    let live::Handle {
        input,
        mut output,
        thread,
    } = handle;
    let config = &shared.config;
    let mut limit = RateLimit::new(config.rate_per_s, config.burst, Instant::now());
    let mut dropped = 0u64;
    let mut last_notice: Option<Instant> = None;
    let mut last_input = tokio::time::Instant::now();
    let reason = loop {
        let idle = tokio::time::sleep_until(last_input + config.idle_timeout);
        tokio::select! {
            incoming = stream.next() => {
                let text = match incoming {
                    None | Some(Err(_)) => break None,
                    Some(Ok(Message::Close(_))) => break None,
                    Some(Ok(Message::Text(t))) => t,
                    Some(Ok(Message::Binary(_))) => {
                        let m = refuse("binary messages are not understood: send JSON text".into());
                        if !send(&mut sink, &m).await { break None; }
                        continue;
                    }
                    Some(Ok(_)) => continue,
                };
                last_input = tokio::time::Instant::now();
                let now = Instant::now();
                if !limit.allow(now) {
                    dropped += 1;
                    if last_notice.is_none_or(|t| now.duration_since(t) >= NOTICE_EVERY) {
                        last_notice = Some(now);
                        let m = refuse(format!(
                            "too many messages: {dropped} dropped (at most {} a second, bursts of {})",
                            config.rate_per_s, config.burst
                        ));
                        dropped = 0;
                        if !send(&mut sink, &m).await { break None; }
                    }
                    continue;
                }
                if text.len() > config.max_message_bytes {
                    let m = refuse(format!(
                        "message of {} bytes refused: at most {} bytes",
                        text.len(),
                        config.max_message_bytes
                    ));
                    if !send(&mut sink, &m).await { break None; }
                    continue;
                }
                match protocol::parse(text.as_str()) {
                    Ok(msg) => {
                        if input.send(msg).is_err() { break None; }
                    }
                    Err(e) => {
                        if !send(&mut sink, &refuse(e)).await { break None; }
                    }
                }
            }
            report = output.recv() => match report {
                Some(m) => if !send(&mut sink, &m).await { break None; },
                None => break None,
            },
            () = idle => break Some(format!(
                "no input for {} s: the session has ended and its recording is saved",
                config.idle_timeout.as_secs()
            )),
            _ = shutdown.changed() => break Some(
                "the server is shutting down: the session's recording is saved".to_string()
            ),
        }
    };
    // Closing the input ends the session thread, which finishes the recording.
    drop(input);
    if let Some(reason) = reason {
        send(&mut sink, &ServerMsg::Bye { reason }).await;
    }
    let _ = sink.send(Message::Close(None)).await;
    tokio::task::spawn_blocking(move || {
        if thread.join().is_err() {
            eprintln!("coherence serve: a session thread panicked");
        }
    });
}
