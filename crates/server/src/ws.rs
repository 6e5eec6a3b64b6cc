//! The WebSocket side of a session: client messages checked against the limits and parsed,
//! then handed to the session thread; the session's reports sent back as JSON.
//!
//! Reading and writing go on side by side, so a tab that stops reading does not stop its
//! input, its idle timer or the shutdown from being seen. Everything sent goes through the
//! session's bounded queue ([`crate::outbox`]), the socket's own replies included, so they
//! stay in order. A tab is disconnected, with a close frame saying why, when a message waits
//! longer than `send_timeout` to be taken or when a message that may not be dropped finds the
//! queue full.
//!
//! Generic over the socket's sink and stream, so a test can drive it over plain channels.
//! Refused input never ends the session: a message that is too large, not JSON, not a known
//! message, binary, or over the rate limit gets an `error` message back and is dropped.

use std::sync::atomic::Ordering;
use std::sync::mpsc::TrySendError;
use std::sync::Arc;
use std::time::{Duration, Instant};

use axum::extract::ws::{close_code, CloseFrame, Message};
use futures_util::{Sink, SinkExt, Stream, StreamExt};
use tokio::sync::{mpsc, oneshot, watch};

use crate::admission;
use crate::limits::RateLimit;
use crate::live::Shared;
use crate::outbox::OUTBOX;
use crate::protocol::{self, ServerMsg};

/// At most one "too many messages" notice a second, whatever the flood.
const NOTICE_EVERY: Duration = Duration::from_secs(1);
/// After its close frame, how long the socket waits for the tab's (the closing handshake).
/// Closing at once, with the tab's messages unread, would reset the connection, and the
/// tab would lose the close frame and the reason in it.
const CLOSE_WAIT: Duration = Duration::from_secs(1);

/// How a send went.
enum Sent {
    Ok,
    /// The tab did not take the message in time.
    TimedOut,
    /// The socket is gone.
    Failed,
}

async fn send<S>(sink: &mut S, msg: &ServerMsg, timeout: Duration) -> Sent
where
    S: Sink<Message> + Unpin,
{
    let Ok(text) = serde_json::to_string(msg) else {
        return Sent::Ok;
    };
    match tokio::time::timeout(timeout, sink.send(Message::Text(text.into()))).await {
        Ok(Ok(())) => Sent::Ok,
        Ok(Err(_)) => Sent::Failed,
        Err(_) => Sent::TimedOut,
    }
}

/// Why the writer stopped.
enum Written {
    /// Told to.
    Stopped,
    /// The session ended and its queue is empty.
    Ended,
    Stalled,
    Gone,
}

/// Sends the queue's messages until told to stop; gives the sink back.
async fn write<S>(
    mut sink: S,
    mut queue: mpsc::Receiver<ServerMsg>,
    timeout: Duration,
    mut stop: oneshot::Receiver<()>,
) -> (S, Written)
where
    S: Sink<Message> + Unpin,
{
    loop {
        let msg = tokio::select! {
            biased;
            _ = &mut stop => return (sink, Written::Stopped),
            m = queue.recv() => match m {
                Some(m) => m,
                None => return (sink, Written::Ended),
            },
        };
        match send(&mut sink, &msg, timeout).await {
            Sent::Ok => {}
            Sent::TimedOut => return (sink, Written::Stalled),
            Sent::Failed => return (sink, Written::Gone),
        }
    }
}

fn refuse(message: String) -> ServerMsg {
    ServerMsg::Error {
        message,
        fatal: false,
    }
}

/// How a session's socket ends.
enum End {
    /// The tab closed it (or the session ended): nothing more to say.
    Gone,
    /// Idle, at its time limit or shutting down: a `bye` with the reason.
    Bye(String),
    /// The tab fell behind: a close frame with the reason (at most 123 bytes).
    Behind(String),
}

/// Runs one tab's session until the tab goes, falls idle or behind, reaches the session
/// limit, or the server shuts down.
pub async fn session<S, R, E>(
    mut sink: S,
    mut stream: R,
    shared: Arc<Shared>,
    mut shutdown: watch::Receiver<bool>,
) where
    S: Sink<Message> + Unpin,
    R: Stream<Item = Result<Message, E>> + Unpin,
{
    let config = &shared.config;
    let admitted = shared.admit().and_then(|()| {
        admission::spawn(Arc::clone(&shared)).map_err(|e| format!("cannot start a session: {e}"))
    });
    let handle = match admitted {
        Ok(h) => h,
        Err(message) => {
            let full = ServerMsg::Error {
                message,
                fatal: true,
            };
            if let Sent::Ok = send(&mut sink, &full, config.send_timeout).await {
                let _ = tokio::time::timeout(config.send_timeout, sink.send(Message::Close(None)))
                    .await;
            }
            return;
        }
    };
    let admission::Handle {
        input,
        output,
        replies,
        thread,
    } = handle;
    let (stop_writer, stop) = oneshot::channel();
    let writer = write(sink, output.messages, config.send_timeout, stop);
    tokio::pin!(writer);
    let mut written = None;
    let mut limit = RateLimit::new(config.rate_per_s, config.burst, Instant::now());
    let mut dropped = 0u64;
    let mut last_notice: Option<Instant> = None;
    let mut last_input = tokio::time::Instant::now();
    let limit_reached = tokio::time::sleep_until(last_input + config.session_limit);
    tokio::pin!(limit_reached);
    let end = loop {
        let idle = tokio::time::sleep_until(last_input + config.idle_timeout);
        tokio::select! {
            incoming = stream.next() => {
                let text = match incoming {
                    None | Some(Err(_)) => break End::Gone,
                    Some(Ok(Message::Close(_))) => break End::Gone,
                    Some(Ok(Message::Text(t))) => t,
                    Some(Ok(Message::Binary(_))) => {
                        replies.push(refuse("binary messages are not understood: send JSON text".into()));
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
                        replies.push(refuse(format!(
                            "too many messages: {dropped} dropped (at most {} a second, bursts of {})",
                            config.rate_per_s, config.burst
                        )));
                        dropped = 0;
                    }
                    continue;
                }
                if text.len() > config.max_message_bytes {
                    replies.push(refuse(format!(
                        "message of {} bytes refused: at most {} bytes",
                        text.len(),
                        config.max_message_bytes
                    )));
                    continue;
                }
                match protocol::parse(text.as_str()) {
                    Ok(msg) => match input.try_send(msg) {
                        Ok(()) => {}
                        Err(TrySendError::Full(_)) => replies.push(refuse(
                            "the session is busy: message dropped, send it again".into(),
                        )),
                        Err(TrySendError::Disconnected(_)) => break End::Gone,
                    },
                    Err(e) => replies.push(refuse(e)),
                }
            }
            w = &mut writer => {
                let end = match &w.1 {
                    Written::Stalled => End::Behind(format!(
                        "the tab fell behind: a message waited {} s to be read",
                        config.send_timeout.as_secs_f64()
                    )),
                    Written::Stopped | Written::Ended | Written::Gone => End::Gone,
                };
                written = Some(w);
                break end;
            }
            () = output.lost.notified() => break End::Behind(format!(
                "the tab fell behind: {OUTBOX} messages were waiting for it"
            )),
            () = idle => break End::Bye(format!(
                "no input for {} s: the session has ended and its recording is saved",
                config.idle_timeout.as_secs()
            )),
            () = &mut limit_reached => break End::Bye(format!(
                "the session reached its {} s limit: it has ended and its recording is saved; \
                 start a new one to go on teaching",
                config.session_limit.as_secs()
            )),
            _ = shutdown.changed() => break End::Bye(
                "the server is shutting down: the session's recording is saved".to_string()
            ),
        }
    };
    // Closing the input ends the session thread, which finishes the recording.
    drop(input);
    let (mut sink, _) = match written {
        Some(w) => w,
        None => {
            let _ = stop_writer.send(());
            writer.await
        }
    };
    let (bye, close) = match end {
        End::Gone => (None, None),
        End::Bye(reason) => (Some(ServerMsg::Bye { reason }), None),
        End::Behind(reason) => {
            shared
                .traffic
                .sessions_behind
                .fetch_add(1, Ordering::Relaxed);
            eprintln!("coherence serve: a tab was disconnected: {reason}");
            let frame = CloseFrame {
                code: close_code::POLICY,
                reason: reason.into(),
            };
            (None, Some(frame))
        }
    };
    // A tab that stopped reading takes neither: give up after one send timeout.
    let _ = tokio::time::timeout(config.send_timeout, async {
        if let Some(bye) = bye {
            if !matches!(send(&mut sink, &bye, config.send_timeout).await, Sent::Ok) {
                return;
            }
        }
        let _ = sink.send(Message::Close(close)).await;
    })
    .await;
    let _ = tokio::time::timeout(CLOSE_WAIT, async {
        while let Some(Ok(msg)) = stream.next().await {
            if let Message::Close(_) = msg {
                break;
            }
        }
    })
    .await;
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
    use crate::config::ServerParams;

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
        // The tab stays a moment after its last message, long enough to be answered.
        let stream = futures_util::stream::iter(inputs.into_iter().map(Ok::<_, Infallible>)).chain(
            futures_util::stream::once(async {
                tokio::time::sleep(Duration::from_millis(500)).await;
                Ok(Message::Close(None))
            }),
        );
        let stream = Box::pin(stream);
        let (_tx, rx) = watch::channel(false);
        session(sink, stream, shared, rx).await;
        let v = out.lock().unwrap_or_else(|e| e.into_inner()).clone();
        v
    }

    fn shared(tune: impl FnOnce(&mut ServerParams)) -> Arc<Shared> {
        let mut p = ServerParams::new(0, std::env::temp_dir().join("coherence-ws-unit"));
        tune(&mut p);
        Arc::new(
            Shared::new(p.validate().expect("valid test settings")).expect("built-in reference"),
        )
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
        let shared = shared(|p| p.max_sessions = 4);
        let got = replies(Arc::clone(&shared), inputs).await;
        let errors: Vec<&str> = got
            .iter()
            .filter(|v| v["type"] == "error")
            .filter_map(|v| v["message"].as_str())
            .collect();
        assert_eq!(errors.len(), 5, "{errors:?}");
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
        let shared = shared(|p| p.max_sessions = 1);
        shared.admit().expect("the one slot");
        let got = replies(shared, vec![]).await;
        assert_eq!(got.len(), 1);
        assert_eq!(got[0]["fatal"], true);
        assert!(got[0]["message"]
            .as_str()
            .is_some_and(|m| m.contains("the server is full")));
    }

    #[tokio::test]
    async fn a_tab_that_takes_nothing_is_disconnected_after_the_send_timeout() {
        let shared = shared(|p| p.send_timeout = Duration::from_millis(200));
        // A sink that never accepts a message: a tab that stopped reading, its buffers full.
        let sink = Box::pin(futures_util::sink::unfold((), |(), _: Message| async {
            std::future::pending::<Result<(), Infallible>>().await
        }));
        let stream = futures_util::stream::pending::<Result<Message, Infallible>>();
        let (_tx, rx) = watch::channel(false);
        let t0 = Instant::now();
        session(sink, stream, Arc::clone(&shared), rx).await;
        // One send timeout for the hello, one for the close frame, then CLOSE_WAIT for the
        // tab's own close frame: 1.4 s. A socket that waited on the tab would never return.
        assert!(t0.elapsed() < Duration::from_secs(3), "{:?}", t0.elapsed());
        let traffic = &shared.traffic;
        assert_eq!(traffic.sessions_behind.load(Ordering::Relaxed), 1);
        assert_eq!(traffic.dropped_messages.load(Ordering::Relaxed), 0);
    }
}
