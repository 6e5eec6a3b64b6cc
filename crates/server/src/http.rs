//! The HTTP side: accepting connections, with a cap on how many are open and a time limit
//! on request heads.
//!
//! axum's own `serve` has neither: it serves every connection for as long as the client
//! likes, and hyper's header timeout needs a timer that it does not set, so a client that
//! opens connections and sends half a request (slow loris) could hold sockets until the
//! process runs out of them. Here:
//! - each connection takes one of `max_connections` slots, and a WebSocket keeps its slot
//!   until its session ends ([`Slot`]); a connection beyond the cap gets a 503 and is closed;
//! - hyper closes a connection that has not sent a whole request head within
//!   `header_timeout` of opening or of its last response (an idle keep-alive connection
//!   too);
//! - request heads are limited to [`HEAD_BYTES`], and each socket's kernel send buffer to
//!   `send_buffer_bytes`, so a stalled client holds little memory.

use std::convert::Infallible;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use axum::body::Body;
use axum::http::Request;
use axum::Router;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{watch, OwnedSemaphorePermit, Semaphore};
use tokio::task::JoinSet;
use tower::ServiceExt;

use crate::config::{ServerConfig, FINISH_WAIT};
use crate::live::Shared;

/// Largest request head, bytes (also the size of hyper's read buffer, which may be no less
/// than 8 KiB): the page's requests are under 1 KiB, and browsers keep the cookies of one
/// host to a few KiB.
pub const HEAD_BYTES: usize = 64 << 10;

/// After a failed accept (out of file descriptors, most often), wait this long rather than
/// spin: connections that end meanwhile give descriptors back.
const ACCEPT_PAUSE: Duration = Duration::from_millis(100);

/// What a connection beyond the cap is told, if its socket takes it at once.
const FULL: &str = "too many connections at once: try again later\n";

/// A connection's place under the cap, in each of its requests' extensions: a WebSocket
/// upgrade takes a copy into its session, so the slot is given back when both the HTTP
/// connection and the session have ended.
#[derive(Clone)]
pub struct Slot {
    _permit: Arc<OwnedSemaphorePermit>,
}

/// Accepts connections on `listener` until `stop` turns true, then lets open ones finish
/// (requests in flight are answered, idle connections are closed) for up to
/// [`FINISH_WAIT`]; returns the end of that wait, which the sessions share.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    shared: Arc<Shared>,
    stop: watch::Receiver<bool>,
) -> tokio::time::Instant {
    let config = &shared.config;
    let slots = Arc::new(Semaphore::new(config.max_connections));
    let mut open = JoinSet::new();
    let mut stopped = stop.clone();
    loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => match Arc::clone(&slots).try_acquire_owned() {
                    Ok(permit) => {
                        let slot = Slot { _permit: Arc::new(permit) };
                        open.spawn(connection(stream, router.clone(), slot, config.clone(), stop.clone()));
                    }
                    Err(_) => {
                        shared.refused_connections.fetch_add(1, Ordering::Relaxed);
                        // Best effort and never waiting: the socket is closed either way.
                        let answer = format!(
                            "HTTP/1.1 503 Service Unavailable\r\ncontent-type: text/plain; charset=utf-8\r\n\
                             content-length: {}\r\nconnection: close\r\nretry-after: 5\r\n\r\n{FULL}",
                            FULL.len()
                        );
                        let _ = stream.try_write(answer.as_bytes());
                    }
                },
                Err(_) => tokio::time::sleep(ACCEPT_PAUSE).await,
            },
            Some(_) = open.join_next(), if !open.is_empty() => {}
            () = stopping(&mut stopped) => break,
        }
    }
    drop(listener);
    let until = tokio::time::Instant::now() + FINISH_WAIT;
    let _ =
        tokio::time::timeout_at(until, async { while open.join_next().await.is_some() {} }).await;
    open.abort_all();
    until
}

/// Until `stop` turns true (or its sender is gone).
async fn stopping(stop: &mut watch::Receiver<bool>) {
    // The guard `wait_for` returns must not be held across an await.
    let _ = stop.wait_for(|&s| s).await.map(|_| ());
}

/// Serves one connection (HTTP/1.1, upgradable to a WebSocket).
async fn connection(
    stream: TcpStream,
    router: Router,
    slot: Slot,
    config: ServerConfig,
    mut stop: watch::Receiver<bool>,
) {
    // Failing to set it only loses the cap on this socket's buffer.
    let _ = socket2::SockRef::from(&stream).set_send_buffer_size(config.send_buffer_bytes);
    let service = hyper::service::service_fn(move |request: Request<Incoming>| {
        let mut request = request.map(Body::new);
        request.extensions_mut().insert(slot.clone());
        let router = router.clone();
        async move { router.oneshot(request).await.map_err(|e: Infallible| e) }
    });
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(config.header_timeout)
        .max_header_size(HEAD_BYTES)
        .max_buf_size(HEAD_BYTES);
    let conn = builder
        .serve_connection(TokioIo::new(stream), service)
        .with_upgrades();
    tokio::pin!(conn);
    tokio::select! {
        _ = conn.as_mut() => return,
        () = stopping(&mut stop) => conn.as_mut().graceful_shutdown(),
    }
    let _ = conn.await;
}
