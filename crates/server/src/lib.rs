//! The browser teaching UI of `coherence serve`: an axum HTTP + WebSocket server and its
//! embedded page (`crates/server/ui/`, plain HTML, JS and canvas).
//!
//! Each browser tab opens one WebSocket, and each socket is one teaching session: a thread
//! that runs the same control loop as `coherence teach` ([`coherence_teach::SessionRun`])
//! at 10 Hz, with the person's stick as the teacher, and records it (MCAP while it runs,
//! the CSV files of `coherence teach` when it ends). The page draws the arena, the robot,
//! its sensors and path, the MQE of both maps, eq. 3 per lap, the stopping rule's advice
//! and where the teaching is inconsistent.
//!
//! Limits ([`ServerParams`], checked into a [`ServerConfig`]): loopback by default, a cap on
//! connections and a time limit on request heads, a message size limit, a per-connection
//! rate limit, a maximum number of sessions, an idle timeout, a bounded queue to each tab
//! (ticks give way to a tab that falls behind; a tab too far behind is disconnected), and a
//! graceful shutdown that finishes every recording. The page's files are a fixed table: no
//! file-system access.
//!
//! ```no_run
//! # async fn demo() -> std::io::Result<()> {
//! use coherence_server::{serve, ServerConfig};
//! let config = ServerConfig::new(8080, "recordings".into());
//! let listener = tokio::net::TcpListener::bind(config.addr).await?;
//! serve(listener, config, async { let _ = tokio::signal::ctrl_c().await; }).await?;
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]

mod admission;
mod advice;
mod assets;
mod config;
mod http;
mod limits;
mod live;
pub mod loadtest;
mod malloc_tuning;
mod outbox;
mod places;
mod protocol;
mod recording;
mod settings;
mod words;
mod ws;

use std::future::Future;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use axum::extract::{State, WebSocketUpgrade};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Extension;
use axum::Router;
use futures_util::StreamExt;
use tokio::net::TcpListener;
use tokio::sync::watch;

pub use config::{ConfigError, ServerConfig, ServerParams};
pub use http::HEAD_BYTES;
pub use live::{Shared, SOLO_EVERY};
pub use outbox::{OUTBOX, TICK_ROOM};
pub use protocol::{parse, ClientMsg, ServerMsg, Settings};

#[derive(Clone)]
struct AppState {
    shared: Arc<Shared>,
    shutdown: watch::Receiver<bool>,
}

/// The routes: `/ws` (one session per socket) and the page's files. `shutdown` turning true
/// ends every session.
pub fn app(shared: Arc<Shared>, shutdown: watch::Receiver<bool>) -> Router {
    Router::new()
        .route("/ws", get(upgrade))
        .fallback(assets::asset)
        .with_state(AppState { shared, shutdown })
}

/// A page from another site must not open sessions in the teacher's browser: a socket whose
/// `Origin` is not this server's own host is refused (clients that send none are tools).
/// On a loopback address the host must also be a loopback name, or a site that rebinds its
/// own name to 127.0.0.1 (DNS rebinding) would pass as same-origin.
fn same_origin(headers: &HeaderMap, loopback: bool) -> bool {
    let host = headers.get(header::HOST).and_then(|h| h.to_str().ok());
    if loopback && !host.is_some_and(is_loopback_host) {
        return false;
    }
    let Some(origin) = headers.get(header::ORIGIN).and_then(|o| o.to_str().ok()) else {
        return true;
    };
    let origin_host = origin
        .strip_prefix("http://")
        .or_else(|| origin.strip_prefix("https://"));
    matches!((origin_host, host), (Some(o), Some(h)) if o == h)
}

/// Whether a `Host` header (`name[:port]`) names this machine.
fn is_loopback_host(host: &str) -> bool {
    let name = match host.strip_prefix('[') {
        Some(v6) => v6.split(']').next().unwrap_or(""),
        None => host.rsplit_once(':').map_or(host, |(n, _)| n),
    };
    name.eq_ignore_ascii_case("localhost")
        || name
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

async fn upgrade(
    State(state): State<AppState>,
    slot: Option<Extension<http::Slot>>,
    headers: HeaderMap,
    ws: WebSocketUpgrade,
) -> Response {
    if !same_origin(&headers, state.shared.config.addr.ip().is_loopback()) {
        return (StatusCode::FORBIDDEN, "cross-origin WebSocket refused\n").into_response();
    }
    let frame = state.shared.config.max_frame_bytes;
    ws.max_message_size(frame)
        .max_frame_size(frame)
        .on_upgrade(move |socket| async move {
            // The connection's slot under the cap is held until the session ends.
            let _slot = slot;
            let (sink, stream) = socket.split();
            ws::session(sink, stream, state.shared, state.shutdown).await;
        })
}

/// What a server did, told when it stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Served {
    /// Sessions started.
    pub sessions: u64,
    /// Tick messages not sent because a tab did not read them fast enough (the next tick
    /// supersedes them).
    pub dropped_ticks: u64,
    /// Other messages not sent because their tab was too far behind.
    pub dropped_messages: u64,
    /// Sessions whose tab was disconnected for falling behind.
    pub sessions_behind: u64,
    /// Connections refused because `max_connections` were open.
    pub refused_connections: u64,
}

impl std::fmt::Display for Served {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} sessions; {} tick messages dropped for tabs that fell behind, {} other messages \
             and {} tabs disconnected for falling too far behind; {} connections refused over \
             the connection cap",
            self.sessions,
            self.dropped_ticks,
            self.dropped_messages,
            self.sessions_behind,
            self.refused_connections
        )
    }
}

impl Served {
    fn of(shared: &Shared) -> Self {
        let traffic = &shared.traffic;
        Self {
            sessions: shared.started.load(Ordering::SeqCst),
            dropped_ticks: traffic.dropped_ticks.load(Ordering::SeqCst),
            dropped_messages: traffic.dropped_messages.load(Ordering::SeqCst),
            sessions_behind: traffic.sessions_behind.load(Ordering::SeqCst),
            refused_connections: shared.refused_connections.load(Ordering::SeqCst),
        }
    }
}

/// Serves on `listener` until `shutdown` completes, then ends every session and waits (up to
/// 10 s) for their recordings to be finished.
pub async fn serve(
    listener: TcpListener,
    config: ServerConfig,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<Served> {
    let shared = Arc::new(Shared::new(config).map_err(std::io::Error::other)?);
    let (tx, rx) = watch::channel(false);
    tokio::spawn(async move {
        shutdown.await;
        let _ = tx.send(true);
    });
    let router = app(Arc::clone(&shared), rx.clone());
    let deadline = http::serve(listener, router, Arc::clone(&shared), rx).await;
    loop {
        let ended = shared.ended.notified();
        tokio::pin!(ended);
        ended.as_mut().enable();
        if shared.live.load(Ordering::SeqCst) == 0 {
            return Ok(Served::of(&shared));
        }
        if tokio::time::timeout_at(deadline, ended).await.is_err() {
            return Err(std::io::Error::other(format!(
                "{} sessions did not finish their recordings in time",
                shared.live.load(Ordering::SeqCst)
            )));
        }
    }
}

/// Runs the server on its own runtime until SIGINT or SIGTERM; `ready` is told the address
/// once it listens.
pub fn run(
    config: ServerConfig,
    ready: impl FnOnce(std::net::SocketAddr),
) -> std::io::Result<Served> {
    malloc_tuning::tune();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let listener = TcpListener::bind(config.addr).await?;
        ready(listener.local_addr()?);
        serve(listener, config, stop_signal()).await
    })
}

async fn stop_signal() {
    #[cfg(unix)]
    {
        let mut term =
            match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
                Ok(s) => s,
                Err(_) => {
                    let _ = tokio::signal::ctrl_c().await;
                    return;
                }
            };
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}
