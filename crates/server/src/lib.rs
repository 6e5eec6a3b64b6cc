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
//! Limits ([`ServerConfig`]): loopback by default, a message size limit, a per-connection
//! rate limit, a maximum number of sessions, an idle timeout, and a graceful shutdown that
//! finishes every recording. The page's files are a fixed table: no file-system access.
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

mod assets;
mod config;
mod limits;
mod live;
mod protocol;
mod recording;
mod words;
mod ws;

use std::future::Future;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{State, WebSocketUpgrade};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use futures_util::StreamExt;
use tokio::net::TcpListener;
use tokio::sync::watch;

pub use config::ServerConfig;
pub use live::Shared;
pub use protocol::{parse, ClientMsg, ServerMsg, Settings};

/// How long shutdown waits for sessions to finish their recordings.
const FINISH_WAIT: Duration = Duration::from_secs(10);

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
            let (sink, stream) = socket.split();
            ws::session(sink, stream, state.shared, state.shutdown).await;
        })
}

/// What a server did, told when it stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Served {
    /// Sessions started.
    pub sessions: u64,
    /// Tick messages not sent because a tab did not read them fast enough.
    pub dropped_ticks: u64,
}

/// Serves on `listener` until `shutdown` completes, then ends every session and waits (up to
/// 10 s) for their recordings to be finished.
pub async fn serve(
    listener: TcpListener,
    config: ServerConfig,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<Served> {
    let shared = Arc::new(Shared::new(config));
    let (tx, rx) = watch::channel(false);
    let signal = async move {
        shutdown.await;
        let _ = tx.send(true);
    };
    axum::serve(listener, app(Arc::clone(&shared), rx))
        .with_graceful_shutdown(signal)
        .await?;
    let deadline = tokio::time::Instant::now() + FINISH_WAIT;
    loop {
        let ended = shared.ended.notified();
        tokio::pin!(ended);
        ended.as_mut().enable();
        if shared.live.load(Ordering::SeqCst) == 0 {
            return Ok(Served {
                sessions: shared.started.load(Ordering::SeqCst),
                dropped_ticks: shared.dropped_ticks.load(Ordering::SeqCst),
            });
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
