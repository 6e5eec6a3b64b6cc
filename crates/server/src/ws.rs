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

/// How long one message may wait for a tab to take it. A tab that stops reading fills its
/// socket's buffer and would block the handler, and with it the idle timer and the
/// shutdown; the limit stays under the shutdown's 10 s wait so that every recording is still
/// finished.
const SEND_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

async fn send<S>(sink: &mut S, msg: &ServerMsg) -> bool
where
    S: Sink<Message> + Unpin,
{
    match serde_json::to_string(msg) {
        Ok(text) => matches!(
            tokio::time::timeout(SEND_TIMEOUT, sink.send(Message::Text(text.into()))).await,
            Ok(Ok(()))
        ),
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

#[cfg(test)]
mod tests {
    use std::convert::Infallible;
    use std::sync::Mutex;

    use super::*;
    use crate::config::ServerConfig;

    /// Runs a session over plain channels: `inputs` in, every reply collected.
    async fn replies(shared: Arc<Shared>, inputs: Vec<Message>) -> Vec<serde_json::Value> {
        let out = Arc::new(Mutex::new(Vec::new()));
        let sink_out = Arc::clone(&out);
        let sink = Box::pin(futures_util::sink::unfold((), move |(), m: Message| {
            let out = Arc::clone(&sink_out);
            async move {
                if let Message::Text(t) = m {
                    if let Ok(v) = serde_json::from_str(t.as_str()) {
                        out.lock().unwrap_or_else(|e| e.into_inner()).push(v);
                    }
                }
                Ok::<_, Infallible>(())
            }
        }));
        let stream = futures_util::stream::iter(inputs.into_iter().map(Ok::<_, Infallible>));
        let (_tx, rx) = watch::channel(false);
        session(sink, stream, shared, rx).await;
        let v = out.lock().unwrap_or_else(|e| e.into_inner()).clone();
        v
    }

    fn shared(max_sessions: usize) -> Arc<Shared> {
        let mut c = ServerConfig::new(0, std::env::temp_dir().join("coherence-ws-unit"));
        c.max_sessions = max_sessions;
        Arc::new(Shared::new(c))
    }

    #[tokio::test]
    async fn each_bad_message_gets_its_error() {
        let inputs = vec![
            Message::Text("{".into()),
            Message::Text(r#"{"type":"jump"}"#.into()),
            Message::Text(
                r#"{"type":"reset","behavior":"flying","case":1,"arena":"paper","teacher":"x"}"#
                    .into(),
            ),
            Message::Text(
                r#"{"type":"reset","behavior":"wandering","case":9,"arena":"paper","teacher":"x"}"#
                    .into(),
            ),
            Message::Text(
                r#"{"type":"reset","behavior":"wandering","case":1,"arena":"../etc","teacher":"x"}"#
                    .into(),
            ),
        ];
        let shared = shared(4);
        let got = replies(Arc::clone(&shared), inputs).await;
        let errors: Vec<&str> = got
            .iter()
            .filter(|v| v["type"] == "error")
            .filter_map(|v| v["message"].as_str())
            .collect();
        // Parse errors are answered by the socket at once; settings errors by the session
        // thread, which may still be answering when the stream ends.
        assert!(errors.len() >= 2, "{errors:?}");
        assert!(errors[0].starts_with("malformed JSON"));
        assert!(errors[1].starts_with("not a message"));
        for e in &errors[2..] {
            assert!(
                e.contains("behavior 'flying'")
                    || e.contains("case 9")
                    || e.contains("arena '../etc'"),
                "{e}"
            );
        }
    }

    #[tokio::test]
    async fn a_full_server_refuses_with_a_fatal_error() {
        let shared = shared(1);
        shared.admit().expect("the one slot");
        let got = replies(shared, vec![]).await;
        assert_eq!(got.len(), 1);
        assert_eq!(got[0]["fatal"], true);
        assert!(got[0]["message"]
            .as_str()
            .is_some_and(|m| m.contains("the server is full")));
    }
}
